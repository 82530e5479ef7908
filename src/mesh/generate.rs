//! Generators for the paper's meshes and ours, with exact definitions that
//! tests and figures rely on.
//!
//! | spec | mesh |
//! |---|---|
//! | `grid:NxM` | N×M unit squares covering \[0, N\]×\[0, M\] at z = 0, each split by the diagonal from (i, j) to (i+1, j+1): 2NM right isosceles triangles (`grid:5x5` has 50, Figure 5.16; `grid:19x19` has 722, Figure 5.8) |
//! | `bell:N` | the `grid:NxN` scaled to [-1,1]², lifted to z = exp(-4(x² + y²)) (`bell:14` has 392 triangles, Figure 5.19) |
//! | `random:N:SEED` | the Delaunay triangulation of N seeded random points in the unit square, its four corners and ⌊√N⌋ random points on each side: a non-uniform planar mesh |
//! | `fold:NxM` | a folded sheet: an N×M grid bent into a U so that a straight blade along z crosses it twice |
//! | `ring:K` | a one-ring: K triangles around a centre node at the origin |
//! | `body:N` | a closed character-like body (torso, neck, head, two arms with flat hands, two legs), N vertices around the torso, twice as dense on the head and hands, split at texture seams as exporters do ([`body`]) |
//! | `saddle:K` | a coarse saddle of K lobes: a centre node and 2K neighbours on the unit circle alternately 0.5 above and below it (`saddle:3`, the monkey saddle) |
//!
//! Every generated mesh has texture coordinates: its parameter square mapped
//! to \[0, 1\]² (on `body:N`, each part its own band of the square, with
//! seams where parts meet).

mod body;

pub use body::{body, body_soup, body_soup_with_parts};

use super::delaunay;
use super::{FaceId, MeshError, SurfaceMesh, TriangleSoup, VertexId};
use crate::geom;
use glam::{DVec2, DVec3};
use std::f64::consts::PI;
use thiserror::Error;

/// A bad generator spec.
#[derive(Clone, Debug, Error, PartialEq, Eq)]
#[error(
    "bad mesh spec `{spec}`: {reason}; expected grid:NxM, bell:N, random:N:SEED, fold:NxM, ring:K, saddle:K or body:N"
)]
pub struct SpecError {
    /// The spec as given.
    pub spec: String,
    /// What is wrong with it.
    pub reason: String,
}

/// The generators [`from_spec`] knows, by the name before the `:`.
pub const SPEC_KINDS: [&str; 7] = ["grid", "bell", "fold", "ring", "saddle", "random", "body"];

/// Builds a mesh from a generator spec (see the [module docs](self)).
pub fn from_spec(spec: &str) -> Result<SurfaceMesh, SpecError> {
    let err = |reason: &str| SpecError {
        spec: spec.to_string(),
        reason: reason.to_string(),
    };
    let (kind, args) = spec.split_once(':').ok_or_else(|| err("missing `:`"))?;
    let int = |s: &str| -> Result<usize, SpecError> {
        s.parse::<usize>()
            .ok()
            .filter(|&n| n > 0 && n <= 4096)
            .ok_or_else(|| err(&format!("`{s}` is not a size between 1 and 4096")))
    };
    let pair = |s: &str| -> Result<(usize, usize), SpecError> {
        let (a, b) = s.split_once('x').ok_or_else(|| err("expected NxM"))?;
        Ok((int(a)?, int(b)?))
    };
    match kind {
        "grid" => {
            let (n, m) = pair(args)?;
            Ok(grid(n, m))
        }
        "bell" => Ok(bell(int(args)?)),
        "fold" => {
            let (n, m) = pair(args)?;
            Ok(folded_sheet(n, m))
        }
        "ring" => {
            let k = int(args)?;
            if k < 3 {
                return Err(err("a one-ring needs at least 3 triangles"));
            }
            Ok(one_ring(k))
        }
        "saddle" => {
            let k = int(args)?;
            if !(2..=64).contains(&k) {
                return Err(err("a saddle has 2 to 64 lobes"));
            }
            Ok(saddle(k))
        }
        "body" => {
            let k = int(args)?;
            if !(12..=256).contains(&k) {
                return Err(err("a body has 12 to 256 vertices around its torso"));
            }
            Ok(body(k))
        }
        "random" => {
            let (n, seed) = args
                .split_once(':')
                .ok_or_else(|| err("expected random:N:SEED"))?;
            let n = n
                .parse::<usize>()
                .ok()
                .filter(|&n| n <= 1_000_000)
                .ok_or_else(|| err("N must be a count up to 1000000"))?;
            let seed = seed
                .parse::<u64>()
                .map_err(|_| err("SEED must be an unsigned integer"))?;
            Ok(random(n, seed))
        }
        _ => Err(err(&format!("unknown generator `{kind}`"))),
    }
}

