//! Conversion between Bevy [`Mesh`] assets and the kernel's [`SurfaceMesh`]:
//! the only file besides `mirror` (which keeps a rendered mesh in step with
//! a cut) that knows both.

use super::components::PlaneFrame;
use super::mirror::{Look, Mirror};
use crate::mesh::{
    BuildOptions, MeshError, RepairReport, RepairedSoup, SurfaceMesh, TriangleSoup, VertexId,
};
use bevy::asset::RenderAssetUsages;
use bevy::mesh::{Indices, Mesh, PrimitiveTopology, VertexAttributeValues};
use glam::{DVec2, DVec3};

/// Builds a kernel mesh from a Bevy triangle-list mesh: positions, indices (or
/// implicit ones) and `ATTRIBUTE_UV_0` if present. Vertices that a renderer
/// split at seams are welded by position for topology; their texture
/// coordinates are kept per corner.
pub fn surface_from_bevy_mesh(mesh: &Mesh) -> Result<SurfaceMesh, MeshError> {
    SurfaceMesh::from_soup(&soup_from_bevy_mesh(mesh)?, BuildOptions::default())
}

/// A Bevy mesh made ready to cut: its kernel mesh, and, when the strict
/// constructor refused the mesh as given (duplicate or degenerate
/// triangles, non-manifold edges or vertices: what exporters leave), the
/// repaired copy that is drawn and cut instead, with what was repaired.
#[derive(Debug)]
pub struct Prepared {
    /// The kernel mesh; its faces are the triangles of the mesh that is
    /// drawn (the repaired one, if any), in order.
    pub kernel: SurfaceMesh,
    /// The repaired Bevy mesh and what was done, if the mesh needed it.
    pub repaired: Option<(Mesh, RepairReport)>,
}

/// Builds the kernel mesh of a Bevy mesh as [`surface_from_bevy_mesh`]
/// does, and if that refuses it, repairs a copy (see
/// [`crate::mesh::repair()`]): the repaired Bevy mesh keeps every vertex
/// attribute of the corners that survive (a vertex split between two
/// sheets is copied whole). The error is the strict one when there was
/// nothing to repair, else why nothing cuttable is left.
pub fn prepare_bevy_mesh(mesh: &Mesh) -> Result<Prepared, MeshError> {
    let soup = soup_from_bevy_mesh(mesh)?;
    let (kernel, repaired) = SurfaceMesh::from_soup_repaired(&soup)?;
    let repaired = repaired.map(|r| (repaired_bevy_mesh(mesh, &r), r.report));
    Ok(Prepared { kernel, repaired })
}

/// The Bevy mesh of repaired triangles: one vertex per (repaired vertex,
/// original vertex) pair, with the original's attributes (positions from
/// the repair: a collapsed needle's vertex moves onto its neighbour).
/// Attributes without one value per vertex are left out, as the cut leaves
/// them out.
fn repaired_bevy_mesh(mesh: &Mesh, r: &RepairedSoup) -> Mesh {
    use super::attributes::{copy_element, empty_like};
    let n = mesh.count_vertices();
    let mut slot_of: std::collections::HashMap<(u32, u32), u32> = Default::default();
    let mut order: Vec<(u32, u32)> = Vec::new();
    let mut indices: Vec<u32> = Vec::with_capacity(3 * r.soup.triangles.len());
    for (tri, corners) in r.soup.triangles.iter().zip(&r.corners) {
        for k in 0..3 {
            let key = (tri[k], corners[k]);
            let slot = *slot_of.entry(key).or_insert_with(|| {
                order.push(key);
                (order.len() - 1) as u32
            });
            indices.push(slot);
        }
    }
    let mut out = Mesh::new(PrimitiveTopology::TriangleList, mesh.asset_usage);
    for (id, values) in mesh.attributes() {
        if values.len() != n {
            continue;
        }
        let buffer = if id.id == Mesh::ATTRIBUTE_POSITION.id {
            VertexAttributeValues::Float32x3(
                order
                    .iter()
                    .map(|&(v, _)| r.soup.positions[v as usize].as_vec3().to_array())
                    .collect(),
            )
        } else {
            let mut b = empty_like(values);
            for (slot, &(_, i)) in order.iter().enumerate() {
                copy_element(&mut b, slot, values, i as usize);
            }
            b
        };
        out.insert_attribute(*id, buffer);
    }
    out.insert_indices(Indices::U32(indices));
    out
}

/// The indexed triangles of a Bevy mesh.
pub fn soup_from_bevy_mesh(mesh: &Mesh) -> Result<TriangleSoup, MeshError> {
    if mesh.primitive_topology() != PrimitiveTopology::TriangleList {
        return Err(MeshError::NonTrianglePrimitive {
            primitive: format!("{:?}", mesh.primitive_topology()),
        });
    }
    let positions = match mesh.try_attribute_option(Mesh::ATTRIBUTE_POSITION) {
        Err(_) => return Err(MeshError::NotInMainWorld),
        Ok(None) => {
            return Err(MeshError::MissingAttribute {
                attribute: "POSITION",
            });
        }
        Ok(Some(VertexAttributeValues::Float32x3(p))) => p
            .iter()
            .map(|p| DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64))
            .collect::<Vec<_>>(),
        Ok(Some(other)) => {
            return Err(MeshError::NonTrianglePrimitive {
                primitive: format!("positions stored as {:?}", other.enum_variant_name()),
            });
        }
    };
    let uvs = match mesh.try_attribute_option(Mesh::ATTRIBUTE_UV_0) {
        Ok(Some(VertexAttributeValues::Float32x2(uv))) => Some(
            uv.iter()
                .map(|t| DVec2::new(t[0] as f64, t[1] as f64))
                .collect::<Vec<_>>(),
        ),
        _ => None,
    };
    let flat: Vec<u32> = match mesh.try_indices_option() {
        Err(_) => return Err(MeshError::NotInMainWorld),
        Ok(Some(Indices::U16(ix))) => ix.iter().map(|&i| i as u32).collect(),
        Ok(Some(Indices::U32(ix))) => ix.clone(),
        Ok(None) => (0..positions.len() as u32).collect(),
    };
    if !flat.len().is_multiple_of(3) {
        return Err(MeshError::NonTrianglePrimitive {
            primitive: format!("{} indices (not a multiple of 3)", flat.len()),
        });
    }
    let triangles: Vec<[u32; 3]> = flat.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
    Ok(match uvs {
        Some(uvs) if uvs.len() == positions.len() => {
            TriangleSoup::with_vertex_uvs(positions, triangles, &uvs)
        }
        _ => TriangleSoup {
            positions,
            triangles,
            corner_uvs: None,
        },
    })
}

