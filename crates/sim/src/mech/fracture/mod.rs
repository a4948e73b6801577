//! Joint failure: the break-and-resolve loop and the active set of broken joints
//! (GEOS's hydrofracture solver does the same).
//!
//! A pass ([`Mechanics::failure_pass`]) solves the linear problem with the current
//! active set, then
//! 1. re-evaluates every broken joint with the joint law (`joint::update` from its state,
//!    at its mean kinematics): an open joint whose gap has closed gets its springs back,
//!    a closed one pulled into tension opens (no springs, traction `-p n`). How the
//!    joint's sub-contacts follow is its [`ContactModel`]: by default the joint opens and
//!    closes as a whole;
//! 2. checks every intact joint's strength on each of its sub-contacts
//!    ([`Mechanics::worst_contact`]) and breaks the worst violators: at most
//!    `break_fraction` of them per pass, at least one, in their failing mode
//!    (`joint::break_joint`), the worst first (ties by joint id, so the order is
//!    deterministic). An intact joint with a softening law is evaluated as a cohesive
//!    joint instead (`cohesive.rs`).
//!
//! **Contact first.** Step 2 breaks no joint on a pass where step 1 found an open joint
//! closed: that pass had faces passing through each other (a block whose joints have all
//! opened is held only by residual springs, [`super::operator::OPEN_STIFFNESS`]), so the
//! intact joints checked on it are overloaded; it is re-solved with the new contacts
//! first. A closed joint found in tension does not defer the breaks: its pass carried
//! too much contact, which unloads the intact joints.
//!
//! **Faces passing through.** A solve in which the faces of a joint open as a whole (no
//! springs) passed through each other by more than its largest aperture `a_max` is
//! undone: the displacement goes back to the pass's start, where those joints were
//! open, they close (counted as a flip) and the pass ends there. Such a solve is no
//! contact to iterate but a block held only by the residual springs of its open joints
//! and pushed by the difference of the pressures on its faces (centimetres to
//! decimetres in one solve); left as it was, the joints closing there would take their
//! shear reference from it and the intact joints around would read its springs' forces
//! (hundreds of MPa) and fail.
//!
//! **Held joints.** A broken joint whose springs change [`MAX_FLIPS`] times in one call
//! (the active set cycles: closed, its springs pull; open, its faces pass through each
//! other) is held for the rest of the call. A whole joint is held closed and
//! frictionless: normal springs, [`HELD_SHEAR_STIFFNESS`] `ks` in shear (no mechanism),
//! its in-situ shear traction cancelled; it stays frictionless, closed, until it opens.
//! It ties no nodes in the coarse level (`Mechanics::tying`): its springs join the
//! groups it separates, so that the coarse level holds the sliding it allows.
//!
//! **Settling.** The call stops when a pass changes nothing (and no cohesive traction
//! moved). A change of the active set rebuilds the springs of the joints concerned; the
//! coarse level is refactored only when its factored matrix changes (a joint closed, a
//! joint was held or let go, or a partly open joint's ties changed); a change of the grouping of block nodes into
//! coarse nodes appends border functions to it (`mech::coarse`); otherwise its factor is
//! kept. A call ends with the coarse level refactored if it has a border
//! ([`Mechanics::consolidate`]). A closed broken joint sticks: elastic in shear, its
//! Coulomb slip is not iterated.
//!
//! The other models, each in its own file: `partly_open.rs` (sub-contacts that open on
//! their own, [`ContactModel::PartlyOpen`]), `cohesive.rs` (the softening law's cohesive
//! joints, chosen per joint by [`crate::joint::JointParams::fracture_energy`]); the
//! snapshot, restore, checkpoint and resume of this state are in `state.rs`.

pub(super) mod cohesive;
mod partly_open;
mod state;
#[cfg(test)]
mod tests;
mod toughness;

pub use cohesive::COHESIVE_TOLERANCE;
pub use state::MechSnapshot;
pub use toughness::{
    face_stress_intensity, FrontEstimate, FIT_NEAREST, FIT_REACH, FIT_RESPONSE, FRONT_SETBACK,
    NUCLEUS,
};

use crate::joint::{
    break_joint, closing_opening, strength_check, update, FailureMode, InSitu, JointParams,
    JointState,
};
use crate::model::BlockModel;

