//! Repair of what exporters leave in a mesh (issue 29): invalid, duplicate
//! and degenerate triangles, edges shared by three or more triangles (or run
//! twice in one direction), non-manifold vertices and unused vertices.
//!
//! [`SurfaceMesh::from_soup`](super::SurfaceMesh::from_soup) stays strict:
//! it refuses each of these with its own [`MeshError`]. [`repair`] is the
//! separate step that the loaders and the plugin call when it does: it
//! works on a copy of the triangles, drops what cannot be kept, dissolves
//! degenerate triangles (collapsing their shortest edge, or flipping the
//! edge a flat triangle lies along), splits non-manifold edges and vertices
//! into separate sheets, and says what it did in a [`RepairReport`]. Every
//! corner that survives keeps the input vertex it came from
//! ([`RepairedSoup::corners`]), so a renderer's attributes (normals, joint
//! weights, colours) go with it.

use super::{BuildOptions, MeshError, SurfaceMesh, TriangleSoup};
use crate::geom;
use glam::{DVec2, DVec3};
use std::collections::{HashMap, HashSet};
use std::fmt;

/// A shortest edge at most this fraction of the longest is collapsed when its
/// triangle is degenerate (a needle); otherwise the triangle is flat along
/// its longest edge (a cap) and that edge is flipped.
const NEEDLE_RATIO: f64 = 1e-3;

/// Passes over the degenerate triangles (each can make a neighbour
/// degenerate); what is left after them is dropped.
const PASSES: usize = 8;

/// How many of one kind of defect were found, and the first (an input
/// triangle or vertex index).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Found {
    /// How many.
    pub count: usize,
    /// The first one's input index.
    pub first: Option<usize>,
}

impl Found {
    fn add(&mut self, index: usize) {
        self.count += 1;
        self.first = Some(self.first.map_or(index, |f| f.min(index)));
    }
}

/// What [`repair`] did. Triangle and vertex indices are the input's.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RepairReport {
    /// Triangles dropped because an index is out of range or a position or
    /// texture coordinate is not finite.
    pub invalid: Found,
    /// Triangles dropped because another has the same three corners.
    pub duplicates: Found,
    /// Degenerate triangles (zero area, a repeated corner, or an angle below
    /// [`geom::DEGENERATE_ANGLE_DEG`]) dissolved.
    pub degenerate: Found,
    /// Of those, how many by collapsing their shortest edge.
    pub collapsed: usize,
    /// Of those, how many by flipping the edge they lie flat along.
    pub flipped: usize,
    /// Of those, how many were dropped (neither worked; a small hole stays).
    pub dropped: usize,
    /// Edges shared by three or more triangles, or run twice in one
    /// direction, split into separate sheets (the first triangle given).
    pub non_manifold_edges: Found,
    /// Vertices whose triangles form more than one fan, split into one
    /// vertex per fan.
    pub non_manifold_vertices: Found,
    /// Vertices no triangle uses, left out.
    pub isolated_vertices: Found,
    /// Triangles wound against their neighbours (their sheet's minority),
    /// turned over to agree.
    pub reoriented: Found,
}

impl RepairReport {
    /// Whether nothing was repaired (isolated vertices aside, which the
    /// strict constructor drops too).
    pub fn is_clean(&self) -> bool {
        self.invalid.count == 0
            && self.duplicates.count == 0
            && self.degenerate.count == 0
            && self.non_manifold_edges.count == 0
            && self.non_manifold_vertices.count == 0
            && self.reoriented.count == 0
    }
}

