//! Every vertex attribute of a cut surface's mesh, carried onto the cut
//! mesh per corner: the reference mapping of §5.5 applied to attributes.
//!
//! The kernel carries positions and the first texture coordinates; every
//! other attribute of the mesh the user gave (normals, tangents, colours, a
//! second UV set, joint indices and weights, custom attributes of any
//! format) is taken from the **original triangle** a corner of the cut mesh
//! lies in:
//!
//! - a corner of a vertex the cut did not move takes the values of the
//!   original corner it is (of the original triangle around the vertex
//!   nearest its face), **bit for bit**, so untouched vertices, hard edges
//!   and smoothing groups stay as authored;
//! - a corner of a vertex the cut made or moved finds the original triangle
//!   nearest it (of several, as on an original edge, the one nearest a point
//!   just inside the corner's face: so the two sides of a hard edge each
//!   take their own) and interpolates there: floats barycentrically; normals then normalised;
//!   tangents re-orthogonalised against the normal, keeping the handedness
//!   of the corner with the largest weight; joint weights blended over the
//!   three corners' joints, the four largest kept and renormalised, with
//!   their joint indices; any other (integer) format copied from the corner
//!   with the largest weight.
//!
//! A mesh without normals gets area-weighted vertex normals, as before.

use crate::mesh::reference::{Closest, ReferenceSurface};
use crate::mesh::{FaceId, HalfEdgeId, SurfaceMesh, VertexId};
use bevy::mesh::{Mesh, MeshVertexAttribute, VertexAttributeValues as V};
use glam::DVec3;

/// How one attribute is carried.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    /// A float attribute, interpolated.
    Float,
    /// Normals: interpolated and normalised.
    Normal,
    /// Tangents (xyz and a handedness sign).
    Tangent,
    /// Joint indices, blended with the weights.
    Joints,
    /// Joint weights.
    Weights,
    /// Any other format: the value of the nearest corner.
    Nearest,
}

/// One carried attribute: its values per vertex of the mesh the user gave.
#[derive(Debug)]
struct Attribute {
    id: MeshVertexAttribute,
    values: V,
    kind: Kind,
}

/// What a corner of the cut mesh takes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Source {
    /// Vertex `i` of the mesh the user gave, as it is, a corner of original
    /// triangle `t`.
    Copy { i: u32, t: u32 },
    /// A point of original triangle `t` with barycentric coordinates `w`.
    Blend { t: u32, w: [f64; 3] },
}

impl Source {
    /// A key that tells corners with different values apart (and gives
    /// corners with the same source the same rendered vertex).
    pub(crate) fn key(self) -> [u64; 4] {
        match self {
            Source::Copy { i, .. } => [u64::MAX, i as u64, 0, 0],
            Source::Blend { t, w } => [t as u64, w[0].to_bits(), w[1].to_bits(), w[2].to_bits()],
        }
    }
}

/// The attributes of the mesh the user gave and where they sit on it.
#[derive(Debug)]
pub(crate) struct Carried {
    attributes: Vec<Attribute>,
    /// Per original triangle: its vertices in the mesh the user gave, and
    /// in the kernel mesh as built.
    triangles: Vec<[u32; 3]>,
    kernel: Vec<[VertexId; 3]>,
    /// Per kernel vertex as built: its position, and the original triangles
    /// around it.
    positions: Vec<DVec3>,
    around: Vec<Vec<u32>>,
    reference: ReferenceSurface,
    /// Whether the mesh had normals (else the mirror computes them).
    pub normals: bool,
    /// How many vertices the mesh had, and their positions as given.
    vertices: usize,
    positions_given: Vec<[f32; 3]>,
    /// Attributes that could not be carried (with fewer or more values than
    /// the mesh has vertices), by name: the cut mesh drops them.
    pub dropped: Vec<String>,
}

impl Source {
    /// The original triangle it lies in.
    pub(crate) fn triangle(self) -> usize {
        match self {
            Source::Copy { t, .. } | Source::Blend { t, .. } => t as usize,
        }
    }
}

/// Attributes the kernel carries itself.
fn kernel_carries(id: &MeshVertexAttribute) -> bool {
    id.id == Mesh::ATTRIBUTE_POSITION.id || id.id == Mesh::ATTRIBUTE_UV_0.id
}

