//! The rendered mesh kept in step with the kernel mesh (the work of
//! [`super::IncisionSystems::Regenerate`]).
//!
//! A [`Mirror`] knows where each kernel face and vertex sits in the Bevy
//! meshes' buffers. The rendered surface is split into *chunks*: spatial
//! tiles of a few thousand triangles (a face goes to the tile of its
//! centroid when it is first written), each written into a `Mesh` asset of
//! its own, so that a frame of a cut rewrites, and Bevy uploads again, only
//! the chunks the cut touched, not the whole surface. Within a chunk there
//! is one Bevy vertex per (kernel vertex, texture coordinate, attribute
//! source) corner, so that seams stay sharp in the texture and the two sides
//! of an incision, which are separate kernel vertices, shade apart; a kernel
//! vertex on a chunk border has a Bevy vertex in each chunk, all written
//! alike (the normal of its whole fan), so shading is continuous across the
//! border. One triangle in a chunk's index buffer per live kernel face.
//!
//! A frame that changed a few faces (the kernel's
//! [`FaceLog::Mirror`](crate::mesh::FaceLog::Mirror)) rewrites only those
//! triangles and the vertices of their corners, so the cost of a frame
//! follows what the cut changed, not the size of the mesh; the mirror's
//! tables grow in [`Blocks`], never copying more than a block of themselves. A changed chunk's
//! `Mesh` is patched where it changed, not written whole. The mirror also
//! keeps the smallest angle over every face (in groups of face slots), for
//! [`super::SurfaceRemeshed`].

use super::attributes::{Carried, Source};
use crate::mesh::metrics::face_smallest_angle;
use crate::mesh::{FaceId, SurfaceMesh, VertexId};
use crate::util::blocks::Blocks;
use bevy::mesh::{Mesh, MeshAccessError, VertexAttributeValues};
use glam::DVec3;

/// No slot, triangle or chunk.
const NONE: u32 = u32::MAX;

/// How many triangles a chunk holds by default
/// ([`CuttableSurface::chunk_triangles`](super::CuttableSurface::chunk_triangles)).
pub const CHUNK_TRIANGLES: usize = 4096;

/// How a kernel position becomes a rendered one.
pub(crate) struct Look<'a, P, K> {
    /// From the cutter's frame to the mesh's local coordinates.
    pub place: P,
    /// How far the sides of an incision are drawn apart (see
    /// [`super::convert::write_opened_surface_into`]).
    pub opening: f64,
    /// The boundary vertices the opening leaves alone (the surface's own rim).
    pub keep: K,
    /// The attributes of the mesh the user gave, carried per corner (`None`:
    /// positions, computed normals and texture coordinates only).
    pub carried: Option<&'a Carried>,
}

/// A Bevy vertex: its chunk and its number in that chunk's buffers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct SlotRef {
    chunk: u32,
    local: u32,
}

const NO_SLOT: SlotRef = SlotRef {
    chunk: NONE,
    local: NONE,
};

/// One Bevy vertex: the kernel vertex it shows, the key that tells seam
/// copies apart (its texture coordinate's bits and the source of its other
/// attributes), how many face corners use it (0: free for reuse), and the
/// next Bevy vertex of the same kernel vertex (in any chunk).
#[derive(Clone, Copy, Debug)]
struct Slot {
    vertex: VertexId,
    key: Key,
    refs: u32,
    /// Where its carried attributes come from.
    source: Option<Source>,
    next: SlotRef,
}

/// A corner's texture coordinate (as bits) and the source of its carried
/// attributes ([`Source::key`]).
type Key = [u64; 6];

mod chunks;
mod smallest_angle;
#[cfg(test)]
mod tests;

use chunks::{Buffers, Chunk, Tiles};
use smallest_angle::SmallestAngle;