impl fmt::Display for RepairReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut parts: Vec<String> = Vec::new();
        let mut say = |found: &Found, one: &str, many: &str, done: &str, of: &str| {
            if found.count > 0 {
                let what = if found.count == 1 { one } else { many };
                let first = found
                    .first
                    .map_or(String::new(), |i| format!(" (first: {of} {i})"));
                parts.push(format!("{} {what} {done}{first}", found.count));
            }
        };
        say(
            &self.invalid,
            "invalid triangle",
            "invalid triangles",
            "dropped",
            "triangle",
        );
        say(
            &self.duplicates,
            "duplicate triangle",
            "duplicate triangles",
            "dropped",
            "triangle",
        );
        let how = format!(
            "dissolved: {} collapsed, {} flipped, {} dropped",
            self.collapsed, self.flipped, self.dropped
        );
        say(
            &self.degenerate,
            "degenerate triangle",
            "degenerate triangles",
            &how,
            "triangle",
        );
        say(
            &self.non_manifold_edges,
            "non-manifold edge",
            "non-manifold edges",
            "split",
            "at triangle",
        );
        say(
            &self.non_manifold_vertices,
            "non-manifold vertex",
            "non-manifold vertices",
            "split",
            "vertex",
        );
        say(
            &self.isolated_vertices,
            "unused vertex",
            "unused vertices",
            "left out",
            "vertex",
        );
        if parts.is_empty() {
            write!(f, "nothing to repair")
        } else {
            write!(f, "{}", parts.join("; "))
        }
    }
}

/// The triangles [`repair`] kept.
#[derive(Clone, Debug, PartialEq)]
pub struct RepairedSoup {
    /// The repaired triangles. Its vertices are already welded by position
    /// and split where sheets met: build it with `weld_by_position: false`
    /// ([`RepairedSoup::build`]).
    pub soup: TriangleSoup,
    /// For each corner of each repaired triangle, the input vertex it came
    /// from (whose attributes it takes).
    pub corners: Vec<[u32; 3]>,
    /// For each repaired triangle, the input triangle it came from (for a
    /// flipped pair, the one it took its first corner from).
    pub sources: Vec<u32>,
    /// What was done.
    pub report: RepairReport,
}

impl RepairedSoup {
    /// The kernel mesh of the repaired triangles, its faces in their order.
    pub fn build(&self) -> Result<SurfaceMesh, MeshError> {
        SurfaceMesh::from_soup(
            &self.soup,
            BuildOptions {
                weld_by_position: false,
            },
        )
    }
}

/// One working triangle: welded (topological) vertices, the input vertex
/// and texture coordinate of each corner, the input triangle.
#[derive(Clone, Copy, Debug)]
struct Tri {
    v: [u32; 3],
    corner: [u32; 3],
    uv: [DVec2; 3],
    source: u32,
    alive: bool,
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let p = parent[parent[x as usize] as usize];
        parent[x as usize] = p;
        x = p;
    }
    x
}

fn key(p: DVec3) -> [u64; 3] {
    p.to_array().map(|c| if c == 0.0 { 0 } else { c.to_bits() })
}

fn degenerate(p: [DVec3; 3]) -> bool {
    geom::is_degenerate_triangle(p[0], p[1], p[2]) || geom::has_degenerate_angle(p[0], p[1], p[2])
}

