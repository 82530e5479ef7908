//! Loading meshes from OBJ (through `tobj`) and glTF/GLB (through `gltf`)
//! files, and from generator specs.
//!
//! Vertices split at texture seams are welded by position for topology; their
//! texture coordinates are kept per corner (see [`BuildOptions`]). Every
//! problem is a [`MeshError`] naming the file and what is wrong.

use super::{BuildOptions, MeshError, SurfaceMesh, TriangleSoup, generate};
use base64::Engine;
use glam::{DMat4, DVec2, DVec3, Mat4};
use std::path::Path;

/// Loads a mesh from a file, choosing the reader by extension (`.obj`,
/// `.gltf`, `.glb`).
pub fn load(path: impl AsRef<Path>) -> Result<SurfaceMesh, MeshError> {
    let soup = load_soup(path)?;
    SurfaceMesh::from_soup(&soup, BuildOptions::default())
}

/// Loads a file into indexed triangles without building the mesh.
pub fn load_soup(path: impl AsRef<Path>) -> Result<TriangleSoup, MeshError> {
    let path = path.as_ref();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    match ext.as_deref() {
        Some("obj") => obj_soup(path),
        Some("gltf") | Some("glb") => gltf_soup(path),
        _ => Err(MeshError::UnsupportedFormat {
            path: path.to_path_buf(),
        }),
    }
}

/// A mesh from a generator spec (`grid:5x5`, `bell:14`, `random:500:7`, …;
/// see [`generate`]) or, when the argument is not a spec, from a file.
pub fn load_or_generate(arg: &str) -> Result<SurfaceMesh, MeshError> {
    let looks_like_spec = arg
        .split_once(':')
        .is_some_and(|(kind, _)| generate::SPEC_KINDS.contains(&kind));
    if looks_like_spec {
        Ok(generate::from_spec(arg)?)
    } else {
        load(arg)
    }
}

