//! The rendered mesh kept in step with the kernel mesh (the work of
//! [`super::IncisionSystems::Regenerate`]).
//!
//! A [`Mirror`] knows where each kernel face and vertex sits in the Bevy
//! mesh's buffers: one Bevy vertex per (kernel vertex, texture coordinate)
//! pair, so that seams stay sharp in the texture and the two sides of an
//! incision, which are separate kernel vertices, shade apart; one triangle in
//! the index buffer per live kernel face. A frame that changed a few faces
//! (the kernel's [`FaceLog::Mirror`](crate::mesh::FaceLog::Mirror)) rewrites
//! only those triangles and the vertices of their corners, so the cost of a
//! frame follows what the cut changed, not the size of the mesh. It also
//! keeps the smallest angle of every face in an ordered count, for
//! [`super::SurfaceRemeshed`].

use super::attributes::{Carried, Source};
use crate::mesh::metrics::face_smallest_angle;
use crate::mesh::{FaceId, SurfaceMesh, VertexId};
use bevy::mesh::{Indices, Mesh, MeshAccessError, VertexAttributeValues};
use glam::DVec3;
use std::collections::{BTreeMap, HashMap};

/// No slot.
const NONE: u32 = u32::MAX;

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

/// One Bevy vertex: the kernel vertex it shows, the key that tells seam
/// copies apart (its texture coordinate's bits and the source of its other
/// attributes) and how many face corners use it (0: free for reuse).
#[derive(Clone, Copy, Debug)]
struct Slot {
    vertex: VertexId,
    key: Key,
    refs: u32,
    /// Where its carried attributes come from.
    source: Option<Source>,
}

/// A corner's texture coordinate (as bits) and the source of its carried
/// attributes ([`Source::key`]).
type Key = [u64; 6];

/// Where the kernel mesh is in a Bevy mesh's buffers.
#[derive(Debug, Default)]
pub(crate) struct Mirror {
    /// Per kernel face slot: its triangle's number in the index buffer.
    tri_of_face: Vec<u32>,
    /// Per triangle of the index buffer: the kernel face it shows.
    face_of_tri: Vec<FaceId>,
    /// Per kernel face slot: the Bevy vertices of its corners as written.
    corners: Vec<[u32; 3]>,
    /// Per Bevy vertex.
    slots: Vec<Slot>,
    /// Bevy vertices no corner uses.
    free: Vec<u32>,
    /// Per kernel vertex: its first Bevy vertex.
    first: Vec<u32>,
    /// The further Bevy vertices of kernel vertices on a texture seam.
    seam: HashMap<VertexId, Vec<u32>>,
    /// Per kernel face slot: the smallest angle it was written with (NaN for
    /// none), and how many faces have each angle (keyed by the angle's bits,
    /// which order as the angles do for angles ≥ 0).
    angle_of_face: Vec<f64>,
    angles: BTreeMap<u64, u32>,
    /// Marks for this update's faces and vertices (a face or vertex is seen
    /// when its mark equals `stamp`).
    face_mark: Vec<u32>,
    vertex_mark: Vec<u32>,
    stamp: u32,
}

/// The buffers of a Bevy mesh while a mirror works on them: computed
/// normals when the mesh the user gave had none (else they are carried),
/// and the carried attributes, in [`Carried::ids`]' order.
struct Buffers {
    positions: Vec<[f32; 3]>,
    normals: Option<Vec<[f32; 3]>>,
    uvs: Vec<[f32; 2]>,
    indices: Vec<u32>,
    extra: Vec<VertexAttributeValues>,
}

impl Mirror {
    /// Writes all of `surface` into `mesh` (dropping any other vertex
    /// attribute, whose length would no longer match) and returns where
    /// everything went.
    pub(crate) fn build<P: Fn(DVec3) -> DVec3, K: Fn(VertexId) -> bool>(
        surface: &SurfaceMesh,
        mesh: &mut Mesh,
        look: &Look<'_, P, K>,
    ) -> Result<Self, MeshAccessError> {
        let carried: Vec<_> = look
            .carried
            .map_or(Vec::new(), |c| c.ids().map(|a| a.id).collect());
        let others: Vec<_> = mesh
            .try_attributes()?
            .map(|(a, _)| a.id)
            .filter(|&id| {
                id != Mesh::ATTRIBUTE_POSITION.id
                    && id != Mesh::ATTRIBUTE_NORMAL.id
                    && id != Mesh::ATTRIBUTE_UV_0.id
                    && !carried.contains(&id)
            })
            .collect();
        for id in others {
            mesh.try_remove_attribute(id)?;
        }
        let mut mirror = Mirror::default();
        let computed_normals = look.carried.is_none_or(|c| !c.normals);
        let mut buffers = Buffers {
            positions: Vec::with_capacity(surface.vertex_count()),
            normals: computed_normals.then(|| Vec::with_capacity(surface.vertex_count())),
            uvs: Vec::with_capacity(surface.vertex_count()),
            indices: Vec::with_capacity(3 * surface.face_count()),
            extra: look.carried.map_or(Vec::new(), Carried::empty_buffers),
        };
        mirror.apply(surface, &mut buffers, surface.faces(), look);
        buffers.put(mesh, look.carried)?;
        Ok(mirror)
    }