use super::coarse::{ties, Coarse, Update};
use super::operator::{from_frame, is_partly_open, joint_spring};
use super::{MechError, Mechanics};
use cohesive::Evaluated;

/// How a broken joint opens and closes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ContactModel {
    /// As a whole, on its mean kinematics, loaded by the mean of its knots' pressures (the
    /// fluid front one joint wide). The default: the reference case and most verification
    /// cases are calibrated with it.
    #[default]
    WholeJoint,
    /// Each sub-contact opens on its own, on its own relative displacement and knot
    /// pressure (`partly_open.rs`); the coupling then loads each sub-contact of a cracked
    /// joint with its own knot's pressure.
    PartlyOpen,
}

/// Settings of the break-and-resolve loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FailureSettings {
    /// Bound on the passes (linear solves) of one call.
    pub max_passes: usize,
    /// Fraction of the violating joints broken per pass (at least one), in (0, 1].
    /// Small values follow the failure sequence more faithfully, at more passes.
    pub break_fraction: f64,
    /// Largest displacement magnitude (m, any component) a pass may reach; beyond it the
    /// call stops and reports [`FailureStats::runaway`]: under load control, a sample cut
    /// through by broken joints is held only by the residual stiffness of open joints and
    /// its displacements run away (the virtual laboratory's failure criterion). Default
    /// infinite (never).
    pub max_displacement: f64,
    /// How broken joints open and close; default [`ContactModel::WholeJoint`].
    pub contact: ContactModel,
}

impl Default for FailureSettings {
    fn default() -> Self {
        FailureSettings {
            max_passes: 500,
            break_fraction: 0.1,
            max_displacement: f64::INFINITY,
            contact: ContactModel::WholeJoint,
        }
    }
}

impl FailureSettings {
    /// The settings of the coupled run (`blockfrac run`, and the coupled tests):
    /// - every violator of a pass breaks (`break_fraction` 1), as every overstressed
    ///   contact fails in the same explicit step in 3DEC;
    /// - at most 60 passes per call: a step whose failure does not settle in them is cut
    ///   (a smaller step breaks fewer joints at once);
    /// - every pass solved to the full tolerance (the joints broken on less accurate
    ///   stresses change the fracture's path).
    pub fn coupled() -> FailureSettings {
        FailureSettings {
            max_passes: 60,
            break_fraction: 1.0,
            ..FailureSettings::default()
        }
    }
}

/// What a break-and-resolve call did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FailureStats {
    /// Linear solves.
    pub passes: usize,
    /// Total CG iterations.
    pub cg_iterations: usize,
    /// Joints broken in tension in this call.
    pub broken_tension: usize,
    /// Joints broken in shear in this call.
    pub broken_shear: usize,
    /// Coarse refactorisations.
    pub refactors: usize,
    /// Coarse updates without a refactorisation (groups split off appended as border
    /// functions, `mech::coarse`).
    pub coarse_updates: usize,
    /// Whether the call stopped because a displacement exceeded
    /// [`FailureSettings::max_displacement`] (the state is then not an equilibrium).
    pub runaway: bool,
}

/// The blocks on either side of the joints `changed`, ascending, once each: those whose
/// diagonal blocks (block Jacobi) their springs enter.
fn changed_blocks(model: &BlockModel, changed: &[usize]) -> Vec<usize> {
    let mut b: Vec<usize> = changed
        .iter()
        .flat_map(|&j| model.joints[j].blocks.map(|b| b.idx()))
        .collect();
    b.sort_unstable();
    b.dedup();
    b
}

/// What a change of the active set did to the coarse level.
enum CoarseChange {
    Refactored,
    Updated,
    Kept,
}

/// Changes of one broken joint's springs (open/closed, or its open sub-contacts) within
/// one call after which it is held: an active set can cycle when a joint's gap is near
/// zero (closing it makes it pull, opening it makes it push); holding it ends the cycle
/// (module docs, "Held joints").
pub const MAX_FLIPS: u8 = 3;

/// Shear stiffness of a joint held closed and frictionless, as a fraction of its elastic
/// `ks` (module docs, "Held joints"): small enough that it carries almost no shear, and
/// not zero, so that its faces are no mechanism along the joint.
pub const HELD_SHEAR_STIFFNESS: f64 = 1e-3;

