//! SVG pictures of a mesh: triangles (optionally shaded by their smallest
//! angle), boundary edges drawn heavier, and polylines (the scalpel path) on
//! top. Used by the `mesh_svg` and figure examples.

use super::SurfaceMesh;
use glam::{DVec2, DVec3};
use std::fmt::Write;

/// How 3D points are laid onto the picture.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Projection {
    /// Seen from above: (x, y). The natural view of a planar mesh.
    #[default]
    Top,
    /// Seen from the side: (x, z).
    Side,
    /// Seen from the front: (y, z), looking along −x.
    Front,
    /// An oblique view from direction (azimuth, elevation) in radians.
    Oblique {
        /// Rotation about z.
        azimuth: f64,
        /// Tilt above the xy-plane.
        elevation: f64,
    },
}

impl Projection {
    /// The 2D picture coordinates (y up) of `p`.
    pub fn project(self, p: DVec3) -> DVec2 {
        self.project_with_depth(p).0
    }

    /// The picture coordinates of `p` and its distance from the viewer along
    /// the view direction (larger is farther), for drawing back to front.
    pub fn project_with_depth(self, p: DVec3) -> (DVec2, f64) {
        match self {
            Projection::Top => (DVec2::new(p.x, p.y), -p.z),
            Projection::Side => (DVec2::new(p.x, p.z), p.y),
            Projection::Front => (DVec2::new(p.y, p.z), -p.x),
            Projection::Oblique { azimuth, elevation } => {
                let (s, c) = azimuth.sin_cos();
                let x = c * p.x - s * p.y;
                let toward = s * p.x + c * p.y;
                let (se, ce) = elevation.sin_cos();
                (
                    DVec2::new(x, ce * p.z - se * toward),
                    -(ce * toward + se * p.z),
                )
            }
        }
    }
}

/// A polyline drawn over the mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct Overlay {
    /// The points, in the mesh's coordinates.
    pub points: Vec<DVec3>,
    /// An SVG colour.
    pub color: String,
    /// Dashed (the paper draws the scalpel trajectory dotted).
    pub dashed: bool,
}

impl Overlay {
    /// A scalpel path: dotted, in red (the paper draws the trajectory dotted).
    pub fn scalpel_path(points: Vec<DVec3>) -> Self {
        Self {
            points,
            color: "#c0392b".into(),
            dashed: true,
        }
    }
}

/// What to draw.
#[derive(Clone, Debug, PartialEq)]
pub struct SvgOptions {
    /// The projection.
    pub projection: Projection,
    /// Picture width in pixels (height follows the mesh's aspect).
    pub width: f64,
    /// Shade each triangle by its smallest angle (red at 0°, white at 60°).
    pub shade_by_min_angle: bool,
    /// Polylines over the mesh.
    pub overlays: Vec<Overlay>,
    /// A caption under the picture.
    pub caption: Option<String>,
}

impl Default for SvgOptions {
    fn default() -> Self {
        Self {
            projection: Projection::Top,
            width: 480.0,
            shade_by_min_angle: false,
            overlays: Vec::new(),
            caption: None,
        }
    }
}

/// The colour for a smallest angle: red at 0°, white at 60° (equilateral).
fn shade(min_angle_deg: f64) -> String {
    let t = (min_angle_deg / 60.0).clamp(0.0, 1.0);
    let g = (90.0 + 165.0 * t) as u8;
    format!("rgb(255,{g},{g})")
}

