//! Checks the screenshots the scenes take, for CI: that neither is blank, and
//! that the scripted cut changed the picture where it was made.
//!
//! ```text
//! cargo run --example screenshot_check -- BEFORE.png AFTER.png [--along AFTER.cut.json]
//! ```
//!
//! `BEFORE` is the scene without the script, `AFTER` with it, from the same
//! fixed camera. A picture is *blank* when its pixels hardly vary (a black
//! frame taken before the shaders were ready, or a scene that drew nothing).
//! A pixel *changed* when it differs by more than 24 levels in some channel.
//! The cut must change at least 40 pixels and less than a third of the
//! picture (the scene itself must not have changed).
//!
//! With `--along`, the file the scene wrote beside `AFTER` (the incisions'
//! realized paths projected into its pixels), the change must lie along the
//! cut: the paths are walked pixel by pixel, and at least 80% of those points
//! must have a changed pixel within 3 pixels. Parts of a cut hidden behind the
//! surface count against it, so scripts cut where the camera looks.
//!
//! Prints one JSON line; exit status 0 when every check passes, 1 when one
//! fails, 2 on bad arguments or unreadable files.

use std::process::ExitCode;

struct Picture {
    width: u32,
    height: u32,
    rgb: Vec<[u8; 3]>,
}

fn load(path: &str) -> Result<Picture, String> {
    let file = std::fs::File::open(path).map_err(|e| format!("{path}: {e}"))?;
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .map_err(|e| format!("{path}: {e}"))?;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| format!("{path}: picture too large"))?;
    let mut buf = vec![0; size];
    let info = reader
        .next_frame(&mut buf)
        .map_err(|e| format!("{path}: {e}"))?;
    let channels = match info.color_type {
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        other => {
            return Err(format!(
                "{path}: colour type {other:?}, expected RGB or RGBA"
            ));
        }
    };
    if info.bit_depth != png::BitDepth::Eight {
        return Err(format!(
            "{path}: {:?} bits per channel, expected 8",
            info.bit_depth
        ));
    }
    let rgb = buf[..info.buffer_size()]
        .chunks_exact(channels)
        .map(|p| [p[0], p[1], p[2]])
        .collect();
    Ok(Picture {
        width: info.width,
        height: info.height,
        rgb,
    })
}

/// The standard deviation of the pixels' luminance.
fn spread(p: &Picture) -> f64 {
    let lum: Vec<f64> = p
        .rgb
        .iter()
        .map(|c| 0.299 * c[0] as f64 + 0.587 * c[1] as f64 + 0.114 * c[2] as f64)
        .collect();
    let mean = lum.iter().sum::<f64>() / lum.len().max(1) as f64;
    (lum.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / lum.len().max(1) as f64).sqrt()
}

/// How much of the incisions' paths (polylines in pixels) has a changed
/// pixel within `radius`: (points walked inside the picture, points near a
/// change).
fn along(
    changed: &[bool],
    width: u32,
    height: u32,
    lines: &[Vec<[f64; 2]>],
    radius: i64,
) -> (usize, usize) {
    let is_changed = |x: i64, y: i64| {
        x >= 0
            && y >= 0
            && x < width as i64
            && y < height as i64
            && changed[(y * width as i64 + x) as usize]
    };
    let (mut walked, mut near) = (0, 0);
    for line in lines {
        for w in line.windows(2) {
            let ([x0, y0], [x1, y1]) = (w[0], w[1]);
            let steps = ((x1 - x0).hypot(y1 - y0).ceil() as usize).max(1);
            for i in 0..steps {
                let t = i as f64 / steps as f64;
                let (x, y) = (
                    (x0 + t * (x1 - x0)).round() as i64,
                    (y0 + t * (y1 - y0)).round() as i64,
                );
                if x < 0 || y < 0 || x >= width as i64 || y >= height as i64 {
                    continue;
                }
                walked += 1;
                let hit = (-radius..=radius)
                    .any(|dy| (-radius..=radius).any(|dx| is_changed(x + dx, y + dy)));
                near += usize::from(hit);
            }
        }
    }
    (walked, near)
}

