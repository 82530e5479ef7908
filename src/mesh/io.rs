//! Loading meshes from OBJ (through `tobj`) and glTF/GLB (through `gltf`)
//! files, and from generator specs.
//!
//! Vertices split at texture seams are welded by position for topology; their
//! texture coordinates are kept per corner (see [`BuildOptions`]). Every
//! problem is a [`MeshError`] naming the file and what is wrong.

use super::{BuildOptions, MeshError, RepairReport, SurfaceMesh, TriangleSoup, generate};
use base64::Engine;
use glam::{DMat4, DVec2, DVec3, Mat4};
use std::path::Path;

/// Loads a mesh from a file, choosing the reader by extension (`.obj`,
/// `.gltf`, `.glb`), and repairs what an exporter left in it (see
/// [`load_repaired`], which also says what was repaired).
pub fn load(path: impl AsRef<Path>) -> Result<SurfaceMesh, MeshError> {
    load_repaired(path).map(|(mesh, _)| mesh)
}

/// Loads a mesh from a file as [`load`] does, and says what
/// [`repair`](super::repair()) did when the strict constructor refused the
/// file's triangles (duplicate or degenerate triangles, non-manifold edges
/// or vertices): `None` when nothing was repaired.
pub fn load_repaired(
    path: impl AsRef<Path>,
) -> Result<(SurfaceMesh, Option<RepairReport>), MeshError> {
    let soup = load_soup(path)?;
    let (mesh, repaired) = SurfaceMesh::from_soup_repaired(&soup)?;
    Ok((mesh, repaired.map(|r| r.report)))
}

/// Loads a file with the strict constructor: any defect is an error.
pub fn load_strict(path: impl AsRef<Path>) -> Result<SurfaceMesh, MeshError> {
    SurfaceMesh::from_soup(&load_soup(path)?, BuildOptions::default())
}

/// Loads a file into indexed triangles without building the mesh.
///
/// A glTF file may be followed by one of Bevy's labels (as
/// `GltfAssetLabel` writes them) to name what to load: `file.glb#Scene1`
/// (that scene's meshes, merged, placed by their nodes), `file.glb#Mesh2`
/// (every primitive of mesh 2) or `file.glb#Mesh2/Primitive0` (one
/// primitive); a mesh and a primitive are read in their own coordinates, as
/// Bevy loads them. Only what is named is read, so a bad mesh elsewhere in
/// the file does not stop it. Without a label, the default scene.
pub fn load_soup(path: impl AsRef<Path>) -> Result<TriangleSoup, MeshError> {
    let path = path.as_ref();
    if let Some((file, label)) = path.to_str().and_then(|s| s.rsplit_once('#'))
        && is_gltf(Path::new(file))
    {
        return gltf_soup_of(Path::new(file), Some(label));
    }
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

/// Whether `path` names a `.gltf` or `.glb` file.
fn is_gltf(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"))
}

/// What a glTF label names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum GltfPart {
    Scene(usize),
    Mesh(usize),
    Primitive(usize, usize),
}

/// Parses a label of Bevy's `GltfAssetLabel` forms: `SceneN`, `MeshN`,
/// `MeshN/PrimitiveM`.
fn parse_label(label: &str) -> Option<GltfPart> {
    let number = |s: &str, prefix: &str| s.strip_prefix(prefix)?.parse::<usize>().ok();
    if let Some(n) = number(label, "Scene") {
        return Some(GltfPart::Scene(n));
    }
    match label.split_once('/') {
        Some((mesh, prim)) => Some(GltfPart::Primitive(
            number(mesh, "Mesh")?,
            number(prim, "Primitive")?,
        )),
        None => number(label, "Mesh").map(GltfPart::Mesh),
    }
}

/// A mesh from a generator spec (`grid:5x5`, `bell:14`, `random:500:7`, …;
/// see [`generate`]) or, when the argument is not a spec, from a file.
pub fn load_or_generate(arg: &str) -> Result<SurfaceMesh, MeshError> {
    load_or_generate_repaired(arg).map(|(mesh, _)| mesh)
}