/// A Bevy triangle-list mesh of `surface`: one Bevy vertex per (kernel vertex,
/// texture coordinate) pair, so seams stay sharp in the texture and an
/// incision's two sides, which are separate kernel vertices, shade apart.
/// Normals are area-weighted vertex normals.
pub fn bevy_mesh_from_surface(surface: &SurfaceMesh) -> Mesh {
    let mut mesh = Mesh::new(
        PrimitiveTopology::TriangleList,
        RenderAssetUsages::default(),
    );
    write_surface_into(surface, &mut mesh);
    mesh
}

/// Overwrites the positions, normals, texture coordinates and indices of
/// `mesh` with those of `surface` (see [`bevy_mesh_from_surface`]).
pub fn write_surface_into(surface: &SurfaceMesh, mesh: &mut Mesh) {
    write_mapped_surface_into(surface, mesh, |p| p);
}

/// [`write_surface_into`] with every kernel position mapped by `place` first
/// (a cutter working in a plane's own 2D frame maps its positions back to the
/// surface's frame this way).
pub fn write_mapped_surface_into(
    surface: &SurfaceMesh,
    mesh: &mut Mesh,
    place: impl Fn(DVec3) -> DVec3,
) {
    write_opened_surface_into(surface, mesh, place, 0.0, |_| false);
}

/// [`write_mapped_surface_into`], with the sides of the incisions drawn apart
/// by `opening` (a distance in the kernel mesh's units): each boundary vertex
/// for which `keep` is false is moved that far toward the inside of its fan
/// of triangles, in the rendered mesh only. A visual aid that makes a cut
/// visible as a gap; the kernel mesh is unchanged.
///
/// Vertex attributes other than positions, normals and texture coordinates
/// are dropped (their lengths would no longer match). Panics if the mesh's
/// data has been moved to the render world (as Bevy's own setters do); the
/// plugin itself never calls it on such a mesh.
pub fn write_opened_surface_into(
    surface: &SurfaceMesh,
    mesh: &mut Mesh,
    place: impl Fn(DVec3) -> DVec3,
    opening: f64,
    keep: impl Fn(VertexId) -> bool,
) {
    let look = Look {
        place,
        opening,
        keep,
        carried: None,
    };
    Mirror::build(surface, &look, 0)
        .write_whole(mesh, None)
        .expect(
            "bevy_incision: write_opened_surface_into needs a mesh whose data is in the main world",
        );
}

/// How far (relative to the mesh's size) a vertex may lie off the plane of a
/// flat surface: rounding in an `f32` mesh, not real curvature.
pub const PLANE_TOLERANCE: f64 = 1e-6;

/// Why [`flatten`] refused.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Flatten {
    /// The mesh does not lie in one plane.
    Curved,
    /// Laid into its plane, the mesh is invalid (it folds over itself there).
    Invalid(String),
}

/// Lays a flat mesh into its plane's own frame (z = 0, its triangles
/// counter-clockwise), where the planar cutter works, and returns the frame
/// that maps it back.
pub fn flatten(mut mesh: SurfaceMesh) -> Result<(SurfaceMesh, PlaneFrame), Flatten> {
    let f = mesh
        .faces()
        .max_by(|&a, &b| mesh.face_area(a).total_cmp(&mesh.face_area(b)))
        .ok_or(Flatten::Curved)?;
    let [a, b, _] = mesh.face_positions(f);
    let n = mesh.face_normal(f).normalize_or_zero();
    let u = (b - a).normalize_or_zero();
    if n == DVec3::ZERO || u == DVec3::ZERO {
        return Err(Flatten::Curved);
    }
    let frame = PlaneFrame {
        origin: a,
        u,
        v: n.cross(u),
        n,
    };
    let (mut lo, mut hi) = (DVec3::splat(f64::MAX), DVec3::splat(f64::MIN));
    for v in mesh.vertices() {
        lo = lo.min(mesh.position(v));
        hi = hi.max(mesh.position(v));
    }
    let size = (hi - lo).length().max(f64::MIN_POSITIVE);
    let flat = mesh
        .vertices()
        .all(|v| frame.to_plane(mesh.position(v)).z.abs() <= PLANE_TOLERANCE * size);
    if !flat {
        return Err(Flatten::Curved);
    }
    for v in mesh.vertices().collect::<Vec<_>>() {
        let q = frame.to_plane(mesh.position(v));
        mesh.set_position(v, DVec3::new(q.x, q.y, 0.0));
    }
    mesh.validate()
        .map_err(|e| Flatten::Invalid(format!("laid into its plane, the mesh is invalid: {e}")))?;
    Ok((mesh, frame))
}