/// Where the kernel mesh is in the chunks' buffers.
#[derive(Debug)]
pub(crate) struct Mirror {
    /// Per kernel face slot: its chunk, its triangle's number in that
    /// chunk's index buffer, and the chunk's Bevy vertices of its corners as
    /// written.
    chunk_of_face: Blocks<u32>,
    tri_of_face: Blocks<u32>,
    corners: Blocks<[u32; 3]>,
    /// Per kernel vertex: its first Bevy vertex (the others follow
    /// [`Slot::next`]).
    first: Blocks<SlotRef>,
    chunks: Vec<Chunk>,
    tiles: Tiles,
    /// Whether normals are computed (the mesh the user gave had none).
    computed_normals: bool,
    /// Empty buffers for the carried attributes (a new chunk's).
    empty_extra: Vec<VertexAttributeValues>,
    /// Per kernel face slot: the smallest angle it was written with.
    angles: SmallestAngle,
    /// Marks for this update's faces and vertices (a face or vertex is seen
    /// when its mark equals `stamp`).
    face_mark: Blocks<u32>,
    vertex_mark: Blocks<u32>,
    stamp: u32,
    /// How many chunk writes copied only what changed.
    patched: usize,
    /// The original triangles nearest the moved vertices met so far.
    nearest: super::attributes::NearestMemo,
}

impl Mirror {
    /// Writes all of `surface` into chunks of about `per_chunk` triangles
    /// (one chunk for 0); every chunk is then changed.
    pub(crate) fn build<P: Fn(DVec3) -> DVec3, K: Fn(VertexId) -> bool>(
        surface: &SurfaceMesh,
        look: &Look<'_, P, K>,
        per_chunk: usize,
    ) -> Self {
        let mut mirror = Mirror {
            chunk_of_face: Blocks::default(),
            tri_of_face: Blocks::default(),
            corners: Blocks::default(),
            first: Blocks::default(),
            chunks: Vec::new(),
            tiles: Tiles::new(surface, per_chunk),
            computed_normals: look.carried.is_none_or(|c| !c.normals),
            empty_extra: look.carried.map_or(Vec::new(), Carried::empty_buffers),
            angles: SmallestAngle::default(),
            face_mark: Blocks::default(),
            vertex_mark: Blocks::default(),
            stamp: 0,
            patched: 0,
            nearest: super::attributes::nearest_memo(),
        };
        mirror.apply(surface, surface.faces(), look);
        mirror
    }

    /// Rewrites what the faces in `changed` (made, changed or freed since the
    /// last build or update) changed, in the chunks they are in.
    pub(crate) fn update<P: Fn(DVec3) -> DVec3, K: Fn(VertexId) -> bool>(
        &mut self,
        surface: &SurfaceMesh,
        changed: Vec<FaceId>,
        look: &Look<'_, P, K>,
    ) {
        self.apply(surface, changed.into_iter(), look);
    }

    /// How many chunks there are.
    pub(crate) fn chunk_count(&self) -> usize {
        self.chunks.len()
    }

    /// The chunks that changed since the last call, in order.
    pub(crate) fn take_changed_chunks(&mut self) -> Vec<usize> {
        let mut out = Vec::new();
        for (k, c) in self.chunks.iter_mut().enumerate() {
            if std::mem::take(&mut c.changed) {
                out.push(k);
            }
        }
        out
    }

    /// How many triangles chunk `k` holds.
    #[cfg(test)]
    fn chunk_triangles(&self, k: usize) -> usize {
        self.chunks[k].face_of_tri.len()
    }

    /// Writes chunk `k` into `mesh`, whole: its buffers replace the mesh's,
    /// and any other vertex attribute of the mesh (whose length would no
    /// longer match) is dropped.
    pub(crate) fn write_chunk(
        &mut self,
        k: usize,
        mesh: &mut Mesh,
        carried: Option<&Carried>,
    ) -> Result<(), MeshAccessError> {
        let patched = self.chunks[k].write(mesh, carried)?;
        self.patched += usize::from(patched);
        Ok(())
    }