/// [`load_or_generate`], saying what was repaired in a file (see
/// [`load_repaired`]).
pub fn load_or_generate_repaired(
    arg: &str,
) -> Result<(SurfaceMesh, Option<RepairReport>), MeshError> {
    let looks_like_spec = arg
        .split_once(':')
        .is_some_and(|(kind, _)| generate::SPEC_KINDS.contains(&kind));
    if looks_like_spec {
        Ok((generate::from_spec(arg)?, None))
    } else {
        load_repaired(arg)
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
    gltf_soup_of(path, None)
}

/// [`gltf_soup`] of what `label` names (see [`load_soup`]), or of the
/// default scene.
fn gltf_soup_of(path: &Path, label: Option<&str>) -> Result<TriangleSoup, MeshError> {
    let bytes = read_file(path)?;
    let malformed = |message: String| MeshError::Malformed {
        path: path.to_path_buf(),
        message,
    };
    let gltf = gltf::Gltf::from_slice(&bytes).map_err(|e| malformed(format!("glTF: {e}")))?;
    let part = match label {
        None => None,
        Some(label) => {
            let found = parse_label(label).filter(|part| match *part {
                GltfPart::Scene(n) => n < gltf.scenes().len(),
                GltfPart::Mesh(m) => m < gltf.meshes().len(),
                GltfPart::Primitive(m, p) => gltf
                    .meshes()
                    .nth(m)
                    .is_some_and(|mesh| p < mesh.primitives().len()),
            });
            Some(found.ok_or_else(|| MeshError::NoSuchLabel {
                path: path.to_path_buf(),
                label: label.to_string(),
                scenes: gltf.scenes().len(),
                meshes: gltf.meshes().len(),
            })?)
        }
    };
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
                    let relative =
                        inside_folder(uri).map_err(|why| MeshError::UriOutsideFolder {
                            path: path.to_path_buf(),
                            buffer: buffer.index(),
                            uri: uri.to_string(),
                            why,
                        })?;
                    let file = base_dir.join(relative);
                    // Read no more than the buffer declares (a file that is
                    // larger, or endless, is not read whole).
                    read_at_most(&file, buffer.length())?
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
    let only_primitive = match part {
        Some(GltfPart::Primitive(_, p)) => Some(p),
        _ => None,
    };
    let mut add_mesh = |mesh: gltf::Mesh, transform: DMat4| -> Result<(), MeshError> {
        for prim in mesh
            .primitives()
            .filter(|p| only_primitive.is_none_or(|only| p.index() == only))
        {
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
            // Every accessor read must lie inside its view and buffer, and be
            // dense: the reader would otherwise index past the data.
            let check = |a: gltf::Accessor, what: &'static str| -> Result<(), MeshError> {
                accessor_in_bounds(&a, &buffers).map_err(|e| match e {
                    Bounds::Sparse => MeshError::SparseAccessor {
                        path: path.to_path_buf(),
                        accessor: a.index(),
                        what,
                    },
                    Bounds::Past { needed, available } => MeshError::AccessorOutOfBounds {
                        path: path.to_path_buf(),
                        accessor: a.index(),
                        what,
                        needed,
                        available,
                    },
                })
            };
            if let Some(a) = prim.get(&gltf::Semantic::Positions) {
                check(a, "POSITION")?;
            }
            if let Some(a) = prim.indices() {
                check(a, "indices")?;
            }
            if let Some(a) = prim.get(&gltf::Semantic::TexCoords(0)) {
                check(a, "TEXCOORD_0")?;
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
                for (corner, &i) in tri.iter().enumerate() {
                    if i as usize >= positions.len() {
                        return Err(MeshError::IndexOutOfRange {
                            triangle: soup.triangles.len(),
                            corner,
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
    if let Some(GltfPart::Mesh(m) | GltfPart::Primitive(m, _)) = part {
        // In the mesh's own coordinates, as Bevy loads a labelled mesh.
        let mesh = gltf.meshes().nth(m).expect("the label was checked");
        add_mesh(mesh, DMat4::IDENTITY)?;
    }
    let scene = match part {
        None => gltf.default_scene().or_else(|| gltf.scenes().next()),
        Some(GltfPart::Scene(n)) => gltf.scenes().nth(n),
        Some(_) => None,
    };
    match scene {
        Some(scene) => {
            let mut stack: Vec<(gltf::Node, DMat4)> =
                scene.nodes().map(|n| (n, DMat4::IDENTITY)).collect();
            // Each node once: a cycle (or a node with two parents) would
            // otherwise be walked forever.
            let mut seen = vec![false; gltf.nodes().len()];
            while let Some((node, parent)) = stack.pop() {
                if std::mem::replace(&mut seen[node.index()], true) {
                    return Err(MeshError::NodeCycle {
                        path: path.to_path_buf(),
                        node: node.index(),
                    });
                }
                let local = Mat4::from_cols_array_2d(&node.transform().matrix()).as_dmat4();
                let world = parent * local;
                if let Some(mesh) = node.mesh() {
                    add_mesh(mesh, world)?;
                }
                stack.extend(node.children().map(|c| (c, world)));
            }
        }
        None if part.is_none() => {
            for mesh in gltf.meshes() {
                add_mesh(mesh, DMat4::IDENTITY)?;
            }
        }
        None => {}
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

/// The path a buffer URI names, if it stays inside the glTF file's folder:
/// a relative path (percent-escapes decoded) whose `..` never climbs above
/// the folder, with no scheme, drive or root.
fn inside_folder(uri: &str) -> Result<std::path::PathBuf, &'static str> {
    let decoded = percent_decode(uri).ok_or("a malformed percent-escape")?;
    if decoded.contains('\0') {
        return Err("a NUL character");
    }
    let first = decoded.split(['/', '\\']).next().unwrap_or("");
    if first.contains(':') {
        return Err("a URI scheme or a drive (only data: URIs and relative paths are read)");
    }
    if decoded.starts_with(['/', '\\']) {
        return Err("an absolute path");
    }
    let mut out = std::path::PathBuf::new();
    let mut depth = 0usize;
    for part in decoded.split(['/', '\\']) {
        match part {
            "" | "." => {}
            ".." => {
                depth = depth
                    .checked_sub(1)
                    .ok_or("a path that leaves the folder")?;
                out.pop();
            }
            name => {
                depth += 1;
                out.push(name);
            }
        }
    }
    if depth == 0 {
        return Err("no file name");
    }
    Ok(out)
}

/// `%XX` escapes decoded (`None` if one is malformed or the result is not
/// UTF-8).
fn percent_decode(s: &str) -> Option<String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// At most `limit` bytes of `file` (a buffer file longer than its glTF
/// declares is read only as far as it is used).
fn read_at_most(file: &Path, limit: usize) -> Result<Vec<u8>, MeshError> {
    use std::io::Read;
    let io = |source| MeshError::Io {
        path: file.to_path_buf(),
        source,
    };
    let f = std::fs::File::open(file).map_err(io)?;
    let mut data = Vec::new();
    f.take(limit as u64).read_to_end(&mut data).map_err(io)?;
    Ok(data)
}

/// Why an accessor cannot be read.
enum Bounds {
    Sparse,
    Past { needed: usize, available: usize },
}

/// Whether accessor `a` reads only inside its buffer view and its buffer's
/// data.
fn accessor_in_bounds(a: &gltf::Accessor, buffers: &[Vec<u8>]) -> Result<(), Bounds> {
    let view = match (a.view(), a.sparse()) {
        (Some(view), None) => view,
        _ => return Err(Bounds::Sparse),
    };
    let element = a.size();
    let stride = view.stride().unwrap_or(element).max(element);
    let count = a.count();
    let needed = if count == 0 {
        0
    } else {
        (count - 1)
            .checked_mul(stride)
            .and_then(|x| x.checked_add(element))
            .and_then(|x| x.checked_add(a.offset()))
            .unwrap_or(usize::MAX)
    };
    if needed > view.length() {
        return Err(Bounds::Past {
            needed,
            available: view.length(),
        });
    }
    let data = buffers.get(view.buffer().index()).map_or(0, Vec::len);
    let end = view.offset().saturating_add(view.length());
    if end > data {
        return Err(Bounds::Past {
            needed: end,
            available: data,
        });
    }
    Ok(())
}