/// Repairs a copy of `soup` (see the module's documentation). Fails only
/// when nothing cuttable remains: no triangles, or none left once the
/// invalid and degenerate ones are gone.
pub fn repair(soup: &TriangleSoup) -> Result<RepairedSoup, MeshError> {
    if soup.triangles.is_empty() {
        return Err(MeshError::Empty {
            what: "no triangles",
        });
    }
    let mut report = RepairReport::default();
    let n = soup.positions.len();
    let uv_of = |t: usize| {
        soup.corner_uvs
            .as_ref()
            .and_then(|u| u.get(t).copied())
            .unwrap_or([DVec2::ZERO; 3])
    };

    // Invalid triangles, and welding by position.
    let mut welded = vec![u32::MAX; n];
    let mut pos: Vec<DVec3> = Vec::new();
    let mut by_key: HashMap<[u64; 3], u32> = HashMap::new();
    let mut tris: Vec<Tri> = Vec::with_capacity(soup.triangles.len());
    for (t, tri) in soup.triangles.iter().enumerate() {
        let uv = uv_of(t);
        let ok = tri
            .iter()
            .all(|&i| (i as usize) < n && soup.positions[i as usize].is_finite())
            && uv.iter().all(|u| u.is_finite())
            && soup.corner_uvs.as_ref().is_none_or(|u| u.len() > t);
        if !ok {
            report.invalid.add(t);
            continue;
        }
        let v = tri.map(|i| {
            let i = i as usize;
            if welded[i] == u32::MAX {
                let next = pos.len() as u32;
                let w = *by_key.entry(key(soup.positions[i])).or_insert(next);
                if w == next {
                    pos.push(soup.positions[i]);
                }
                welded[i] = w;
            }
            welded[i]
        });
        tris.push(Tri {
            v,
            corner: *tri,
            uv,
            source: t as u32,
            alive: true,
        });
    }
    for (i, &w) in welded.iter().enumerate() {
        if w == u32::MAX {
            report.isolated_vertices.add(i);
        }
    }

    // Duplicates and degenerate triangles, pass after pass.
    let mut parent: Vec<u32> = (0..pos.len() as u32).collect();
    let mut counted: HashSet<u32> = HashSet::new();
    for pass in 0..=PASSES {
        for t in tris.iter_mut() {
            t.v = t.v.map(|x| find(&mut parent, x));
        }
        let mut changed = false;
        let mut seen: HashSet<[u32; 3]> = HashSet::new();
        for t in tris.iter_mut().filter(|t| t.alive) {
            let [a, b, c] = t.v;
            if a == b || b == c || a == c {
                // A repeated corner (given, or left by a collapse): no area.
                // (After a collapse, the needle and its neighbour across the
                // short edge: gone with the collapse, counted there.)
                t.alive = false;
                if pass == 0 && counted.insert(t.source) {
                    report.degenerate.add(t.source as usize);
                    report.dropped += 1;
                }
                changed = true;
                continue;
            }
            let mut k = t.v;
            k.sort_unstable();
            if !seen.insert(k) {
                t.alive = false;
                report.duplicates.add(t.source as usize);
                changed = true;
            }
        }
        let corners = |t: &Tri| t.v.map(|x| pos[x as usize]);
        let bad: Vec<usize> = (0..tris.len())
            .filter(|&i| tris[i].alive && degenerate(corners(&tris[i])))
            .collect();
        if bad.is_empty() {
            if changed {
                continue;
            }
            break;
        }
        // Too many to dissolve a neighbourhood at a time (a fan of slivers
        // round one node, or a mesh of points): dropped at once.
        let hopeless = pass > 0 && bad.len() > 64.max(tris.len() / 100);
        // The live triangles at the longest edges of the degenerate ones
        // (where a cap's flip looks for its neighbour).
        let longest_edge = |t: &Tri| {
            let p = corners(t);
            let k = (0..3)
                .max_by(|&x, &y| {
                    let l = |k: usize| (p[(k + 1) % 3] - p[k]).length_squared();
                    l(x).total_cmp(&l(y))
                })
                .unwrap_or(0);
            let (a, b) = (t.v[k], t.v[(k + 1) % 3]);
            (a.min(b), a.max(b))
        };
        // And the neighbours of their corners (whether a flip's new edge is
        // there already).
        let mut at_edge: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
        let mut star: HashMap<u32, Vec<u32>> = HashMap::new();
        if !hopeless {
            at_edge = bad
                .iter()
                .map(|&i| (longest_edge(&tris[i]), Vec::new()))
                .collect();
            star = bad
                .iter()
                .flat_map(|&i| tris[i].v)
                .map(|v| (v, Vec::new()))
                .collect();
            for (i, t) in tris.iter().enumerate().filter(|(_, t)| t.alive) {
                for k in 0..3 {
                    let (a, b) = (t.v[k], t.v[(k + 1) % 3]);
                    if let Some(at) = at_edge.get_mut(&(a.min(b), a.max(b))) {
                        at.push(i);
                    }
                    if let Some(n) = star.get_mut(&a) {
                        n.push(b);
                        n.push(t.v[(k + 2) % 3]);
                    }
                }
            }
        }
        let edge_exists = |c: u32, d: u32| star.get(&c).is_some_and(|n| n.contains(&d));
        // Vertices touched this pass: a second repair near them waits for
        // the next pass, when the maps are new.
        let mut touched: HashSet<u32> = HashSet::new();
        for &i in &bad {
            let t = tris[i];
            if !t.alive || t.v.iter().any(|x| touched.contains(x)) {
                continue;
            }
            let p = corners(&t);
            if !degenerate(p) {
                continue;
            }
            changed = true;
            if counted.insert(t.source) {
                report.degenerate.add(t.source as usize);
            }
            if pass == PASSES || hopeless {
                tris[i].alive = false;
                report.dropped += 1;
                continue;
            }
            let len = |k: usize| (p[(k + 1) % 3] - p[k]).length();
            let edges = [len(0), len(1), len(2)];
            let shortest = (0..3)
                .min_by(|&x, &y| edges[x].total_cmp(&edges[y]))
                .unwrap_or(0);
            let longest = (0..3)
                .max_by(|&x, &y| edges[x].total_cmp(&edges[y]))
                .unwrap_or(0);
            if edges[shortest] <= NEEDLE_RATIO * edges[longest] || !edges[longest].is_normal() {
                // A needle: its short edge collapses onto its first end.
                let (a, b) = (t.v[shortest], t.v[(shortest + 1) % 3]);
                parent[b as usize] = a;
                touched.extend(t.v);
                report.collapsed += 1;
                continue;
            }
            // A cap: flat along its longest edge a b, its apex c near it.
            let (ka, kb, kc) = (longest, (longest + 1) % 3, (longest + 2) % 3);
            let (a, b, c) = (t.v[ka], t.v[kb], t.v[kc]);
            let other = at_edge
                .get(&(a.min(b), a.max(b)))
                .filter(|ts| ts.len() == 2)
                .and_then(|ts| ts.iter().copied().find(|&j| j != i));
            let flip = other.and_then(|j| {
                let u = tris[j];
                if !u.alive || u.v.iter().any(|x| touched.contains(x)) {
                    return None;
                }
                // The neighbour runs b → a (consistent orientation).
                let kb2 = (0..3).find(|&k| u.v[k] == b && u.v[(k + 1) % 3] == a)?;
                let kd = (kb2 + 2) % 3;
                let d = u.v[kd];
                if d == c || edge_exists(c, d) {
                    return None;
                }
                let (pa, pb, pc, pd) = (p[ka], p[kb], p[kc], pos[d as usize]);
                let before = geom::triangle_normal(pa, pb, pc) + geom::triangle_normal(pb, pa, pd);
                let good = |x: [DVec3; 3]| {
                    !degenerate(x) && geom::triangle_normal(x[0], x[1], x[2]).dot(before) > 0.0
                };
                (good([pc, pa, pd]) && good([pd, pb, pc])).then_some((j, kb2, kd))
            });
            match flip {
                Some((j, kb2, kd)) => {
                    let u = tris[j];
                    // c a d, and d b c: corners from the triangle each came from.
                    tris[i] = Tri {
                        v: [c, a, u.v[kd]],
                        corner: [t.corner[kc], t.corner[ka], u.corner[kd]],
                        uv: [t.uv[kc], t.uv[ka], u.uv[kd]],
                        source: t.source,
                        alive: true,
                    };
                    tris[j] = Tri {
                        v: [u.v[kd], b, c],
                        corner: [u.corner[kd], u.corner[kb2], t.corner[kc]],
                        uv: [u.uv[kd], u.uv[kb2], t.uv[kc]],
                        source: u.source,
                        alive: true,
                    };
                    touched.extend([a, b, c, u.v[kd]]);
                    report.flipped += 1;
                }
                None => {
                    tris[i].alive = false;
                    report.dropped += 1;
                }
            }
        }
        if !changed {
            break;
        }
    }
    let live: Vec<Tri> = tris.into_iter().filter(|t| t.alive).collect();
    if live.is_empty() {
        return Err(MeshError::Empty {
            what: "no triangles left once the invalid and degenerate ones are dropped",
        });
    }
    let live = orient(live, &mut report);
    let (positions, live) = split_sheets(&pos, live, &welded, &mut report);
    let triangles: Vec<[u32; 3]> = live.iter().map(|t| t.v).collect();
    Ok(RepairedSoup {
        soup: TriangleSoup {
            positions,
            triangles,
            corner_uvs: soup
                .corner_uvs
                .as_ref()
                .map(|_| live.iter().map(|t| t.uv).collect()),
        },
        corners: live.iter().map(|t| t.corner).collect(),
        sources: live.iter().map(|t| t.source).collect(),
        report,
    })
}

