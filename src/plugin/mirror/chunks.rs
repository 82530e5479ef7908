//! The chunks of the rendered surface: spatial tiles of a few thousand
//! triangles, each with its own buffers written into a `Mesh` asset of its
//! own, patched where it changed (see [`super`]).

use super::super::attributes::Carried;
use super::Slot;
use crate::mesh::{FaceId, SurfaceMesh};
use bevy::mesh::{Indices, Mesh, MeshAccessError, VertexAttributeValues};
use glam::DVec3;
use std::collections::HashMap;

/// The buffers of one chunk: computed normals when the mesh the user gave
/// had none (else they are carried), and the carried attributes, in
/// [`Carried::ids`]' order.
#[derive(Clone, Debug)]
pub(super) struct Buffers {
    pub(super) positions: Vec<[f32; 3]>,
    pub(super) normals: Option<Vec<[f32; 3]>>,
    pub(super) uvs: Vec<[f32; 2]>,
    pub(super) indices: Vec<u32>,
    pub(super) extra: Vec<VertexAttributeValues>,
}

/// One chunk: its buffers, its Bevy vertices and its triangles.
#[derive(Debug)]
pub(super) struct Chunk {
    pub(super) buffers: Buffers,
    pub(super) slots: Vec<Slot>,
    /// Bevy vertices no corner uses.
    pub(super) free: Vec<u32>,
    /// Per triangle of the index buffer: the kernel face it shows.
    pub(super) face_of_tri: Vec<FaceId>,
    /// Whether it changed since [`Mirror::take_changed_chunks`].
    pub(super) changed: bool,
    /// Whether its `Mesh` holds its buffers as last written, but for the
    /// Bevy vertices in `dirty` and the triangles in `dirty_triangles`
    /// (written since) and what has grown: then a write copies only those
    /// (a frame of a cut rewrites a few dozen vertices of a chunk of
    /// thousands). False until the first write, and after a posed one.
    pub(super) synced: bool,
    /// How many Bevy vertices and indices its mesh held after the last
    /// write: a mesh with other lengths is not in sync, whatever `synced`
    /// says (someone else replaced it).
    pub(super) held: [usize; 2],
    pub(super) dirty: Vec<u32>,
    pub(super) dirty_triangles: Vec<u32>,
}

impl Chunk {
    /// Bevy vertex `s` was written.
    pub(super) fn dirty(&mut self, s: u32) {
        self.changed = true;
        if self.synced {
            self.dirty.push(s);
            self.bound_dirt();
        }
    }

    /// Triangle `t` of the index buffer was written.
    pub(super) fn dirty_triangle(&mut self, t: u32) {
        self.changed = true;
        if self.synced {
            self.dirty_triangles.push(t);
            self.bound_dirt();
        }
    }

    /// More written since the last write than the chunk holds (its mesh has
    /// not been written for a while): the next write is whole, and the
    /// lists stop growing.
    pub(super) fn bound_dirt(&mut self) {
        if self.dirty.len() + self.dirty_triangles.len() > self.slots.len() + self.face_of_tri.len()
        {
            self.unsync();
        }
    }

    /// Writes it into `mesh`: only what changed if `mesh` is in sync (see
    /// [`Chunk::synced`]) and little changed, else whole.
    /// Returns whether only what changed was copied.
    pub(super) fn write(
        &mut self,
        mesh: &mut Mesh,
        carried: Option<&Carried>,
    ) -> Result<bool, MeshAccessError> {
        let few = self.dirty.len() + self.dirty_triangles.len() < self.slots.len() / 2;
        let patched = self.synced
            && few
            && self
                .buffers
                .patch(mesh, carried, &self.dirty, &self.dirty_triangles, self.held)?;
        if !patched {
            self.buffers.clone().put(mesh, carried)?;
        }
        self.held = [self.buffers.positions.len(), self.buffers.indices.len()];
        self.synced = true;
        self.dirty.clear();
        self.dirty_triangles.clear();
        Ok(patched)
    }

    /// Its mesh no longer holds its buffers as written.
    pub(super) fn unsync(&mut self) {
        self.synced = false;
        self.dirty.clear();
        self.dirty_triangles.clear();
    }
}

/// The spatial tiles faces are sorted into: cubes of side `cell` from
/// `origin` (one tile when `cell` is infinite), each a chunk.
#[derive(Debug)]
pub(super) struct Tiles {
    pub(super) origin: DVec3,
    pub(super) cell: f64,
    pub(super) chunk_of: HashMap<[i32; 3], u32>,
}

impl Tiles {
    /// Tiles holding about `per_chunk` triangles each of `surface` (one tile
    /// for 0, or for a surface of fewer than two chunks' worth).
    pub(super) fn new(surface: &SurfaceMesh, per_chunk: usize) -> Self {
        let n = surface.face_count();
        let mut tiles = Tiles {
            origin: DVec3::ZERO,
            cell: f64::INFINITY,
            chunk_of: HashMap::new(),
        };
        if per_chunk == 0 || n <= 2 * per_chunk {
            return tiles;
        }
        let mut area = 0.0;
        let mut min = DVec3::splat(f64::INFINITY);
        for f in surface.faces() {
            let [a, b, c] = surface.face_positions(f);
            area += 0.5 * (b - a).cross(c - a).length();
            min = min.min(a).min(b).min(c);
        }
        // A piece of surface crossing a cube of side c has an area of
        // about c².
        let cell = (area * per_chunk as f64 / n as f64).sqrt();
        if cell.is_finite() && cell > 0.0 && min.is_finite() {
            tiles.origin = min;
            tiles.cell = cell;
        }
        tiles
    }

