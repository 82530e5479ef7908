//! The plugin's components.

use crate::cut::{
    Blade, BladeCutter, CutParams, Cutter, DelaunayCutter, IncisionRecord, SubdivisionCutter,
    SurfaceCutter, ThresholdScale,
};
use crate::mesh::SurfaceMesh;
use bevy::asset::Handle;
use bevy::ecs::component::Component;
use bevy::ecs::entity::Entity;
use bevy::ecs::reflect::ReflectComponent;
use bevy::mesh::Mesh;
use bevy::reflect::Reflect;
use bevy::reflect::std_traits::ReflectDefault;
use bevy::transform::components::Transform;
use glam::DVec3;

/// A child entity drawing one chunk of a large cuttable surface (see
/// [`CuttableSurface::chunk_triangles`]): made and owned by the plugin, with
/// the surface's own material and rendering components copied onto it
/// (`MeshMaterial3d`, `SkinnedMesh`, `NotShadowCaster`,
/// `NotShadowReceiver`, `RenderLayers`, `MeshTag` and the wireframe
/// components, when the surface has them and they are registered for
/// reflection). A game that puts other components on its surface for
/// drawing can add them to the chunks with an `On<Add, SurfaceChunk>`
/// observer. Picking or ray casts that hit a chunk find its surface here.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq, Reflect)]
#[reflect(Component)]
pub struct SurfaceChunk {
    /// The surface entity (the chunk's parent).
    pub surface: Entity,
    /// The chunk's number (1 and on; chunk 0 is the surface's own mesh).
    pub index: usize,
}

/// Which cutting method a surface uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Reflect)]
#[reflect(Default)]
pub enum CutterChoice {
    /// The Delaunay method of the paper: few, well-shaped triangles.
    #[default]
    Delaunay,
    /// The subdivision baseline: every sliced triangle becomes three.
    Subdivision,
}

