//! Where the incisions are in a screenshot, for `screenshot_check --along`:
//! each incision's realized path (entry, split points, exit) projected by the
//! scene's camera into the picture's pixels, written beside the screenshot as
//! `NAME.cut.json`.

use bevy::prelude::*;
use bevy_incision::plugin::SurfaceCutState;
use std::path::{Path, PathBuf};

/// The file written beside the screenshot `picture`: `NAME.cut.json`.
pub fn cut_file_for(picture: &Path) -> PathBuf {
    picture.with_extension("cut.json")
}

/// The incisions of `surfaces` as polylines in the picture's pixels (origin at
/// the top left, physical pixels: the viewport's logical pixels times
/// `scale`). Points the camera cannot see (behind it) break a polyline.
pub fn incisions_in_pixels<'a>(
    camera: &Camera,
    camera_at: &GlobalTransform,
    scale: f32,
    surfaces: impl IntoIterator<Item = (&'a SurfaceCutState, &'a GlobalTransform)>,
) -> Vec<Vec<[f32; 2]>> {
    let mut out = Vec::new();
    for (state, at) in surfaces {
        for incision in state.incisions() {
            let mut line = Vec::new();
            for &p in &incision.realized {
                let world = at.transform_point(state.to_local(p).as_vec3());
                match camera.world_to_viewport(camera_at, world) {
                    Ok(px) => line.push([px.x * scale, px.y * scale]),
                    Err(_) => {
                        if line.len() > 1 {
                            out.push(std::mem::take(&mut line));
                        }
                        line.clear();
                    }
                }
            }
            if line.len() > 1 {
                out.push(line);
            }
        }
    }
    out
}

/// Writes `NAME.cut.json` beside `picture`: its size and the incisions'
/// polylines in its pixels.
pub fn write_cut_file(
    picture: &Path,
    size: UVec2,
    incisions: &[Vec<[f32; 2]>],
) -> std::io::Result<PathBuf> {
    let path = cut_file_for(picture);
    let json = serde_json::json!({
        "picture": picture.file_name().map(|n| n.to_string_lossy().into_owned()),
        "width": size.x,
        "height": size.y,
        "incisions": incisions,
    });
    std::fs::write(&path, json.to_string())?;
    Ok(path)
}

/// What a scene taking one scripted picture does this frame
/// ([`screenshot_step`]).
pub enum Shot {
    /// Nothing yet (or the picture is being saved).
    Wait,
    /// Ask for the picture now (it is saved to the path given) and write
    /// where the incisions are in it.
    Take,
    /// The picture is saved (or was not, after 30 s): exit so.
    Exit(AppExit),
}

/// One scripted picture: once `ready` (the script played, the shaders had
/// time), a screenshot is taken to `path`, then the app exits when the file
/// exists. `requested` keeps when it was asked for. A picture left at `path`
/// by an earlier run is removed first, or the scene would exit before its
/// own is written.
pub fn screenshot_step(
    commands: &mut Commands,
    path: &Path,
    now: std::time::Duration,
    ready: bool,
    requested: &mut Option<std::time::Duration>,
) -> Shot {
    match *requested {
        None if ready => {
            let _ = std::fs::remove_file(path);
            commands
                .spawn(bevy::render::view::screenshot::Screenshot::primary_window())
                .observe(bevy::render::view::screenshot::save_to_disk(PathBuf::from(
                    path,
                )));
            *requested = Some(now);
            Shot::Take
        }
        Some(at) if path.exists() || now - at > std::time::Duration::from_secs(30) => {
            Shot::Exit(if path.exists() {
                AppExit::Success
            } else {
                error!("the screenshot {} was not saved", path.display());
                AppExit::error()
            })
        }
        _ => Shot::Wait,
    }
}
