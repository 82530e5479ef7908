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
use crate::mesh::blocks::Blocks;
use crate::mesh::metrics::face_smallest_angle;
use crate::mesh::{FaceId, SurfaceMesh, VertexId};
use bevy::mesh::{Indices, Mesh, MeshAccessError, VertexAttributeValues};
use glam::DVec3;
use std::collections::HashMap;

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

/// The buffers of one chunk: computed normals when the mesh the user gave
/// had none (else they are carried), and the carried attributes, in
/// [`Carried::ids`]' order.
#[derive(Clone, Debug)]
struct Buffers {
    positions: Vec<[f32; 3]>,
    normals: Option<Vec<[f32; 3]>>,
    uvs: Vec<[f32; 2]>,
    indices: Vec<u32>,
    extra: Vec<VertexAttributeValues>,
}

/// One chunk: its buffers, its Bevy vertices and its triangles.
#[derive(Debug)]
struct Chunk {
    buffers: Buffers,
    slots: Vec<Slot>,
    /// Bevy vertices no corner uses.
    free: Vec<u32>,
    /// Per triangle of the index buffer: the kernel face it shows.
    face_of_tri: Vec<FaceId>,
    /// Whether it changed since [`Mirror::take_changed_chunks`].
    changed: bool,
    /// Whether its `Mesh` holds its buffers as last written, but for the
    /// Bevy vertices in `dirty` and the triangles in `dirty_triangles`
    /// (written since) and what has grown: then a write copies only those
    /// (a frame of a cut rewrites a few dozen vertices of a chunk of
    /// thousands). False until the first write, and after a posed one.
    synced: bool,
    /// How many Bevy vertices and indices its mesh held after the last
    /// write: a mesh with other lengths is not in sync, whatever `synced`
    /// says (someone else replaced it).
    held: [usize; 2],
    dirty: Vec<u32>,
    dirty_triangles: Vec<u32>,
}

impl Chunk {
    /// Bevy vertex `s` was written.
    fn dirty(&mut self, s: u32) {
        self.changed = true;
        if self.synced {
            self.dirty.push(s);
            self.bound_dirt();
        }
    }

    /// Triangle `t` of the index buffer was written.
    fn dirty_triangle(&mut self, t: u32) {
        self.changed = true;
        if self.synced {
            self.dirty_triangles.push(t);
            self.bound_dirt();
        }
    }

    /// More written since the last write than the chunk holds (its mesh has
    /// not been written for a while): the next write is whole, and the
    /// lists stop growing.
    fn bound_dirt(&mut self) {
        if self.dirty.len() + self.dirty_triangles.len() > self.slots.len() + self.face_of_tri.len()
        {
            self.unsync();
        }
    }

    /// Writes it into `mesh`: only what changed if `mesh` is in sync (see
    /// [`Chunk::synced`]) and little changed, else whole.
    /// Returns whether only what changed was copied.
    fn write(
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
    fn unsync(&mut self) {
        self.synced = false;
        self.dirty.clear();
        self.dirty_triangles.clear();
    }
}

/// The spatial tiles faces are sorted into: cubes of side `cell` from
/// `origin` (one tile when `cell` is infinite), each a chunk.
#[derive(Debug)]
struct Tiles {
    origin: DVec3,
    cell: f64,
    chunk_of: HashMap<[i32; 3], u32>,
}

impl Tiles {
    /// Tiles holding about `per_chunk` triangles each of `surface` (one tile
    /// for 0, or for a surface of fewer than two chunks' worth).
    fn new(surface: &SurfaceMesh, per_chunk: usize) -> Self {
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
    fn key(&self, p: DVec3) -> [i32; 3] {
        if self.cell.is_infinite() {
            return [0; 3];
        }
        // (`as` saturates, and takes NaN to 0.)
        let q = ((p - self.origin) / self.cell).floor();
        [q.x as i32, q.y as i32, q.z as i32]
    }
}

/// Face slots per group of [`SmallestAngle`], and groups per group above.
const GROUP: usize = 64;

/// The smallest of the faces' smallest angles, kept over groups of face
/// slots: a face whose angle changes marks its group, and an update takes
/// the smallest again over the marked groups (64 slots each), then over their
/// groups (64 groups each), then over those few. (A search tree keyed by
/// angle, which this replaces, cost a few cache misses for each changed face
/// on a mesh of a million triangles.)
#[derive(Debug)]
struct SmallestAngle {
    /// Per face slot: its angle (NaN for none).
    face: Blocks<f64>,
    /// The smallest per 64 slots, and per 64 of those (NaN for none).
    low: Blocks<f64>,
    high: Vec<f64>,
    /// Low groups marked since the last update.
    marked: Vec<u32>,
    /// The smallest of all, as of the last update (∞ for none).
    smallest: f64,
}

impl Default for SmallestAngle {
    fn default() -> Self {
        Self {
            face: Blocks::default(),
            low: Blocks::default(),
            high: Vec::new(),
            marked: Vec::new(),
            smallest: f64::INFINITY,
        }
    }
}

impl SmallestAngle {
    fn grow_to(&mut self, faces: usize) {
        self.face.grow_to(faces, f64::NAN);
        self.low.grow_to(faces.div_ceil(GROUP), f64::NAN);
        let high = self.low.len().div_ceil(GROUP);
        if self.high.len() < high {
            self.high.resize(high, f64::NAN);
        }
    }