impl Carried {
    /// The attributes of `mesh`, located on `kernel` (the kernel mesh just
    /// built from it, in the cutter's frame, its faces the mesh's
    /// triangles in order). `None` when the two do not match (the caller
    /// then writes positions, computed normals and texture coordinates only).
    pub(crate) fn new(mesh: &Mesh, kernel: &SurfaceMesh) -> Option<Self> {
        let n = mesh.count_vertices();
        let flat: Vec<u32> = match mesh.indices() {
            Some(ix) => ix.iter().map(|i| i as u32).collect(),
            None => (0..n as u32).collect(),
        };
        let triangles: Vec<[u32; 3]> = flat.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
        if triangles.len() != kernel.face_count() || kernel.face_capacity() != triangles.len() {
            return None;
        }
        let kernel_tris: Vec<[VertexId; 3]> = (0..triangles.len())
            .map(|t| kernel.face_vertices(FaceId(t as u32)))
            .collect();
        let positions: Vec<DVec3> = (0..kernel.vertex_capacity())
            .map(|v| kernel.position(VertexId(v as u32)))
            .collect();
        let mut around = vec![Vec::new(); positions.len()];
        for (t, tri) in kernel_tris.iter().enumerate() {
            for v in tri {
                around[v.index()].push(t as u32);
            }
        }
        let mut attributes = Vec::new();
        let mut normals = false;
        let mut dropped = Vec::new();
        for (id, values) in mesh.attributes() {
            if kernel_carries(id) {
                continue;
            }
            if values.len() != n {
                dropped.push(id.name.to_string());
                continue;
            }
            let kind = if id.id == Mesh::ATTRIBUTE_NORMAL.id {
                normals = true;
                Kind::Normal
            } else if id.id == Mesh::ATTRIBUTE_TANGENT.id {
                Kind::Tangent
            } else if id.id == Mesh::ATTRIBUTE_JOINT_INDEX.id {
                Kind::Joints
            } else if id.id == Mesh::ATTRIBUTE_JOINT_WEIGHT.id {
                Kind::Weights
            } else if matches!(
                values,
                V::Float32(_) | V::Float32x2(_) | V::Float32x3(_) | V::Float32x4(_)
            ) {
                Kind::Float
            } else {
                Kind::Nearest
            };
            attributes.push(Attribute {
                id: *id,
                values: values.clone(),
                kind,
            });
        }
        let h = crate::mesh::metrics::mean_edge_length(kernel);
        Some(Self {
            attributes,
            triangles,
            kernel: kernel_tris,
            positions,
            around,
            reference: ReferenceSurface::new(kernel, h),
            normals,
            vertices: n,
            positions_given: match mesh.attribute(Mesh::ATTRIBUTE_POSITION) {
                Some(V::Float32x3(p)) => p.clone(),
                _ => Vec::new(),
            },
            dropped,
        })
    }

