//! What a scalpel step did: the report every cutter call returns, for tests,
//! the UI and debugging.

use crate::mesh::{EdgeId, VertexId};
use glam::DVec3;

/// One thing that happened during a step, in the paper's words.
#[derive(Clone, Debug, PartialEq)]
pub enum CutEvent {
    /// The scalpel entered the mesh through the boundary (Figure 5.6):
    /// `snapped` when an existing boundary node within `eps_entry` became the
    /// active node, otherwise a node was inserted at the entry point.
    Entered {
        /// The new active node.
        node: VertexId,
        /// Where the scalpel crossed the boundary.
        at: DVec3,
        /// Whether an existing node was taken.
        snapped: bool,
    },
    /// The entry fix-up (Figure 5.6): nodes were added at the entry point,
    /// turning the dent into an incision.
    EntryFixUp {
        /// The two nodes at the entry point, one on each side of the incision.
        nodes: [VertexId; 2],
    },
    /// The scalpel was withdrawn before the entry fix-up: the dent stays.
    DentLeft {
        /// The node that stays displaced.
        node: VertexId,
    },
    /// The scalpel passed out of the mesh through another part of the
    /// boundary before the entry fix-up, with the dented node unable to
    /// follow (a stroke across a corner): the node went back to its entry
    /// point, so the boundary is as it was, and the scalpel is outside
    /// again. (Our addition: the paper leaves the dent only when the scalpel
    /// is withdrawn.)
    DentUndone {
        /// The node that went back.
        node: VertexId,
    },
    /// Delaunay flips around the active node.
    Flips(usize),
    /// An internal node within `eps_edge` of the active node was removed
    /// (§5.2.2; by ear flipping, Figure 5.10).
    NodeRemoved {
        /// Where the node was.
        at: DVec3,
    },
    /// On a curved surface: the active node came within `eps_edge` of a node
    /// whose removal would change the surface's shape, and was merged into
    /// it (the incision passes through that node, which becomes the active
    /// node).
    SnappedTo {
        /// The node, now the active node.
        node: VertexId,
        /// Where it is.
        at: DVec3,
    },
    /// Ours (issue 28): a texture seam edge in front of the active node
    /// (which no flip may change) was split where the scalpel's move crosses
    /// it, so that the incision crosses the seam through the new node.
    SeamSplit {
        /// The node on the seam.
        node: VertexId,
        /// Where it is.
        at: DVec3,
    },
    /// An incision split (Figure 5.5): nodes c1′, c2′ inserted in the cut edges
    /// where o1o2 crosses the stored scalpel path.
    IncisionSplit {
        /// The new nodes, on the o1 side and the o2 side.
        nodes: [VertexId; 2],
        /// The point on the path.
        at: DVec3,
    },
    /// Exit prediction (Figure 5.7a): the extrapolated movement meets the
    /// boundary within `eps_exit`; a node was inserted (or taken) there.
    ExitPredicted {
        /// The node on the boundary.
        node: VertexId,
        /// Where the extrapolation met the boundary.
        at: DVec3,
    },
    /// Ours (issue 30): an exit into an old incision's side (a T-junction)
    /// put a node on the other side too, facing the exit node across the
    /// slit the incision split's dilation keeps open, so that the junction
    /// is one node of the incisions on every side.
    SideJoined {
        /// The node put on the other side.
        node: VertexId,
        /// Where.
        at: DVec3,
    },
    /// Edges were dissected (opened) (Figure 5.7c, or a subdivision cut).
    Dissected {
        /// The edges opened.
        edges: Vec<EdgeId>,
    },
    /// Short edges left by the exit were contracted (Figure 5.7d).
    Contracted(usize),
    /// Annihilation (Figure 5.13): the active node came within `eps_edge` of
    /// a node separating it from other active nodes (or of an edge between
    /// them, where a node was put), and the edges from that node to the active
    /// nodes were dissected: the incisions met and became one cut, and all of
    /// them ended.
    Annihilated {
        /// The node the incisions met at.
        node: VertexId,
        /// Where it is.
        at: DVec3,
        /// How many incisions ended (the one moving and those it met).
        incisions: usize,
        /// Whether the node was put on a restricted edge for this (the
        /// active node came close to the edge, not to a node).
        inserted: bool,
    },
    /// Branching (Figures 5.14, 5.18): the blade met several of the active
    /// triangles of an incision; a node was put at each meeting point and
    /// the edges from the old active node to them were dissected. The old
    /// incision ended at `node`; `into` new incisions go on from it.
    Branched {
        /// The old active node, where the branches meet.
        node: VertexId,
        /// Where it is.
        at: DVec3,
        /// How many incisions it branched into.
        into: usize,
    },
    /// The blade left the surface (pulled out, §5.3): the contact ends where
    /// the active node is.
    Withdrawn,
    /// The incision is finished (the scalpel exited or was lifted).
    Finished,
    /// Relaxation behind the scalpel (our addition, issue 11): this many
    /// moves of free nodes near the incision, to better their triangles.
    Relaxed(usize),
    /// Relaxation behind the scalpel (our addition, issue 11): this many
    /// incision nodes slid along the incision to lengthen a short cut edge
    /// (`cut::relax::slide_incision_node`).
    Slid(usize),
    /// The scalpel is back in its own incision, behind the tip (a shaky
    /// hand, a stroke gone back over the cut): the active node stays, and
    /// the incision goes on from it when the scalpel comes forward again
    /// (ours: the paper's tip would be dragged back into its own cut and
    /// exit there).
    InSlit,
    /// Step-size control split the move into this many sub-moves.
    SubMoves(usize),
    /// Nothing more could be done this step.
    Refused(Refusal),
    /// Subdivision: a triangle sliced by the path was replaced by three.
    TriangleSliced,
}