fn read_file(path: &Path) -> Result<Vec<u8>, MeshError> {
    std::fs::read(path).map_err(|source| MeshError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Reads an OBJ file. Polygons are triangulated; all objects in the file are
/// merged into one soup. Texture coordinates are kept per corner when the file
/// has them for every corner, with v turned to the glTF/Bevy convention
/// (`v = 1 − v_obj`, origin at the image's top left).
pub fn obj_soup(path: &Path) -> Result<TriangleSoup, MeshError> {
    let bytes = read_file(path)?;
    obj_soup_from_bytes(&bytes, path)
}

/// Parses OBJ text (`path` is only used in messages).
pub fn obj_soup_from_bytes(bytes: &[u8], path: &Path) -> Result<TriangleSoup, MeshError> {
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let mut reader = std::io::BufReader::new(bytes);
    let (models, _materials) = tobj::load_obj_buf(&mut reader, &options, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(|e| MeshError::Malformed {
        path: path.to_path_buf(),
        message: format!("OBJ: {e}"),
    })?;
    let mut soup = TriangleSoup::default();
    let mut uvs: Vec<[DVec2; 3]> = Vec::new();
    let mut all_have_uvs = true;
    for model in &models {
        let m = &model.mesh;
        let base = soup.positions.len() as u32;
        soup.positions.extend(
            m.positions
                .chunks_exact(3)
                .map(|p| DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64)),
        );
        let has_uv = !m.texcoords.is_empty() && m.texcoord_indices.len() == m.indices.len();
        all_have_uvs &= has_uv;
        for (t, tri) in m.indices.chunks_exact(3).enumerate() {
            soup.triangles
                .push([base + tri[0], base + tri[1], base + tri[2]]);
            if has_uv {
                let corner = |k: usize| {
                    let i = m.texcoord_indices[3 * t + k] as usize;
                    match m.texcoords.get(2 * i..2 * i + 2) {
                        // OBJ counts v upwards; glTF and Bevy count it downwards.
                        Some(uv) => DVec2::new(uv[0] as f64, 1.0 - uv[1] as f64),
                        None => DVec2::NAN,
                    }
                };
                uvs.push([corner(0), corner(1), corner(2)]);
            }
        }
    }
    if soup.triangles.is_empty() && soup.positions.is_empty() {
        return Err(MeshError::Empty {
            what: "the OBJ file has no vertices or faces",
        });
    }
    if all_have_uvs && !uvs.is_empty() {
        soup.corner_uvs = Some(uvs);
    }
    Ok(soup)
}

/// Reads a glTF (`.gltf` with external or embedded buffers) or binary GLB
/// file: every triangle primitive of the default scene (or of every mesh, when
/// the file has no scene), placed by its node's world transform, merged into
/// one soup. Texture coordinates come from `TEXCOORD_0`.
pub fn gltf_soup(path: &Path) -> Result<TriangleSoup, MeshError> {
    let bytes = read_file(path)?;
    let malformed = |message: String| MeshError::Malformed {
        path: path.to_path_buf(),
        message,
    };
    let gltf = gltf::Gltf::from_slice(&bytes).map_err(|e| malformed(format!("glTF: {e}")))?;
    let base_dir = path.parent().unwrap_or(Path::new("."));
    let mut buffers: Vec<Vec<u8>> = Vec::new();
    for buffer in gltf.buffers() {
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => gltf
                .blob
                .clone()
                .ok_or_else(|| malformed("the GLB binary chunk is missing".into()))?,
            gltf::buffer::Source::Uri(uri) => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    let (_, b64) = rest.split_once(";base64,").ok_or_else(|| {
                        malformed(format!("buffer {}: unsupported data URI", buffer.index()))
                    })?;
                    base64::engine::general_purpose::STANDARD
                        .decode(b64)
                        .map_err(|e| {
                            malformed(format!("buffer {}: bad base64: {e}", buffer.index()))
                        })?
                } else {
                    let file = base_dir.join(uri);
                    std::fs::read(&file).map_err(|source| MeshError::Io { path: file, source })?
                }
            }
        };
        if data.len() < buffer.length() {
            return Err(malformed(format!(
                "buffer {} holds {} bytes but declares {}",
                buffer.index(),
                data.len(),
                buffer.length()
            )));
        }
        buffers.push(data);
    }
    let mut soup = TriangleSoup::default();
    let mut uvs: Vec<[DVec2; 3]> = Vec::new();
    let mut all_have_uvs = true;
    let mut add_mesh = |mesh: gltf::Mesh, transform: DMat4| -> Result<(), MeshError> {
        for prim in mesh.primitives() {
            if prim.mode() != gltf::mesh::Mode::Triangles {
                return Err(MeshError::NonTrianglePrimitive {
                    primitive: format!(
                        "{:?} (mesh {}, primitive {})",
                        prim.mode(),
                        mesh.index(),
                        prim.index()
                    ),
                });
            }
            let reader = prim.reader(|b| buffers.get(b.index()).map(|d| d.as_slice()));
            let positions: Vec<DVec3> = reader
                .read_positions()
                .ok_or(MeshError::MissingAttribute {
                    attribute: "POSITION",
                })?
                .map(|p| {
                    transform.transform_point3(DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64))
                })
                .collect();
            let base = soup.positions.len() as u32;
            let indices: Vec<u32> = match reader.read_indices() {
                Some(ix) => ix.into_u32().collect(),
                None => (0..positions.len() as u32).collect(),
            };
            if !indices.len().is_multiple_of(3) {
                return Err(malformed(format!(
                    "mesh {} primitive {}: {} indices is not a whole number of triangles",
                    mesh.index(),
                    prim.index(),
                    indices.len()
                )));
            }
            let tex: Option<Vec<DVec2>> = reader.read_tex_coords(0).map(|t| {
                t.into_f32()
                    .map(|uv| DVec2::new(uv[0] as f64, uv[1] as f64))
                    .collect()
            });
            all_have_uvs &= tex.is_some();
            for tri in indices.chunks_exact(3) {
                for &i in tri {
                    if i as usize >= positions.len() {
                        return Err(MeshError::IndexOutOfRange {
                            triangle: soup.triangles.len(),
                            corner: 0,
                            index: i,
                            vertex_count: positions.len(),
                        });
                    }
                }
                soup.triangles
                    .push([base + tri[0], base + tri[1], base + tri[2]]);
                if let Some(tex) = &tex {
                    uvs.push(
                        [0, 1, 2].map(|k| tex.get(tri[k] as usize).copied().unwrap_or(DVec2::NAN)),
                    );
                }
            }
            soup.positions.extend(positions);
        }
        Ok(())
    };
    let scene = gltf.default_scene().or_else(|| gltf.scenes().next());
    match scene {
        Some(scene) => {
            let mut stack: Vec<(gltf::Node, DMat4)> =
                scene.nodes().map(|n| (n, DMat4::IDENTITY)).collect();
            while let Some((node, parent)) = stack.pop() {
                let local = Mat4::from_cols_array_2d(&node.transform().matrix()).as_dmat4();
                let world = parent * local;
                if let Some(mesh) = node.mesh() {
                    add_mesh(mesh, world)?;
                }
                stack.extend(node.children().map(|c| (c, world)));
            }
        }
        None => {
            for mesh in gltf.meshes() {
                add_mesh(mesh, DMat4::IDENTITY)?;
            }
        }
    }
    if soup.triangles.is_empty() {
        return Err(MeshError::Empty {
            what: "the glTF file has no triangle meshes",
        });
    }
    if all_have_uvs {
        soup.corner_uvs = Some(uvs);
    }
    Ok(soup)
}