/// Marks an entity with a `Mesh3d` as cuttable. `CuttableSurface::default()`
/// is the paper's set-up: the Delaunay method with `eps_edge` = h̄/3 and
/// `eps_entry` = `eps_exit` = h̄/6.
///
/// On first sight the plugin builds the cutting state from the entity's mesh
/// (waiting until the asset has loaded) and gives the entity its own copy of
/// the mesh asset, so other entities sharing the original are not cut.
/// Changing the fields after that has no effect on the cut in progress;
/// remove and insert the component to start over with new settings.
#[derive(Component, Clone, Debug, PartialEq, Reflect)]
#[reflect(Component, Default)]
pub struct CuttableSurface {
    /// The cutting method.
    pub cutter: CutterChoice,
    /// `eps_edge`, as a fraction of the length scale: the mean edge length
    /// h̄, or the local one with `scale_independent`.
    pub eps_edge: f64,
    /// `eps_entry`, as a fraction of the length scale.
    pub eps_entry: f64,
    /// `eps_exit`, as a fraction of the length scale.
    pub eps_exit: f64,
    /// Measure every threshold against the local edge length where it is
    /// used instead of the mean h̄, and use an angle criterion for node
    /// removal (for meshes of varying size; §5.5; [`ThresholdScale::Local`]).
    pub scale_independent: bool,
    /// A visual opening of the cuts, as a fraction of h̄: in the rendered
    /// mesh, each side of an incision is drawn this far into its own side
    /// (at most 0.3 of its shortest edge; a tip stays), so the cut shows as
    /// a gap, and with [`CuttableSurface::walls`] its walls show in the gap.
    /// The kernel mesh is unchanged (and the surface's own boundary stays
    /// put). 0 by default.
    pub opening: f64,
    /// Wound walls (§5.5, [`crate::cut::walls`]): each incision's two sides
    /// are joined under the skin, so that the cut surface with its walls is
    /// closed wherever the skin was. Drawn on a child entity
    /// ([`WoundWall`](super::WoundWall)) with the surface's look or that of
    /// a [`WoundLook`](super::WoundLook). The walls are kept up to date
    /// where each step changed the cut ([`crate::cut::walls::LiveWalls`]),
    /// and their mesh written only there, so a frame costs the same however
    /// long the incisions and however large the mesh; it is still 1.5–2.5
    /// times the frame without them (see `docs/wound-walls.md`), so they
    /// are off by default. [`SurfaceCutState::closed_mesh`] gives skin and
    /// walls merged either way.
    pub walls: bool,
    /// How deep the walls reach, as a fraction of the local edge length
    /// (kept between about 0.7 and 1.5 times the cut edges there, and
    /// within the body's thickness). 0.5 by default; a depth that is NaN,
    /// not positive, under 0.2 or over 20 is replaced with a warning.
    pub wound_depth: f64,
    /// The rest of [`CutParams`], each as documented there: the angle of
    /// the scale-independent node removal (degrees).
    pub edge_angle_deg: f64,
    /// How far the two nodes of an incision split are drawn apart (over h̄).
    pub split_dilation: f64,
    /// Step-size control: at most this many sub-moves per scalpel move.
    pub max_submoves: usize,
    /// On curved surfaces: how far (over h̄) a flip may move the surface.
    pub flip_deviation: f64,
    /// On curved surfaces: the smallest sub-move (over h̄).
    pub min_submove: f64,
    /// Rounds of relaxation behind the scalpel (0: none, as in the paper).
    pub relaxation: usize,
    /// How far (over h̄) the path may stray from the incision before a node
    /// follows it (`None`: as in the paper).
    pub bend_tolerance: Option<f64>,
    /// How near (over h̄) a boundary node slides to an entry or exit point
    /// (`None`: as in the paper).
    pub boundary_slide: Option<f64>,
    /// On curved surfaces: the angle (degrees) past which a triangle on the
    /// cut edges asks for an incision split (`None`: at the Delaunay test,
    /// as in the paper).
    pub split_angle_deg: Option<f64>,
    /// The guards for unsteady input (`CutParams::guards`; off in the
    /// paper's method).
    pub guards: bool,
    /// About how many triangles each rendered chunk holds (0: one mesh,
    /// never split). A surface of more than twice this many triangles is
    /// drawn as spatial tiles, each its own `Mesh` asset on a child entity
    /// ([`SurfaceChunk`]), so that a frame of a cut rewrites and uploads only
    /// the tiles it touched. 4096 by default.
    pub chunk_triangles: usize,
}

impl Default for CuttableSurface {
    fn default() -> Self {
        Self::with_params(CutterChoice::Delaunay, CutParams::default())
    }
}

impl CuttableSurface {
    /// A surface cut by `cutter` with every parameter from `params`
    /// ([`CutParams::paper`] for the paper's method as written), no visual
    /// opening.
    pub fn with_params(cutter: CutterChoice, params: CutParams) -> Self {
        Self {
            cutter,
            eps_edge: params.eps_edge,
            eps_entry: params.eps_entry,
            eps_exit: params.eps_exit,
            scale_independent: params.scale == ThresholdScale::Local,
            opening: 0.0,
            walls: false,
            wound_depth: crate::cut::walls::DEFAULT_DEPTH,
            edge_angle_deg: params.edge_angle_deg,
            split_dilation: params.split_dilation,
            max_submoves: params.max_submoves,
            flip_deviation: params.flip_deviation,
            min_submove: params.min_submove,
            relaxation: params.relaxation,
            bend_tolerance: params.bend_tolerance,
            boundary_slide: params.boundary_slide,
            split_angle_deg: params.split_angle_deg,
            guards: params.guards,
            chunk_triangles: super::mirror::CHUNK_TRIANGLES,
        }
    }

    /// The cutter parameters these settings give.
    pub fn params(&self) -> CutParams {
        CutParams {
            eps_edge: self.eps_edge,
            eps_entry: self.eps_entry,
            eps_exit: self.eps_exit,
            scale: if self.scale_independent {
                ThresholdScale::Local
            } else {
                ThresholdScale::MeanEdgeLength
            },
            edge_angle_deg: self.edge_angle_deg,
            split_dilation: self.split_dilation,
            max_submoves: self.max_submoves,
            flip_deviation: self.flip_deviation,
            min_submove: self.min_submove,
            relaxation: self.relaxation,
            bend_tolerance: self.bend_tolerance,
            boundary_slide: self.boundary_slide,
            split_angle_deg: self.split_angle_deg,
            guards: self.guards,
        }
    }
}

