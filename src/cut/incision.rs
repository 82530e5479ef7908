//! Incisions: what every cutter records of a cut (§5.2.2, §5.3.2), and who
//! made it.
//!
//! A cut is made of **incisions**. In the plane one scalpel makes one
//! incision at a time; on a surface a line scalpel may meet the surface in
//! several places at once, and several scalpels may cut one surface (§5.3.2),
//! so each incision says which scalpel owns it.

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Which scalpel a cutter call is for. A cutter driven by one scalpel uses
/// [`ScalpelId::DEFAULT`] (what [`super::BladeCutter::move_blade`] and
/// [`super::Cutter::move_scalpel`] do); the plugin gives each scalpel entity
/// its own.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize,
)]
pub struct ScalpelId(pub u64);

impl ScalpelId {
    /// The scalpel of a cutter driven by one scalpel.
    pub const DEFAULT: ScalpelId = ScalpelId(0);
}

/// An incision's number in its cutter: its index in
/// [`super::BladeCutter::incisions`], in the order the incisions started.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize,
)]
pub struct IncisionId(pub u32);

impl IncisionId {
    /// The index of the incision's record.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// One incision: from one entry (or branch) of a scalpel to its exit, its
/// withdrawal, its annihilation or the scalpel being lifted.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct IncisionRecord {
    /// The realized incision: the entry point, each split point, and the exit
    /// point (or the active node's last position).
    pub realized: Vec<DVec3>,
    /// The scalpel path inside the mesh, from the entry point.
    pub scalpel: Vec<DVec3>,
    /// Whether the incision has ended.
    pub finished: bool,
    /// The scalpel that made it.
    pub owner: ScalpelId,
}

impl IncisionRecord {
    /// A record that starts at `entry` (where the incision's first node is)
    /// with the scalpel at `at`.
    pub(crate) fn starting(owner: ScalpelId, entry: DVec3, at: DVec3) -> Self {
        Self {
            realized: vec![entry],
            scalpel: vec![at],
            finished: false,
            owner,
        }
    }
}

/// An incision node moved from `from` to `to` (relaxation slid it along the
/// incision): the realized point within `within` of `from` follows it. The
/// node is one of the latest, so the search starts from the newest incision
/// and its newest points (a step does not grow with the incisions made).
pub(crate) fn node_moved(records: &mut [IncisionRecord], from: DVec3, to: DVec3, within: f64) {
    let point = records
        .iter_mut()
        .rev()
        .flat_map(|r| r.realized.iter_mut().rev())
        .find(|p| (**p - from).length() <= within);
    if let Some(p) = point {
        *p = to;
    }
}

/// The index in `states` of the per-scalpel state that `is` picks, the one
/// `new` makes pushed first if there is none: how every cutter finds what it
/// keeps of a scalpel.
pub(crate) fn slot<T>(
    states: &mut Vec<T>,
    is: impl Fn(&T) -> bool,
    new: impl FnOnce() -> T,
) -> usize {
    match states.iter().position(is) {
        Some(k) => k,
        None => {
            states.push(new());
            states.len() - 1
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_moved_node_moves_its_realized_point_and_no_other() {
        let owner = ScalpelId(0);
        let mut records = vec![
            IncisionRecord::starting(owner, DVec3::ZERO, DVec3::ZERO),
            IncisionRecord::starting(owner, DVec3::X, DVec3::X),
        ];
        records[0].realized.push(DVec3::new(0.0, 1.0, 0.0));
        records[1]
            .realized
            .extend([DVec3::new(1.0, 1.0, 0.0), DVec3::new(1.0, 2.0, 0.0)]);
        let to = DVec3::new(1.05, 1.0, 0.0);
        node_moved(&mut records, DVec3::new(1.0, 1.0 + 1e-4, 0.0), to, 1e-3);
        assert_eq!(
            records[1].realized,
            vec![DVec3::X, to, DVec3::new(1.0, 2.0, 0.0)]
        );
        assert_eq!(
            records[0].realized,
            vec![DVec3::ZERO, DVec3::new(0.0, 1.0, 0.0)]
        );
        // Nothing within reach: nothing moves.
        let before = records.clone();
        node_moved(&mut records, DVec3::new(5.0, 5.0, 0.0), to, 1e-3);
        assert_eq!(records, before);
    }
}