    /// The original triangles, in the kernel's frame, and each one's
    /// vertices in the mesh the user gave.
    pub(crate) fn reference_triangles(&self) -> impl Iterator<Item = ([DVec3; 3], [u32; 3])> + '_ {
        (0..self.triangles.len()).map(|t| (self.reference.triangle(t), self.triangles[t]))
    }

    /// The position of vertex `i` of the mesh the user gave, as given (for
    /// an untouched vertex, written back bit for bit).
    pub(crate) fn position_given(&self, i: u32) -> Option<[f32; 3]> {
        self.positions_given.get(i as usize).copied()
    }

    /// How many vertices the mesh the user gave had.
    pub(crate) fn vertex_count(&self) -> usize {
        self.vertices
    }

    /// Which carried buffers hold normals and tangents.
    pub(crate) fn normal_and_tangent(&self) -> (Option<usize>, Option<usize>) {
        (
            self.attributes.iter().position(|a| a.kind == Kind::Normal),
            self.attributes.iter().position(|a| a.kind == Kind::Tangent),
        )
    }

    /// The attributes carried, in the order of [`Carried::write`]'s buffers.
    pub(crate) fn ids(&self) -> impl Iterator<Item = &MeshVertexAttribute> {
        self.attributes.iter().map(|a| &a.id)
    }

    /// Empty buffers for the carried attributes, one per attribute.
    pub(crate) fn empty_buffers(&self) -> Vec<V> {
        self.attributes
            .iter()
            .map(|a| empty_like(&a.values))
            .collect()
    }

    /// Whether kernel vertex `v` is where it was when the mesh was built.
    fn unmoved(&self, mesh: &SurfaceMesh, v: VertexId) -> bool {
        self.positions.get(v.index()).is_some_and(|p| {
            p.to_array().map(f64::to_bits) == mesh.position(v).to_array().map(f64::to_bits)
        })
    }

    /// What corner `h` (of its face, at its origin) of the cut mesh takes.
    /// `memo` keeps the original triangles nearest the moved vertices asked
    /// about, by position (a node the incision left behind is asked about
    /// whenever a face at it changes).
    pub(crate) fn source(
        &self,
        mesh: &SurfaceMesh,
        h: HalfEdgeId,
        memo: &mut NearestMemo,
    ) -> Source {
        let v = mesh.origin(h);
        let f = mesh.face(h).expect("a corner has a face");
        let [a, b, c] = mesh.face_vertices(f);
        // A face as it was built: its own triangle.
        if let Some(tri) = self.kernel.get(f.index())
            && tri == &[a, b, c]
            && [a, b, c].iter().all(|&x| self.unmoved(mesh, x))
        {
            let k = tri.iter().position(|&x| x == v).expect("v is a corner");
            return Source::Copy {
                i: self.triangles[f.index()][k],
                t: f.index() as u32,
            };
        }
        let p = mesh.position(v);
        let centroid = mesh.face_positions(f).into_iter().sum::<DVec3>() / 3.0;
        if self.unmoved(mesh, v) {
            // An original vertex: the original corner of the triangle
            // around it nearest its face.
            let distance = |t: u32| {
                let [x, y, z] = self.reference.triangle(t as usize);
                crate::geom::closest_point_on_triangle(centroid, x, y, z)
                    .0
                    .distance_squared(centroid)
            };
            let best = self.around[v.index()]
                .iter()
                .map(|&t| (distance(t), t))
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .map(|(_, t)| t);
            if let Some(t) = best {
                let k = self.kernel[t as usize].iter().position(|&x| x == v);
                if let Some(k) = k {
                    return Source::Copy {
                        i: self.triangles[t as usize][k],
                        t,
                    };
                }
            }
        }
        // A new or moved vertex: the original triangle just inside its face.
        let inside = p + (centroid - p) * 0.05;
        let Closest {
            triangle: t,
            barycentric: w,
            ..
        } = {
            if memo.len() >= MEMO_LIMIT {
                memo.clear();
            }
            let near = memo
                .entry(p.to_array().map(f64::to_bits))
                .or_insert_with(|| self.reference.nearest(p));
            self.reference.toward(near, inside)
        };
        if t == usize::MAX {
            return Source::Copy { i: 0, t: 0 };
        }
        let corners = self.reference.triangle(t);
        // A new vertex where an original one is (an incision's two sides at
        // a node it passed through): that corner, as it is.
        let bits = |q: DVec3| q.to_array().map(f64::to_bits);
        if let Some(k) = corners.iter().position(|&q| bits(q) == bits(p)) {
            return Source::Copy {
                i: self.triangles[t][k],
                t: t as u32,
            };
        }
        Source::Blend { t: t as u32, w }
    }

    /// Writes the carried attributes of `source` into rendered vertex `slot`
    /// of `buffers` (pushing it if `slot` is the buffers' length).
    pub(crate) fn write(&self, source: Source, buffers: &mut [V], slot: usize) {
        match source {
            Source::Copy { i, .. } => {
                for (a, out) in self.attributes.iter().zip(buffers.iter_mut()) {
                    copy_element(out, slot, &a.values, i as usize);
                }
            }
            Source::Blend { t, w } => {
                let tri = self.triangles[t as usize].map(|i| i as usize);
                let largest = (0..3).max_by(|&i, &j| w[i].total_cmp(&w[j])).unwrap_or(0);
                let normal = self
                    .attributes
                    .iter()
                    .find(|a| a.kind == Kind::Normal)
                    .and_then(|a| blend(&a.values, tri, w))
                    .map(|n| DVec3::new(n[0], n[1], n[2]).normalize_or(DVec3::Z));
                let weights = self.attributes.iter().find(|a| a.kind == Kind::Weights);
                let joints = self.attributes.iter().find(|a| a.kind == Kind::Joints);
                let skin = match (joints, weights) {
                    (Some(j), Some(wt)) => blend_skin(&j.values, &wt.values, tri, w),
                    _ => None,
                };
                for (a, out) in self.attributes.iter().zip(buffers.iter_mut()) {
                    let value = match a.kind {
                        Kind::Float => blend(&a.values, tri, w),
                        Kind::Normal => normal.map(|n| [n.x, n.y, n.z, 0.0]),
                        Kind::Tangent => blend(&a.values, tri, w).map(|t| {
                            let sign = match &a.values {
                                V::Float32x4(v) if v[tri[largest]][3] < 0.0 => -1.0,
                                _ => 1.0,
                            };
                            let mut d = DVec3::new(t[0], t[1], t[2]);
                            if let Some(n) = normal {
                                d -= n * n.dot(d);
                            }
                            let d = d.normalize_or(DVec3::X);
                            [d.x, d.y, d.z, sign]
                        }),
                        Kind::Weights => skin.map(|(_, wt)| wt.map(f64::from)),
                        Kind::Joints | Kind::Nearest => None,
                    };
                    match (a.kind, value, skin) {
                        (Kind::Joints, _, Some((j, _))) => set_joints(out, slot, j),
                        (_, Some(value), _) => set_floats(out, slot, value),
                        _ => copy_element(out, slot, &a.values, tri[largest]),
                    }
                }
            }
        }
    }
}

