//! The incision split on a surface (Figure 5.5, §5.3.1), and the split that
//! opens a puncture's constrained edge into an incision (§5.3.2).

use super::chart::TangentChart;
use super::{PathPoint, SurfaceCutter, SurfacePhase};
use crate::cut::remesh::{self, Chart};
use crate::cut::report::StepReport;
use crate::cut::segment_crossing;
use crate::geom;
use crate::mesh::VertexId;
use crate::mesh::delaunay::is_delaunay;
use glam::{DVec2, DVec3};

impl SurfaceCutter {
    /// §5.3.2: the constrained edge from the entry node `e` to the active node
    /// becomes a real incision when it fails the empty-circle test: a node is
    /// put on it where the path is closest to the line through the two
    /// opposite nodes, and the two halves are dissected.
    pub(super) fn puncture_split(&mut self, report: &mut StepReport, a: VertexId, e: VertexId) {
        let Some(ha) = self.mesh.find_halfedge(a, e) else {
            return;
        };
        let limit = self.params.flip_deviation * self.scale_at(a);
        let legal = is_delaunay(&self.mesh, ha.edge());
        if legal
            && match &self.inc().phase {
                SurfacePhase::Puncture { path, .. } => {
                    farthest_from_chord(path, self.mesh.position(e), self.mesh.position(a))
                        .is_none_or(|(d, _)| d <= limit)
                }
                _ => true,
            }
        {
            return;
        }
        let (Some(_), Some(_)) = (self.mesh.face(ha), self.mesh.face(ha.twin())) else {
            return;
        };
        let o1 = self.mesh.origin(self.mesh.prev(ha));
        let o2 = self.mesh.origin(self.mesh.prev(ha.twin()));
        let chart = TangentChart::at(&self.mesh, a);
        let (p1, p2) = (
            chart.p2(self.mesh.position(o1)),
            chart.p2(self.mesh.position(o2)),
        );
        let SurfacePhase::Puncture { path, .. } = &self.inc().phase else {
            return;
        };
        let pe = PathPoint {
            at: self.mesh.position(e),
            uv: self.mesh.vertex_uv(e),
        };
        let pa = PathPoint {
            at: self.mesh.position(a),
            uv: self.mesh.vertex_uv(a),
        };
        let crossing = if legal {
            farthest_from_chord(path, pe.at, pa.at).map(|(_, i)| (i, path[i]))
        } else {
            path_crossing(&chart, path, p1, p2).or_else(|| {
                path_crossing(&chart, &[pe, pa], p1, p2)
                    .map(|(_, x)| (path.len().saturating_sub(2), x))
            })
        };
        let Some((seg, mut x)) = crossing else {
            return;
        };
        if self.params.guards {
            // Ours (issue 28): the node goes where the two halves keep
            // their triangles' shape, the path's point or one nearer the
            // constrained edge; with none, the split waits for the next
            // step (on `body:24` a shaky blade's split left 4.9°).
            let (pe, pa) = (self.mesh.position(e), self.mesh.position(a));
            let d = pa - pe;
            let t =
                ((x.at - pe).dot(d) / d.length_squared().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
            let on_edge = pe + d * t;
            let Some(y) = (0..4)
                .map(|k| on_edge + (x.at - on_edge) * 0.5f64.powi(k))
                .chain([on_edge])
                .find(|&y| remesh::opens_well(&self.mesh, e, a, y))
            else {
                return;
            };
            x.at = y;
        }
        let rest: Vec<PathPoint> = std::iter::once(x)
            .chain(path.get(seg + 1..).unwrap_or(&[]).iter().copied())
            .collect();
        let uv = x.uv;
        let placed = |mesh: &mut crate::mesh::SurfaceMesh, m| mesh.set_vertex_uv(m, uv);
        if remesh::open_puncture(report, &mut self.mesh, e, a, x.at, placed).is_none() {
            return;
        }
        let entry_at = pe.at;
        let rec = self.record();
        rec.realized = vec![entry_at, x.at];
        self.inc_mut().phase = SurfacePhase::Incising {
            active: a,
            path: rest,
        };
        self.legalize_around(report, a);
    }

    /// Figure 5.5 on a surface: the incision split. Returns whether a split
    /// was made. With [`CutParams::split_angle_deg`](crate::cut::CutParams)
    /// (ours), cut edges that fail the Delaunay test are split only once a
    /// triangle on them has an angle past it.
    pub(super) fn incision_split(&mut self, report: &mut StepReport, a: VertexId) -> bool {
        let Some(quad) = remesh::cut_quad(&self.mesh, a) else {
            return false;
        };
        let m = &self.mesh;
        let chart = TangentChart::at(m, a);
        let pa = chart.p2(m.position(a));
        let c = (chart.p2(m.position(quad.c1)) + chart.p2(m.position(quad.c2))) * 0.5;
        let (p1, p2) = (chart.p2(m.position(quad.o1)), chart.p2(m.position(quad.o2)));
        let SurfacePhase::Incising { path, .. } = &self.inc().phase else {
            return false;
        };
        let back = PathPoint {
            at: (m.position(quad.c1) + m.position(quad.c2)) * 0.5,
            uv: (m.vertex_uv(quad.c1) + m.vertex_uv(quad.c2)) * 0.5,
        };
        let stray = farthest_from_chord(path, back.at, m.position(a));
        let limit = self.params.flip_deviation * self.scale_at(a);
        let legal = geom::is_delaunay_edge_2d(pa, c, p1, p2)
            || self.params.split_angle_deg.is_some_and(|split_angle| {
                // Our addition (issue 11): the triangles on the cut edges
                // are still well shaped, so no split yet.
                let corner = |o: VertexId, x: VertexId, y: VertexId| {
                    geom::angle_at(m.position(o), m.position(x), m.position(y))
                };
                let most = split_angle.to_radians();
                corner(quad.o1, quad.c1, a) <= most && corner(quad.o2, a, quad.c2) <= most
            });
        if legal && stray.is_none_or(|(d, _)| d <= limit) {
            return false;
        }
        // Our addition: between two nodes the active node snapped to, a
        // chord on the surface that the path keeps near needs no split.
        if legal
            && self.inc().snapped == Some(a)
            && self.chord_serves(
                beside_chord(path, back.at, m.position(a)),
                back.at,
                m.position(a),
            )
        {
            return false;
        }
        let tip = PathPoint {
            at: m.position(a),
            uv: m.vertex_uv(a),
        };
        let crossing = if legal {
            // The path strays from the chord of the cut edges: split where it
            // strays most, so the incision follows the surface.
            stray.map(|(_, i)| (i, path[i]))
        } else {
            path_crossing(&chart, path, p1, p2)
                .or_else(|| path_crossing(&chart, &[back, tip], p1, p2).map(|(_, x)| (0, x)))
        };
        let Some((mut seg, mut x)) = crossing else {
            return false;
        };
        // Our addition (issue 11): no split right before a node the active
        // node has just snapped to (§5.3.1), whichever rule asks for it; the
        // cut edges to that node stay as they are.
        // Our additions keep splits h̄/2 from other incision nodes.
        let gap = self.params.bend_tolerance.map(|_| 0.5 * self.scale_at(a));
        if let Some(gap) = gap
            && self.inc().snapped == Some(a)
            && (x.at - self.mesh.position(a)).length() < gap
        {
            return false;
        }
        if !legal && let Some(gap) = gap {
            // Our addition, as in the plane: a split this close behind the
            // last incision node would leave a short incision edge and thin
            // triangles on it; the nodes go a little farther along the path.
            let tip = self.mesh.position(a);
            if (x.at - back.at).length() < gap
                && (tip - back.at).length() > 2.0 * gap
                && let Some(i) = path.iter().position(|p| (p.at - back.at).length() >= gap)
                && i + 1 < path.len()
            {
                seg = i;
                x = path[i];
            }
        }
        if legal && let Some(gap) = gap {
            // The same for a split where the path strays from the chord: the
            // point that strays most among those h̄/2 from the last incision
            // node, or none yet.
            if (x.at - back.at).length() < gap {
                let tip = self.mesh.position(a);
                let far = farthest_from_chord_where(path, back.at, tip, |p| {
                    (p.at - back.at).length() >= gap
                });
                match far {
                    Some((d, i)) if d > limit => {
                        seg = i;
                        x = path[i];
                    }
                    _ => return false,
                }
            }
        }
        if gap.is_some()
            && (x.at - self.mesh.position(a)).length() < remesh::CUT_EDGE_FLOOR * self.scale_at(a)
        {
            // Our addition (issue 28): nor right behind the tip, whose cut
            // edge to the new nodes would be as short (0.085 h on `bell:22`
            // under a shaky blade: 4.3° after the flips); the split comes
            // when the tip has gone on.
            return false;
        }
        let normal = chart.dir3((c - pa).perp().normalize_or_zero());
        let delta = self.params.split_dilation * self.scale_at(a);
        let dilated = [x.at + normal * delta, x.at - normal * delta];
        let Some([n1, n2]) = remesh::split_cut_edges(report, &mut self.mesh, &quad, dilated, x.at)
        else {
            return false;
        };
        self.mesh.set_vertex_uv(n1, x.uv);
        self.mesh.set_vertex_uv(n2, x.uv);
        if let Some(path) = self.path_mut() {
            let mut rest = vec![x];
            rest.extend_from_slice(&path[(seg + 1).min(path.len())..]);
            *path = rest;
        }
        self.record().realized.push(x.at);
        self.inc_mut().snapped = None;
        true
    }
}

/// Where the stored `path`, seen in `chart`, first crosses segment `p1p2`:
/// the index of the path segment and the point (position and texture
/// coordinate interpolated along it).
fn path_crossing(
    chart: &TangentChart,
    path: &[PathPoint],
    p1: DVec2,
    p2: DVec2,
) -> Option<(usize, PathPoint)> {
    for (i, w) in path.windows(2).enumerate() {
        let (q0, q1) = (chart.p2(w[0].at), chart.p2(w[1].at));
        if let Some((t, _)) = segment_crossing(q0, q1, p1, p2) {
            return Some((
                i,
                PathPoint {
                    at: w[0].at.lerp(w[1].at, t),
                    uv: w[0].uv.lerp(w[1].uv, t),
                },
            ));
        }
    }
    None
}

impl SurfaceCutter {
    /// Our addition (issue 11, with `bend_tolerance`; off in the paper's
    /// method): the path strays from the chord `from`–`to` of the cut edges
    /// by `stray`, more than `flip_deviation` maybe, but no more than
    /// `bend_tolerance`, and the chord itself lies within `flip_deviation`
    /// of the surface. Then no split is needed there: the incision is on the
    /// surface and follows the path within the tolerance. Where the blade
    /// runs beside a row of nodes it snaps to (a column of the bell's
    /// lattice), a split between two of them made the incision zigzag, with
    /// triangles of 150° and more between.
    pub(super) fn chord_serves(&self, stray: f64, from: DVec3, to: DVec3) -> bool {
        let Some(t) = self.params.bend_tolerance else {
            return false;
        };
        let limit = self.params.flip_deviation * self.scale.at_point(from);
        stray <= t * self.scale.at_point(from)
            && [0.25, 0.5, 0.75]
                .iter()
                .all(|&s| self.reference.within(from.lerp(to, s), limit))
    }
}

/// How far the points of `path` that lie beside the chord `from`–`to`
/// (their projection onto its line falls inside it) stray from it. After a
/// snap the stored path may begin before `from`, where the incision went
/// through other nodes.
fn beside_chord(path: &[PathPoint], from: DVec3, to: DVec3) -> f64 {
    let d = to - from;
    let len2 = d.length_squared();
    if len2 == 0.0 {
        return 0.0;
    }
    path.iter()
        .filter(|p| (0.0..=1.0).contains(&((p.at - from).dot(d) / len2)))
        .map(|p| geom::point_segment_distance(p.at, from, to).0)
        .fold(0.0, f64::max)
}

/// The inner point of `path` farthest from the chord `from`–`to`: its
/// distance and index (none for a path of fewer than three points).
fn farthest_from_chord(path: &[PathPoint], from: DVec3, to: DVec3) -> Option<(f64, usize)> {
    farthest_from_chord_where(path, from, to, |_| true)
}

/// [`farthest_from_chord`] among the inner points `keep` accepts.
fn farthest_from_chord_where(
    path: &[PathPoint],
    from: DVec3,
    to: DVec3,
    keep: impl Fn(&PathPoint) -> bool,
) -> Option<(f64, usize)> {
    path.iter()
        .enumerate()
        .skip(1)
        .take(path.len().saturating_sub(2))
        .filter(|(_, p)| keep(p))
        .map(|(i, p)| (geom::point_segment_distance(p.at, from, to).0, i))
        .max_by(|a, b| a.0.total_cmp(&b.0))
}
