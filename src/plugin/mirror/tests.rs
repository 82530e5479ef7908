use super::smallest_angle::GROUP;
use super::*;
use crate::cut::trajectory::{Sample, Trajectory};
use crate::cut::{
    Blade, BladeCutter, CutParams, Cutter, DelaunayCutter, SubdivisionCutter, SurfaceCutter,
};
use crate::mesh::{generate, io, metrics};
use bevy::asset::RenderAssetUsages;
use bevy::mesh::Indices;
use bevy::mesh::PrimitiveTopology;
use glam::DVec2;

type Corner = ([u32; 3], [u32; 2]);

/// The rendered triangles of `mesh` as (position, texture coordinate)
/// corners, each rotated to start at its smallest corner, with the
/// normals of the corners; sorted.
fn rendered(mesh: &Mesh) -> Vec<([Corner; 3], [[f32; 3]; 3])> {
    let Some(VertexAttributeValues::Float32x3(p)) = mesh.attribute(Mesh::ATTRIBUTE_POSITION) else {
        panic!("positions")
    };
    let Some(VertexAttributeValues::Float32x3(n)) = mesh.attribute(Mesh::ATTRIBUTE_NORMAL) else {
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

fn play_blades(cutter: &mut dyn BladeCutter, trajectory: &Trajectory, per_chunk: usize) -> Watch {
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
fn a_mirror_kept_in_step_with_the_bell_cut_in_figure_5_19_matches_the_kernel_mesh_at_every_step() {
    for cutter in [
        &mut SurfaceCutter::new(generate::bell(14), CutParams::default()) as &mut dyn BladeCutter,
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
        &mut SurfaceCutter::new(generate::bell(24), CutParams::default()) as &mut dyn BladeCutter,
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