/// A scalpel: a blade in its entity's local space from the origin (the head)
/// to `-Y * length` (the tip). Wherever the blade crosses a cuttable surface
/// between two runs of the plugin it cuts; lifted out of the surface, the
/// incision ends. It requires a [`Transform`], so a scalpel spawned with
/// none gets one at the origin (and a `GlobalTransform` with it).
#[derive(Component, Clone, Debug, PartialEq, Reflect)]
#[reflect(Component, Default)]
#[require(Transform)]
pub struct Scalpel {
    /// The blade's length, in the entity's local units.
    pub length: f32,
}

impl Default for Scalpel {
    fn default() -> Self {
        Self { length: 0.5 }
    }
}

impl Scalpel {
    /// A blade from `head` to `tip`, as the scalpel and the transform that
    /// put it there (a zero-length blade points down −Y).
    pub fn between(head: bevy::math::Vec3, tip: bevy::math::Vec3) -> (Self, Transform) {
        use bevy::math::{Quat, Vec3};
        let d = tip - head;
        (
            Self {
                length: d.length().max(1e-6),
            },
            Transform::from_translation(head).with_rotation(Quat::from_rotation_arc(
                Vec3::NEG_Y,
                d.normalize_or(Vec3::NEG_Y),
            )),
        )
    }
}

/// Set on a [`CuttableSurface`] whose mesh cannot be cut; the mesh is left as
/// it was and rendering unchanged. Remove it (or the surface component) to
/// try again.
#[derive(Component, Clone, Debug, PartialEq)]
pub struct Uncuttable(pub String);

/// Which cutter a surface has: a planar cutter (the paper's 2D case, for a
/// flat surface, in its plane frame) or a line-scalpel cutter (curved
/// surfaces, in the entity's local coordinates: the Delaunay surface cutter
/// or the subdivision baseline).
pub enum SurfaceEngine {
    /// A flat surface: a point scalpel where the blade crosses its plane.
    Planar(Box<dyn Cutter + Send + Sync>),
    /// A curved surface: the blade itself (§5.3).
    Surface(Box<dyn BladeCutter + Send + Sync>),
}

/// What the sweep saw of one scalpel for one surface in one frame: what the
/// cutter is given, and what a [`RecordCut`](super::RecordCut) keeps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Observed {
    /// The blade, in the surface entity's local coordinates (on a flat
    /// surface the cutter gets the point where it crosses the plane, if it
    /// does).
    Blade(Blade),
    /// The scalpel is gone (despawned), or a played-back stroke was lifted.
    Gone,
}

/// One scalpel as a surface knows it. Its index in
/// [`SurfaceCutState::scalpels`] is its [`ScalpelId`](crate::cut::ScalpelId)
/// in the cutter and its number in a recorded trajectory, so that a
/// recording plays back into the same cutter calls.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ScalpelSlot {
    /// The live scalpel entity that drives it; `None` for a scalpel of a
    /// played-back trajectory.
    pub entity: Option<Entity>,
    /// Whether the cutter has been moved and not lifted since.
    pub active: bool,
    /// A scalpel that was in the skin when the surface was reset
    /// ([`ResetCut`](super::ResetCut)): the fresh cutter is not given its
    /// blade until it has left the skin, so a reset shows fresh skin rather
    /// than a puncture where the scalpel happened to be.
    pub held_off: bool,
}

