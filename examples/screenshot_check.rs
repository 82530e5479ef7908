//! Checks the screenshots the scenes take, for CI: that neither is blank, and
//! that the scripted cut changed the picture where it was made.
//!
//! ```text
//! cargo run --example screenshot_check -- BEFORE.png AFTER.png
//! ```
//!
//! `BEFORE` is the scene without the script, `AFTER` with it, from the same
//! fixed camera. A picture is *blank* when its pixels hardly vary (a black
//! frame taken before the shaders were ready, or a scene that drew nothing).
//! The cut must change at least 40 pixels (by more than 24 levels in some
//! channel), and less than a third of the picture (the scene itself must not
//! have changed). Prints one JSON line; exit status 0 when both checks pass,
//! 1 when one fails, 2 on bad arguments or unreadable files.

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

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [before, after] = args.as_slice() else {
        eprintln!("usage: screenshot_check BEFORE.png AFTER.png");
        return ExitCode::from(2);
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
    let changed = a
        .rgb
        .iter()
        .zip(&b.rgb)
        .filter(|(p, q)| (0..3).any(|k| (p[k] as i32 - q[k] as i32).abs() > 24))
        .count();
    let (sa, sb) = (spread(&a), spread(&b));
    let blank = sa < 4.0 || sb < 4.0;
    let total = a.rgb.len();
    let cut_visible = changed >= 40 && changed < total / 3;
    println!(
        "{{\"width\": {}, \"height\": {}, \"spread_before\": {sa:.1}, \"spread_after\": {sb:.1}, \"changed_pixels\": {changed}, \"blank\": {blank}, \"cut_visible\": {cut_visible}}}",
        a.width, a.height
    );
    if blank {
        eprintln!("screenshot_check: a picture is blank");
    }
    if !cut_visible {
        eprintln!("screenshot_check: the cut did not change the picture as expected");
    }
    if blank || !cut_visible {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}