    /// Writes every chunk into `mesh` as one (the whole surface). Written
    /// into chunk 0's own mesh, it leaves buffers longer than the chunk's
    /// (or, for a surface of one chunk, the chunk's own), so the chunk's next
    /// write is still right.
    pub(crate) fn write_whole(
        &self,
        mesh: &mut Mesh,
        carried: Option<&Carried>,
    ) -> Result<(), MeshAccessError> {
        let mut all = Buffers::empty(self.computed_normals, &self.empty_extra);
        for c in &self.chunks {
            let base = all.positions.len() as u32;
            let b = &c.buffers;
            all.positions.extend_from_slice(&b.positions);
            if let (Some(to), Some(from)) = (&mut all.normals, &b.normals) {
                to.extend_from_slice(from);
            }
            all.uvs.extend_from_slice(&b.uvs);
            all.indices.extend(b.indices.iter().map(|i| i + base));
            for (to, from) in all.extra.iter_mut().zip(&b.extra) {
                super::attributes::append(to, from);
            }
        }
        all.put(mesh, carried)
    }

    /// Carried attribute `k` of kernel vertex `v` as last written (the
    /// buffer and the element of its first Bevy vertex), for what hangs
    /// from it (the wound walls).
    pub(crate) fn extra_of(
        &self,
        v: VertexId,
        k: usize,
    ) -> Option<(&VertexAttributeValues, usize)> {
        let at = *self.first.get(v.index())?;
        if at == NO_SLOT {
            return None;
        }
        let c = &self.chunks[at.chunk as usize];
        Some((c.buffers.extra.get(k)?, at.local as usize))
    }

    /// The original triangle whose attributes kernel vertex `v` took (its
    /// first Bevy vertex's), for posing what hangs from it.
    pub(crate) fn source_triangle(&self, v: VertexId) -> Option<usize> {
        let at = *self.first.get(v.index())?;
        if at == NO_SLOT {
            return None;
        }
        self.slot(at).source.map(Source::triangle)
    }

    /// The smallest angle of the mesh as last written, in degrees (∞ when it
    /// has no triangle).
    pub(crate) fn smallest_angle_deg(&self) -> f64 {
        self.angles.smallest.to_degrees()
    }

    /// How many triangles the chunks hold.
    #[cfg(test)]
    fn triangle_count(&self) -> usize {
        self.chunks.iter().map(|c| c.face_of_tri.len()).sum()
    }

    /// The chunk a face not yet written goes to: the tile of its centroid
    /// (made if new).
    fn chunk_for(&mut self, surface: &SurfaceMesh, f: FaceId) -> u32 {
        let [a, b, c] = surface.face_positions(f);
        let key = self.tiles.key((a + b + c) / 3.0);
        if let Some(&k) = self.tiles.chunk_of.get(&key) {
            return k;
        }
        let k = self.chunks.len() as u32;
        self.chunks.push(Chunk {
            buffers: Buffers::empty(self.computed_normals, &self.empty_extra),
            slots: Vec::new(),
            free: Vec::new(),
            face_of_tri: Vec::new(),
            changed: true,
            synced: false,
            held: [0; 2],
            dirty: Vec::new(),
            dirty_triangles: Vec::new(),
        });
        self.tiles.chunk_of.insert(key, k);
        k
    }