/// The cutting state of a surface: its cutter (which owns the kernel mesh),
/// the frame it works in, and the scalpels it follows. Inspect it with a
/// query; the plugin adds and removes it.
#[derive(Component)]
pub struct SurfaceCutState {
    pub(crate) engine: SurfaceEngine,
    pub(crate) frame: PlaneFrame,
    /// The entity's own copy of the mesh asset, which the cut is written
    /// into, and the mesh the user gave (kept for [`ResetCut`](super::ResetCut)).
    pub(crate) mesh: Handle<Mesh>,
    pub(crate) original: Handle<Mesh>,
    pub(crate) scalpels: Vec<ScalpelSlot>,
    /// What the sweep saw this frame, by scalpel index, in index order.
    pub(crate) pending: Vec<(usize, Observed)>,
    /// The scalpel (its index) of each incision (by the incision's index),
    /// and the incisions in progress.
    pub(crate) owners: Vec<usize>,
    pub(crate) open: Vec<crate::cut::IncisionId>,
    pub(crate) dirty: bool,
    /// The visual opening (an absolute distance) and the vertices of the
    /// surface's own boundary, which it leaves alone.
    pub(crate) opening: f64,
    /// The wound walls, and where they are drawn.
    pub(crate) walls: super::walls::WallsState,
    /// Where the kernel mesh is in the rendered chunks' buffers, once
    /// written; about how many triangles a chunk holds; the mesh asset and
    /// child entity of each chunk after the first (the first is `mesh`, on
    /// the surface entity itself).
    pub(crate) mirror: Option<super::mirror::Mirror>,
    pub(crate) chunk_triangles: usize,
    pub(crate) chunks: Vec<(Handle<Mesh>, Entity)>,
    /// Every other vertex attribute of the mesh the user gave, carried onto
    /// the cut per corner (`None` if its triangles did not match the kernel's).
    pub(crate) carried: Option<super::attributes::Carried>,
    /// The surface's current deformation ([`DeformedSurface`](super::DeformedSurface)),
    /// whether the rendered mesh shows it, and whether a deformation of
    /// the wrong size was reported.
    pub(crate) deformation: Option<crate::cut::deformation::Deformation>,
    /// A skinned surface's skin, this frame's joint transforms, and whether
    /// its weights made no skin (it is then posed whole).
    pub(crate) skin: Option<crate::cut::deformation::Skin>,
    pub(crate) skin_pose: Vec<glam::DAffine3>,
    pub(crate) skin_refused: bool,
    pub(crate) render_deformed: bool,
    pub(crate) deformation_refused: bool,
    /// For the [`CutScore`](super::CutScore): the faces the cut created or
    /// changed, the triangle count before it, the strokes (a scalpel
    /// starting to cut after cutting nothing) and the seconds with an
    /// incision open; `rescore` when any of it changed.
    pub(crate) touched: Touched,
    pub(crate) faces_before: usize,
    pub(crate) mean_edge: f64,
    pub(crate) strokes: usize,
    pub(crate) seconds: f64,
    pub(crate) rescore: bool,
}

/// A set of faces that grows without ever rehashing or copying itself (a
/// mark per face slot and a list, in [`Blocks`](crate::util::blocks::Blocks)):
/// a cut's frame adds to it in time of what it changed.
#[derive(Debug, Default)]
pub(crate) struct Touched {
    marked: crate::util::blocks::Blocks<bool>,
    list: crate::util::blocks::Blocks<crate::mesh::FaceId>,
}

impl Touched {
    /// Room for the face slots of `mesh` (at load: later growth is then in
    /// step with the mesh's).
    fn for_mesh(mesh: &SurfaceMesh) -> Self {
        let mut t = Self::default();
        t.marked.grow_to(mesh.face_capacity(), false);
        t
    }

    pub(crate) fn extend(&mut self, faces: impl IntoIterator<Item = crate::mesh::FaceId>) {
        for f in faces {
            self.marked.grow_to(f.index() + 1, false);
            if !std::mem::replace(&mut self.marked[f.index()], true) {
                self.list.push(f);
            }
        }
    }

    pub(crate) fn iter(&self) -> impl Iterator<Item = &crate::mesh::FaceId> {
        self.list.iter()
    }
}