/// The mesh as an SVG document.
pub fn to_svg(mesh: &SurfaceMesh, options: &SvgOptions) -> String {
    let proj = options.projection;
    let mut lo = DVec2::splat(f64::INFINITY);
    let mut hi = DVec2::splat(f64::NEG_INFINITY);
    let overlay_points = options
        .overlays
        .iter()
        .flat_map(|o| o.points.iter().copied());
    for q in mesh
        .vertices()
        .map(|v| mesh.position(v))
        .chain(overlay_points)
    {
        let q = proj.project(q);
        lo = lo.min(q);
        hi = hi.max(q);
    }
    if !lo.is_finite() {
        lo = DVec2::ZERO;
        hi = DVec2::ONE;
    }
    let span = (hi - lo).max(DVec2::splat(1e-9));
    let margin = 12.0;
    let scale = (options.width - 2.0 * margin) / span.x.max(span.y);
    let height = span.y * scale + 2.0 * margin;
    let width = span.x * scale + 2.0 * margin;
    let caption_h = if options.caption.is_some() { 22.0 } else { 0.0 };
    let map = |p: DVec3| {
        let q = proj.project(p);
        DVec2::new(margin + (q.x - lo.x) * scale, margin + (hi.y - q.y) * scale)
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{:.0}" height="{:.0}" viewBox="0 0 {:.1} {:.1}">"#,
        width,
        height + caption_h,
        width,
        height + caption_h
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    // Back to front (painter's order), each triangle followed by its boundary
    // edges, so the far side of a curved surface is hidden by the near side.
    let mut order: Vec<(f64, super::FaceId)> = mesh
        .faces()
        .map(|f| {
            let d: f64 = mesh
                .face_positions(f)
                .iter()
                .map(|&q| proj.project_with_depth(q).1)
                .sum();
            (d, f)
        })
        .collect();
    order.sort_by(|a, b| b.0.total_cmp(&a.0));
    let _ = writeln!(
        s,
        r##"<g stroke="#555" stroke-width="0.8" stroke-linejoin="round">"##
    );
    for (_, f) in order {
        let pts: Vec<DVec2> = mesh.face_positions(f).into_iter().map(map).collect();
        let fill = if options.shade_by_min_angle {
            let min = mesh
                .face_angles(f)
                .into_iter()
                .fold(f64::INFINITY, f64::min);
            shade(min.to_degrees())
        } else {
            "#eef3fb".to_string()
        };
        let _ = writeln!(
            s,
            r#"<polygon points="{:.2},{:.2} {:.2},{:.2} {:.2},{:.2}" fill="{}"/>"#,
            pts[0].x, pts[0].y, pts[1].x, pts[1].y, pts[2].x, pts[2].y, fill
        );
        for h in mesh.face_halfedges(f) {
            if mesh.is_boundary_edge(h.edge()) {
                let a = map(mesh.position(mesh.origin(h)));
                let b = map(mesh.position(mesh.target(h)));
                let _ = writeln!(
                    s,
                    r##"<line x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="#111" stroke-width="2.4" stroke-linecap="round"/>"##,
                    a.x, a.y, b.x, b.y
                );
            }
        }
    }
    let _ = writeln!(s, "</g>");
    for o in &options.overlays {
        let pts: Vec<String> = o
            .points
            .iter()
            .map(|&p| {
                let q = map(p);
                format!("{:.2},{:.2}", q.x, q.y)
            })
            .collect();
        let dash = if o.dashed {
            r#" stroke-dasharray="4 3""#
        } else {
            ""
        };
        let _ = writeln!(
            s,
            r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="1.6"{}/>"#,
            pts.join(" "),
            o.color,
            dash
        );
    }
    if let Some(c) = &options.caption {
        let _ = writeln!(
            s,
            r##"<text x="{:.1}" y="{:.1}" font-family="sans-serif" font-size="13" fill="#222">{}</text>"##,
            margin,
            height + 15.0,
            xml_escape(c)
        );
    }
    s.push_str("</svg>\n");
    s
}

/// Escapes text for SVG.
pub fn xml_escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// One series of a histogram chart.
#[derive(Clone, Debug, PartialEq)]
pub struct Series<'a> {
    /// The legend label.
    pub label: &'a str,
    /// The counts per bin.
    pub counts: &'a [usize],
    /// An SVG colour.
    pub color: &'a str,
}

/// A bar chart of histograms over [0°, 180°] with bins of `bin_width_deg`
/// (Figure 5.17): the series side by side in each bin.
pub fn histogram_svg(title: &str, bin_width_deg: f64, series: &[Series]) -> String {
    let bins = series
        .iter()
        .map(|s| s.counts.len())
        .max()
        .unwrap_or(0)
        .max(1);
    let top = series
        .iter()
        .flat_map(|s| s.counts.iter().copied())
        .max()
        .unwrap_or(1)
        .max(1) as f64;
    let (w, h, left, bottom, right, head) = (560.0, 300.0, 44.0, 40.0, 12.0, 44.0);
    let plot_w = w - left - right;
    let plot_h = h - bottom - head;
    let bin_w = plot_w / bins as f64;
    let bar_w = (bin_w - 4.0) / series.len().max(1) as f64;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.0} {h:.0}" font-family="sans-serif">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r##"<text x="{left}" y="18" font-size="14" fill="#222">{}</text>"##,
        xml_escape(title)
    );
    for (k, se) in series.iter().enumerate() {
        let x = left + 8.0 + k as f64 * 190.0;
        let _ = writeln!(
            s,
            r#"<rect x="{x:.1}" y="26" width="12" height="10" fill="{}"/>"#,
            se.color
        );
        let _ = writeln!(
            s,
            r##"<text x="{:.1}" y="35" font-size="11" fill="#222">{}</text>"##,
            x + 16.0,
            xml_escape(se.label)
        );
        for (i, &c) in se.counts.iter().enumerate() {
            if c == 0 {
                continue;
            }
            let bh = plot_h * c as f64 / top;
            let x = left + i as f64 * bin_w + 2.0 + k as f64 * bar_w;
            let _ = writeln!(
                s,
                r#"<rect x="{x:.1}" y="{:.1}" width="{:.1}" height="{bh:.1}" fill="{}"><title>{c}</title></rect>"#,
                head + plot_h - bh,
                bar_w.max(1.0),
                se.color
            );
        }
    }
    let base = head + plot_h;
    let _ = writeln!(
        s,
        r##"<line x1="{left}" y1="{base:.1}" x2="{:.1}" y2="{base:.1}" stroke="#333"/>"##,
        w - right
    );
    for i in 0..=bins {
        let deg = i as f64 * bin_width_deg;
        if i % 3 == 0 {
            let x = left + i as f64 * bin_w;
            let _ = writeln!(
                s,
                r##"<text x="{x:.1}" y="{:.1}" font-size="10" text-anchor="middle" fill="#333">{deg:.0}°</text>"##,
                base + 14.0
            );
        }
    }
    let _ = writeln!(
        s,
        r##"<text x="{left}" y="{:.1}" font-size="10" fill="#333">max {top:.0} triangles per bin</text>"##,
        base + 30.0
    );
    s.push_str("</svg>\n");
    s
}