    /// The update itself: takes the changed faces' old triangles and corners
    /// back, writes the live ones again, and rewrites every vertex a changed
    /// face touches (its normal and opening depend on its whole fan).
    fn apply<P: Fn(DVec3) -> DVec3, K: Fn(VertexId) -> bool>(
        &mut self,
        surface: &SurfaceMesh,
        changed: impl Iterator<Item = FaceId>,
        look: &Look<'_, P, K>,
    ) {
        self.grow(surface);
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            self.face_mark.fill(0);
            self.vertex_mark.fill(0);
            self.stamp = 1;
        }
        let mut faces = Vec::new();
        let mut touched = Vec::new();
        // First every changed face gives back its corners (a freed vertex's
        // Bevy vertices become free; a vertex handle used again finds them
        // gone or, with the same texture coordinate, takes one back).
        for f in changed {
            let i = f.index();
            if self.face_mark[i] == self.stamp {
                continue;
            }
            self.face_mark[i] = self.stamp;
            faces.push(f);
            if self.tri_of_face[i] != NONE {
                let chunk = self.chunk_of_face[i];
                for local in self.corners[i] {
                    let s = SlotRef { chunk, local };
                    let v = self.slot(s).vertex;
                    self.release(s);
                    self.touch(v, &mut touched);
                }
            }
            self.angles.set(i, f64::NAN);
        }
        // Then the live ones take corners again and are (re)written; the
        // freed ones leave their chunk's index buffer (its last triangle
        // moves into the hole).
        for f in faces {
            let i = f.index();
            if surface.is_face_alive(f) {
                let written = self.tri_of_face[i] != NONE;
                let chunk = if written {
                    self.chunk_of_face[i]
                } else {
                    self.chunk_for(surface, f)
                };
                let hs = surface.face_halfedges(f);
                let mut corner = [NONE; 3];
                for (k, h) in hs.into_iter().enumerate() {
                    let v = surface.origin(h);
                    let uv = surface.corner_uv(h);
                    let source = look
                        .carried
                        .map(|c| (c, c.source(surface, h, &mut self.nearest)));
                    let [a, b, c, d] = source.map_or([0; 4], |(_, s)| s.key());
                    let key = [uv.x.to_bits(), uv.y.to_bits(), a, b, c, d];
                    corner[k] = self.acquire(v, key, chunk, uv, source);
                    self.touch(v, &mut touched);
                }
                self.corners[i] = corner;
                let c = &mut self.chunks[chunk as usize];
                if written {
                    let t = self.tri_of_face[i] as usize;
                    c.buffers.indices[3 * t..3 * t + 3].copy_from_slice(&corner);
                    c.dirty_triangle(t as u32);
                } else {
                    self.tri_of_face[i] = c.face_of_tri.len() as u32;
                    self.chunk_of_face[i] = chunk;
                    c.face_of_tri.push(f);
                    c.buffers.indices.extend(corner);
                    c.dirty_triangle(self.tri_of_face[i]);
                }
                // (max: a degenerate triangle's NaN counts as 0.)
                self.angles.set(i, face_smallest_angle(surface, f).max(0.0));
            } else if self.tri_of_face[i] != NONE {
                let t = self.tri_of_face[i] as usize;
                let c = &mut self.chunks[self.chunk_of_face[i] as usize];
                c.changed = true;
                let last = c.face_of_tri.len() - 1;
                if t != last {
                    let moved = c.face_of_tri[last];
                    c.face_of_tri[t] = moved;
                    self.tri_of_face[moved.index()] = t as u32;
                    c.buffers.indices.copy_within(3 * last..3 * last + 3, 3 * t);
                    c.dirty_triangle(t as u32);
                }
                c.face_of_tri.pop();
                c.buffers.indices.truncate(3 * last);
                self.tri_of_face[i] = NONE;
                self.chunk_of_face[i] = NONE;
            }
        }
        for v in touched {
            if surface.is_vertex_alive(v) && self.first[v.index()] != NO_SLOT {
                self.write_vertex(surface, v, look);
            }
        }
        self.angles.update();
    }

    /// Makes the per-handle tables as long as the mesh's handle ranges.
    fn grow(&mut self, surface: &SurfaceMesh) {
        let faces = surface.face_capacity();
        self.tri_of_face.grow_to(faces, NONE);
        self.chunk_of_face.grow_to(faces, NONE);
        self.corners.grow_to(faces, [NONE; 3]);
        self.angles.grow_to(faces);
        self.face_mark.grow_to(faces, 0);
        let vertices = surface.vertex_capacity();
        self.first.grow_to(vertices, NO_SLOT);
        self.vertex_mark.grow_to(vertices, 0);
    }

    fn touch(&mut self, v: VertexId, touched: &mut Vec<VertexId>) {
        if self.vertex_mark[v.index()] != self.stamp {
            self.vertex_mark[v.index()] = self.stamp;
            touched.push(v);
        }
    }

    fn slot(&self, s: SlotRef) -> &Slot {
        &self.chunks[s.chunk as usize].slots[s.local as usize]
    }

    /// The Bevy vertex in `chunk` of corner (`v`, `key`), made if it has
    /// none yet (with texture coordinate `uv` and the carried attributes of
    /// `source`); one more corner uses it. Returns its number in the chunk.
    fn acquire(
        &mut self,
        v: VertexId,
        key: Key,
        chunk: u32,
        uv: glam::DVec2,
        source: Option<(&Carried, Source)>,
    ) -> u32 {
        let mut at = self.first[v.index()];
        while at != NO_SLOT {
            let slot = self.slot(at);
            if at.chunk == chunk && slot.key == key {
                break;
            }
            at = slot.next;
        }
        let local = if at != NO_SLOT {
            at.local
        } else {
            let slot = Slot {
                vertex: v,
                key,
                refs: 0,
                source: source.map(|(_, s)| s),
                next: self.first[v.index()],
            };
            let uv = uv.as_vec2().to_array();
            let c = &mut self.chunks[chunk as usize];
            let local = match c.free.pop() {
                Some(s) => {
                    c.slots[s as usize] = slot;
                    c.buffers.uvs[s as usize] = uv;
                    s
                }
                None => {
                    c.slots.push(slot);
                    c.buffers.positions.push([0.0; 3]);
                    if let Some(n) = &mut c.buffers.normals {
                        n.push([0.0; 3]);
                    }
                    c.buffers.uvs.push(uv);
                    (c.slots.len() - 1) as u32
                }
            };
            if let Some((carried, source)) = source {
                carried.write(source, &mut c.buffers.extra, local as usize);
            }
            c.dirty(local);
            self.first[v.index()] = SlotRef { chunk, local };
            local
        };
        self.chunks[chunk as usize].slots[local as usize].refs += 1;
        local
    }

    /// One corner fewer uses Bevy vertex `s`; with none left it is freed
    /// (and leaves its kernel vertex's list).
    fn release(&mut self, s: SlotRef) {
        let slot = &mut self.chunks[s.chunk as usize].slots[s.local as usize];
        slot.refs -= 1;
        if slot.refs > 0 {
            return;
        }
        let (v, next) = (slot.vertex, slot.next);
        self.chunks[s.chunk as usize].free.push(s.local);
        if self.first[v.index()] == s {
            self.first[v.index()] = next;
            return;
        }
        let mut at = self.first[v.index()];
        while at != NO_SLOT {
            let n = self.slot(at).next;
            if n == s {
                self.chunks[at.chunk as usize].slots[at.local as usize].next = next;
                return;
            }
            at = n;
        }
        debug_assert!(false, "a Bevy vertex missing from its vertex's list");
    }

    /// The rendered position (opened, in the mesh's local coordinates) and
    /// the area-weighted normal of kernel vertex `v`.
    fn placed<P: Fn(DVec3) -> DVec3, K: Fn(VertexId) -> bool>(
        surface: &SurfaceMesh,
        v: VertexId,
        look: &Look<'_, P, K>,
    ) -> (DVec3, DVec3) {
        let p = surface.position(v);
        let mut normal = DVec3::ZERO;
        for h in surface.outgoing(v) {
            if let Some(f) = surface.face(h) {
                let [a, b, c] = surface.face_positions(f).map(&look.place);
                normal += (b - a).cross(c - a);
            }
        }
        // The sides parted as the wound walls hang from them.
        let opened = if look.opening == 0.0 || !surface.is_boundary_vertex(v) || (look.keep)(v) {
            p
        } else {
            crate::cut::walls::parted(surface, v, look.opening)
        };
        ((look.place)(opened), normal.normalize_or(DVec3::Z))
    }

    /// Writes the position (opened) and, unless the normals are carried, the
    /// area-weighted normal of kernel vertex `v` into each of its Bevy
    /// vertices, in every chunk.
    fn write_vertex<P: Fn(DVec3) -> DVec3, K: Fn(VertexId) -> bool>(
        &mut self,
        surface: &SurfaceMesh,
        v: VertexId,
        look: &Look<'_, P, K>,
    ) {
        let (position, normal) = Self::placed(surface, v, look);
        let moved = position != (look.place)(surface.position(v));
        let position = position.as_vec3().to_array();
        let normal = normal.as_vec3().to_array();
        let mut at = self.first[v.index()];
        while at != NO_SLOT {
            let c = &mut self.chunks[at.chunk as usize];
            let s = at.local as usize;
            // An original vertex the cut left where it was (and the opening
            // did not move): its position as given, bit for bit (the frame
            // of a flat surface would round it).
            let given = match (c.slots[s].source, look.carried) {
                (Some(Source::Copy { i, .. }), Some(k)) if !moved => k.position_given(i),
                _ => None,
            };
            c.buffers.positions[s] = given.unwrap_or(position);
            if let Some(n) = &mut c.buffers.normals {
                n[s] = normal;
            }
            c.dirty(at.local);
            at = c.slots[s].next;
        }
    }

    /// Writes chunk `k` into `mesh` deformed by `deformation`: each rendered
    /// vertex's position by the map of the original triangle its attributes
    /// come from, its normal by that map's inverse transpose, its tangent by
    /// the map (a frame of a deforming surface rewrites every chunk). The
    /// mirror's own buffers keep the rest shape.
    pub(crate) fn write_chunk_posed<P: Fn(DVec3) -> DVec3, K: Fn(VertexId) -> bool>(
        &mut self,
        k: usize,
        surface: &SurfaceMesh,
        mesh: &mut Mesh,
        look: &Look<'_, P, K>,
        deformation: &crate::cut::deformation::Deformation,
    ) -> Result<(), MeshAccessError> {
        let Some(carried) = look.carried else {
            return self.write_chunk(k, mesh, None);
        };
        self.chunks[k].unsync();
        let chunk = &self.chunks[k];
        let mut buffers = chunk.buffers.clone();
        let (normal_at, tangent_at) = carried.normal_and_tangent();
        for (s, slot) in chunk.slots.iter().enumerate() {
            let Some(source) = slot.source.filter(|_| slot.refs > 0) else {
                continue;
            };
            let t = source.triangle();
            if t >= deformation.len() {
                continue;
            }
            let map = deformation.forward(t);
            let turn_normal = map.matrix3.inverse().transpose();
            let (position, normal) = Self::placed(surface, slot.vertex, look);
            buffers.positions[s] = map.transform_point3(position).as_vec3().to_array();
            if let Some(n) = &mut buffers.normals {
                n[s] = (turn_normal * normal)
                    .normalize_or(DVec3::Z)
                    .as_vec3()
                    .to_array();
            }
            if let Some(VertexAttributeValues::Float32x3(n)) =
                normal_at.map(|a| &mut buffers.extra[a])
            {
                let turned = turn_normal * glam::Vec3::from(n[s]).as_dvec3();
                n[s] = turned.normalize_or(DVec3::Z).as_vec3().to_array();
            }
            if let Some(VertexAttributeValues::Float32x4(tg)) =
                tangent_at.map(|a| &mut buffers.extra[a])
            {
                let [x, y, z, w] = tg[s];
                let turned = (map.matrix3 * DVec3::new(x as f64, y as f64, z as f64))
                    .normalize_or(DVec3::X)
                    .as_vec3();
                tg[s] = [turned.x, turned.y, turned.z, w];
            }
        }
        buffers.put(mesh, look.carried)
    }
}