/// The barycentric blend of a float attribute over triangle `tri` (`None`
/// for another format), as up to four components.
fn blend(values: &V, tri: [usize; 3], w: [f64; 3]) -> Option<[f64; 4]> {
    let mut out = [0.0; 4];
    let mut add = |k: usize, x: &[f32]| {
        for (o, &c) in out.iter_mut().zip(x) {
            *o += w[k] * c as f64;
        }
    };
    for (k, &i) in tri.iter().enumerate() {
        match values {
            V::Float32(v) => add(k, &[v[i]]),
            V::Float32x2(v) => add(k, &v[i]),
            V::Float32x3(v) => add(k, &v[i]),
            V::Float32x4(v) => add(k, &v[i]),
            _ => return None,
        }
    }
    Some(out)
}

/// Joint weights blended over the three corners' joints: the four largest
/// kept and renormalised, with their joint indices.
fn blend_skin(
    joints: &V,
    weights: &V,
    tri: [usize; 3],
    w: [f64; 3],
) -> Option<([u16; 4], [f32; 4])> {
    let (V::Uint16x4(j), V::Float32x4(wt)) = (joints, weights) else {
        return None;
    };
    let mut acc: Vec<(u16, f64)> = Vec::with_capacity(12);
    for (k, &i) in tri.iter().enumerate() {
        for c in 0..4 {
            let weight = w[k] * wt[i][c] as f64;
            if weight <= 0.0 {
                continue;
            }
            match acc.iter_mut().find(|(x, _)| *x == j[i][c]) {
                Some((_, s)) => *s += weight,
                None => acc.push((j[i][c], weight)),
            }
        }
    }
    acc.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    acc.truncate(4);
    let total: f64 = acc.iter().map(|x| x.1).sum();
    let (mut ji, mut wi) = ([0u16; 4], [0f32; 4]);
    if total <= 0.0 {
        // No weight anywhere: the first corner's (all zero) as it is.
        return Some((j[tri[0]], wt[tri[0]]));
    }
    for (c, &(joint, weight)) in acc.iter().enumerate() {
        ji[c] = joint;
        wi[c] = (weight / total) as f32;
    }
    Some((ji, wi))
}

/// Sets (or, at the end, pushes) element `slot` of a float buffer.
fn set_floats(out: &mut V, slot: usize, x: [f64; 4]) {
    fn put<T: Copy>(v: &mut Vec<T>, slot: usize, x: T) {
        if slot == v.len() {
            v.push(x);
        } else {
            v[slot] = x;
        }
    }
    let f = x.map(|c| c as f32);
    match out {
        V::Float32(v) => put(v, slot, f[0]),
        V::Float32x2(v) => put(v, slot, [f[0], f[1]]),
        V::Float32x3(v) => put(v, slot, [f[0], f[1], f[2]]),
        V::Float32x4(v) => put(v, slot, f),
        _ => {}
    }
}

fn set_joints(out: &mut V, slot: usize, j: [u16; 4]) {
    if let V::Uint16x4(v) = out {
        if slot == v.len() {
            v.push(j);
        } else {
            v[slot] = j;
        }
    }
}

/// The original triangles nearest moved vertices, by position (which is all
/// they depend on), for [`Carried::source`].
pub(crate) type NearestMemo = std::collections::HashMap<[u64; 3], crate::mesh::reference::Nearest>;