    /// Rewrites in `mesh` what the faces in `changed` (made, changed or
    /// freed since the last build or update) changed. If `mesh` no longer
    /// has the buffers this mirror wrote (someone else replaced them), it
    /// is written whole again.
    pub(crate) fn update<P: Fn(DVec3) -> DVec3, K: Fn(VertexId) -> bool>(
        &mut self,
        surface: &SurfaceMesh,
        mesh: &mut Mesh,
        changed: Vec<FaceId>,
        look: &Look<'_, P, K>,
    ) -> Result<(), MeshAccessError> {
        let mut buffers = Buffers::take(mesh, look.carried)?;
        let n = self.slots.len();
        if buffers.positions.len() != n
            || buffers.normals.as_ref().is_some_and(|v| v.len() != n)
            || buffers.uvs.len() != n
            || buffers.extra.iter().any(|v| v.len() != n)
            || buffers.indices.len() != 3 * self.face_of_tri.len()
        {
            buffers.put(mesh, look.carried)?;
            *self = Self::build(surface, mesh, look)?;
            return Ok(());
        }
        self.apply(surface, &mut buffers, changed.into_iter(), look);
        buffers.put(mesh, look.carried)
    }

    /// The smallest angle of the mesh as last written, in degrees (∞ when it
    /// has no triangle).
    pub(crate) fn smallest_angle_deg(&self) -> f64 {
        self.angles
            .keys()
            .next()
            .map_or(f64::INFINITY, |&bits| f64::from_bits(bits).to_degrees())
    }

    /// How many triangles the index buffer holds.
    #[cfg(test)]
    fn triangle_count(&self) -> usize {
        self.face_of_tri.len()
    }