/// Winds every sheet one way: across each edge of exactly two triangles,
/// the second is turned over if it runs the edge the same way as the
/// first; then, in each sheet, the winding most of its triangles had wins
/// (a few triangles an exporter flipped are turned, not the sheet). A
/// sheet that cannot be wound one way (a Möbius band) keeps its conflicts,
/// which [`split_sheets`] then cuts apart.
fn orient(mut tris: Vec<Tri>, report: &mut RepairReport) -> Vec<Tri> {
    let mut at_edge: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
    for (i, t) in tris.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t.v[k], t.v[(k + 1) % 3]);
            at_edge.entry((a.min(b), a.max(b))).or_default().push(i);
        }
    }
    let runs = |t: &Tri, a: u32, b: u32| (0..3).any(|k| t.v[k] == a && t.v[(k + 1) % 3] == b);
    let mut turned = vec![false; tris.len()];
    let mut seen = vec![false; tris.len()];
    for start in 0..tris.len() {
        if seen[start] {
            continue;
        }
        seen[start] = true;
        let mut sheet = vec![start];
        let mut queue = vec![start];
        while let Some(i) = queue.pop() {
            for k in 0..3 {
                // The edge as triangle i runs it, once turned if it is.
                let (mut a, mut b) = (tris[i].v[k], tris[i].v[(k + 1) % 3]);
                if turned[i] {
                    (a, b) = (b, a);
                }
                let Some(ts) = at_edge
                    .get(&(a.min(b), a.max(b)))
                    .filter(|ts| ts.len() == 2)
                else {
                    continue;
                };
                let j = if ts[0] == i { ts[1] } else { ts[0] };
                if seen[j] {
                    continue;
                }
                seen[j] = true;
                // Agreeing, j runs the edge b → a.
                turned[j] = runs(&tris[j], a, b);
                sheet.push(j);
                queue.push(j);
            }
        }
        let flipped = sheet.iter().filter(|&&i| turned[i]).count();
        if 2 * flipped > sheet.len() {
            for &i in &sheet {
                turned[i] = !turned[i];
            }
        }
    }
    for (t, &turn) in tris.iter_mut().zip(&turned) {
        if turn {
            t.v.swap(1, 2);
            t.corner.swap(1, 2);
            t.uv.swap(1, 2);
            report.reoriented.add(t.source as usize);
        }
    }
    tris
}