/// A broken joint's state made closed (stick), keeping its history.
fn close(state: &JointState) -> JointState {
    match state {
        JointState::Open(h) | JointState::Slip(h) | JointState::Stick(h) => JointState::Stick(*h),
        s => *s,
    }
}

/// Whether a joint in `state` is open as a whole (it has no springs).
fn is_open(state: &JointState) -> bool {
    matches!(state, JointState::Open(_))
}

/// Intact joints over their strength found by a pass: (excess, joint, mode).
type Violators = Vec<(f64, usize, FailureMode)>;

impl Mechanics {
    /// The worst strength violation of intact joint `j` over its three sub-contacts
    /// (mode and excess, Pa), `None` if none exceeds its strength (or the joint is
    /// broken). A joint fails when its most loaded sub-contact does, as 3DEC's
    /// sub-contacts fail: the sub-contact at a vertex on the borehole wall carries the
    /// wall's stress concentration, which the mean over the joint would dilute by the
    /// steep stress gradient across the first layer of blocks (wellbore breakdown about
    /// 10 % above Hubbert-Willis with the mean).
    pub fn worst_contact(&self, model: &BlockModel, j: usize) -> Option<(FailureMode, f64)> {
        let JointState::Intact(hist) = &self.joint_state[j] else {
            return None;
        };
        let insitu = self.joint_insitu(model, j);
        let p = self.joint_pressure[j];
        let prm = &self.joint_params[j];
        (0..3)
            .filter_map(|c| {
                let kin = self.contact_kinematics(model, j, c);
                strength_check(prm, hist, &insitu, &kin, p).worst()
            })
            .max_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// Whether any intact joint exceeds its strength at the current displacement (on a
    /// front with growth by toughness: its toughness), or one with a softening law has
    /// gone past its peak (`cohesive.rs`).
    pub fn any_violation(&self, model: &BlockModel) -> bool {
        let front = self.front_checks(model);
        (0..model.joints.len())
            .any(|j| self.intact_violation(model, j, &front).is_some() || self.past_peak(model, j))
    }

    /// How intact joint `j` (without a softening law) fails at the current displacement,
    /// if it does: by toughness on a front (`front`: [`Mechanics::front_checks`]), or by
    /// its strength where that is checked (off any fracture, or at a nucleus); the mode
    /// and the excess, Pa.
    fn intact_violation(
        &self,
        model: &BlockModel,
        j: usize,
        front: &std::collections::BTreeMap<usize, toughness::FrontCheck>,
    ) -> Option<(FailureMode, f64)> {
        match front.get(&j) {
            Some(f) if f.excess >= 0.0 => Some((FailureMode::Tension, f.excess)),
            Some(f) if !f.strength => None,
            _ => self.worst_contact(model, j),
        }
    }

    /// Whether intact joint `j` has a softening law and its mean opening is past the
    /// peak, `delta > T / kn`.
    fn past_peak(&self, model: &BlockModel, j: usize) -> bool {
        let prm = &self.joint_params[j];
        if prm.fracture_energy.is_none() || self.joint_state[j].is_broken() {
            return false;
        }
        let insitu = self.joint_insitu(model, j);
        cohesive::past_peak(prm, &insitu, &self.joint_kinematics(model, j))
    }

    /// Give every joint its law parameters (stiffness, strengths, apertures); until then
    /// joints are unbreakable.
    /// The springs follow the parameters' kn and ks from then on.
    pub fn set_joint_params(
        &mut self,
        model: &BlockModel,
        params: Vec<JointParams>,
    ) -> Result<(), MechError> {
        if params.len() != self.joint_state.len() {
            return Err(MechError::Input(format!(
                "{} joint parameter sets for {} joints",
                params.len(),
                self.joint_state.len()
            )));
        }
        self.joint_params = params;
        let all: Vec<usize> = (0..self.joint_params.len()).collect();
        self.apply_active_set(model, &all)?;
        Ok(())
    }

    /// The blocks' elastic constants.
    pub fn elastic(&self) -> crate::mech::element::Elastic {
        self.elastic
    }

    /// The joints' law parameters (as [`Mechanics::set_joint_params`] gave them).
    pub fn joint_params(&self) -> &[JointParams] {
        &self.joint_params
    }

    /// The joints' states.
    pub fn joint_states(&self) -> &[JointState] {
        &self.joint_state
    }

    /// Start one break-and-resolve call ([`Mechanics::failure_pass`]): the intact joints'
    /// damage now is the one its passes evaluate the softening law from; returns its
    /// zeroed flip counters, one per joint.
    pub fn flip_counters(&mut self) -> Vec<u8> {
        self.cohesive.commit(&self.joint_state);
        vec![0; self.joint_state.len()]
    }

    /// Solve for equilibrium with joint failure: the break-and-resolve loop.
    pub fn solve_with_failure(
        &mut self,
        model: &BlockModel,
        settings: &FailureSettings,
    ) -> Result<FailureStats, MechError> {
        let mut stats = FailureStats::default();
        let mut flips = self.flip_counters();
        for _ in 0..settings.max_passes {
            if self.failure_pass(model, settings, &mut flips, &mut stats)? {
                if self.consolidate(model)? {
                    stats.refactors += 1;
                }
                return Ok(stats);
            }
        }
        Err(MechError::Input(format!(
            "joint failure did not settle in {} break-and-resolve passes",
            settings.max_passes
        )))
    }

    /// One pass of the break-and-resolve loop: solve with the current active set, then
    /// update the broken joints' states and break the worst violators (module docs).
    /// Returns whether the pass changed nothing (equilibrium with the active set and no
    /// joint over its strength) or the displacements ran away
    /// ([`FailureStats::runaway`]). `flips` ([`Mechanics::flip_counters`]) counts each
    /// joint's changes over the passes of one call (zeros at its start); `stats`
    /// accumulates.
    pub fn failure_pass(
        &mut self,
        model: &BlockModel,
        settings: &FailureSettings,
        flips: &mut [u8],
        stats: &mut FailureStats,
    ) -> Result<bool, MechError> {
        let start = self.u.clone();
        let s = self.solve(model)?;
        stats.passes += 1;
        stats.cg_iterations += s.iterations;
        if self.u.iter().any(|x| x.abs() > settings.max_displacement) {
            stats.runaway = true;
            return Ok(true);
        }
        if settings.contact == ContactModel::WholeJoint {
            let through = self.passed_through(model);
            if !through.is_empty() {
                // Undone (module docs, "Faces passing through"): back to the pass's
                // start, where those joints were open, and they close.
                if crate::profile::pass_trace() {
                    eprintln!(
                        "pass: cg {} undone: {} open joints' faces passed through each other by more than a_max",
                        s.iterations,
                        through.len()
                    );
                }
                self.u = start;
                let mut changed = Vec::new();
                for j in through {
                    let insitu = self.joint_insitu(model, j);
                    let closed = close(&self.joint_state[j]);
                    self.scan_whole_joint(model, j, closed, &insitu, &mut flips[j], &mut changed);
                }
                return self.change_active_set(model, settings, stats, Vec::new(), changed);
            }
        }
        let (violators, changed, moved, by_toughness) =
            crate::profile::time(crate::profile::Part::Scan, || {
                self.scan(model, settings.contact, flips)
            });
        if crate::profile::pass_trace() {
            let slip = self
                .joint_state
                .iter()
                .filter(|x| matches!(x, JointState::Slip(_)))
                .count();
            eprintln!(
                "pass: cg {} ratio {:.2e}, {} over strength or toughness ({by_toughness} on a front), {} springs changed, {} sliding{}",
                s.iterations,
                s.ratio,
                violators.len(),
                changed.len(),
                slip,
                if moved { " (tractions moved)" } else { "" }
            );
        }
        if violators.is_empty() && changed.is_empty() {
            // A cohesive joint whose traction moved needs another solve.
            return Ok(!moved);
        }
        // Contact first (module docs): no joint breaks on a pass that found an open
        // joint closed (`joint_active` is still the solved pass's contact state).
        let penetrated = changed
            .iter()
            .any(|&j| self.solved_mask(j) & !self.contact_open[j] != 0);
        let violators = if penetrated { Vec::new() } else { violators };
        self.change_active_set(model, settings, stats, violators, changed)
    }

    /// The joints open as a whole in the last solve (no springs) whose faces passed
    /// through each other by more than the joint's largest aperture `a_max`: past the
    /// opening below which the law closes them ([`closing_opening`]).
    fn passed_through(&self, model: &BlockModel) -> Vec<usize> {
        (0..self.joint_state.len())
            .filter(|&j| {
                let JointState::Open(h) = &self.joint_state[j] else {
                    return false;
                };
                if self.joint_active[j] {
                    return false;
                }
                let prm = &self.joint_params[j];
                let touch = closing_opening(prm, h, &self.joint_insitu(model, j));
                touch - self.joint_kinematics(model, j).du_n > prm.a_max
            })
            .collect()
    }

    /// Re-evaluate the broken joints (their states follow the kinematics; the second list
    /// gets those whose springs change) and the cohesive ones, and list the intact joints
    /// over their strength or, on a front, their toughness. The flag: some cohesive
    /// traction moved by more than [`COHESIVE_TOLERANCE`]. The count: the violators on a
    /// front (over their toughness).
    fn scan(
        &mut self,
        model: &BlockModel,
        contact: ContactModel,
        flips: &mut [u8],
    ) -> (Violators, Vec<usize>, bool, usize) {
        let mut changed: Vec<usize> = Vec::new();
        let mut violators = Violators::new();
        let mut moved = false;
        let mut by_toughness = 0;
        let front = self.front_checks(model);
        for (j, flip) in flips.iter_mut().enumerate() {
            match self.joint_state[j] {
                JointState::Intact(_) if self.joint_params[j].fracture_energy.is_some() => {
                    moved |= self.scan_cohesive(model, j, flip, &mut changed, &mut violators);
                }
                JointState::Intact(_) => {
                    if let Some((mode, excess)) = self.intact_violation(model, j, &front) {
                        violators.push((excess, j, mode));
                        by_toughness += usize::from(front.get(&j).is_some_and(|f| f.excess >= 0.0));
                    }
                }
                // Held for the rest of the call.
                _ if *flip >= MAX_FLIPS => {}
                _ => self.scan_broken(model, contact, j, flip, &mut changed),
            }
        }
        (violators, changed, moved, by_toughness)
    }

    /// Re-evaluate broken joint `j` with the law at its mean kinematics, then as its
    /// contact model has it.
    fn scan_broken(
        &mut self,
        model: &BlockModel,
        contact: ContactModel,
        j: usize,
        flip: &mut u8,
        changed: &mut Vec<usize>,
    ) {
        let insitu = self.joint_insitu(model, j);
        let kin = self.joint_kinematics(model, j);
        let prm = &self.joint_params[j];
        let mean = update(
            prm,
            &self.joint_state[j],
            &insitu,
            &kin,
            self.joint_pressure[j],
        );
        match contact {
            ContactModel::WholeJoint => {
                self.scan_whole_joint(model, j, mean.state, &insitu, flip, changed)
            }
            ContactModel::PartlyOpen => {
                self.scan_partly_open(model, j, mean.state, &insitu, flip, changed)
            }
        }
    }

    /// Broken joint `j` opens and closes as a whole, to `new_state`, its law's state at
    /// its mean kinematics; held closed and frictionless at the flip limit.
    fn scan_whole_joint(
        &mut self,
        model: &BlockModel,
        j: usize,
        new_state: JointState,
        insitu: &InSitu,
        flip: &mut u8,
        changed: &mut Vec<usize>,
    ) {
        let mask = if is_open(&new_state) { 7 } else { 0 };
        if self.count_flip(j, &new_state, mask, flip, changed) {
            // Held closed (stick): its springs carry the (small) contact.
            self.joint_state[j] = close(&self.joint_state[j]);
            self.contact_open[j] = 0;
            self.hold_frictionless(model, j, insitu);
            return;
        }
        self.joint_state[j] = new_state;
        self.contact_open[j] = mask;
    }

    /// Broken joint `j`'s sub-contacts open on their own (`partly_open.rs`), from `mean`,
    /// its law's state at its mean kinematics; held with the union of its open sets at
    /// the flip limit.
    fn scan_partly_open(
        &mut self,
        model: &BlockModel,
        j: usize,
        mean: JointState,
        insitu: &InSitu,
        flip: &mut u8,
        changed: &mut Vec<usize>,
    ) {
        let kins = [0, 1, 2].map(|c| self.contact_kinematics(model, j, c));
        let (new_state, mask) = partly_open::contact_states(
            &self.joint_params[j],
            &self.joint_state[j],
            insitu,
            &kins,
            self.contact_pressure[j],
            mean,
        );
        let (new_state, mask) = if self.count_flip(j, &new_state, mask, flip, changed) {
            partly_open::held(&new_state, self.solved_mask(j), mask)
        } else {
            (new_state, mask)
        };
        self.joint_state[j] = new_state;
        self.contact_open[j] = mask;
    }

    /// Whether broken joint `j`'s springs change from those the last solve had to those of
    /// `new_state` with the open mask `mask`; if so, counts the change in `flip` and lists
    /// `j` in `changed`. Returns whether the joint is now to be held (its flips reached
    /// [`MAX_FLIPS`]). A joint held frictionless is stuck again once it has opened.
    fn count_flip(
        &mut self,
        j: usize,
        new_state: &JointState,
        mask: u8,
        flip: &mut u8,
        changed: &mut Vec<usize>,
    ) -> bool {
        if is_open(new_state) == self.springs_off(j) && mask == self.solved_mask(j) {
            return false;
        }
        *flip += 1;
        changed.push(j);
        if *flip >= MAX_FLIPS {
            return true;
        }
        if is_open(new_state) {
            self.held_ks[j] = 0.0;
            self.held_traction[j] = [0.0; 3];
        }
        false
    }

    /// Hold closed broken joint `j` frictionless: its normal springs carry the contact,
    /// its shear springs keep [`HELD_SHEAR_STIFFNESS`] `ks` and its in-situ shear
    /// traction is cancelled (`held_traction`), so it carries no shear but what that
    /// small stiffness gives (module docs, "Held joints").
    fn hold_frictionless(&mut self, model: &BlockModel, j: usize, insitu: &InSitu) {
        self.held_ks[j] = self.held_stiffness(j);
        self.held_traction[j] = from_frame(
            &model.joints[j].frame,
            0.0,
            [-insitu.tau0[0], -insitu.tau0[1]],
        );
    }

    /// Re-evaluate intact joint `j` with a softening law (`cohesive.rs`) on its mean
    /// kinematics. `violators` gets it at the end of the softening branch (tension) or
    /// when a sub-contact exceeds the shear strength while elastic; `changed` gets it
    /// when it becomes cohesive or stops being so (unless `flip` is at the limit: it is
    /// then held as it is). Returns whether its cohesive traction moved by more than
    /// [`COHESIVE_TOLERANCE`].
    fn scan_cohesive(
        &mut self,
        model: &BlockModel,
        j: usize,
        flip: &mut u8,
        changed: &mut Vec<usize>,
        violators: &mut Violators,
    ) -> bool {
        let shear = if self.cohesive.active[j] {
            None
        } else {
            match self.worst_contact(model, j) {
                Some((FailureMode::Shear, excess)) => Some(excess),
                _ => None,
            }
        };
        let insitu = self.joint_insitu(model, j);
        let kin = self.joint_kinematics(model, j);
        let outcome = self.cohesive.evaluate(
            j,
            &self.joint_params[j],
            &model.joints[j].frame,
            (&insitu, &kin, self.joint_pressure[j]),
            shear,
            *flip < MAX_FLIPS,
        );
        match outcome {
            Evaluated::Fails(excess, mode) => {
                violators.push((excess, j, mode));
                false
            }
            Evaluated::Held => false,
            Evaluated::State {
                state,
                changed: c,
                moved,
            } => {
                if c {
                    *flip += 1;
                    changed.push(j);
                }
                self.joint_state[j] = state;
                moved
            }
        }
    }

    /// Whether joint `j` has no springs now (open as a whole, or cohesive).
    fn springs_off(&self, j: usize) -> bool {
        !self.joint_active[j] || is_open(&self.joint_state[j])
    }

    /// Which sub-contacts of joint `j` the last solve had open (bit `c` for sub-contact
    /// `c`): 7 for a joint without springs (open as a whole, or cohesive), else the
    /// operator's mask.
    fn solved_mask(&self, j: usize) -> u8 {
        if self.joint_active[j] {
            self.op.contact_open[j]
        } else {
            7
        }
    }

    /// Break the worst violators and apply the new active set. Returns `Ok(false)`: the
    /// pass changed something.
    fn change_active_set(
        &mut self,
        model: &BlockModel,
        settings: &FailureSettings,
        stats: &mut FailureStats,
        mut violators: Violators,
        mut changed: Vec<usize>,
    ) -> Result<bool, MechError> {
        violators.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        let n = ((settings.break_fraction * violators.len() as f64).ceil() as usize)
            .clamp(1, violators.len().max(1));
        for &(_, j, mode) in violators.iter().take(n) {
            let insitu = self.joint_insitu(model, j);
            let kin = self.joint_kinematics(model, j);
            let r = break_joint(
                &self.joint_params[j],
                mode,
                &insitu,
                &kin,
                self.joint_pressure[j],
            );
            self.joint_state[j] = r.state;
            self.contact_open[j] = if is_open(&r.state) { 7 } else { 0 };
            self.cohesive.release(j);
            match mode {
                FailureMode::Tension => stats.broken_tension += 1,
                FailureMode::Shear => stats.broken_shear += 1,
            }
            changed.push(j);
        }
        match self.apply_active_set(model, &changed)? {
            CoarseChange::Refactored => stats.refactors += 1,
            CoarseChange::Updated => stats.coarse_updates += 1,
            CoarseChange::Kept => {}
        }
        Ok(false)
    }

    /// Make the springs of the joints in `changed` follow their states; rebuild the
    /// preconditioner. Returns what became of the coarse level.
    ///
    /// The coarse level is refactored when a joint that ties its nodes ([`Mechanics::tying`])
    /// closed (springs added) since it was factored, a joint was held or let go (its
    /// springs between groups changed), or a partly open joint's ties changed. When opened joints only split
    /// coarse nodes, the groups split off are appended to it as border functions
    /// ([`Coarse::updated`]; refactored instead when the border would exceed
    /// [`super::coarse::MAX_BORDER`] unknowns). Otherwise its matrix is unchanged, since
    /// the springs of joints inside a coarse node do not enter it.
    fn apply_active_set(
        &mut self,
        model: &BlockModel,
        changed: &[usize],
    ) -> Result<CoarseChange, MechError> {
        self.set_springs(model, changed);
        let tying = self.tying();
        let now = ties(&tying, &self.op.contact_open);
        let stiffer = tying.iter().zip(&self.coarse_active).any(|(a, c)| *a && !c)
            || self.held_change_separates(model, &now);
        // A partly open joint's ties and the weights of its open sub-contacts are in the
        // coarse matrix: any change of them refactors it (so that a resumed run, which
        // rebuilds the coarse level from its active set and the current open masks, has
        // the same one).
        let coarse = self.pre.coarse();
        let partly = now
            .iter()
            .zip(&coarse.ties)
            .any(|(&t, &c)| t != c && (is_partly_open(t) || is_partly_open(c)));
        let update = if stiffer || partly {
            Update::Refactor
        } else {
            crate::profile::time(crate::profile::Part::CoarseUpdate, || {
                coarse.updated(model, &self.op, &now)
            })
        };
        if crate::profile::pass_trace() {
            let why = match &update {
                Update::Refactor if stiffer => "refactored: a joint closed",
                Update::Refactor if partly => "refactored: a partly open joint's ties changed",
                Update::Refactor => "refactored: groups merged, border full or a pivot lost",
                Update::Updated(_) => "updated: border appended",
                Update::Same => "kept",
            };
            let border = match &update {
                Update::Updated(c) => c.border_unknowns(),
                _ => 0,
            };
            eprintln!("coarse: {why} ({border} border unknowns)");
        }
        match update {
            Update::Refactor => {
                self.refactor(model)?;
                Ok(CoarseChange::Refactored)
            }
            Update::Updated(c) => {
                self.pre
                    .refresh_blocks(&self.op, &changed_blocks(model, changed), Some(*c))?;
                Ok(CoarseChange::Updated)
            }
            Update::Same => {
                self.pre
                    .refresh_blocks(&self.op, &changed_blocks(model, changed), None)?;
                Ok(CoarseChange::Kept)
            }
        }
    }

    /// Refactor the coarse level if functions were appended to it since it was
    /// factored, so that it is again a function of the active set it was factored with
    /// (what a checkpoint stores). Called at the end of a break-and-resolve call and of
    /// a coupled step. Returns whether it refactored.
    pub fn consolidate(&mut self, model: &BlockModel) -> Result<bool, MechError> {
        if !self.pre.coarse().has_border() {
            return Ok(false);
        }
        self.refactor(model)?;
        Ok(true)
    }

    /// The sub-contact spring of joint `j` (N/m, 3 x 3), active or open; an active joint
    /// held frictionless has the shear stiffness `held_ks` in place of the elastic `ks`.
    fn spring(&self, model: &BlockModel, j: usize, active: bool) -> [f64; 9] {
        self.spring_with(model, j, active, self.held_ks[j])
    }

    /// The shear stiffness of joint `j` held frictionless, Pa/m.
    fn held_stiffness(&self, j: usize) -> f64 {
        HELD_SHEAR_STIFFNESS * self.joint_params[j].ks
    }

    /// [`Mechanics::spring`] with the held shear stiffness `held` (Pa/m, 0: not held).
    fn spring_with(&self, model: &BlockModel, j: usize, active: bool, held: f64) -> [f64; 9] {
        let jt = &model.joints[j];
        let prm = &self.joint_params[j];
        if !(active && held != 0.0) {
            return joint_spring(jt.frame.n, jt.area, prm.kn, prm.ks, active);
        }
        // The normal spring, plus (area/3) sum_pq k_pq e_p e_q^T over e = (s, t).
        let mut k = joint_spring(jt.frame.n, jt.area, prm.kn, 0.0, true);
        let ksl = [[held, 0.0], [0.0, held]];
        let e = [jt.frame.s, jt.frame.t];
        let w = jt.area / 3.0;
        for (a, row) in k.chunks_mut(3).enumerate() {
            for (b, v) in row.iter_mut().enumerate() {
                for (p, ep) in e.iter().enumerate() {
                    for (q, eq) in e.iter().enumerate() {
                        *v += w * ksl[p][q] * ep[a] * eq[b];
                    }
                }
            }
        }
        k
    }

    /// Whether a joint held or let go since the coarse level was factored separates
    /// coarse nodes of the grouping of the ties `now` ([`ties`]; its springs, changed,
    /// are then in the coarse matrix; inside a coarse node they cancel).
    fn held_change_separates(&self, model: &BlockModel, now: &[u8]) -> bool {
        let moved: Vec<usize> = (0..now.len())
            .filter(|&j| (self.held_ks[j] != 0.0) != self.coarse_held[j])
            .collect();
        if moved.is_empty() {
            return false;
        }
        let groups = Coarse::grouping(model, now);
        moved.iter().any(|&j| {
            model.joints[j]
                .contacts
                .iter()
                .any(|c| groups[c.nodes[0].idx()] != groups[c.nodes[1].idx()])
        })
    }

    /// The joints whose sub-contacts tie their nodes in the coarse level: the active
    /// ones but those held frictionless, whose soft shear the coarse level must
    /// represent (their springs join the groups they separate).
    fn tying(&self) -> Vec<bool> {
        self.joint_active
            .iter()
            .zip(&self.held_ks)
            .map(|(a, k)| *a && *k == 0.0)
            .collect()
    }

    /// Make the active flags and springs of the joints in `changed` follow their states.
    fn set_springs(&mut self, model: &BlockModel, changed: &[usize]) {
        for &j in changed {
            let active = !is_open(&self.joint_state[j]) && !self.cohesive.active[j];
            self.joint_active[j] = active;
            self.op.contact_open[j] = if active { self.contact_open[j] } else { 0 };
            self.op.joint_k[j] = self.spring(model, j, active);
        }
    }

    /// Refactor the coarse level and refresh the block-Jacobi factors.
    pub(super) fn refactor(&mut self, model: &BlockModel) -> Result<(), MechError> {
        let tying = self.tying();
        let coarse = crate::profile::time(crate::profile::Part::Coarse, || {
            Coarse::new(model, &self.op, &tying)
        })?;
        self.pre.refresh(&self.op, Some(coarse))?;
        self.coarse_active = tying;
        self.coarse_held = self.held_ks.iter().map(|k| *k != 0.0).collect();
        Ok(())
    }
}
