//! The cutting parameters of §5.4, with the paper's defaults.

use serde::{Deserialize, Serialize};

/// How the distance thresholds are measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum ThresholdScale {
    /// As in the paper (§5.4): each `eps_*` is a fraction of the mean edge
    /// length h̄ of the starting mesh. Suited to uniform meshes.
    #[default]
    MeanEdgeLength,
    /// Scale-independent, for non-uniform meshes (the paper's §5.5 suggests
    /// it): every threshold (the `eps_*`, the split dilation, the flip
    /// deviation limit, the smallest sub-move, `d_max`) is a fraction of the
    /// local edge length h where it is measured: the mean edge length of the
    /// starting mesh's triangle nearest to that point, so the scale does not
    /// drift as the cut remeshes. A node is *too close* for node removal when
    /// an angle opposite its edge to the active node is below
    /// [`CutParams::edge_angle_deg`].
    Local,
}

/// Parameters of the Delaunay cutter. Distances are fractions of a length
/// scale chosen by [`CutParams::scale`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CutParams {
    /// `eps_edge`: internal nodes closer than this to the active node are
    /// removed (§5.2.2). Paper: h̄/3 (Figures 5.8, 5.16) and h̄/8 (Figure 5.16).
    pub eps_edge: f64,
    /// `eps_entry`: the scalpel snaps to a boundary node within this distance
    /// of its entry point, and the entry fix-up happens once the active node is
    /// this far from the entry point (Figure 5.6). Paper: h̄/6.
    pub eps_entry: f64,
    /// `eps_exit`: the cut is finished when the extrapolated movement meets
    /// the boundary within this distance of the active node (Figure 5.7).
    /// Paper: h̄/6.
    pub eps_exit: f64,
    /// The length scale of the three thresholds.
    pub scale: ThresholdScale,
    /// With [`ThresholdScale::Local`], the angle (degrees) below which an edge
    /// from the active node counts as too short: about 19° matches
    /// `eps_edge` = h̄/3 on an equilateral mesh.
    pub edge_angle_deg: f64,
    /// How far (as a fraction of h̄) the two nodes of an incision split are
    /// moved apart, each to its own side of the path ("dilated slightly, to
    /// prevent numerical problems when a path self-intersects", §5.2.2).
    pub split_dilation: f64,
    /// Step-size control: at most this many sub-moves per scalpel move; a
    /// move that would invert a triangle is halved until it does not.
    pub max_submoves: usize,
    /// On curved surfaces (§5.3.1): a Delaunay flip is skipped when it would
    /// move the surface by more than this fraction of h̄ (the distance between
    /// the two diagonals of the unfolded quadrilateral), and an internal node
    /// is removed only when it lies within twice this of the triangles that
    /// replace it. Flips on a curved surface change its shape; this keeps the
    /// change small. 0 in the plane.
    ///
    /// 0.07 by default, 0.03 in [`CutParams::paper`] (our first bound, which
    /// the paper's method as we run it keeps). The looser bound leaves better
    /// shaped cuts on a coarse curved mesh, where the stricter one forbids
    /// most flips near the cut: on 40 random wavy strokes over `bell:22`
    /// (`examples/random_strokes.rs`, seed 7, our method otherwise) the mean
    /// smallest cut angle goes from 17.3° to 22.6°, the mean largest from
    /// 129.6° to 114.5°, the strokes within h̄/4 of their path from 95% to
    /// 100%, the mean growth from +20.9 to +9.8 triangles, and the largest
    /// distance from the surface before cutting from 0.063 h̄ to 0.104 h̄.
    /// (It was 0.06 until [`CutParams::split_angle_deg`] came in: with
    /// fewer incision splits, 0.06 left the tilted blade's cut over the bell
    /// a 16° angle, and two of 200 random strokes over `bell:14` (seed 11)
    /// still stalled halfway; at 0.07 none does.)
    #[serde(default = "default_flip_deviation")]
    pub flip_deviation: f64,
    /// On curved surfaces: the smallest sub-move, as a fraction of h̄, however
    /// small the paper's `d_max` (Figure 5.11) gets when the blade passes
    /// close to the line of an edge.
    #[serde(default = "default_min_submove")]
    pub min_submove: f64,
    /// Relaxation behind the scalpel (our addition, issue 11; see
    /// `cut::relax`): rounds of moving the free nodes around the nodes an
    /// incision left, once the scalpel has passed them, to improve their
    /// worst triangle; the incision split's nodes also slide along the
    /// incision once (`cut::relax::slide_incision_node`). 0 turns both off,
    /// as in the paper.
    #[serde(default = "default_relaxation")]
    pub relaxation: usize,
    /// Following the path (our addition, issue 11): in the plane, where the
    /// stored scalpel path strays from the incision's last straight piece
    /// (the cut edges) by more than this fraction of the length scale, an
    /// incision node is put where it strays most (if that is `eps_edge` from
    /// the incision's last node and from the active node), so a curve stays a
    /// curve. `None`, as in the paper: nodes only where the Delaunay test
    /// asks. (On a curved surface the cutter already splits where the path
    /// strays from the chord by `flip_deviation`, a tighter limit.)
    #[serde(default = "default_bend_tolerance")]
    pub bend_tolerance: Option<f64>,
    /// Sliding boundary nodes (our addition, issue 11): where an entry or an
    /// exit point lies on a straight stretch of the boundary within this
    /// fraction of the length scale of a boundary node (but farther than the
    /// paper's snapping distance), that node slides along the boundary to
    /// the point instead of a node being inserted beside it, which would
    /// leave a short boundary edge and a thin triangle on it. An exit point
    /// within `eps_exit` of a node that cannot slide (a corner, or a node of
    /// an incision) exits through that node. `None`, as in the paper.
    #[serde(default = "default_boundary_slide")]
    pub boundary_slide: Option<f64>,
    /// The incision split's angle on a curved surface (our addition, issue
    /// 11; degrees): where the cut edges behind the active node fail the
    /// Delaunay test (Figure 5.5), the split is made only once an angle of
    /// the two triangles on them, opposite a cut edge, passes this. Below
    /// it the triangles are still well shaped (our bound on a cut's largest
    /// angle is 130°), and a split would only add two triangles and a node
    /// of the incision that the surface's shape bound (`flip_deviation`)
    /// often keeps in worse triangles. `None`, as in the paper and in the
    /// plane: a split wherever the test fails. See the README for what it
    /// gives and what it costs in the plane.
    #[serde(default = "default_split_angle")]
    pub split_angle_deg: Option<f64>,
    /// Guards for unsteady input (our addition, issue 28; `true`, off in the
    /// paper's method). In the plane: an incision split goes where its four
    /// triangles keep their shape (the path point, else nearer the cut edges'
    /// chord; none below 5°, `cut::remesh::shapely_split`); a move of the
    /// active node that would flatten a triangle at it below 5° where no flip
    /// can mend it (against the boundary or a locked edge) is halved by the
    /// step-size control, as an inverting one is, and the exit through that
    /// boundary looked for up to h ahead; and a scalpel whose
    /// incision ended (an exit predicted that it did not take) but that goes
    /// on inside the mesh, away from the incisions, punctures it again.
    #[serde(default = "default_guards")]
    pub guards: bool,
}