fn build(soup: TriangleSoup) -> SurfaceMesh {
    SurfaceMesh::from_soup(&soup, Default::default())
        .unwrap_or_else(|e: MeshError| panic!("bevy_incision bug: generator made a bad mesh: {e}"))
}

/// A lattice of (n+1)×(m+1) points mapped by `place`, each square split by the
/// diagonal from (i, j) to (i+1, j+1).
fn lattice(n: usize, m: usize, place: impl Fn(f64, f64) -> DVec3) -> SurfaceMesh {
    let mut positions = Vec::with_capacity((n + 1) * (m + 1));
    let mut uvs = Vec::with_capacity((n + 1) * (m + 1));
    for j in 0..=m {
        for i in 0..=n {
            let (u, v) = (i as f64 / n as f64, j as f64 / m as f64);
            positions.push(place(u, v));
            uvs.push(DVec2::new(u, v));
        }
    }
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let mut triangles = Vec::with_capacity(2 * n * m);
    for j in 0..m {
        for i in 0..n {
            triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    build(TriangleSoup::with_vertex_uvs(positions, triangles, &uvs))
}

/// `grid:NxM`: N×M unit squares over \[0, N\]×\[0, M\] at z = 0, 2NM triangles.
pub fn grid(n: usize, m: usize) -> SurfaceMesh {
    lattice(n, m, |u, v| DVec3::new(u * n as f64, v * m as f64, 0.0))
}

/// `bell:N`: the N×N split grid over [-1,1]², lifted to z = exp(-4(x² + y²))
/// (the Gaussian bell of Figure 5.19).
pub fn bell(n: usize) -> SurfaceMesh {
    lattice(n, n, |u, v| {
        let (x, y) = (2.0 * u - 1.0, 2.0 * v - 1.0);
        DVec3::new(x, y, (-4.0 * (x * x + y * y)).exp())
    })
}

/// `fold:NxM`: a sheet of width 1 (along y) bent into a U in the xz-plane:
/// a flat leg along +x at z = 0 of length 1, a half-turn of radius 0.25, and
/// a leg back along −x at z = 0.5. A vertical blade at 0 < x < 1 crosses it
/// twice. N cells along the sheet's length, M across.
pub fn folded_sheet(n: usize, m: usize) -> SurfaceMesh {
    let (leg, r) = (1.0, 0.25);
    let total = 2.0 * leg + PI * r;
    lattice(n, m, |u, v| {
        let s = u * total;
        let (x, z) = if s <= leg {
            (s, 0.0)
        } else if s <= leg + PI * r {
            let th = (s - leg) / r;
            (leg + r * th.sin(), r - r * th.cos())
        } else {
            (leg - (s - leg - PI * r), 2.0 * r)
        };
        DVec3::new(x, v, z)
    })
}

/// `ring:K`: a one-ring of K triangles around a centre node at the origin,
/// its outer nodes on the unit circle.
pub fn one_ring(k: usize) -> SurfaceMesh {
    let mut positions = vec![DVec3::ZERO];
    let mut uvs = vec![DVec2::splat(0.5)];
    for i in 0..k {
        let a = 2.0 * PI * i as f64 / k as f64;
        positions.push(DVec3::new(a.cos(), a.sin(), 0.0));
        uvs.push(DVec2::new(0.5 + 0.5 * a.cos(), 0.5 + 0.5 * a.sin()));
    }
    let triangles = (0..k as u32)
        .map(|i| [0, 1 + i, 1 + (i + 1) % k as u32])
        .collect();
    build(TriangleSoup::with_vertex_uvs(positions, triangles, &uvs))
}

/// `saddle:K`: a coarse saddle of K lobes, a centre node at the origin and
/// 2K neighbours on the unit circle alternately 0.5 above and below it
/// (`saddle:2` an ordinary saddle, `saddle:3` the monkey saddle on which a
/// blade under the centre crosses three of its triangles, Figure 5.18).
pub fn saddle(k: usize) -> SurfaceMesh {
    let n = 2 * k;
    let mut positions = vec![DVec3::ZERO];
    let mut uvs = vec![DVec2::splat(0.5)];
    for i in 0..n {
        let a = 2.0 * PI * i as f64 / n as f64;
        let z = if i % 2 == 0 { 0.5 } else { -0.5 };
        positions.push(DVec3::new(a.cos(), a.sin(), z));
        uvs.push(DVec2::new(0.5 + 0.5 * a.cos(), 0.5 + 0.5 * a.sin()));
    }
    let triangles = (0..n as u32)
        .map(|i| [0, 1 + i, 1 + (i + 1) % n as u32])
        .collect();
    build(TriangleSoup::with_vertex_uvs(positions, triangles, &uvs))
}

/// A small deterministic generator (SplitMix64), so that `random:N:SEED` is the
/// same mesh on every machine.
#[derive(Clone, Debug)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform `f64` in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `random:N:SEED`: the Delaunay triangulation of N seeded random points in the
/// unit square, plus its four corners and ⌊√N⌋ seeded random points on each
/// side (so that the boundary is about as fine as the inside), built by
/// incremental insertion with exact predicates and Lawson flips. Points that
/// fall on an existing node, or so near an edge that a triangle would be a
/// sliver, are skipped.
pub fn random(n: usize, seed: u64) -> SurfaceMesh {
    let mut mesh = grid(1, 1);
    let mut rng = SplitMix64(seed);
    let mut hint = mesh.faces().next().unwrap();
    // ⌊√N⌋ random points on each side, so the boundary is as fine as the inside.
    let per_side = (n as f64).sqrt() as usize;
    let mut points = Vec::with_capacity(n + 4 * per_side);
    for side in 0..4 {
        for _ in 0..per_side {
            let t = rng.next_f64();
            points.push(match side {
                0 => DVec2::new(t, 0.0),
                1 => DVec2::new(1.0, t),
                2 => DVec2::new(t, 1.0),
                _ => DVec2::new(0.0, t),
            });
        }
    }
    for _ in 0..n {
        points.push(DVec2::new(rng.next_f64(), rng.next_f64()));
    }
    for p in points {
        if p.x < 0.0 || p.y < 0.0 {
            continue;
        }
        if let Some(v) = insert_delaunay(&mut mesh, &mut hint, p) {
            let seeds: Vec<_> = mesh.outgoing(v).map(|h| mesh.next(h).edge()).collect();
            delaunay::legalize(&mut mesh, seeds, |_, _| false);
            hint = mesh.vertex_faces(v).next().unwrap();
        }
    }
    mesh
}

/// Inserts `p` into a planar mesh by a visibility walk from `hint`: into the
/// face that contains it, or onto the edge it lies on. `None` if `p` is an
/// existing node or outside the mesh.
fn insert_delaunay(mesh: &mut SurfaceMesh, hint: &mut FaceId, p: DVec2) -> Option<VertexId> {
    let mut f = *hint;
    let p3 = p.extend(0.0);
    for _ in 0..mesh.face_count() * 4 + 16 {
        let hs = mesh.face_halfedges(f);
        let mut moved = false;
        let mut on_edge = None;
        for h in hs {
            let a = mesh.position(mesh.origin(h)).truncate();
            let b = mesh.position(mesh.target(h)).truncate();
            if a == p || b == p {
                return None;
            }
            let o = geom::orient2d(a, b, p);
            if o < 0.0 {
                let tw = h.twin();
                f = mesh.face(tw)?;
                moved = true;
                break;
            } else if o == 0.0 {
                on_edge = Some(h);
            }
        }
        if moved {
            continue;
        }
        *hint = f;
        // A point so near an edge that a new triangle would be a sliver is
        // skipped, as one on an existing node is.
        return match on_edge {
            Some(h) if mesh.can_split_edge(h.edge(), p3).is_ok() => {
                Some(mesh.split_edge(h.edge(), p3))
            }
            None if mesh.can_insert_in_face(f, p3).is_ok() => Some(mesh.insert_in_face(f, p3)),
            _ => None,
        };
    }
    None
}