/// How many positions a [`NearestMemo`] keeps before it starts again.
const MEMO_LIMIT: usize = 1 << 14;

/// An empty memo with room for [`MEMO_LIMIT`] positions, so that it never
/// rehashes inside a frame (growing past 8,192 entries did, in one frame of
/// a million-triangle cut, with fresh pages for the bigger table). Its
/// buckets are address space until they are used; clearing keeps the room,
/// and a [`Nearest`](crate::mesh::reference::Nearest) of up to six triangles
/// holds nothing on the heap, so clearing frees nothing either.
pub(crate) fn nearest_memo() -> NearestMemo {
    NearestMemo::with_capacity(MEMO_LIMIT)
}

/// Every variant of Bevy's vertex attribute values, for the generic copies.
macro_rules! each_variant {
    ($m:ident, $($args:tt)*) => {
        $m!($($args)*; Uint8, Uint8x2, Uint8x4, Sint8, Sint8x2, Sint8x4, Unorm8, Unorm8x2,
            Unorm8x4, Snorm8, Snorm8x2, Snorm8x4, Uint16, Uint16x2, Uint16x4, Sint16, Sint16x2,
            Sint16x4, Unorm16, Unorm16x2, Unorm16x4, Snorm16, Snorm16x2, Snorm16x4, Float16,
            Float16x2, Float16x4, Float32, Float32x2, Float32x3, Float32x4, Sint32, Sint32x2,
            Sint32x3, Sint32x4, Uint32, Uint32x2, Uint32x3, Uint32x4, Float64, Float64x2,
            Float64x3, Float64x4, Unorm10_10_10_2, Unorm8x4Bgra)
    };
}

macro_rules! copy_arms {
    ($out:ident, $slot:ident, $src:ident, $i:ident; $($v:ident),*) => {
        match ($out, $src) {
            $((V::$v(d), V::$v(s)) => {
                if $slot == d.len() {
                    d.push(s[$i]);
                } else {
                    d[$slot] = s[$i];
                }
            })*
            _ => {}
        }
    };
}

macro_rules! empty_arms {
    ($src:ident; $($v:ident),*) => {
        match $src {
            $(V::$v(_) => V::$v(Vec::new()),)*
        }
    };
}

/// Sets (or, at the end, pushes) element `slot` of `out` to element `i` of
/// `src` (the same format).
pub(crate) fn copy_element(out: &mut V, slot: usize, src: &V, i: usize) {
    each_variant!(copy_arms, out, slot, src, i);
}

/// An empty buffer of the format of `src`.
pub(crate) fn empty_like(src: &V) -> V {
    each_variant!(empty_arms, src)
}

macro_rules! append_arms {
    ($to:ident, $from:ident; $($v:ident),*) => {
        match ($to, $from) {
            $((V::$v(d), V::$v(s)) => d.extend_from_slice(s),)*
            _ => {}
        }
    };
}

/// Appends `from` to `to` (the same format; nothing otherwise).
pub(crate) fn append(to: &mut V, from: &V) {
    each_variant!(append_arms, to, from);
}

macro_rules! patch_arms {
    ($to:ident, $from:ident, $dirty:ident, $held:ident; $($v:ident),*) => {
        match ($to, $from) {
            $((V::$v(d), V::$v(s)) => patch_slice(d, s, $dirty, $held),)*
            _ => false,
        }
    };
}

/// Brings `to`, an earlier copy of `from` that has since changed only at
/// the elements `dirty` and by growing, up to date: the new tail appended
/// and the dirty elements copied. False, with `to` left as it was, when
/// `to` does not hold the `held` elements of that copy or is longer than
/// `from` (not such a copy).
pub(crate) fn patch_slice<T: Copy>(
    to: &mut Vec<T>,
    from: &[T],
    dirty: &[u32],
    held: usize,
) -> bool {
    let old = to.len();
    if old != held || old > from.len() {
        return false;
    }
    to.extend_from_slice(&from[old..]);
    for &i in dirty {
        let i = i as usize;
        if i < old {
            to[i] = from[i];
        }
    }
    true
}

/// [`patch_slice`] for attribute buffers (false too for another format).
pub(crate) fn patch(to: &mut V, from: &V, dirty: &[u32], held: usize) -> bool {
    each_variant!(patch_arms, to, from, dirty, held)
}