/// Splits non-manifold edges and vertices into sheets: two triangles are
/// joined across an edge only when it is theirs alone and they run it in
/// opposite directions (of three or more, the first such pair); the
/// triangles at a vertex joined so form its fans, and every fan after the
/// first gets a vertex of its own. Returns the positions (compacted) and the
/// triangles over them.
fn split_sheets(
    pos: &[DVec3],
    mut tris: Vec<Tri>,
    welded: &[u32],
    report: &mut RepairReport,
) -> (Vec<DVec3>, Vec<Tri>) {
    // The input vertex first welded into each welded vertex (for reports).
    let mut first_input = vec![u32::MAX; pos.len()];
    for (i, &w) in welded.iter().enumerate() {
        if w != u32::MAX && first_input[w as usize] == u32::MAX {
            first_input[w as usize] = i as u32;
        }
    }
    let mut at_edge: HashMap<(u32, u32), Vec<(usize, bool)>> = HashMap::new();
    for (i, t) in tris.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t.v[k], t.v[(k + 1) % 3]);
            at_edge
                .entry((a.min(b), a.max(b)))
                .or_default()
                .push((i, a < b));
        }
    }
    // Joined (triangle, triangle) pairs across each edge.
    let mut joined: HashMap<(u32, u32), (usize, usize)> = HashMap::new();
    let mut bad_edges: Vec<((u32, u32), usize)> = Vec::new();
    for (&e, ts) in &at_edge {
        let pair = ts.iter().enumerate().find_map(|(x, &(i, up))| {
            ts[x + 1..]
                .iter()
                .find(|&&(_, up2)| up2 != up)
                .map(|&(j, _)| (i, j))
        });
        if ts.len() > 2 || (ts.len() == 2 && pair.is_none()) {
            let first = ts.iter().map(|&(i, _)| tris[i].source as usize).min();
            bad_edges.push((e, first.unwrap_or(0)));
        }
        if let Some(p) = pair {
            joined.insert(e, p);
        }
    }
    bad_edges.sort_unstable();
    for (_, first) in bad_edges {
        report.non_manifold_edges.add(first);
    }
    // Corners at each vertex, grouped into fans.
    let mut corners_at: Vec<Vec<(usize, usize)>> = vec![Vec::new(); pos.len()];
    for (i, t) in tris.iter().enumerate() {
        for k in 0..3 {
            corners_at[t.v[k] as usize].push((i, k));
        }
    }
    let mut positions: Vec<DVec3> = Vec::with_capacity(pos.len());
    let mut new_of: Vec<Vec<(usize, usize, u32)>> = Vec::new();
    for (v, corners) in corners_at.iter().enumerate() {
        if corners.is_empty() {
            continue;
        }
        let v = v as u32;
        // Union-find over this vertex's corners.
        let mut group: Vec<u32> = (0..corners.len() as u32).collect();
        let index_of: HashMap<usize, usize> = corners
            .iter()
            .enumerate()
            .map(|(x, &(i, _))| (i, x))
            .collect();
        for &(i, k) in corners {
            let t = &tris[i];
            for w in [t.v[(k + 1) % 3], t.v[(k + 2) % 3]] {
                if let Some(&(p, q)) = joined.get(&(v.min(w), v.max(w))) {
                    let (Some(&x), Some(&y)) = (index_of.get(&p), index_of.get(&q)) else {
                        continue;
                    };
                    let (rx, ry) = (find(&mut group, x as u32), find(&mut group, y as u32));
                    if rx != ry {
                        group[rx.max(ry) as usize] = rx.min(ry);
                    }
                }
            }
        }
        let mut id_of_root: HashMap<u32, u32> = HashMap::new();
        let mut assigned = Vec::with_capacity(corners.len());
        for (x, &(i, k)) in corners.iter().enumerate() {
            let r = find(&mut group, x as u32);
            let id = *id_of_root.entry(r).or_insert_with(|| {
                positions.push(pos[v as usize]);
                (positions.len() - 1) as u32
            });
            assigned.push((i, k, id));
        }
        if id_of_root.len() > 1 {
            report
                .non_manifold_vertices
                .add(first_input[v as usize] as usize);
        }
        new_of.push(assigned);
    }
    for assigned in new_of {
        for (i, k, id) in assigned {
            tris[i].v[k] = id;
        }
    }
    (positions, tris)
}

