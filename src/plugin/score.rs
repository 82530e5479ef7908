//! A planned incision on a surface and the live score of the cut against it.

use super::components::SurfaceCutState;
use super::messages::ScoreChanged;
use crate::cut::score::{PlanFit, fit_to_plan};
use crate::mesh::metrics::face_smallest_angle;
use bevy::ecs::change_detection::{DetectChanges, Ref};
use bevy::ecs::component::Component;
use bevy::ecs::entity::Entity;
use bevy::ecs::message::MessageWriter;
use bevy::ecs::reflect::ReflectComponent;
use bevy::ecs::system::{Commands, Query};
use bevy::math::Vec3;
use bevy::reflect::Reflect;
use bevy::reflect::std_traits::ReflectDefault;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// A planned incision: the line a trainee should cut, put on the surface
/// entity beside [`CuttableSurface`](super::CuttableSurface). The plugin
/// keeps a [`CutScore`] of the surface's cut against it.
#[derive(Component, Clone, Debug, Default, PartialEq, Reflect, Serialize, Deserialize)]
#[reflect(Component, Default)]
pub struct PlannedIncision {
    /// The planned line, a polyline in the surface entity's local
    /// coordinates (on the skin: points off it are measured as they are).
    pub points: Vec<Vec3>,
    /// How far from the line a cut still counts as on it, in the same
    /// units; `None`: half the mean edge length h̄ of the surface's mesh
    /// (the paper's nodes sit within `eps_edge` = h̄/3 of the path).
    pub tolerance: Option<f32>,
}

impl PlannedIncision {
    /// A straight planned incision from `from` to `to`, with the default
    /// tolerance.
    pub fn line(from: Vec3, to: Vec3) -> Self {
        Self {
            points: vec![from, to],
            tolerance: None,
        }
    }
}

/// How a surface's cut scores against its [`PlannedIncision`], updated by
/// the plugin as the scalpel moves (with a [`ScoreChanged`] message and
/// event when it changes). Lengths and distances are in the surface's local
/// units; the plan-fit figures are defined in [`crate::cut::score`].
#[derive(Component, Clone, Copy, Debug, Default, PartialEq, Reflect, Serialize, Deserialize)]
#[reflect(Component, Default)]
pub struct CutScore {
    /// The fraction of the plan's length within the tolerance of an
    /// incision, from 0 to 1.
    pub coverage: f64,
    /// The greatest distance from an incision to the plan.
    pub max_distance: f64,
    /// The distance from the incisions to the plan, averaged over their
    /// length.
    pub mean_distance: f64,
    /// The length of incision outside the plan's tolerance.
    pub outside_length: f64,
    /// The total length of the incisions.
    pub incision_length: f64,
    /// The tolerance used (the plan's, or h̄/2).
    pub tolerance: f64,
    /// The mean edge length h̄ of the surface before the cut, the unit of
    /// the paper's thresholds.
    pub mean_edge: f64,
    /// Strokes: how many times a scalpel started cutting this surface
    /// while it cut nothing.
    pub strokes: usize,
    /// Incisions: one per entry of a blade into the skin (a blade meeting a
    /// curved surface in two places makes two), or branch.
    pub incisions: usize,
    /// The length of the scalpels' paths inside the mesh.
    pub path_length: f64,
    /// Seconds (of the app's `Time`) with at least one incision open (not
    /// part of a save: a restored cut counts from 0, a replay in its own
    /// time).
    pub seconds: f64,
    /// The smallest angle, in degrees, of the triangles the cut created or
    /// changed (`None` before any).
    pub min_angle_deg: Option<f64>,
    /// Triangles now, less the triangles before the cut.
    pub triangles_added: i64,
}

/// Updates the [`CutScore`] of each planned surface whose cut or plan
/// changed, and reports it when it did.
pub(crate) fn score_cuts(
    mut commands: Commands,
    mut surfaces: Query<(
        Entity,
        &mut SurfaceCutState,
        Ref<PlannedIncision>,
        Option<&CutScore>,
    )>,
    mut changed: MessageWriter<ScoreChanged>,
) {
    for (surface, mut state, plan, old) in &mut surfaces {
        if !state.rescore && !plan.is_changed() && old.is_some() {
            continue;
        }
        state.rescore = false;
        let score = score_of(&state, &plan);
        if old != Some(&score) {
            commands.entity(surface).insert(score);
            changed.write(ScoreChanged { surface, score });
            commands.trigger(ScoreChanged { surface, score });
        }
    }
}

/// The score of a surface's cut against `plan` (see [`CutScore`]).
pub(crate) fn score_of(state: &SurfaceCutState, plan: &PlannedIncision) -> CutScore {
    let mesh = state.mesh();
    let mean_edge = state.mean_edge;
    let tolerance = plan
        .tolerance
        .map_or(mean_edge / 2.0, f64::from)
        .max(f64::MIN_POSITIVE);
    let points: Vec<DVec3> = plan.points.iter().map(|p| p.as_dvec3()).collect();
    let local =
        |line: &[DVec3]| -> Vec<DVec3> { line.iter().map(|&p| state.to_local(p)).collect() };
    // An open incision reaches on to its active node, which is where the
    // scalpel is.
    let realized: Vec<Vec<DVec3>> = state
        .incisions()
        .iter()
        .map(|r| {
            let mut line = local(&r.realized);
            if !r.finished
                && let Some(&at) = r.scalpel.last()
            {
                line.push(state.to_local(at));
            }
            line
        })
        .collect();
    let borrowed: Vec<&[DVec3]> = realized.iter().map(Vec::as_slice).collect();
    let PlanFit {
        coverage,
        max_distance,
        mean_distance,
        outside_length,
        incision_length,
    } = fit_to_plan(&points, tolerance, &borrowed);
    let path_length = state
        .incisions()
        .iter()
        .map(|r| {
            r.scalpel
                .windows(2)
                .map(|w| w[0].distance(w[1]))
                .sum::<f64>()
        })
        .sum();
    let min_angle_deg = state
        .touched
        .iter()
        .filter(|&&f| mesh.is_face_alive(f))
        .map(|&f| face_smallest_angle(mesh, f).to_degrees())
        .reduce(f64::min);
    CutScore {
        coverage,
        max_distance,
        mean_distance,
        outside_length,
        incision_length,
        tolerance,
        mean_edge,
        strokes: state.strokes,
        incisions: state.incisions().len(),
        path_length,
        seconds: state.seconds,
        min_angle_deg,
        triangles_added: mesh.face_count() as i64 - state.faces_before as i64,
    }
}
