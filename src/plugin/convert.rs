//! Conversion between Bevy [`Mesh`] assets and the kernel's [`SurfaceMesh`]:
//! the only file that knows both.

use crate::mesh::{BuildOptions, MeshError, SurfaceMesh, TriangleSoup, VertexId};
use bevy::asset::RenderAssetUsages;
use bevy::mesh::{Indices, Mesh, PrimitiveTopology, VertexAttributeValues};
use glam::{DVec2, DVec3};
use std::collections::HashMap;

/// Builds a kernel mesh from a Bevy triangle-list mesh: positions, indices (or
/// implicit ones) and `ATTRIBUTE_UV_0` if present. Vertices that a renderer
/// split at seams are welded by position for topology; their texture
/// coordinates are kept per corner.
pub fn surface_from_bevy_mesh(mesh: &Mesh) -> Result<SurfaceMesh, MeshError> {
    SurfaceMesh::from_soup(&soup_from_bevy_mesh(mesh)?, BuildOptions::default())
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
    let mut normals: HashMap<VertexId, DVec3> = HashMap::with_capacity(surface.vertex_count());
    for f in surface.faces() {
        let n = surface.face_normal(f);
        for v in surface.face_vertices(f) {
            *normals.entry(v).or_default() += n;
        }
    }
    let mut slot: HashMap<(VertexId, [u64; 2]), u32> =
        HashMap::with_capacity(surface.vertex_count());
    let mut positions: Vec<[f32; 3]> = Vec::with_capacity(surface.vertex_count());
    let mut out_normals: Vec<[f32; 3]> = Vec::with_capacity(surface.vertex_count());
    let mut uvs: Vec<[f32; 2]> = Vec::with_capacity(surface.vertex_count());
    let mut indices: Vec<u32> = Vec::with_capacity(surface.face_count() * 3);
    for f in surface.faces() {
        for h in surface.face_halfedges(f) {
            let v = surface.origin(h);
            let uv = surface.corner_uv(h);
            let key = (v, [uv.x.to_bits(), uv.y.to_bits()]);
            let i = *slot.entry(key).or_insert_with(|| {
                let p = surface.position(v);
                let n = normals
                    .get(&v)
                    .copied()
                    .unwrap_or(DVec3::Z)
                    .normalize_or(DVec3::Z);
                positions.push(p.as_vec3().to_array());
                out_normals.push(n.as_vec3().to_array());
                uvs.push(uv.as_vec2().to_array());
                (positions.len() - 1) as u32
            });
            indices.push(i);
        }
    }
    mesh.insert_attribute(Mesh::ATTRIBUTE_POSITION, positions);
    mesh.insert_attribute(Mesh::ATTRIBUTE_NORMAL, out_normals);
    mesh.insert_attribute(Mesh::ATTRIBUTE_UV_0, uvs);
    mesh.insert_indices(Indices::U32(indices));
}
