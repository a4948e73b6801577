//! Cohesive joints: intact joints with the bilinear softening law
//! ([`crate::joint::JointParams::fracture_energy`]), chosen per joint by its parameters.
//!
//! Such a joint is evaluated on its mean kinematics (one integration point: its cohesive
//! traction is uniform over it). With `T` its tensile strength (Pa), `kn` its normal
//! stiffness (Pa/m) and `G_f` its fracture energy (J/m^2), its opening `delta` (m) runs
//! through three ranges:
//! - `delta <= T / kn` (the peak): it carries its elastic springs, and fails in shear as
//!   a brittle joint does;
//! - past the peak and opening (`delta > 0`) it is *cohesive*: its springs are taken off,
//!   as an open joint's, and its law's traction at the last solve's opening (the
//!   softening branch, or the damaged secant towards the origin below the largest
//!   opening) acts on its faces as a load, with the fluid pressure in the joint (a joint
//!   past its peak is cracked, `joint::is_cracked`, and conducts where only cracks do).
//!   It carries no shear: the fracture it is for opens in mode I;
//! - at `delta_c = 2 G_f / T` it breaks in tension. A cohesive joint that closes
//!   (`delta <= 0`) gets its springs back (elastic contact).
//!
//! Each pass solves with the tractions of the previous one; a pass is settled when, besides
//! no joint changing, no cohesive traction moved by [`COHESIVE_TOLERANCE`] `T`. This fixed
//! point contracts when the cohesive zone spans several blocks (the softening slope
//! `T^2 / (2 G_f)` is then small against the blocks' stiffness over the zone), which is
//! also when the law is mesh-objective. The damage the passes evaluate from is the one
//! committed at the start of the call, so that a pass that overshoots does not damage the
//! joint for good. Checked against the radial fracture's toughness vertex
//! (`verification::propagation`).

use crate::joint::{
    intact_trial, is_cracked, normal_opening, FailureMode, InSitu, IntactHistory, JointParams,
    JointState, Kinematics,
};
use crate::model::Frame;

use super::super::operator::from_frame;

/// Change of a cohesive joint's traction between two passes, as a fraction of its
/// tensile strength `T`, below which the pass counts it as unchanged (module docs).
pub const COHESIVE_TOLERANCE: f64 = 1e-2;

/// The cohesive state of the joints, one entry per joint (zero, `false` on joints
/// without a softening law).
#[derive(Clone, Debug)]
pub(in crate::mech) struct Cohesive {
    /// Whether each intact joint is carried as a cohesive load: past its peak and
    /// opening, it has no springs (as an open joint) and `traction` on its faces.
    pub(in crate::mech) active: Vec<bool>,
    /// The law's traction of each cohesive joint on `blocks[0]`'s face at the last
    /// solve's opening, Pa, tension-positive, global frame; zero on every other joint.
    pub(in crate::mech) traction: Vec<[f64; 3]>,
    /// Largest opening `delta` of each intact joint at the start of the current
    /// break-and-resolve call, m: the damage the passes evaluate the law from.
    committed_opening: Vec<f64>,
}

/// What re-evaluating a softening joint gave ([`Cohesive::evaluate`]).
#[derive(Clone, Copy, Debug)]
pub(in crate::mech) enum Evaluated {
    /// It fails, by this excess (Pa), in this mode: at the end of the softening branch
    /// (tension), or a sub-contact over the shear strength while elastic.
    Fails(f64, FailureMode),
    /// It would become cohesive or stop being so, but is held as it is (an active set
    /// that cycles).
    Held,
    /// Its new state; whether it became cohesive or stopped being so; whether its
    /// cohesive traction moved by more than [`COHESIVE_TOLERANCE`] `T`.
    State {
        /// The law's state at the joint's opening.
        state: JointState,
        /// Whether its springs change (cohesive to elastic or back).
        changed: bool,
        /// Whether its cohesive traction moved.
        moved: bool,
    },
}

/// Whether a joint with the softening law `prm` is past its peak, `delta > T / kn`, at
/// the kinematics `kin` from the in-situ state `insitu`.
pub(super) fn past_peak(prm: &JointParams, insitu: &InSitu, kin: &Kinematics) -> bool {
    normal_opening(prm, insitu, kin) > prm.softening_peak_opening()
}

impl Cohesive {
    /// No joint cohesive, for `n` joints.
    pub(in crate::mech) fn new(n: usize) -> Cohesive {
        Cohesive {
            active: vec![false; n],
            traction: vec![[0.0; 3]; n],
            committed_opening: vec![0.0; n],
        }
    }

    /// The traction joint `j` carries as a cohesive load, if it is cohesive.
    pub(in crate::mech) fn load(&self, j: usize) -> Option<[f64; 3]> {
        self.active[j].then_some(self.traction[j])
    }

    /// Start of a break-and-resolve call: the intact joints' largest openings in
    /// `states` are the damage its passes evaluate from.
    pub(super) fn commit(&mut self, states: &[JointState]) {
        for (c, s) in self.committed_opening.iter_mut().zip(states) {
            if let JointState::Intact(h) = s {
                *c = h.max_opening;
            }
        }
    }

    /// Joint `j` breaks: it is no longer cohesive.
    pub(super) fn release(&mut self, j: usize) {
        if std::mem::take(&mut self.active[j]) {
            self.traction[j] = [0.0; 3];
        }
    }

    /// Re-evaluate intact joint `j` with the softening law `prm` at `point` (its in-situ
    /// state, its mean kinematics and its fluid pressure, Pa), `frame` its frame, `shear`
    /// the excess of its worst sub-contact over the shear strength (Pa) if it fails in
    /// shear while elastic. A change between cohesive and elastic is made only when
    /// `may_change`.
    pub(super) fn evaluate(
        &mut self,
        j: usize,
        prm: &JointParams,
        frame: &Frame,
        point: (&InSitu, &Kinematics, f64),
        shear: Option<f64>,
        may_change: bool,
    ) -> Evaluated {
        let (insitu, kin, p) = point;
        let delta = normal_opening(prm, insitu, kin);
        let (d0, t) = (prm.softening_peak_opening(), prm.tensile_strength);
        let dc = prm.softening_final_opening().unwrap_or(f64::INFINITY);
        if delta >= dc {
            return Evaluated::Fails(t * (delta - dc) / (dc - d0), FailureMode::Tension);
        }
        if let Some(excess) = shear {
            return Evaluated::Fails(excess, FailureMode::Shear);
        }
        let hist = IntactHistory {
            max_opening: self.committed_opening[j],
        };
        let r = intact_trial(prm, &hist, insitu, kin, p);
        let cohesive = is_cracked(prm, &r.state) && delta > 0.0;
        let was = self.active[j];
        if cohesive != was {
            if !may_change {
                return Evaluated::Held;
            }
            self.active[j] = cohesive;
        }
        let changed = cohesive != was;
        if !cohesive {
            self.traction[j] = [0.0; 3];
            return Evaluated::State {
                state: r.state,
                changed,
                moved: false,
            };
        }
        // The law's traction, tension-positive on `blocks[0]`'s face.
        let target = from_frame(frame, -r.sigma_n_eff, [0.0; 2]);
        let d = [0, 1, 2].map(|a| target[a] - self.traction[j][a]);
        self.traction[j] = target;
        Evaluated::State {
            state: r.state,
            changed,
            moved: was && (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() > COHESIVE_TOLERANCE * t,
        }
    }
}
