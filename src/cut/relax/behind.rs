//! Which nodes relaxation moves, and when: what a step left waits behind the
//! scalpel until no active node is next to it; then the free nodes around it
//! are taken in rounds (see [`super`]).

use super::*;

/// The free nodes at and around `seeds` (their neighbours), each once: nodes
/// relaxation may move.
pub(crate) fn free_nodes_around(
    mesh: &SurfaceMesh,
    seeds: &[VertexId],
    frozen: &[VertexId],
) -> Vec<VertexId> {
    let mut out: Vec<VertexId> = Vec::new();
    for &s in seeds {
        if !mesh.is_vertex_alive(s) {
            continue;
        }
        for n in std::iter::once(s).chain(mesh.neighbours(s)) {
            if !out.contains(&n) && is_free(mesh, n, frozen) {
                out.push(n);
            }
        }
    }
    out
}

/// What waits behind the scalpels for relaxation: the nodes the incisions
/// left, and the two copies of each node the incision split inserted (for
/// [`slide_incision_node`]).
#[derive(Clone, Debug, Default)]
pub(crate) struct Behind {
    pub(super) nodes: Vec<VertexId>,
    pub(super) splits: Vec<[VertexId; 2]>,
}

/// What is ready behind the scalpels after a step ([`Behind::take`]).
pub(crate) struct Ready {
    /// The nodes whose free neighbours are to be relaxed.
    pub(crate) seeds: Vec<VertexId>,
    /// The incision splits whose nodes may slide along the incision.
    pub(crate) splits: Vec<[VertexId; 2]>,
}

impl Behind {
    /// Notes what the step left ([`note_behind`]) and takes what is ready:
    /// the nodes no active node is next to any more ([`take_ready`]), and
    /// the splits both of whose copies are.
    pub(crate) fn take(
        &mut self,
        mesh: &SurfaceMesh,
        report: &StepReport,
        before: &[VertexId],
        active: &[VertexId],
    ) -> Ready {
        note_behind(&mut self.nodes, report, before, active);
        for e in &report.events {
            if let CutEvent::IncisionSplit { nodes, .. } = e {
                self.splits.push(*nodes);
            }
        }
        let mut splits = Vec::new();
        self.splits.retain(|copies| {
            if !copies.iter().all(|&v| mesh.is_vertex_alive(v)) {
                return false;
            }
            if copies.iter().any(|&v| near_active(mesh, v, active)) {
                return true;
            }
            splits.push(*copies);
            false
        });
        let seeds = take_ready(&mut self.nodes, mesh, active);
        Ready { seeds, splits }
    }
}

/// Whether `v` is an active node or next to one.
pub(super) fn near_active(mesh: &SurfaceMesh, v: VertexId, active: &[VertexId]) -> bool {
    active.contains(&v) || mesh.neighbours(v).any(|n| active.contains(&n))
}

/// Adds to `behind` the nodes a step's incisions left: those its report
/// names (entry fix-up, incision split, exit, annihilation and branch nodes)
/// and the active nodes of `before` that are active no more.
pub(crate) fn note_behind(
    behind: &mut Vec<VertexId>,
    report: &StepReport,
    before: &[VertexId],
    active: &[VertexId],
) {
    for e in &report.events {
        match e {
            CutEvent::EntryFixUp { nodes } | CutEvent::IncisionSplit { nodes, .. } => {
                behind.extend_from_slice(nodes)
            }
            CutEvent::ExitPredicted { node, .. }
            | CutEvent::Annihilated { node, .. }
            | CutEvent::Branched { node, .. } => behind.push(*node),
            _ => {}
        }
    }
    behind.extend(before.iter().filter(|v| !active.contains(v)));
    behind.sort_unstable();
    behind.dedup();
}

/// Takes from `behind` the nodes no active node is next to any more (and
/// drops those gone), leaving the others to wait.
pub(crate) fn take_ready(
    behind: &mut Vec<VertexId>,
    mesh: &SurfaceMesh,
    active: &[VertexId],
) -> Vec<VertexId> {
    let mut ready = Vec::new();
    behind.retain(|&v| {
        if !mesh.is_vertex_alive(v) {
            return false;
        }
        if near_active(mesh, v, active) {
            return true;
        }
        ready.push(v);
        false
    });
    ready
}

/// The rounds of relaxation over `nodes`, as the cutters drive them: the
/// first round visits every node, each later one only the nodes next to one
/// that moved in the round before (the others' stars did not change), until
/// a round moves none or `rounds` are done.
pub(crate) struct Rounds {
    pub(super) nodes: Vec<VertexId>,
    pub(super) visit: Vec<bool>,
    pub(super) next_visit: Vec<bool>,
    pub(super) round: usize,
    pub(super) rounds: usize,
    pub(super) at: usize,
    /// Nodes moved so far.
    pub(crate) moved: usize,
}

impl Rounds {
    pub(crate) fn new(nodes: Vec<VertexId>, rounds: usize) -> Self {
        let n = nodes.len();
        Self {
            nodes,
            visit: vec![true; n],
            next_visit: vec![false; n],
            round: 0,
            rounds,
            at: 0,
            moved: 0,
        }
    }

    /// The next node to try, free in `mesh` with the active nodes `active`.
    pub(crate) fn next(&mut self, mesh: &SurfaceMesh, active: &[VertexId]) -> Option<VertexId> {
        while self.round < self.rounds {
            while self.at < self.nodes.len() {
                let k = self.at;
                self.at += 1;
                let v = self.nodes[k];
                if self.visit[k] && mesh.is_vertex_alive(v) && is_free(mesh, v, active) {
                    return Some(v);
                }
            }
            self.round += 1;
            self.at = 0;
            std::mem::swap(&mut self.visit, &mut self.next_visit);
            self.next_visit.iter_mut().for_each(|x| *x = false);
            if !self.visit.iter().any(|&x| x) {
                break;
            }
        }
        None
    }

    /// `v` (the node last given) moved: its neighbours are visited again.
    pub(crate) fn moved(&mut self, mesh: &SurfaceMesh, v: VertexId) {
        self.moved += 1;
        for (k, &n) in self.nodes.iter().enumerate() {
            if n == v || mesh.neighbours(v).any(|x| x == n) {
                self.next_visit[k] = true;
            }
        }
    }
}

/// Whether relaxation may move `v`: internal, not on a texture seam, with no
/// locked edge, not an active node or next to one.
pub(crate) fn is_free(mesh: &SurfaceMesh, v: VertexId, frozen: &[VertexId]) -> bool {
    !mesh.is_boundary_vertex(v)
        && !mesh.is_seam_vertex(v)
        && !frozen.contains(&v)
        && !mesh.neighbours(v).any(|n| frozen.contains(&n))
        && !mesh.outgoing(v).any(|h| mesh.is_locked(h.edge()))
}