    /// Face slot `i` (within the length grown to) has angle `a` (NaN: none).
    fn set(&mut self, i: usize, a: f64) {
        if self.face[i].to_bits() != a.to_bits() {
            self.face[i] = a;
            self.marked.push((i / GROUP) as u32);
        }
    }

    /// The smallest of `n` slots from `start` (`f64::min` passes over NaN).
    fn least(values: impl Fn(usize) -> f64, start: usize, n: usize) -> f64 {
        (start..start + n).map(values).fold(f64::NAN, f64::min)
    }

    fn update(&mut self) {
        if self.marked.is_empty() {
            return;
        }
        self.marked.sort_unstable();
        self.marked.dedup();
        let mut highs: Vec<usize> = Vec::new();
        for &g in &self.marked {
            let g = g as usize;
            let n = GROUP.min(self.face.len() - g * GROUP);
            self.low[g] = Self::least(|i| self.face[i], g * GROUP, n);
            if highs.last() != Some(&(g / GROUP)) {
                highs.push(g / GROUP);
            }
        }
        self.marked.clear();
        for h in highs {
            let n = GROUP.min(self.low.len() - h * GROUP);
            self.high[h] = Self::least(|i| self.low[i], h * GROUP, n);
        }
        let least = self.high.iter().copied().fold(f64::NAN, f64::min);
        self.smallest = if least.is_nan() { f64::INFINITY } else { least };
    }
}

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
        let mut inward = DVec3::ZERO;
        for h in surface.outgoing(v) {
            if let Some(f) = surface.face(h) {
                let [a, b, c] = surface.face_positions(f).map(&look.place);
                normal += (b - a).cross(c - a);
                let [x, y] = [surface.target(h), surface.target(surface.next(h))];
                inward += (surface.position(x) + surface.position(y)) * 0.5 - p;
            }
        }
        let opened = if look.opening == 0.0 || !surface.is_boundary_vertex(v) || (look.keep)(v) {
            p
        } else {
            p + inward.normalize_or_zero() * look.opening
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

impl Buffers {
    fn empty(computed_normals: bool, extra: &[VertexAttributeValues]) -> Self {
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
    fn patch(
        &self,
        mesh: &mut Mesh,
        carried: Option<&Carried>,
        dirty: &[u32],
        dirty_triangles: &[u32],
        [vertices, indices]: [usize; 2],
    ) -> Result<bool, MeshAccessError> {
        use super::attributes::{patch, patch_slice};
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
    fn put(self, mesh: &mut Mesh, carried: Option<&Carried>) -> Result<(), MeshAccessError> {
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
#[cfg(test)]
mod tests {
    use super::*;
    use crate::cut::trajectory::{Sample, Trajectory};
    use crate::cut::{
        Blade, BladeCutter, CutParams, Cutter, DelaunayCutter, SubdivisionCutter, SurfaceCutter,
    };
    use crate::mesh::{generate, io, metrics};
    use bevy::asset::RenderAssetUsages;
    use bevy::mesh::PrimitiveTopology;
    use glam::DVec2;

    type Corner = ([u32; 3], [u32; 2]);

    /// The rendered triangles of `mesh` as (position, texture coordinate)
    /// corners, each rotated to start at its smallest corner, with the
    /// normals of the corners; sorted.
    fn rendered(mesh: &Mesh) -> Vec<([Corner; 3], [[f32; 3]; 3])> {
        let Some(VertexAttributeValues::Float32x3(p)) = mesh.attribute(Mesh::ATTRIBUTE_POSITION)
        else {
            panic!("positions")
        };
        let Some(VertexAttributeValues::Float32x3(n)) = mesh.attribute(Mesh::ATTRIBUTE_NORMAL)
        else {
            panic!("normals")
        };
        let Some(VertexAttributeValues::Float32x2(t)) = mesh.attribute(Mesh::ATTRIBUTE_UV_0) else {
            panic!("uvs")
        };
        let Some(Indices::U32(ix)) = mesh.indices() else {
            panic!("indices")
        };
        assert!(p.len() == n.len() && p.len() == t.len());
        let mut out: Vec<_> = ix
            .chunks_exact(3)
            .map(|tri| {
                triangle([0, 1, 2].map(|k| {
                    let i = tri[k] as usize;
                    ((p[i].map(f32::to_bits), t[i].map(f32::to_bits)), n[i])
                }))
            })
            .collect();
        out.sort_by_key(|a| a.0);
        out
    }

    /// One triangle's corners and normals, rotated to start at its smallest
    /// corner.
    fn triangle(mut c: [(Corner, [f32; 3]); 3]) -> ([Corner; 3], [[f32; 3]; 3]) {
        let k = (0..3).min_by_key(|&k| c[k].0).unwrap();
        c.rotate_left(k);
        (c.map(|x| x.0), c.map(|x| x.1))
    }

    /// The same, worked out from the kernel mesh alone (opening 0, no
    /// frame): area-weighted vertex normals summed face by face.
    fn expected(surface: &SurfaceMesh) -> Vec<([Corner; 3], [[f32; 3]; 3])> {
        let mut normal = vec![DVec3::ZERO; surface.vertex_capacity()];
        for f in surface.faces() {
            let [a, b, c] = surface.face_positions(f);
            for v in surface.face_vertices(f) {
                normal[v.index()] += (b - a).cross(c - a);
            }
        }
        let mut out: Vec<_> = surface
            .faces()
            .map(|f| {
                triangle(surface.face_halfedges(f).map(|h| {
                    let v = surface.origin(h);
                    let p = surface.position(v).as_vec3().to_array();
                    let t = surface.corner_uv(h).as_vec2().to_array();
                    let n = normal[v.index()]
                        .normalize_or(DVec3::Z)
                        .as_vec3()
                        .to_array();
                    ((p.map(f32::to_bits), t.map(f32::to_bits)), n)
                }))
            })
            .collect();
        out.sort_by_key(|a| a.0);
        out
    }

    fn same(a: &[([Corner; 3], [[f32; 3]; 3])], b: &[([Corner; 3], [[f32; 3]; 3])], at: &str) {
        assert_eq!(a.len(), b.len(), "{at}: triangle counts");
        for (x, y) in a.iter().zip(b) {
            assert_eq!(x.0, y.0, "{at}: corners");
            for k in 0..3 {
                let d = glam::Vec3::from(x.1[k]).distance(glam::Vec3::from(y.1[k]));
                assert!(d < 1e-4, "{at}: normals {:?} and {:?}", x.1[k], y.1[k]);
            }
        }
    }

    fn empty_mesh() -> Mesh {
        Mesh::new(
            PrimitiveTopology::TriangleList,
            RenderAssetUsages::default(),
        )
    }

    type Plain = Look<'static, fn(DVec3) -> DVec3, fn(VertexId) -> bool>;
    const IDENTITY: Plain = Look {
        place: |p| p,
        opening: 0.0,
        keep: |_| false,
        carried: None,
    };

    /// The whole mesh a mirror shows, all its chunks together.
    fn whole<P: Fn(DVec3) -> DVec3, K: Fn(VertexId) -> bool>(
        mirror: &Mirror,
        look: &Look<'_, P, K>,
    ) -> Mesh {
        let mut mesh = empty_mesh();
        mirror.write_whole(&mut mesh, look.carried).unwrap();
        mesh
    }

    /// Keeps a mirror in step with a cutter's mesh after every step and
    /// checks it against the kernel mesh each time: what Regenerate does.
    /// Each chunk is also kept in a mesh of its own, written only when the
    /// mirror says it changed; together they must show the whole.
    struct Watch {
        chunks: Vec<Mesh>,
        mirror: Mirror,
        steps: usize,
        grown: usize,
        /// How many chunk writes the steps made.
        written: usize,
    }

    impl Watch {
        fn new(surface: &SurfaceMesh, changes: Vec<FaceId>, per_chunk: usize) -> Self {
            assert!(changes.is_empty(), "the first call starts the record");
            let mirror = Mirror::build(surface, &IDENTITY, per_chunk);
            same(
                &rendered(&whole(&mirror, &IDENTITY)),
                &expected(surface),
                "built",
            );
            let mut watch = Self {
                chunks: Vec::new(),
                mirror,
                steps: 0,
                grown: 0,
                written: 0,
            };
            watch.write_changed();
            watch.written = 0;
            watch
        }

        fn write_changed(&mut self) {
            for k in self.mirror.take_changed_chunks() {
                while self.chunks.len() <= k {
                    self.chunks.push(empty_mesh());
                }
                self.mirror
                    .write_chunk(k, &mut self.chunks[k], None)
                    .unwrap();
                self.written += 1;
            }
        }

        fn step(&mut self, surface: &SurfaceMesh, changes: Vec<FaceId>) {
            crate::mesh::SurfaceMesh::validate(surface).expect("valid");
            self.steps += 1;
            self.grown += usize::from(!changes.is_empty());
            self.mirror.update(surface, changes, &IDENTITY);
            self.write_changed();
            let mut shown: Vec<_> = self.chunks.iter().flat_map(rendered).collect();
            shown.sort_by_key(|a| a.0);
            same(&shown, &expected(surface), &format!("step {}", self.steps));
            same(
                &rendered(&whole(&self.mirror, &IDENTITY)),
                &expected(surface),
                &format!("step {}", self.steps),
            );
            assert_eq!(self.mirror.triangle_count(), surface.face_count());
            assert_eq!(
                self.mirror.smallest_angle_deg(),
                metrics::smallest_angle_deg(surface),
                "step {}",
                self.steps
            );
            // Each corner is drawn with a Bevy vertex of its own kernel
            // vertex (the two sides of a cut share positions, normals aside,
            // so the comparison above alone would not tell them apart).
            for f in surface.faces() {
                let chunk = self.mirror.chunk_of_face[f.index()];
                for (k, h) in surface.face_halfedges(f).into_iter().enumerate() {
                    let local = self.mirror.corners[f.index()][k];
                    assert_eq!(
                        self.mirror.slot(SlotRef { chunk, local }).vertex,
                        surface.origin(h),
                        "step {}",
                        self.steps
                    );
                }
            }
            for c in &self.mirror.chunks {
                let used = c.slots.iter().filter(|s| s.refs > 0).count();
                assert_eq!(used + c.free.len(), c.slots.len());
            }
        }
    }

    fn play_blades(
        cutter: &mut dyn BladeCutter,
        trajectory: &Trajectory,
        per_chunk: usize,
    ) -> Watch {
        let changes = cutter.take_mirror_changes();
        let mut watch = Watch::new(cutter.mesh(), changes, per_chunk);
        for stroke in &trajectory.strokes {
            for s in stroke {
                let Sample::Segment { head, tail } = *s else {
                    panic!("a blade trajectory")
                };
                cutter.move_blade(Blade::new(head, tail));
                let changes = cutter.take_mirror_changes();
                watch.step(cutter.mesh(), changes);
            }
            cutter.lift();
            let changes = cutter.take_mirror_changes();
            watch.step(cutter.mesh(), changes);
        }
        watch
    }

    fn trajectory(name: &str) -> Trajectory {
        Trajectory::load(format!(
            "{}/docs/trajectories/{name}",
            env!("CARGO_MANIFEST_DIR")
        ))
        .expect("trajectory loads")
    }

    #[test]
    fn a_mirror_kept_in_step_with_the_bell_cut_in_figure_5_19_matches_the_kernel_mesh_at_every_step()
     {
        for cutter in [
            &mut SurfaceCutter::new(generate::bell(14), CutParams::default())
                as &mut dyn BladeCutter,
            &mut SubdivisionCutter::new(generate::bell(14)),
        ] {
            let watch = play_blades(cutter, &trajectory("fig5_19.json"), 0);
            assert!(cutter.mesh().face_count() > 392);
            assert!(watch.grown > 50, "{} steps changed the mesh", watch.grown);
            assert_eq!(watch.mirror.chunk_count(), 1);
        }
    }

    #[test]
    fn a_bell_in_chunks_shows_the_whole_cut_at_every_step_and_each_step_writes_few_chunks() {
        for cutter in [
            &mut SurfaceCutter::new(generate::bell(24), CutParams::default())
                as &mut dyn BladeCutter,
            &mut SubdivisionCutter::new(generate::bell(24)),
        ] {
            let watch = play_blades(cutter, &trajectory("fig5_19.json"), 64);
            let chunks = watch.mirror.chunk_count();
            assert!(
                chunks >= 10,
                "{chunks} chunks of about 64 of 1152 triangles"
            );
            for k in 0..chunks {
                assert!(watch.mirror.chunk_triangles(k) < 400, "chunk {k} is a tile");
            }
            // Each changing step rewrote a few chunks, not all of them.
            let per_step = watch.written as f64 / watch.grown as f64;
            assert!(
                per_step < chunks as f64 / 3.0,
                "{per_step} chunk writes per changing step, of {chunks} chunks"
            );
        }
    }

    #[test]
    fn the_smallest_angle_kept_in_groups_is_the_smallest_of_every_face_slot_after_each_update() {
        let mut rng = crate::mesh::generate::SplitMix64(9);
        let mut kept = SmallestAngle::default();
        let mut all: Vec<f64> = Vec::new();
        let least = |all: &[f64]| {
            all.iter()
                .copied()
                .filter(|a| !a.is_nan())
                .fold(f64::INFINITY, f64::min)
        };
        for round in 0..400 {
            // Faces are made (past two levels of groups), changed and freed.
            let len = (all.len() + (rng.next_u64() % 64) as usize).min(20_000);
            kept.grow_to(len);
            all.resize(len, f64::NAN);
            for _ in 0..(rng.next_u64() % 40) {
                let i = (rng.next_u64() % len.max(1) as u64) as usize;
                if i < len {
                    let a = if rng.next_u64().is_multiple_of(4) {
                        f64::NAN
                    } else {
                        rng.next_f64()
                    };
                    kept.set(i, a);
                    all[i] = a;
                }
            }
            kept.update();
            assert_eq!(kept.smallest, least(&all), "round {round}");
        }
        assert!(all.len() > 2 * GROUP * GROUP);
        // Freeing the smallest gives the next.
        let i = (0..all.len()).find(|&i| all[i] == least(&all)).unwrap();
        kept.set(i, f64::NAN);
        all[i] = f64::NAN;
        kept.update();
        assert_eq!(kept.smallest, least(&all));
        assert_eq!(SmallestAngle::default().smallest, f64::INFINITY);
    }

    #[test]
    fn a_chunk_mesh_replaced_between_writes_is_written_whole_and_an_untouched_one_only_where_it_changed()
     {
        let mut cutter = SurfaceCutter::new(generate::bell(24), CutParams::default());
        let trajectory = trajectory("fig5_19.json");
        let changes = cutter.take_mirror_changes();
        let mut watch = Watch::new(cutter.mesh(), changes, 64);
        let mut samples = 0;
        let mut forced = 0;
        for stroke in &trajectory.strokes {
            for s in stroke {
                let Sample::Segment { head, tail } = *s else {
                    panic!("a blade trajectory")
                };
                cutter.move_blade(Blade::new(head, tail));
                samples += 1;
                // Every 7th step someone else replaces every chunk's mesh:
                // an empty one, or one whose positions are longer than the
                // chunk's; every chunk is then written again.
                let replaced = samples % 7 == 0;
                if replaced {
                    for (k, mesh) in watch.chunks.iter_mut().enumerate() {
                        if k % 2 == 0 {
                            *mesh = empty_mesh();
                        } else if let Some(VertexAttributeValues::Float32x3(p)) =
                            mesh.attribute_mut(Mesh::ATTRIBUTE_POSITION)
                        {
                            p.push([9.0; 3]);
                        }
                    }
                    for c in &mut watch.mirror.chunks {
                        c.changed = true;
                    }
                }
                let changes = cutter.take_mirror_changes();
                let (written, patched) = (watch.written, watch.mirror.patched);
                watch.step(cutter.mesh(), changes);
                if replaced {
                    assert_eq!(
                        watch.mirror.patched, patched,
                        "a replaced mesh is written whole"
                    );
                    forced += watch.written - written;
                }
            }
        }
        assert!(samples > 30 && forced > 0);
        // The other writes copied only what changed (the step checks what
        // every chunk shows).
        let others = watch.written - forced;
        assert!(
            watch.mirror.patched * 10 >= others * 9,
            "{} of {others} writes patched",
            watch.mirror.patched
        );
    }

    #[test]
    fn a_mirror_of_textured_spot_keeps_its_seams_and_texture_through_the_skin_scenes_cut() {
        let spot = io::load(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/assets/spot/spot_triangulated.obj"
        ))
        .expect("spot loads");
        let mut cutter = SurfaceCutter::new(spot.clone(), CutParams::default());
        let first = whole(&Mirror::build(&spot, &IDENTITY, 0), &IDENTITY);
        let seams = first.count_vertices() - spot.vertex_count();
        assert!(seams > 0, "Spot has texture seams");
        let watch = play_blades(&mut cutter, &trajectory("spot_cut.json"), 512);
        assert!(watch.mirror.chunk_count() > 4);
        // The cut opened closed Spot (it may leave fewer triangles than
        // before: the nodes it removes near the incision outnumber those it
        // adds).
        let m = cutter.mesh();
        assert!(spot.edges().all(|e| !spot.is_boundary_edge(e)));
        assert!(m.edges().filter(|&e| m.is_boundary_edge(e)).count() > 10);
        assert!(watch.grown > 10);
    }

    #[test]
    fn a_mirror_follows_wandering_point_strokes_on_a_grid_through_both_planar_cutters() {
        let mut rng = generate::SplitMix64(11);
        for delaunay in [true, false] {
            let grid = generate::grid(12, 12);
            let mut cutter: Box<dyn Cutter> = if delaunay {
                Box::new(DelaunayCutter::new(grid, CutParams::default()))
            } else {
                Box::new(SubdivisionCutter::new(grid))
            };
            let changes = cutter.take_mirror_changes();
            let mut watch = Watch::new(cutter.mesh(), changes, if delaunay { 0 } else { 40 });
            for _ in 0..4 {
                let mut p = DVec2::new(-1.0, rng.next_f64() * 12.0);
                let mut dir = DVec2::new(1.0, rng.next_f64() - 0.5).normalize();
                for _ in 0..120 {
                    dir = (dir + DVec2::new(0.0, 0.6 * (rng.next_f64() - 0.5))).normalize();
                    p += dir * 0.12;
                    cutter.move_scalpel(p);
                    let changes = cutter.take_mirror_changes();
                    watch.step(cutter.mesh(), changes);
                }
                cutter.lift();
                let changes = cutter.take_mirror_changes();
                watch.step(cutter.mesh(), changes);
            }
            assert!(watch.grown > 20, "{} steps changed the mesh", watch.grown);
        }
    }

    #[test]
    fn an_opened_mirror_matches_the_opened_mesh_written_whole() {
        let mut cutter = SurfaceCutter::new(generate::bell(14), CutParams::default());
        let rim: std::collections::HashSet<VertexId> = cutter
            .mesh()
            .vertices()
            .filter(|&v| cutter.mesh().is_boundary_vertex(v))
            .collect();
        let look = Look {
            place: |p: DVec3| p * 2.0 + DVec3::X,
            opening: 0.05,
            keep: |v| rim.contains(&v),
            carried: None,
        };
        cutter.take_mirror_changes();
        let mut mirror = Mirror::build(cutter.mesh(), &look, 50);
        for stroke in &trajectory("fig5_19.json").strokes {
            for s in stroke {
                let Sample::Segment { head, tail } = *s else {
                    panic!("a blade trajectory")
                };
                cutter.move_blade(Blade::new(head, tail));
                let changes = cutter.take_mirror_changes();
                mirror.update(cutter.mesh(), changes, &look);
                let anew = Mirror::build(cutter.mesh(), &look, 0);
                same(
                    &rendered(&whole(&mirror, &look)),
                    &rendered(&whole(&anew, &look)),
                    "opened",
                );
            }
            cutter.lift();
        }
        assert!(cutter.mesh().boundary_loops().len() > 1, "the bell was cut");
    }

    #[test]
    fn other_vertex_attributes_are_dropped_so_every_buffer_has_the_same_length() {
        let bell = generate::bell(6);
        let mut mesh = empty_mesh();
        mesh.insert_attribute(Mesh::ATTRIBUTE_COLOR, vec![[1.0f32; 4]; 3]);
        Mirror::build(&bell, &IDENTITY, 0)
            .write_whole(&mut mesh, None)
            .unwrap();
        assert!(mesh.attribute(Mesh::ATTRIBUTE_COLOR).is_none());
        same(&rendered(&mesh), &expected(&bell), "built");
    }
}