    /// The update itself: takes the changed faces' old triangles and corners
    /// back, writes the live ones again, and rewrites every vertex a changed
    /// face touches (its normal and opening depend on its whole fan).
    fn apply<P: Fn(DVec3) -> DVec3, K: Fn(VertexId) -> bool>(
        &mut self,
        surface: &SurfaceMesh,
        buffers: &mut Buffers,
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
                for s in self.corners[i] {
                    let v = self.slots[s as usize].vertex;
                    self.release(s);
                    self.touch(v, &mut touched);
                }
            }
            let old = std::mem::replace(&mut self.angle_of_face[i], f64::NAN);
            if !old.is_nan() {
                let key = old.to_bits();
                let n = self.angles.get_mut(&key).expect("angle recorded");
                *n -= 1;
                if *n == 0 {
                    self.angles.remove(&key);
                }
            }
        }
        // Then the live ones take corners again and are (re)written; the
        // freed ones leave the index buffer (the last triangle moves into
        // the hole).
        for f in faces {
            let i = f.index();
            if surface.is_face_alive(f) {
                let hs = surface.face_halfedges(f);
                let mut corner = [NONE; 3];
                for (k, h) in hs.into_iter().enumerate() {
                    let v = surface.origin(h);
                    let uv = surface.corner_uv(h);
                    let source = look.carried.map(|c| (c, c.source(surface, h)));
                    let [a, b, c, d] = source.map_or([0; 4], |(_, s)| s.key());
                    let key = [uv.x.to_bits(), uv.y.to_bits(), a, b, c, d];
                    corner[k] = self.acquire(v, key, buffers, uv, source);
                    self.touch(v, &mut touched);
                }
                self.corners[i] = corner;
                if self.tri_of_face[i] == NONE {
                    self.tri_of_face[i] = self.face_of_tri.len() as u32;
                    self.face_of_tri.push(f);
                    buffers.indices.extend(corner);
                } else {
                    let t = self.tri_of_face[i] as usize;
                    buffers.indices[3 * t..3 * t + 3].copy_from_slice(&corner);
                }
                // (max: a degenerate triangle's NaN counts as 0.)
                let angle = face_smallest_angle(surface, f).max(0.0);
                self.angle_of_face[i] = angle;
                *self.angles.entry(angle.to_bits()).or_insert(0) += 1;
            } else if self.tri_of_face[i] != NONE {
                let t = self.tri_of_face[i] as usize;
                let last = self.face_of_tri.len() - 1;
                if t != last {
                    let moved = self.face_of_tri[last];
                    self.face_of_tri[t] = moved;
                    self.tri_of_face[moved.index()] = t as u32;
                    buffers.indices.copy_within(3 * last..3 * last + 3, 3 * t);
                }
                self.face_of_tri.pop();
                buffers.indices.truncate(3 * last);
                self.tri_of_face[i] = NONE;
            }
        }
        for v in touched {
            if surface.is_vertex_alive(v) && self.first[v.index()] != NONE {
                self.write_vertex(surface, v, buffers, look);
            }
        }
    }

    /// Makes the per-handle tables as long as the mesh's handle ranges.
    fn grow(&mut self, surface: &SurfaceMesh) {
        let faces = surface.face_capacity();
        if self.tri_of_face.len() < faces {
            self.tri_of_face.resize(faces, NONE);
            self.corners.resize(faces, [NONE; 3]);
            self.angle_of_face.resize(faces, f64::NAN);
            self.face_mark.resize(faces, 0);
        }
        let vertices = surface.vertex_capacity();
        if self.first.len() < vertices {
            self.first.resize(vertices, NONE);
            self.vertex_mark.resize(vertices, 0);
        }
    }

    fn touch(&mut self, v: VertexId, touched: &mut Vec<VertexId>) {
        if self.vertex_mark[v.index()] != self.stamp {
            self.vertex_mark[v.index()] = self.stamp;
            touched.push(v);
        }
    }

    /// The Bevy vertex of corner (`v`, `key`), made if it has none yet (with
    /// texture coordinate `uv` and the carried attributes of `source`); one
    /// more corner uses it.
    fn acquire(
        &mut self,
        v: VertexId,
        key: Key,
        buffers: &mut Buffers,
        uv: glam::DVec2,
        source: Option<(&Carried, Source)>,
    ) -> u32 {
        let first = self.first[v.index()];
        let found = if first != NONE && self.slots[first as usize].key == key {
            Some(first)
        } else {
            self.seam.get(&v).and_then(|list| {
                list.iter()
                    .copied()
                    .find(|&s| self.slots[s as usize].key == key)
            })
        };
        let s = match found {
            Some(s) => s,
            None => {
                let slot = Slot {
                    vertex: v,
                    key,
                    refs: 0,
                    source: source.map(|(_, s)| s),
                };
                let uv = uv.as_vec2().to_array();
                let s = match self.free.pop() {
                    Some(s) => {
                        self.slots[s as usize] = slot;
                        buffers.uvs[s as usize] = uv;
                        s
                    }
                    None => {
                        self.slots.push(slot);
                        buffers.positions.push([0.0; 3]);
                        if let Some(n) = &mut buffers.normals {
                            n.push([0.0; 3]);
                        }
                        buffers.uvs.push(uv);
                        (self.slots.len() - 1) as u32
                    }
                };
                if let Some((carried, source)) = source {
                    carried.write(source, &mut buffers.extra, s as usize);
                }
                if first == NONE {
                    self.first[v.index()] = s;
                } else {
                    self.seam.entry(v).or_default().push(s);
                }
                s
            }
        };
        self.slots[s as usize].refs += 1;
        s
    }

    /// One corner fewer uses Bevy vertex `s`; with none left it is freed.
    fn release(&mut self, s: u32) {
        let slot = &mut self.slots[s as usize];
        slot.refs -= 1;
        if slot.refs > 0 {
            return;
        }
        let v = slot.vertex;
        self.free.push(s);
        let extra = self.seam.get_mut(&v);
        if self.first[v.index()] == s {
            // A seam copy, if any, becomes the first.
            self.first[v.index()] = match extra {
                Some(list) => {
                    let next = list.pop().expect("seam lists are never empty");
                    if list.is_empty() {
                        self.seam.remove(&v);
                    }
                    next
                }
                None => NONE,
            };
        } else if let Some(list) = extra {
            list.retain(|&x| x != s);
            if list.is_empty() {
                self.seam.remove(&v);
            }
        }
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
    /// vertices.
    fn write_vertex<P: Fn(DVec3) -> DVec3, K: Fn(VertexId) -> bool>(
        &self,
        surface: &SurfaceMesh,
        v: VertexId,
        buffers: &mut Buffers,
        look: &Look<'_, P, K>,
    ) {
        let (position, normal) = Self::placed(surface, v, look);
        let moved = position != (look.place)(surface.position(v));
        let position = position.as_vec3().to_array();
        let normal = normal.as_vec3().to_array();
        let first = self.first[v.index()];
        let seam = self.seam.get(&v).map(Vec::as_slice).unwrap_or(&[]);
        for &s in std::iter::once(&first).chain(seam) {
            // An original vertex the cut left where it was (and the opening
            // did not move): its position as given, bit for bit (the frame
            // of a flat surface would round it).
            let given = match (self.slots[s as usize].source, look.carried) {
                (Some(Source::Copy { i, .. }), Some(c)) if !moved => c.position_given(i),
                _ => None,
            };
            buffers.positions[s as usize] = given.unwrap_or(position);
            if let Some(n) = &mut buffers.normals {
                n[s as usize] = normal;
            }
        }
    }

    /// Writes every rendered vertex deformed by `deformation`: its position
    /// by the map of the original triangle its attributes come from, its
    /// normal by that map's inverse transpose, its tangent by the map (a
    /// frame of a deforming surface rewrites the whole mesh).
    pub(crate) fn pose<P: Fn(DVec3) -> DVec3, K: Fn(VertexId) -> bool>(
        &self,
        surface: &SurfaceMesh,
        mesh: &mut Mesh,
        look: &Look<'_, P, K>,
        deformation: &crate::cut::deformation::Deformation,
    ) -> Result<(), MeshAccessError> {
        let Some(carried) = look.carried else {
            return Ok(());
        };
        let mut buffers = Buffers::take(mesh, look.carried)?;
        if buffers.positions.len() != self.slots.len() {
            return buffers.put(mesh, look.carried);
        }
        let (normal_at, tangent_at) = carried.normal_and_tangent();
        for (s, slot) in self.slots.iter().enumerate() {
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
            // The attributes as carried, then normals and tangents turned.
            carried.write(source, &mut buffers.extra, s);
            if let Some(VertexAttributeValues::Float32x3(n)) =
                normal_at.map(|k| &mut buffers.extra[k])
            {
                let turned = turn_normal * glam::Vec3::from(n[s]).as_dvec3();
                n[s] = turned.normalize_or(DVec3::Z).as_vec3().to_array();
            }
            if let Some(VertexAttributeValues::Float32x4(tg)) =
                tangent_at.map(|k| &mut buffers.extra[k])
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
    /// Takes the mirror's buffers out of `mesh` (no copy); a missing or
    /// differently typed buffer comes out empty.
    fn take(mesh: &mut Mesh, carried: Option<&Carried>) -> Result<Self, MeshAccessError> {
        let f32x3 = |v: Result<VertexAttributeValues, MeshAccessError>| match v {
            Ok(VertexAttributeValues::Float32x3(v)) => Ok(v),
            Ok(_) | Err(MeshAccessError::NotFound) => Ok(Vec::new()),
            Err(e) => Err(e),
        };
        let positions = f32x3(mesh.try_remove_attribute(Mesh::ATTRIBUTE_POSITION))?;
        let computed_normals = carried.is_none_or(|c| !c.normals);
        let normals = if computed_normals {
            Some(f32x3(mesh.try_remove_attribute(Mesh::ATTRIBUTE_NORMAL))?)
        } else {
            None
        };
        let mut extra = Vec::new();
        for id in carried.into_iter().flat_map(Carried::ids) {
            match mesh.try_remove_attribute(id.id) {
                Ok(v) => extra.push(v),
                Err(MeshAccessError::NotFound) => {
                    extra.push(VertexAttributeValues::Float32(Vec::new()))
                }
                Err(e) => return Err(e),
            }
        }
        let uvs = match mesh.try_remove_attribute(Mesh::ATTRIBUTE_UV_0) {
            Ok(VertexAttributeValues::Float32x2(v)) => v,
            Ok(_) | Err(MeshAccessError::NotFound) => Vec::new(),
            Err(e) => return Err(e),
        };
        let indices = match mesh.try_remove_indices()? {
            Some(Indices::U32(v)) => v,
            _ => Vec::new(),
        };
        Ok(Self {
            positions,
            normals,
            uvs,
            indices,
            extra,
        })
    }

    /// Puts the buffers (back) into `mesh`.
    fn put(self, mesh: &mut Mesh, carried: Option<&Carried>) -> Result<(), MeshAccessError> {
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

    /// Keeps a mirror in step with a cutter's mesh after every step and
    /// checks it against the kernel mesh each time: what Regenerate does.
    struct Watch {
        mesh: Mesh,
        mirror: Mirror,
        steps: usize,
        grown: usize,
    }

    impl Watch {
        fn new(surface: &SurfaceMesh, changes: Vec<FaceId>) -> Self {
            assert!(changes.is_empty(), "the first call starts the record");
            let mut mesh = empty_mesh();
            let mirror = Mirror::build(surface, &mut mesh, &IDENTITY).unwrap();
            same(&rendered(&mesh), &expected(surface), "built");
            Self {
                mesh,
                mirror,
                steps: 0,
                grown: 0,
            }
        }

        fn step(&mut self, surface: &SurfaceMesh, changes: Vec<FaceId>) {
            crate::mesh::SurfaceMesh::validate(surface).expect("valid");
            self.steps += 1;
            self.grown += usize::from(!changes.is_empty());
            self.mirror
                .update(surface, &mut self.mesh, changes, &IDENTITY)
                .unwrap();
            same(
                &rendered(&self.mesh),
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
                for (k, h) in surface.face_halfedges(f).into_iter().enumerate() {
                    let s = self.mirror.corners[f.index()][k] as usize;
                    assert_eq!(
                        self.mirror.slots[s].vertex,
                        surface.origin(h),
                        "step {}",
                        self.steps
                    );
                }
            }
            let used = self.mirror.slots.iter().filter(|s| s.refs > 0).count();
            assert_eq!(used + self.mirror.free.len(), self.mirror.slots.len());
        }
    }

    fn play_blades(cutter: &mut dyn BladeCutter, trajectory: &Trajectory) -> Watch {
        let changes = cutter.take_mirror_changes();
        let mut watch = Watch::new(cutter.mesh(), changes);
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
            let watch = play_blades(cutter, &trajectory("fig5_19.json"));
            assert!(cutter.mesh().face_count() > 392);
            assert!(watch.grown > 50, "{} steps changed the mesh", watch.grown);
        }
    }

    #[test]
    fn a_mirror_of_textured_spot_keeps_its_seams_and_texture_through_the_skin_scenes_cut() {
        let spot = io::load(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/assets/spot/spot_triangulated.obj"
        ))
        .expect("spot loads");
        let mut cutter = SurfaceCutter::new(spot.clone(), CutParams::default());
        let mut first = empty_mesh();
        Mirror::build(&spot, &mut first, &IDENTITY).unwrap();
        let seams = first.count_vertices() - spot.vertex_count();
        assert!(seams > 0, "Spot has texture seams");
        let watch = play_blades(&mut cutter, &trajectory("spot_cut.json"));
        assert!(cutter.mesh().face_count() > spot.face_count());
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
            let mut watch = Watch::new(cutter.mesh(), changes);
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
        let mut mesh = empty_mesh();
        let mut mirror = Mirror::build(cutter.mesh(), &mut mesh, &look).unwrap();
        for stroke in &trajectory("fig5_19.json").strokes {
            for s in stroke {
                let Sample::Segment { head, tail } = *s else {
                    panic!("a blade trajectory")
                };
                cutter.move_blade(Blade::new(head, tail));
                let changes = cutter.take_mirror_changes();
                mirror
                    .update(cutter.mesh(), &mut mesh, changes, &look)
                    .unwrap();
                let mut whole = empty_mesh();
                Mirror::build(cutter.mesh(), &mut whole, &look).unwrap();
                same(&rendered(&mesh), &rendered(&whole), "opened");
            }
            cutter.lift();
        }
        assert!(cutter.mesh().boundary_loops().len() > 1, "the bell was cut");
    }

    #[test]
    fn a_mesh_whose_buffers_were_replaced_is_written_whole_again() {
        let mut cutter = SurfaceCutter::new(generate::bell(14), CutParams::default());
        cutter.take_mirror_changes();
        let mut mesh = empty_mesh();
        let mut mirror = Mirror::build(cutter.mesh(), &mut mesh, &IDENTITY).unwrap();
        mesh.insert_indices(Indices::U32(vec![0, 1, 2]));
        mirror
            .update(cutter.mesh(), &mut mesh, Vec::new(), &IDENTITY)
            .unwrap();
        same(&rendered(&mesh), &expected(cutter.mesh()), "rebuilt");
    }

    #[test]
    fn other_vertex_attributes_are_dropped_so_every_buffer_has_the_same_length() {
        let bell = generate::bell(6);
        let mut mesh = empty_mesh();
        mesh.insert_attribute(Mesh::ATTRIBUTE_COLOR, vec![[1.0f32; 4]; 3]);
        Mirror::build(&bell, &mut mesh, &IDENTITY).unwrap();
        assert!(mesh.attribute(Mesh::ATTRIBUTE_COLOR).is_none());
        same(&rendered(&mesh), &expected(&bell), "built");
    }
}