impl SurfaceMesh {
    /// Builds a mesh from `soup` as [`SurfaceMesh::from_soup`] does, and if
    /// that refuses it, from [`repair`]'s copy of it. Returns the mesh and,
    /// when it was repaired, the repaired triangles (its faces, in order,
    /// with the input vertex of each corner). The error is the strict one
    /// when the repair found nothing to do, else the repair's.
    pub fn from_soup_repaired(
        soup: &TriangleSoup,
    ) -> Result<(Self, Option<RepairedSoup>), MeshError> {
        let strict = match Self::from_soup(soup, BuildOptions::default()) {
            Ok(mesh) => return Ok((mesh, None)),
            Err(e) => e,
        };
        let repaired = repair(soup)?;
        if repaired.report.is_clean() {
            return Err(strict);
        }
        let mesh = repaired.build()?;
        Ok((mesh, Some(repaired)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::generate::grid;

    fn soup(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> TriangleSoup {
        TriangleSoup {
            positions: positions.iter().map(|&p| DVec3::from(p)).collect(),
            triangles: triangles.to_vec(),
            corner_uvs: None,
        }
    }

    /// Repairs `s`, builds the mesh, validates it and checks that each
    /// corner's input vertex is where the corner is (or was collapsed from
    /// within `moved`).
    fn repaired(s: &TriangleSoup, moved: f64) -> (SurfaceMesh, RepairedSoup) {
        let r = repair(s).expect("something to keep");
        let m = r.build().expect("the repaired soup builds");
        m.validate().expect("a valid mesh");
        assert_eq!(m.face_count(), r.soup.triangles.len());
        for (t, c) in r.soup.triangles.iter().zip(&r.corners) {
            for k in 0..3 {
                let d = (r.soup.positions[t[k] as usize] - s.positions[c[k] as usize]).length();
                assert!(d <= moved, "corner moved {d}");
            }
        }
        (m, r)
    }

    /// A generated mesh's triangles, without texture coordinates (so that
    /// triangles can be added).
    fn plain(m: SurfaceMesh) -> TriangleSoup {
        let (mut s, _) = m.to_soup();
        s.corner_uvs = None;
        s
    }

    const SQUARE: [[f64; 3]; 4] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ];

    #[test]
    fn a_clean_mesh_is_built_as_the_strict_constructor_builds_it() {
        let (s, _) = grid(4, 4).to_soup();
        let (m, r) = SurfaceMesh::from_soup_repaired(&s).expect("clean");
        assert!(r.is_none());
        assert_eq!(m.face_count(), s.triangles.len());
        assert!(repair(&s).expect("clean").report.is_clean());
    }

    #[test]
    fn a_duplicate_triangle_is_dropped_and_named() {
        let mut s = plain(grid(4, 4));
        let n = s.triangles.len();
        s.triangles.push(s.triangles[5]);
        s.triangles
            .push([s.triangles[7][1], s.triangles[7][2], s.triangles[7][0]]);
        assert!(SurfaceMesh::from_soup(&s, BuildOptions::default()).is_err());
        let (m, r) = repaired(&s, 0.0);
        assert_eq!(m.face_count(), n);
        assert_eq!(
            r.report.duplicates,
            Found {
                count: 2,
                first: Some(n)
            }
        );
        let said = format!("2 duplicate triangles dropped (first: triangle {n})");
        assert!(r.report.to_string().contains(&said), "{}", r.report);
    }

    #[test]
    fn a_needle_is_dissolved_by_collapsing_its_short_edge() {
        let mut p = SQUARE.to_vec();
        p.push([1.0, 1e-9, 0.0]);
        let s = soup(&p, &[[0, 1, 3], [1, 4, 3], [4, 2, 3]]);
        assert!(matches!(
            SurfaceMesh::from_soup(&s, BuildOptions::default()),
            Err(MeshError::SliverTriangle { triangle: 1, .. })
        ));
        let (m, r) = repaired(&s, 2e-9);
        assert_eq!(m.face_count(), 2);
        assert_eq!(
            (r.report.collapsed, r.report.degenerate.first),
            (1, Some(1))
        );
    }

    #[test]
    fn a_flat_triangle_against_a_diagonal_is_dissolved_by_a_flip() {
        let mut p = SQUARE.to_vec();
        p.push([0.5, 0.5 + 1e-9, 0.0]);
        let s = soup(&p, &[[0, 1, 2], [0, 2, 4], [0, 4, 3], [4, 2, 3]]);
        let (m, r) = repaired(&s, 0.0);
        assert_eq!((m.face_count(), r.report.flipped), (4, 1));
        let worst = m
            .faces()
            .flat_map(|f| m.face_angles(f))
            .fold(f64::INFINITY, f64::min);
        assert!(worst.to_degrees() > 40.0, "{}", worst.to_degrees());
    }

    #[test]
    fn triangles_with_a_repeated_corner_or_a_bad_index_are_dropped() {
        let mut s = plain(grid(3, 3));
        let n = s.triangles.len();
        s.triangles.push([0, 0, 1]);
        s.triangles.push([0, 1, 99]);
        s.positions.push(DVec3::NAN);
        let nan = (s.positions.len() - 1) as u32;
        s.triangles.push([0, 1, nan]);
        let (m, r) = repaired(&s, 0.0);
        assert_eq!(m.face_count(), n);
        assert_eq!(
            r.report.invalid,
            Found {
                count: 2,
                first: Some(n + 1)
            }
        );
        assert_eq!(
            r.report.degenerate,
            Found {
                count: 1,
                first: Some(n)
            }
        );
    }

    #[test]
    fn a_fin_on_an_edge_and_a_bow_tie_vertex_become_separate_sheets() {
        // Three triangles on the edge 0–1, and a fourth and fifth meeting
        // the first only at vertex 2.
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.5, 1.0, 0.0],
            [0.5, -1.0, 0.0],
            [0.5, 0.0, 1.0],
            [1.5, 2.0, 0.0],
            [-0.5, 2.0, 0.0],
        ];
        let s = soup(&p, &[[0, 1, 2], [1, 0, 3], [0, 1, 4], [2, 5, 6]]);
        assert!(SurfaceMesh::from_soup(&s, BuildOptions::default()).is_err());
        let (m, r) = repaired(&s, 0.0);
        assert_eq!(m.face_count(), 4);
        assert_eq!(r.report.non_manifold_edges.count, 1);
        assert!(r.report.non_manifold_vertices.count >= 2, "{}", r.report);
        assert!(m.vertex_count() > p.len());
    }

    #[test]
    fn triangles_wound_against_their_neighbours_are_turned_over() {
        // Two of a grid's triangles written clockwise: the strict build
        // refuses the mesh; repaired, they agree with the rest.
        let mut s = plain(grid(4, 4));
        let n = s.triangles.len();
        for t in [3, 11] {
            s.triangles[t].swap(1, 2);
        }
        assert!(SurfaceMesh::from_soup(&s, BuildOptions::default()).is_err());
        let (m, r) = repaired(&s, 0.0);
        assert_eq!(m.face_count(), n);
        assert_eq!(
            r.report.reoriented,
            Found {
                count: 2,
                first: Some(3)
            }
        );
        assert_eq!(r.report.non_manifold_vertices.count, 0, "{}", r.report);
        // One sheet, as before: no boundary inside the grid.
        let boundary = m.edges().filter(|&e| m.is_boundary_edge(e)).count();
        assert_eq!(boundary, 16);
    }

    #[test]
    fn nothing_cuttable_left_is_an_error() {
        let s = soup(&SQUARE, &[[0, 0, 1], [1, 2, 2]]);
        assert!(matches!(repair(&s), Err(MeshError::Empty { .. })));
        let empty = soup(&SQUARE, &[]);
        assert!(matches!(repair(&empty), Err(MeshError::Empty { .. })));
    }

    #[test]
    fn defects_scattered_over_a_random_mesh_are_all_repaired() {
        // Duplicates, repeated corners, fins, needles from points put next
        // to vertices, over random meshes: the repair always builds a valid
        // mesh, and drops no more than it found.
        let mut rng = 12345u64;
        let mut next = |k: usize| {
            rng = rng
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((rng >> 33) as usize) % k
        };
        for seed in 0..20 {
            let mut s = plain(crate::mesh::generate::random(200, seed));
            let n = s.triangles.len();
            for _ in 0..10 {
                let t = s.triangles[next(n)];
                match next(4) {
                    0 => s.triangles.push(t),
                    1 => s.triangles.push([t[0], t[0], t[1]]),
                    2 => {
                        let p = s.positions[t[0] as usize] + DVec3::new(0.1, 0.2, 0.3);
                        s.positions.push(p);
                        let v = (s.positions.len() - 1) as u32;
                        s.triangles.push([t[1], t[0], v]);
                    }
                    _ => {
                        // A needle: the triangle's first corner moved onto a
                        // copy of itself a hair away, as a bad weld leaves.
                        let p = s.positions[t[0] as usize] + DVec3::new(1e-10, 0.0, 0.0);
                        s.positions.push(p);
                        let v = (s.positions.len() - 1) as u32;
                        s.triangles.push([v, t[0], t[1]]);
                    }
                }
            }
            let (m, r) = repaired(&s, 1e-9);
            assert_eq!(r.report.invalid.count, 0, "{}", r.report);
            assert!(
                r.report.duplicates.count + r.report.degenerate.count > 0,
                "{}",
                r.report
            );
            assert!(
                m.face_count() + 10 >= n,
                "{} of {n}: {}",
                m.face_count(),
                r.report
            );
        }
    }
}