/// The incisions' polylines from a scene's `.cut.json`, checked against the
/// picture's size.
fn load_cut(path: &str, width: u32, height: u32) -> Result<Vec<Vec<[f64; 2]>>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let json: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{path}: {e}"))?;
    let size = (json["width"].as_u64(), json["height"].as_u64());
    if size != (Some(width as u64), Some(height as u64)) {
        return Err(format!(
            "{path}: written for a {:?}x{:?} picture, the picture is {width}x{height}",
            size.0, size.1
        ));
    }
    let lines = json["incisions"]
        .as_array()
        .ok_or_else(|| format!("{path}: no \"incisions\" list"))?;
    lines
        .iter()
        .map(|line| {
            line.as_array()
                .ok_or_else(|| format!("{path}: an incision is not a list of points"))?
                .iter()
                .map(|p| match (p[0].as_f64(), p[1].as_f64()) {
                    (Some(x), Some(y)) => Ok([x, y]),
                    _ => Err(format!("{path}: a point is not [x, y]")),
                })
                .collect()
        })
        .collect()
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (before, after, cut) = match args.as_slice() {
        [b, a] => (b, a, None),
        [b, a, flag, c] if flag == "--along" => (b, a, Some(c)),
        _ => {
            eprintln!("usage: screenshot_check BEFORE.png AFTER.png [--along AFTER.cut.json]");
            return ExitCode::from(2);
        }
    };
    let (a, b) = match (load(before), load(after)) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("screenshot_check: {e}");
            return ExitCode::from(2);
        }
    };
    if (a.width, a.height) != (b.width, b.height) {
        eprintln!(
            "screenshot_check: the pictures differ in size ({}x{} and {}x{})",
            a.width, a.height, b.width, b.height
        );
        return ExitCode::from(1);
    }
    let lines = match cut.map(|c| load_cut(c, a.width, a.height)).transpose() {
        Ok(l) => l,
        Err(e) => {
            eprintln!("screenshot_check: {e}");
            return ExitCode::from(2);
        }
    };
    let changed_at: Vec<bool> = a
        .rgb
        .iter()
        .zip(&b.rgb)
        .map(|(p, q)| (0..3).any(|k| (p[k] as i32 - q[k] as i32).abs() > 24))
        .collect();
    let changed = changed_at.iter().filter(|&&c| c).count();
    let (sa, sb) = (spread(&a), spread(&b));
    let blank = sa < 4.0 || sb < 4.0;
    let total = a.rgb.len();
    let cut_visible = changed >= 40 && changed < total / 3;
    let mut along_json = String::new();
    let mut along_ok = true;
    if let Some(lines) = &lines {
        let (walked, near) = along(&changed_at, a.width, a.height, lines, 3);
        let fraction = near as f64 / walked.max(1) as f64;
        along_ok = walked >= 20 && fraction >= 0.8;
        along_json = format!(
            ", \"incisions\": {}, \"path_pixels\": {walked}, \"path_changed_fraction\": {fraction:.3}, \"changed_along_cut\": {along_ok}",
            lines.len()
        );
        if walked < 20 {
            eprintln!(
                "screenshot_check: the cut file has {walked} path pixels inside the picture; no incision to check"
            );
        } else if !along_ok {
            eprintln!(
                "screenshot_check: only {:.0}% of the cut's path changed (80% needed)",
                100.0 * fraction
            );
        }
    }
    println!(
        "{{\"width\": {}, \"height\": {}, \"spread_before\": {sa:.1}, \"spread_after\": {sb:.1}, \"changed_pixels\": {changed}, \"blank\": {blank}, \"cut_visible\": {cut_visible}{along_json}}}",
        a.width, a.height
    );
    if blank {
        eprintln!("screenshot_check: a picture is blank");
    }
    if !cut_visible {
        eprintln!("screenshot_check: the cut did not change the picture as expected");
    }
    if blank || !cut_visible || !along_ok {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}