impl SurfaceCutState {
    /// The state of a surface built from `mesh` (the asset of `original`):
    /// a planar cutter for a flat mesh, the surface cutter (or subdivision)
    /// for a curved one. Its `mesh` (the copy the cut is written into) is
    /// for the caller to set.
    pub(crate) fn build(
        surface: &CuttableSurface,
        mesh: &Mesh,
        original: Handle<Mesh>,
    ) -> Result<Self, String> {
        let prepared = super::convert::prepare_bevy_mesh(mesh).map_err(|e| e.to_string())?;
        match &prepared.repaired {
            Some((repaired, _)) => {
                Self::build_prepared(surface, repaired, prepared.kernel, original)
            }
            None => Self::build_prepared(surface, mesh, prepared.kernel, original),
        }
    }

    /// [`SurfaceCutState::build`] from a mesh made ready to cut
    /// ([`super::convert::prepare_bevy_mesh`]): `mesh` is the one drawn (the
    /// repaired copy, if any) and `kernel` its kernel mesh.
    pub(crate) fn build_prepared(
        surface: &CuttableSurface,
        mesh: &Mesh,
        kernel: SurfaceMesh,
        original: Handle<Mesh>,
    ) -> Result<Self, String> {
        use super::convert::{Flatten, flatten};
        let params = surface.params();
        let (engine, frame) = match flatten(kernel.clone()) {
            Ok((flat, frame)) => {
                let cutter: Box<dyn Cutter + Send + Sync> = match surface.cutter {
                    CutterChoice::Delaunay => Box::new(DelaunayCutter::new(flat, params)),
                    CutterChoice::Subdivision => Box::new(SubdivisionCutter::new(flat)),
                };
                (SurfaceEngine::Planar(cutter), frame)
            }
            Err(Flatten::Curved) => {
                let cutter: Box<dyn BladeCutter + Send + Sync> = match surface.cutter {
                    CutterChoice::Delaunay => Box::new(SurfaceCutter::new(kernel, params)),
                    CutterChoice::Subdivision => Box::new(SubdivisionCutter::new(kernel)),
                };
                (SurfaceEngine::Surface(cutter), PlaneFrame::IDENTITY)
            }
            Err(Flatten::Invalid(why)) => return Err(why),
        };
        let mut state = Self {
            engine,
            frame,
            mesh: Handle::default(),
            original,
            scalpels: Vec::new(),
            pending: Vec::new(),
            owners: Vec::new(),
            open: Vec::new(),
            // The first Regenerate writes the mesh whole (at load, not at the
            // first cut, where it would stall a frame on a large surface).
            dirty: true,
            opening: 0.0,
            walls: Default::default(),
            mirror: None,
            chunk_triangles: surface.chunk_triangles,
            chunks: Vec::new(),
            carried: None,
            deformation: None,
            skin: None,
            skin_pose: Vec::new(),
            skin_refused: false,
            render_deformed: false,
            deformation_refused: false,
            touched: Default::default(),
            faces_before: 0,
            mean_edge: 0.0,
            strokes: 0,
            seconds: 0.0,
            rescore: true,
        };
        state.mean_edge = crate::mesh::metrics::mean_edge_length(state.mesh());
        state.opening = surface.opening * state.mean_edge;
        let depth = match crate::cut::walls::WallParams::checked_depth(surface.wound_depth) {
            Ok(d) => d,
            Err((d, why)) => {
                bevy::log::warn!("bevy_incision: CuttableSurface::wound_depth: {why} (using {d})");
                d
            }
        };
        state.walls = super::walls::WallsState {
            enabled: surface.walls,
            params: crate::cut::walls::WallParams {
                depth,
                opening: state.opening,
                inward_normals: super::walls::faces_inward(state.mesh()),
                // The wound's texture repeats every four edges along it.
                uv_length: 4.0 * state.mean_edge,
            },
            ..Default::default()
        };
        state.faces_before = state.mesh().face_count();
        state.touched = Touched::for_mesh(state.mesh());
        state.carried = super::attributes::Carried::new(mesh, state.mesh());
        match &state.carried {
            Some(c) => {
                for name in &c.dropped {
                    bevy::log::warn!(
                        "bevy_incision: the vertex attribute {name} has not one value per \
                         vertex and cannot be carried onto the cut; the cut mesh drops it"
                    );
                }
            }
            None => bevy::log::warn!(
                "bevy_incision: the mesh's triangles do not match its kernel mesh; only \
                 positions, normals and texture coordinates will be kept by the cut"
            ),
        }
        // The cutter logs the faces it changes from its first step on (the
        // mirror and the score's `touched` read them).
        state.take_mirror_changes();
        Ok(state)
    }

