//! The tissue model's parameters, and how bad ones are replaced.

/// The parameters of the tissue model ([`Tissue`](super::Tissue)). Lengths
/// are in the mesh's units unless named as a multiple of h̄ (the mesh's
/// mean edge length when the model was made); compliances are inverse
/// stiffnesses in length per unit force (XPBD's α); forces in the units of
/// `density` × length / time².
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TissueParams {
    /// Mass per unit area of the skin (> 0).
    pub density: f64,
    /// Compliance of each edge's stretch constraint (> 0): how far an edge
    /// gives per unit of force pulling it.
    pub stretch_compliance: f64,
    /// Compliance of each interior edge's bending constraint (> 0), kept
    /// as the distance between the two nodes opposite the edge (as cloth
    /// solvers do).
    pub bend_compliance: f64,
    /// Compliance of the tether (> 0) that holds each vertex to where it
    /// lies on the body beneath (its rest position): how loosely the skin
    /// is attached.
    pub tether_compliance: f64,
    /// Pre-tension, a fraction in `[0, 0.5)`: the stretch constraints' rest
    /// lengths are this much shorter than the reference's, as living skin
    /// is stretched over the body, so that a cut gapes.
    pub pretension: f64,
    /// Substeps in a step of 1/60 s (1–64); a shorter step takes as many
    /// in proportion, at least one (a step of 1 ms at the default: one),
    /// so a substep lasts about as long at any rate.
    pub substeps: u32,
    /// The share of its velocity a vertex loses each substep, in `[0, 1)`.
    pub damping: f64,
    /// The farthest any vertex may be from its rest position, in h̄ (> 0):
    /// a model that does not converge is held there, never allowed to
    /// explode.
    pub max_displacement: f64,
    /// The farthest any vertex may move in one step, in h̄ (> 0).
    pub max_move: f64,
    /// The radius of a scalpel tip's contact, in h̄ (> 0): the tip is a ball
    /// this large whose lowest point is the tip.
    pub contact_radius: f64,
    /// The normal force at which a tip pressing on the skin goes through it
    /// (> 0; §5.5: "surgical instruments must overcome a threshold in force
    /// to puncture membranes").
    pub puncture_force: f64,
}

impl Default for TissueParams {
    fn default() -> Self {
        Self {
            density: 1.0,
            stretch_compliance: 1e-2,
            bend_compliance: 1e-2,
            tether_compliance: 0.5,
            pretension: 0.1,
            substeps: 8,
            damping: 0.05,
            max_displacement: 3.0,
            max_move: 0.5,
            contact_radius: 0.5,
            puncture_force: 20.0,
        }
    }
}

/// A parameter that was not usable, and what was used instead.
#[derive(Clone, Debug, PartialEq)]
pub struct TissueWarning {
    /// The field's name.
    pub field: &'static str,
    /// The value given.
    pub given: f64,
    /// The value used.
    pub used: f64,
}

impl std::fmt::Display for TissueWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "TissueParams::{} = {} is not usable (see its documentation for the range); {} is used instead",
            self.field, self.given, self.used
        )
    }
}

impl TissueParams {
    /// The parameters with every unusable value (zero, negative, NaN or out
    /// of its range) replaced by its default, and a warning naming each.
    pub fn checked(self) -> (Self, Vec<TissueWarning>) {
        let d = Self::default();
        let mut out = self;
        let mut warnings = Vec::new();
        let mut fix = |field: &'static str, value: &mut f64, ok: bool, default: f64| {
            if !ok {
                warnings.push(TissueWarning {
                    field,
                    given: *value,
                    used: default,
                });
                *value = default;
            }
        };
        let positive = |x: f64| x.is_finite() && x > 0.0;
        fix(
            "density",
            &mut out.density,
            positive(self.density),
            d.density,
        );
        fix(
            "stretch_compliance",
            &mut out.stretch_compliance,
            positive(self.stretch_compliance),
            d.stretch_compliance,
        );
        fix(
            "bend_compliance",
            &mut out.bend_compliance,
            positive(self.bend_compliance),
            d.bend_compliance,
        );
        fix(
            "tether_compliance",
            &mut out.tether_compliance,
            positive(self.tether_compliance),
            d.tether_compliance,
        );
        fix(
            "pretension",
            &mut out.pretension,
            (0.0..0.5).contains(&self.pretension),
            d.pretension,
        );
        fix(
            "damping",
            &mut out.damping,
            (0.0..1.0).contains(&self.damping),
            d.damping,
        );
        fix(
            "max_displacement",
            &mut out.max_displacement,
            positive(self.max_displacement),
            d.max_displacement,
        );
        fix(
            "max_move",
            &mut out.max_move,
            positive(self.max_move),
            d.max_move,
        );
        fix(
            "contact_radius",
            &mut out.contact_radius,
            positive(self.contact_radius),
            d.contact_radius,
        );
        fix(
            "puncture_force",
            &mut out.puncture_force,
            positive(self.puncture_force),
            d.puncture_force,
        );
        if !(1..=64).contains(&self.substeps) {
            warnings.push(TissueWarning {
                field: "substeps",
                given: self.substeps as f64,
                used: d.substeps as f64,
            });
            out.substeps = d.substeps;
        }
        (out, warnings)
    }
}