    /// The tile of point `p`.
    pub(super) fn key(&self, p: DVec3) -> [i32; 3] {
        if self.cell.is_infinite() {
            return [0; 3];
        }
        // (`as` saturates, and takes NaN to 0.)
        let q = ((p - self.origin) / self.cell).floor();
        [q.x as i32, q.y as i32, q.z as i32]
    }
}

impl Buffers {
    pub(super) fn empty(computed_normals: bool, extra: &[VertexAttributeValues]) -> Self {
        Self {
            positions: Vec::new(),
            normals: computed_normals.then(Vec::new),
            uvs: Vec::new(),
            indices: Vec::new(),
            extra: extra.to_vec(),
        }
    }

    /// Brings `mesh`, which holds these buffers as they were at an earlier
    /// write, up to date: what grew since is appended, and the Bevy vertices
    /// `dirty` and triangles `dirty_triangles` are copied. False when `mesh`
    /// turns out not to hold such buffers (other attributes, other formats,
    /// longer buffers), which [`Buffers::put`] then replaces whole.
    pub(super) fn patch(
        &self,
        mesh: &mut Mesh,
        carried: Option<&Carried>,
        dirty: &[u32],
        dirty_triangles: &[u32],
        [vertices, indices]: [usize; 2],
    ) -> Result<bool, MeshAccessError> {
        use super::super::attributes::{patch, patch_slice};
        use VertexAttributeValues as V;
        let extra = carried.map_or(0, |c| c.ids().count());
        let ours = 2 + usize::from(self.normals.is_some()) + extra;
        if mesh.try_attributes()?.count() != ours {
            return Ok(false);
        }
        let fits = match mesh.try_attribute_mut_option(Mesh::ATTRIBUTE_POSITION)? {
            Some(V::Float32x3(to)) => patch_slice(to, &self.positions, dirty, vertices),
            _ => false,
        };
        if !fits {
            return Ok(false);
        }
        if let Some(normals) = &self.normals {
            let fits = match mesh.try_attribute_mut_option(Mesh::ATTRIBUTE_NORMAL)? {
                Some(V::Float32x3(to)) => patch_slice(to, normals, dirty, vertices),
                _ => false,
            };
            if !fits {
                return Ok(false);
            }
        }
        let fits = match mesh.try_attribute_mut_option(Mesh::ATTRIBUTE_UV_0)? {
            Some(V::Float32x2(to)) => patch_slice(to, &self.uvs, dirty, vertices),
            _ => false,
        };
        if !fits {
            return Ok(false);
        }
        for (id, from) in carried.into_iter().flat_map(Carried::ids).zip(&self.extra) {
            let fits = match mesh.try_attribute_mut_option(id.id)? {
                Some(to) => patch(to, from, dirty, vertices),
                None => false,
            };
            if !fits {
                return Ok(false);
            }
        }
        let Some(Indices::U32(to)) = mesh.try_indices_mut_option()? else {
            return Ok(false);
        };
        if to.len() != indices {
            return Ok(false);
        }
        // Triangles leave from the end of the index buffer.
        to.truncate(self.indices.len());
        let old = to.len();
        to.extend_from_slice(&self.indices[old..]);
        for &t in dirty_triangles {
            let t = 3 * t as usize;
            if t + 3 <= old {
                to[t..t + 3].copy_from_slice(&self.indices[t..t + 3]);
            }
        }
        Ok(true)
    }

    /// Puts the buffers into `mesh`, replacing its own; any other vertex
    /// attribute is dropped, so every buffer has the same length.
    pub(super) fn put(
        self,
        mesh: &mut Mesh,
        carried: Option<&Carried>,
    ) -> Result<(), MeshAccessError> {
        let ours: Vec<_> = carried
            .into_iter()
            .flat_map(Carried::ids)
            .map(|a| a.id)
            .collect();
        let others: Vec<_> = mesh
            .try_attributes()?
            .map(|(a, _)| a.id)
            .filter(|&id| {
                id != Mesh::ATTRIBUTE_POSITION.id
                    && id != Mesh::ATTRIBUTE_NORMAL.id
                    && id != Mesh::ATTRIBUTE_UV_0.id
                    && !ours.contains(&id)
            })
            .collect();
        for id in others {
            mesh.try_remove_attribute(id)?;
        }
        mesh.try_insert_attribute(Mesh::ATTRIBUTE_POSITION, self.positions)?;
        if let Some(normals) = self.normals {
            mesh.try_insert_attribute(Mesh::ATTRIBUTE_NORMAL, normals)?;
        }
        mesh.try_insert_attribute(Mesh::ATTRIBUTE_UV_0, self.uvs)?;
        for (id, values) in carried.into_iter().flat_map(Carried::ids).zip(self.extra) {
            mesh.try_insert_attribute(*id, values)?;
        }
        mesh.try_insert_indices(Indices::U32(self.indices))
    }
}