    /// The mesh assets the surface is drawn with, in chunk order: the
    /// surface entity's own `Mesh3d` first, then those of its
    /// [`SurfaceChunk`] children (none for a surface of one chunk). Merged
    /// (for example with `Mesh::merge`), they are the whole cut surface.
    pub fn chunk_meshes(&self) -> impl Iterator<Item = &Handle<Mesh>> {
        std::iter::once(&self.mesh).chain(self.chunks.iter().map(|(h, _)| h))
    }

    /// The child entities that draw the chunks after the first.
    pub fn chunk_entities(&self) -> impl Iterator<Item = Entity> + '_ {
        self.chunks.iter().map(|&(_, e)| e)
    }

    /// The cut mesh, in the surface's frame (see [`SurfaceCutState::to_local`]).
    pub fn mesh(&self) -> &SurfaceMesh {
        match &self.engine {
            SurfaceEngine::Planar(c) => c.mesh(),
            SurfaceEngine::Surface(c) => c.mesh(),
        }
    }

    /// The faces changed since the last call (see
    /// [`Cutter::take_mirror_changes`]).
    pub(crate) fn take_mirror_changes(&mut self) -> Vec<crate::mesh::FaceId> {
        match &mut self.engine {
            SurfaceEngine::Planar(c) => c.take_mirror_changes(),
            SurfaceEngine::Surface(c) => c.take_mirror_changes(),
        }
    }

    /// The wound walls of the incisions as last drawn, kept up to date step
    /// by step (empty without [`CuttableSurface::walls`], or before an
    /// incision opens).
    pub fn wound_walls(&self) -> &crate::cut::walls::LiveWalls {
        &self.walls.walls
    }

    /// The child entity that draws the wound walls, once made.
    pub fn wound_wall_entity(&self) -> Option<Entity> {
        self.walls.entity
    }

    /// The cut surface and its wound walls as one triangle soup, in the
    /// surface's local coordinates, the sides parted as drawn: closed and
    /// manifold wherever the mesh given was closed (for export, volume or
    /// inside tests, or physics), built for the mesh as it is now, whether
    /// or not [`CuttableSurface::walls`] draws them.
    pub fn closed_mesh(&self) -> crate::mesh::TriangleSoup {
        // The walls drawn, where they are drawn and up to date (a reset
        // empties them until the next cut).
        let walls = if self.walls.enabled && !self.walls.stale && !self.dirty {
            self.walls.walls.to_walls()
        } else {
            crate::cut::walls::WoundWalls::build(self.mesh(), &self.walls.params, self.reference())
        };
        let (positions, triangles) = walls.closed_soup(self.mesh(), self.opening);
        crate::mesh::TriangleSoup {
            positions: positions
                .into_iter()
                .map(|p| self.frame.to_local(p))
                .collect(),
            triangles,
            corner_uvs: None,
        }
    }

    /// The surface before cutting, as the cutter keeps it (none for a flat
    /// surface's planar cutter).
    pub(crate) fn reference(&self) -> Option<&crate::mesh::reference::ReferenceSurface> {
        match &self.engine {
            SurfaceEngine::Planar(_) => None,
            SurfaceEngine::Surface(c) => c.reference(),
        }
    }

    /// The cutter.
    pub fn engine(&self) -> &SurfaceEngine {
        &self.engine
    }

    /// The planar cutter of a flat surface (`None` for a curved one).
    pub fn cutter(&self) -> Option<&dyn Cutter> {
        match &self.engine {
            SurfaceEngine::Planar(c) => Some(&**c),
            SurfaceEngine::Surface(_) => None,
        }
    }

    /// The line-scalpel cutter of a curved surface (`None` for a flat one).
    pub fn blade_cutter(&self) -> Option<&dyn BladeCutter> {
        match &self.engine {
            SurfaceEngine::Planar(_) => None,
            SurfaceEngine::Surface(c) => Some(&**c),
        }
    }

    /// The incisions made in this surface so far, in the cutter's frame (map
    /// a point with [`SurfaceCutState::to_local`]): for each, the realized
    /// incision (entry, split points, exit) and the scalpel's path inside the
    /// mesh. [`CutScore`](super::CutScore) scores them against a
    /// [`PlannedIncision`](super::PlannedIncision).
    pub fn incisions(&self) -> &[IncisionRecord] {
        match &self.engine {
            SurfaceEngine::Planar(c) => c.incisions(),
            SurfaceEngine::Surface(c) => c.incisions(),
        }
    }

    /// The scalpel entity that made each incision, beside its record (in the
    /// order of [`SurfaceCutState::incisions`]); `Entity::PLACEHOLDER` for
    /// an incision of a played-back or restored scalpel that no live
    /// scalpel took over.
    pub fn incisions_by_scalpel(&self) -> impl Iterator<Item = (Entity, &IncisionRecord)> {
        self.owners
            .iter()
            .map(|&i| self.scalpel_entity(i))
            .zip(self.incisions())
    }

    /// The entity of scalpel `index` (`Entity::PLACEHOLDER` for a
    /// played-back one).
    pub(crate) fn scalpel_entity(&self, index: usize) -> Entity {
        self.scalpels
            .get(index)
            .and_then(|s| s.entity)
            .unwrap_or(Entity::PLACEHOLDER)
    }

    /// The incisions in progress.
    pub fn open_incisions(&self) -> &[crate::cut::IncisionId] {
        &self.open
    }

    /// A point of the cut mesh in the surface entity's local coordinates.
    pub fn to_local(&self, p: DVec3) -> DVec3 {
        self.frame.to_local(p)
    }

    /// The frame the cutter works in: a flat surface's plane frame, or the
    /// identity for a curved surface (cut in the entity's local coordinates).
    pub fn frame(&self) -> PlaneFrame {
        self.frame
    }

    /// The mesh asset the user gave (the cut is written into the entity's
    /// own copy, its `Mesh3d` now).
    pub fn original_mesh(&self) -> &Handle<Mesh> {
        &self.original
    }
}