/// Why (part of) a step was not carried out. The mesh is valid regardless.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Refusal {
    /// The active node could not reach the scalpel within
    /// [`CutParams::max_submoves`](super::CutParams::max_submoves) sub-moves
    /// (every further move would invert a triangle); it lags behind and
    /// follows on the next step.
    StepLimited,
    /// The entry point could not get a node (a triangle would be degenerate).
    EntryRejected,
    /// The entry fix-up could not be done yet; it is retried next step.
    FixUpDeferred,
    /// The exit was predicted but could not be carried out here; retried next step.
    ExitDeferred,
    /// A move sample is not finite.
    NotFinite,
    /// An entry into an edge or triangle that is already active (incident
    /// with the active node of another incision) was refused (§5.3.2).
    AlreadyActive,
}

/// The report of one scalpel call.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepReport {
    /// What happened, in order.
    pub events: Vec<CutEvent>,
    /// The active node after the step, if an incision is in progress.
    pub active: Option<VertexId>,
    /// Whether the active node dented the boundary during this step (before
    /// the entry fix-up; the mesh's area shrinks while it does).
    pub dent: bool,
}

impl StepReport {
    pub(crate) fn push(&mut self, e: CutEvent) {
        self.events.push(e);
    }

    /// Whether an event matching `f` happened.
    pub fn has(&self, f: impl Fn(&CutEvent) -> bool) -> bool {
        self.events.iter().any(f)
    }

    /// The total number of Delaunay flips in the step.
    pub fn flips(&self) -> usize {
        self.events
            .iter()
            .map(|e| if let CutEvent::Flips(n) = e { *n } else { 0 })
            .sum()
    }

    /// Whether the scalpel entered the mesh in this step.
    pub fn entered(&self) -> bool {
        self.has(|e| matches!(e, CutEvent::Entered { .. }))
    }

    /// Whether an incision finished in this step.
    pub fn finished(&self) -> bool {
        self.has(|e| matches!(e, CutEvent::Finished))
    }
}