fn default_guards() -> bool {
    true
}

fn default_boundary_slide() -> Option<f64> {
    Some(1.0 / 3.0)
}

fn default_bend_tolerance() -> Option<f64> {
    Some(0.25)
}

fn default_split_angle() -> Option<f64> {
    Some(120.0)
}

fn default_relaxation() -> usize {
    1
}

fn default_flip_deviation() -> f64 {
    0.07
}

fn default_min_submove() -> f64 {
    0.05
}

impl Default for CutParams {
    fn default() -> Self {
        Self {
            eps_edge: 1.0 / 3.0,
            eps_entry: 1.0 / 6.0,
            eps_exit: 1.0 / 6.0,
            scale: ThresholdScale::MeanEdgeLength,
            edge_angle_deg: 19.0,
            split_dilation: 1e-3,
            max_submoves: 64,
            flip_deviation: default_flip_deviation(),
            min_submove: default_min_submove(),
            relaxation: default_relaxation(),
            bend_tolerance: default_bend_tolerance(),
            boundary_slide: default_boundary_slide(),
            split_angle_deg: default_split_angle(),
            guards: default_guards(),
        }
    }
}

impl CutParams {
    /// The paper's method as it is written: the defaults with our additions
    /// to the cut's quality (issue 11: relaxation behind the scalpel, the
    /// path followed at its bends, boundary nodes slid to entry and exit
    /// points) turned off, and flips on a curved surface held to the
    /// stricter `flip_deviation` of 0.03 h̄. For reproducing the paper's
    /// figures and measuring what the additions give.
    pub fn paper() -> Self {
        Self {
            relaxation: 0,
            bend_tolerance: None,
            boundary_slide: None,
            split_angle_deg: None,
            guards: false,
            flip_deviation: 0.03,
            ..Self::default()
        }
    }

    /// The paper's defaults with `eps_edge` set to `fraction` of h̄.
    pub fn with_eps_edge(fraction: f64) -> Self {
        Self {
            eps_edge: fraction,
            ..Self::default()
        }
    }
}