/// Kept on a surface entity once the plugin has given it its own copy of
/// the mesh asset, even after [`CuttableSurface`] is removed, so that
/// inserting it again starts over from the mesh the user gave.
#[derive(Component, Clone, Debug)]
pub(crate) struct CutOrigin {
    /// The handle the user gave.
    pub original: Handle<Mesh>,
    /// The entity's own copy, which the cut is written into.
    pub copy: Handle<Mesh>,
    /// The original mesh as it was when the plugin first read it (an asset
    /// kept only in the render world can no longer be read later).
    pub source: std::sync::Arc<Mesh>,
}

/// A flat surface's own frame: its plane's origin and axes, so that the
/// planar cutter works at z = 0 whatever way the plane faces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaneFrame {
    /// A point of the plane (a vertex of the mesh).
    pub origin: DVec3,
    /// The first in-plane axis.
    pub u: DVec3,
    /// The second in-plane axis, `n × u`.
    pub v: DVec3,
    /// The plane's normal, on the side the triangles face.
    pub n: DVec3,
}

impl PlaneFrame {
    /// The identity: local coordinates as they are.
    pub const IDENTITY: PlaneFrame = PlaneFrame {
        origin: DVec3::ZERO,
        u: DVec3::X,
        v: DVec3::Y,
        n: DVec3::Z,
    };

    /// Plane coordinates (x, y in the plane, z off it) of a local point.
    pub fn to_plane(&self, p: DVec3) -> DVec3 {
        let d = p - self.origin;
        DVec3::new(d.dot(self.u), d.dot(self.v), d.dot(self.n))
    }

    /// The local point of plane coordinates `q`.
    pub fn to_local(&self, q: DVec3) -> DVec3 {
        self.origin + self.u * q.x + self.v * q.y + self.n * q.z
    }
}
