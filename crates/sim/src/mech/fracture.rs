//! Joint failure: the break-and-resolve loop and the active set of broken joints
//! (GEOS's hydrofracture solver does the same).
//!
//! A pass solves the linear problem with the current active set, then
//! 1. re-evaluates every broken joint with the joint law (`joint::update` from its
//!    committed state): an open joint whose gap has closed gets its springs back, a closed
//!    one pulled into tension opens (no springs, traction `-p n`);
//! 2. checks every intact joint's strength (`joint::strength_check`, on the mean relative
//!    displacement of its sub-contacts) and breaks the worst violators: at most
//!    `break_fraction` of them per pass, at least one, in their failing mode
//!    (`joint::break_joint`), the worst first (ties by joint id, so the order is
//!    deterministic).
//!
//! **Contact first.** Step 2 breaks no joint on a pass where step 1 found an open joint
//! closed: such a pass is re-solved with the new contacts first. Its displacements had
//! faces passing through each other, and a block whose joints have all opened is held
//! only by the open joints' residual springs ([`super::operator::OPEN_STIFFNESS`]), so
//! the pressure difference between its faces can move it by centimetres, or metres,
//! through the neighbours it would touch. The intact joints checked on that state were
//! found over their strength by the thousand, and breaking them all at once took the
//! small model of `examples/sensitivity` with a 2 s shut-in to a network of 20,000
//! broken joints in one step, or to a failure that did not settle in 60 passes
//! (measured, `BLOCKFRAC_TRACE_PASSES=1`). A closed joint found in tension (closed to
//! open) does not defer the breaks: its pass carried too much contact, which unloads
//! the intact joints rather than overloading them. Deferring on every contact change
//! was measured too: the shut-in ran through as well, but the radial fracture of
//! `verification::propagation` grew 26 to 27 % long, against 21 % with only the
//! closures deferred, as before the change. Putting back, on such a pass, the joints it
//! found opening (closures only, then the rest) was worse: 3,582 joints broke in one
//! step of that shut-in.
//!
//! It stops when a pass changes nothing. [`Mechanics::failure_pass`] is one pass, for a
//! caller that interleaves the passes with other work (the coupled step re-solves the
//! flow between them). A change of the active set rebuilds the block
//! springs of the joints concerned; the coarse level is refactored only when the grouping
//! of block nodes into coarse nodes changes (an opened joint splits a vertex), otherwise
//! the coarse matrix is the same and its factor is kept.
//!
//! **Held joints.** A broken joint that flips between open and closed [`MAX_FLIPS`]
//! times in one call is held closed for the rest of it (the active set cycles: closed,
//! its springs pull; open, its faces pass through each other), and, while slip is not
//! iterated, frictionless: normal springs, [`SLIP_STIFFNESS`] `ks` in shear, no
//! in-situ shear traction ([`Mechanics::hold_frictionless`]); it stays frictionless until
//! it opens. Held with its stick springs, as before, such joints carried whatever the
//! solve put on them: on the small model of `examples/sensitivity` after breakdown, 30
//! to 120 joints (278 in one step) were held at the end of every accepted step, 80 to
//! 90 % of them opened by the law, with up to 1,322 MPa of tension on their springs (the
//! worst per step 46 to 1,322 MPa), and releasing them in the next step's passes set off
//! the cascades that stopped a shut-in of 0.3 s at t = 4.7968 s. Held frictionless, the
//! worst tension per step is 27 to 61 MPa and that shut-in runs through. Two other
//! holds were measured and not kept: holding the joint in its law's state (open), which
//! cascaded at t = 4.19 s of the injection (4,000 to 5,000 joints over their strength);
//! and restarting a reclosing joint's shear springs from the faces' position at the
//! start of the call (the law's shear reference), which cascaded at t = 4.78 s (5,600 to
//! 8,100 springs changing a pass).
//!
//! **Softening** ([`crate::joint::JointParams::fracture_energy`]). An intact joint with
//! the bilinear softening law is evaluated on its mean kinematics (one integration point:
//! its cohesive traction is uniform over it). While its opening `delta` is below the
//! peak `T/kn` it carries its elastic springs (and fails in shear as a brittle joint).
//! Past the peak, and while it opens (`delta > 0`), it is *cohesive*: its springs are
//! taken off, as an open joint's, and its law's traction at the last solve's opening
//! (the softening branch, or the damaged secant towards the origin below the largest
//! opening) acts on its faces as a load, with the fluid pressure in the joint (a joint
//! past its peak is cracked, `joint::is_cracked`, and conducts where only cracks do: the
//! fluid enters the cohesive zone). Each pass solves with the tractions of
//! the previous one; the pass is settled when, besides no joint changing, no cohesive
//! traction moved by [`COHESIVE_TOLERANCE`] `T`. This fixed point contracts when the
//! cohesive zone spans several blocks (the softening slope `T^2 / (2 G_f)` is then small
//! against the blocks' stiffness over the zone), which is also when the law is
//! mesh-objective; the damage the passes evaluate from is the one committed at the start
//! of the call. A cohesive joint that closes (`delta <= 0`) gets its springs back
//! (elastic contact); one whose opening reaches `delta_c = 2 G_f / T` breaks in tension.
//! The cohesive joint carries no shear (its shear springs go with the normal ones): the
//! law keeps `ks`, but the fracture it is for opens in mode I. Checked against the radial
//! fracture's toughness vertex (`verification::propagation`).
//!
//! Limitation: by default a closed broken joint is solved with its elastic springs
//! (stick): its Coulomb slip is not iterated. Tried first: the slip as a load on the elastic
//! springs (initial stiffness), iterated by the passes until no traction moves by 10 kPa.
//! On the small model to breakdown at sigma_H = 40 MPa it gave the same breakdown (36.216
//! against 36.288 MPa) in 1,003 passes and 5,547 CG iterations, against 126 and 1,028:
//! the slip needs a tangent stiffness in the operator, not a load.
//!
//! **Slip (experimental, [`FailureSettings::coulomb_slip`], off by default).** Every pass
//! evaluates each broken joint's law from its state at the start of the call (the
//! committed state, as a return mapping must; from the previous iterate instead, the
//! slip direction of a wall joint flipped from pass to pass). A closed broken joint
//! carries its springs with the shear part replaced, while it slides, by the symmetric
//! part of its law's consistent tangent plus [`SLIP_STIFFNESS`] `ks`, and a traction
//! (`joint_extra`) that makes the springs' traction at the current displacement the
//! law's: the plastic slip and dilation of its history when stuck, the sliding traction
//! when sliding, under-relaxed by [`SLIP_RELAXATION`]. A pass is settled when, besides
//! no joint changing, no sliding joint's traction moved by [`SLIP_TOLERANCE`]. The
//! coarse level ties the nodes of sliding joints as of any closed one. Measured
//! (`tests/slip.rs`): the small borehole broken out in shear at excavation carries a
//! shear traction at most 3.4 kPa over its friction on the closed broken joints, against
//! 6.3 MPa over with the joints stuck. Not yet usable on a propagation run: on the small
//! model of `examples/sensitivity` (`coulomb_slip = true` in `[solver]`) the first
//! steps after breakdown took 7 to 13 passes against 4 to 5 stuck, and the step after
//! t = 3.70 s went from 81 joints over their strength in one pass to 7,522 in the next
//! and 9,000 sliding joints with 1,000 to 2,000 CG iterations a pass: a block held by
//! sliding joints on every side is nearly a mechanism, and a slip increment per pass
//! would need a bound.
//!
//! **Partly open joints ([`FailureSettings::partly_open`], off by default; on in the
//! radial viscosity-vertex case).** By default a broken joint opens and closes as a
//! whole, on its mean kinematics, loaded by the mean of its knots' pressures
//! (ARCHITECTURE.md, "Flow", the fluid front one joint wide). With the setting, and
//! slip not iterated:
//! - each sub-contact of a broken joint is evaluated with the law on its own relative
//!   displacement and pressure and opens on its own: its spring is the residual
//!   [`super::operator::OPEN_STIFFNESS`] one (the operator's `contact_open` mask) and its
//!   third of the faces carries only its pressure. The joint's state is `Open` when all
//!   three are, closed otherwise, with the history of the law at the mean kinematics
//!   and, once a sub-contact has opened, no residual strength;
//! - the coupling loads each sub-contact of a cracked joint with its own knot's
//!   pressure ([`crate::mech::Mechanics::set_contact_pressures`]), stores at each knot
//!   the hydraulic aperture of the sub-contact there (the volume that knot's pressure
//!   works on; `crate::flow::FlowSolver::set_apertures_at_knots`), and gives a closed
//!   sub-contact of a partly open joint its spring's split storage;
//! - a joint whose open set cycles ([`MAX_FLIPS`] changes) is held with every
//!   sub-contact open that was open on either side of its last change. Held closed, as
//!   a whole joint is, the cycling rim joints of the test below were left with up to
//!   1.0 MPa of tension in their springs; held so, none was;
//! - the coarse level ties the nodes of a partly open joint's closed sub-contacts only,
//!   and joins the groups its open ones separate by their residual springs, as the
//!   operator weighs them ([`super::coarse::ties`]); any change of a partly open
//!   joint's open set refactors it. Tying the whole joint, as a closed one, took 74 CG
//!   iterations per contact pass on the radial viscosity case (50 mm) against 14 so,
//!   and the run 270 s against 56 s, started side by side.
//!
//! Measured. The contact test (`verification::propagation`,
//! `sub_contacts_open_and_close_on_their_own`): a pre-broken penny under graded knot
//! pressures has 26 partly open joints and no sub-contact against its state (to 10 kPa),
//! against 30 sub-contacts, with up to 0.37 MPa of tension, with whole joints. The radial
//! viscosity-vertex case on 50 mm (probes, with the setting on): the fracture propagates
//! at `a0` = 0.1 um, where with whole joints it stops at the notch. Counted by the
//! paper's criterion (any opening) it is longer than with whole joints (at 10 s R is
//! 0.535 m against 0.483 m, the vertex 0.400 m, with `a0` = 1 um): the partly open
//! joints on the front open by nanometres over their whole area. Counted as the joints
//! opened by more than `a0` (`Case::front_opening`), R at 10 s is +17.4, +12.2 and
//! +10.7 % on 50, 30 and 20 mm with 0.25 um (+20.8 and +19.5 % on 50 and 30 mm with
//! whole joints and 1 um): its error falls with the mesh, and the radial viscosity and
//! KGD cases run so, their fractures counted by sub-contact (`Case::fracture_area`,
//! `verification/propagation/README.md`). A run stopped while joints are partly open
//! resumes bit for bit (`a_resumed_partly_open_run_repeats_the_uninterrupted_one`). It
//! stays off by default: the reference XLOT case and the other verification cases were
//! calibrated with whole joints.

use std::sync::Arc;

use crate::checkpoint::{check_len, CheckpointError, Reader, Writer};
use crate::joint::{
    break_joint, intact_trial, is_cracked, normal_opening, strength_check, update, BrokenHistory,
    FailureMode, InSitu, IntactHistory, JointParams, JointState, Kinematics, Response,
};
use crate::model::BlockModel;

use super::coarse::{ties, Coarse};
use super::operator::{is_partly_open, joint_spring};
use super::{MechError, Mechanics};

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
    /// Whether the Coulomb slip of closed broken joints is iterated (module docs,
    /// "Slip"); `false`: they stick, elastic in shear.
    pub coulomb_slip: bool,
    /// Whether a broken joint opens and closes per sub-contact, each loaded by its own
    /// knot's pressure (module docs, "Partly open joints"); `false`: as a whole, under
    /// the mean of its knots' pressures. Only without slip iteration.
    pub partly_open: bool,
}

impl Default for FailureSettings {
    fn default() -> Self {
        FailureSettings {
            max_passes: 500,
            break_fraction: 0.1,
            max_displacement: f64::INFINITY,
            coulomb_slip: false,
            partly_open: false,
        }
    }
}

impl FailureSettings {
    /// The settings of the coupled run (`blockfrac run`, and the coupled tests):
    /// - every violator of a pass breaks (`break_fraction` 1), as every overstressed
    ///   contact fails in the same explicit step in 3DEC. Measured against a quarter per
    ///   pass: the same breakdown (36.229 against 36.225 MPa, small model at sigma_H =
    ///   40) and the same calibrated T_j, with about half the solves per step on the
    ///   reference model;
    /// - at most 60 passes per call: a step whose failure does not settle in them is cut
    ///   (a smaller step breaks fewer joints at once);
    /// - every pass solved to the full tolerance. Passes solved to a loose tolerance (1e-4)
    ///   while the active set changes, then confirmed at the full one, were tried on the
    ///   small model: to breakdown at sigma_H = 40 MPa, 1,110 CG iterations in 141
    ///   passes against 2,161 in 93, and the same breakdown (36.282 against 36.286 MPa).
    ///   But the joints they break on the less accurate stresses change the fracture's
    ///   path: with sigma_H at 60 deg the mean normal came out 10.2 deg from sigma_h,
    ///   against 4.1 at the full tolerance; so they were removed.
    pub fn coupled() -> FailureSettings {
        FailureSettings {
            max_passes: 60,
            break_fraction: 1.0,
            max_displacement: f64::INFINITY,
            coulomb_slip: false,
            partly_open: false,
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
    /// Whether the call stopped because a displacement exceeded
    /// [`FailureSettings::max_displacement`] (the state is then not an equilibrium).
    pub runaway: bool,
}

/// Open/closed changes of one broken joint within one call after which it is held
/// closed: an active set can cycle when a joint's gap is near zero (closing it makes it
/// pull, opening it makes it push); holding it closed ends the cycle with the joint in
/// contact, frictionless while slip is not iterated (module docs, "Held joints").
pub const MAX_FLIPS: u8 = 3;

/// Change of a cohesive joint's traction between two passes, as a fraction of its
/// tensile strength `T`, below which the pass counts it as unchanged (module docs,
/// "Softening").
pub const COHESIVE_TOLERANCE: f64 = 1e-2;

/// Fraction of its elastic shear stiffness that a closed broken joint sliding on its
/// Coulomb surface gets on top of its law's tangent while slip is iterated
/// ([`FailureSettings::coulomb_slip`]): the tangent is zero along the slip, and this
/// keeps the joint's faces from being a mechanism along it.
pub const SLIP_STIFFNESS: f64 = 1e-3;

/// Relaxation of a sliding joint's slip traction from one pass to the next: without it
/// the traction of a joint at the wall alternated between two values from pass to pass
/// (the tangent leaves out the friction's dependence on the normal stress, which the
/// symmetric operator cannot carry).
pub const SLIP_RELAXATION: f64 = 0.5;

/// Change of a joint's slip traction (Pa, vector norm) between two passes below which the
/// pass counts it as unchanged.
pub const SLIP_TOLERANCE: f64 = 1e4;

/// How a joint's springs are set: open (residual), closed and elastic (intact, stick),
/// closed and sliding (the shear springs at the sliding stiffness,
/// [`Mechanics::set_slip_stiffness`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum SpringKind {
    Open,
    Closed,
    Sliding,
}

/// A broken joint's state made closed (stick), keeping its history.
fn close(state: &JointState) -> JointState {
    match state {
        JointState::Open(h) | JointState::Slip(h) | JointState::Stick(h) => JointState::Stick(*h),
        s => *s,
    }
}

/// A copy of the mechanical state that a step may change: displacements, joint states,
/// active set, joint pressures and the applied forces ([`Mechanics::snapshot`]).
#[derive(Clone, Debug)]
pub struct MechSnapshot {
    u: Vec<f64>,
    state: Vec<JointState>,
    active: Vec<bool>,
    pressure: Vec<f64>,
    well: Option<f64>,
    f_ext: Vec<f64>,
    coarse: Arc<Coarse>,
    coarse_active: Vec<bool>,
    extra: Vec<[f64; 3]>,
    slip_k: Vec<[f64; 3]>,
    cohesive: Vec<bool>,
    contact_pressure: Vec<[f64; 3]>,
    contact_open: Vec<u8>,
}

impl Mechanics {
    /// A copy of the state a step may change.
    pub fn snapshot(&self) -> MechSnapshot {
        MechSnapshot {
            u: self.u.clone(),
            state: self.joint_state.clone(),
            active: self.joint_active.clone(),
            pressure: self.joint_pressure.clone(),
            well: self.well,
            f_ext: self.f_ext.clone(),
            coarse: self.pre.shared_coarse(),
            coarse_active: self.coarse_active.clone(),
            extra: self.joint_extra.clone(),
            slip_k: self.joint_slip_k.clone(),
            cohesive: self.joint_cohesive.clone(),
            contact_pressure: self.contact_pressure.clone(),
            contact_open: self.contact_open.clone(),
        }
    }

    /// Go back to a snapshot: the springs of the joints whose active flag differs and
    /// the block-Jacobi factors are rebuilt, and the snapshot's coarse level is put back
    /// as it was (not refactored).
    pub fn restore(&mut self, model: &BlockModel, s: &MechSnapshot) -> Result<(), MechError> {
        let changed: Vec<usize> = (0..s.active.len())
            .filter(|&j| {
                let then = if s.active[j] {
                    self.spring_kind_of(&s.state[j])
                } else {
                    SpringKind::Open
                };
                let mask = if s.active[j] { s.contact_open[j] } else { 0 };
                then != self.spring_kind(j)
                    || s.slip_k[j] != self.joint_slip_k[j]
                    || mask != self.op.contact_open[j]
            })
            .collect();
        self.contact_open.clone_from(&s.contact_open);
        self.contact_pressure.clone_from(&s.contact_pressure);
        self.joint_cohesive.clone_from(&s.cohesive);
        self.u.clone_from(&s.u);
        self.joint_state.clone_from(&s.state);
        self.joint_extra.clone_from(&s.extra);
        self.joint_slip_k.clone_from(&s.slip_k);
        self.joint_pressure.clone_from(&s.pressure);
        self.well = s.well;
        self.f_ext.clone_from(&s.f_ext);
        if !changed.is_empty() {
            self.set_springs(model, &changed);
            self.pre.refresh(&self.op, None)?;
        }
        self.pre.set_coarse(Arc::clone(&s.coarse));
        self.coarse_active.clone_from(&s.coarse_active);
        Ok(())
    }

    /// Append the state a run carries from step to step to a checkpoint: displacements,
    /// joint states with their histories, joint and well pressures, the applied forces,
    /// the joints' traction offsets and shear stiffnesses (slip, held and cohesive joints)
    /// and which joints are cohesive, and the active set the coarse level was factored
    /// with. (The active set itself is not written: a joint carries its springs unless
    /// its state is open or it is cohesive. Nor is the
    /// preconditioner: its coarse matrix is a function of the active set it was factored
    /// with, since the springs of active joints inside a coarse node do not enter it,
    /// those of open joints are their residual springs and the casing's are fixed, so
    /// [`Mechanics::resume`] rebuilds the same one and the resumed solves repeat the
    /// uninterrupted ones bit for bit.)
    pub fn checkpoint(&self, w: &mut Writer) {
        w.f64s(&self.u);
        w.usize(self.joint_state.len());
        for s in &self.joint_state {
            s.encode(w);
        }
        w.f64s(&self.joint_pressure);
        w.bool(self.well.is_some());
        w.f64(self.well.unwrap_or(0.0));
        w.f64s(&self.f_ext);
        w.bools(&self.coarse_active);
        // The joints' traction offsets and shear stiffnesses (the slip tractions and
        // sliding stiffnesses while slip is iterated, the frictionless springs of held
        // joints, the cohesive tractions) and which joints are cohesive.
        w.bool(self.coulomb_slip);
        let extra: Vec<f64> = self.joint_extra.iter().flatten().copied().collect();
        w.f64s(&extra);
        let k: Vec<f64> = self.joint_slip_k.iter().flatten().copied().collect();
        w.f64s(&k);
        w.bools(&self.joint_cohesive);
        let p: Vec<f64> = self.contact_pressure.iter().flatten().copied().collect();
        w.f64s(&p);
        w.usize(self.contact_open.len());
        w.raw(&self.contact_open);
    }

    /// Continue from a checkpoint written by [`Mechanics::checkpoint`]. `self` must be
    /// set up as the checkpointed mechanics was (the same model, joint parameters and
    /// casing: the same case through the same stages); a checkpoint of another model is
    /// refused by its vector lengths.
    pub fn resume(&mut self, model: &BlockModel, r: &mut Reader) -> Result<(), MechError> {
        let u = r.f64s("displacements")?;
        check_len(&u, self.u.len(), "displacements")?;
        let n = r.usize("joint states")?;
        if n != self.joint_state.len() {
            return Err(CheckpointError::Length {
                what: "joint states",
                found: n,
                expected: self.joint_state.len(),
            }
            .into());
        }
        let state = (0..n)
            .map(|_| JointState::decode(r))
            .collect::<Result<Vec<_>, _>>()?;
        let pressure = r.f64s("joint pressures")?;
        check_len(&pressure, n, "joint pressures")?;
        let has_well = r.bool("well pressure")?;
        let well = r.f64("well pressure")?;
        let f_ext = r.f64s("applied forces")?;
        check_len(&f_ext, self.u.len(), "applied forces")?;
        let coarse_active = r.bools("coarse active set")?;
        check_len(&coarse_active, n, "coarse active set")?;
        let slip = r.bool("coulomb slip")?;
        let extra = r.f64s("joint traction offsets")?;
        check_len(&extra, 3 * n, "joint traction offsets")?;
        let k = r.f64s("joint shear stiffnesses")?;
        check_len(&k, 3 * n, "joint shear stiffnesses")?;
        let cohesive = r.bools("cohesive joints")?;
        check_len(&cohesive, n, "cohesive joints")?;
        let cp = r.f64s("sub-contact pressures")?;
        check_len(&cp, 3 * n, "sub-contact pressures")?;
        let m = r.usize("open sub-contacts")?;
        if m != n {
            return Err(CheckpointError::Length {
                what: "open sub-contacts",
                found: m,
                expected: n,
            }
            .into());
        }
        let open = r.raw(n, "open sub-contacts")?.to_vec();
        if let Some(j) = open.iter().position(|&b| b > 7) {
            return Err(CheckpointError::Invalid {
                what: "open sub-contacts",
                reason: format!("joint {j}: mask {}", open[j]),
            }
            .into());
        }
        self.contact_pressure = cp.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
        self.contact_open = open;
        self.coulomb_slip = slip;
        self.joint_extra = extra.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
        self.joint_slip_k = k.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
        self.joint_cohesive = cohesive;
        self.joint_state = state;
        let all: Vec<usize> = (0..n).collect();
        self.set_springs(model, &all);
        let springs: Vec<[f64; 9]> = (0..n)
            .map(|j| self.spring(model, j, coarse_active[j]))
            .collect();
        let coarse = Coarse::with_springs(
            model,
            &self.op,
            &springs,
            &ties(&coarse_active, &self.op.contact_open),
        )?;
        self.pre.refresh(&self.op, Some(coarse))?;
        self.coarse_active = coarse_active;
        self.u = u;
        self.joint_pressure = pressure;
        self.well = has_well.then_some(well);
        self.f_ext = f_ext;
        Ok(())
    }

    /// The worst strength violation of intact joint `j` over its three sub-contacts
    /// (mode and excess, Pa), `None` if none exceeds its strength (or the joint is
    /// broken). A joint fails when its most loaded sub-contact does, as 3DEC's
    /// sub-contacts fail: the sub-contact at a vertex on the borehole wall carries the
    /// wall's stress concentration, which the mean over the joint would dilute by the
    /// steep stress gradient across the first layer of blocks (measured: wellbore
    /// breakdown about 10 % above Hubbert-Willis with the mean).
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

    /// Whether any intact joint exceeds its strength at the current displacement, or one
    /// with a softening law has gone past its peak (module docs, "Softening").
    pub fn any_violation(&self, model: &BlockModel) -> bool {
        (0..model.joints.len())
            .any(|j| self.worst_contact(model, j).is_some() || self.past_peak(model, j))
    }

    /// Whether intact joint `j` has a softening law and its mean opening is past the
    /// peak, `delta > T / kn`.
    fn past_peak(&self, model: &BlockModel, j: usize) -> bool {
        let prm = &self.joint_params[j];
        if prm.fracture_energy.is_none() || self.joint_state[j].is_broken() {
            return false;
        }
        let opening = normal_opening(
            prm,
            &self.joint_insitu(model, j),
            &self.joint_kinematics(model, j),
        );
        opening > prm.softening_peak_opening()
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
    /// ([`FailureStats::runaway`]). `flips` ([`Mechanics::flip_counters`]) counts each joint's open/closed changes, and each casing support's, over
    /// the passes of one call (zeros at its start); `stats` accumulates.
    pub fn failure_pass(
        &mut self,
        model: &BlockModel,
        settings: &FailureSettings,
        flips: &mut [u8],
        stats: &mut FailureStats,
    ) -> Result<bool, MechError> {
        if settings.coulomb_slip != self.coulomb_slip {
            self.set_coulomb_slip(model, settings.coulomb_slip)?;
        }
        self.partly_open = settings.partly_open && !settings.coulomb_slip;
        let s = self.solve(model)?;
        stats.passes += 1;
        stats.cg_iterations += s.iterations;
        if self.u.iter().any(|x| x.abs() > settings.max_displacement) {
            stats.runaway = true;
            return Ok(true);
        }
        let (violators, mut changed, sliding, restiffen) =
            crate::profile::time(crate::profile::Part::Scan, || self.scan(model, flips));
        if crate::profile::pass_trace() {
            let slip = self
                .joint_state
                .iter()
                .filter(|x| matches!(x, JointState::Slip(_)))
                .count();
            eprintln!(
                "pass: cg {} ratio {:.2e}, {} over strength, {} springs changed, {} sliding{}",
                s.iterations,
                s.ratio,
                violators.len(),
                changed.len(),
                slip,
                if sliding { " (tractions moved)" } else { "" }
            );
        }
        if violators.is_empty() && changed.is_empty() {
            // The sliding joints' springs follow their new tangent (their slip
            // tractions are offsets from it); a sliding joint whose traction moved needs
            // another solve.
            if !restiffen.is_empty() {
                self.set_springs(model, &restiffen);
                self.pre.refresh(&self.op, None)?;
            }
            return Ok(!sliding);
        }
        // Contact first (module docs): no joint breaks on a pass that found an open
        // joint closed (`joint_active` is still the solved pass's contact state).
        let penetrated = changed
            .iter()
            .any(|&j| self.solved_mask(j) & !self.contact_open[j] != 0);
        let violators = if penetrated { Vec::new() } else { violators };
        changed.extend(restiffen);
        self.change_active_set(model, settings, stats, violators, changed)
    }

    /// Re-evaluate the broken joints (their states follow the kinematics; `changed` gets
    /// those whose springs change: open/closed, and stick/slip when slip is iterated)
    /// and list the intact joints over their strength (excess, joint, mode). The flag:
    /// some sliding joint's traction moved by more than [`SLIP_TOLERANCE`]; the last list:
    /// the joints that go on sliding, whose springs follow their tangent.
    #[allow(clippy::type_complexity)]
    fn scan(
        &mut self,
        model: &BlockModel,
        flips: &mut [u8],
    ) -> (Vec<(f64, usize, FailureMode)>, Vec<usize>, bool, Vec<usize>) {
        let mut changed: Vec<usize> = Vec::new();
        let mut restiffen: Vec<usize> = Vec::new();
        let mut violators: Vec<(f64, usize, FailureMode)> = Vec::new();
        let mut sliding = false;
        for (j, flip) in flips.iter_mut().enumerate() {
            match &self.joint_state[j] {
                JointState::Intact(_) if self.joint_params[j].fracture_energy.is_some() => {
                    sliding |= self.scan_cohesive(model, j, flip, &mut changed, &mut violators);
                }
                JointState::Intact(_) => {
                    if let Some((mode, excess)) = self.worst_contact(model, j) {
                        violators.push((excess, j, mode));
                    }
                }
                state => {
                    if *flip >= MAX_FLIPS {
                        continue;
                    }
                    // The mean kinematics only for broken joints: intact ones are
                    // checked per sub-contact above.
                    let insitu = self.joint_insitu(model, j);
                    let kin = self.joint_kinematics(model, j);
                    let p = self.joint_pressure[j];
                    let prm = &self.joint_params[j];
                    let base = if self.coulomb_slip {
                        &self.joint_committed[j]
                    } else {
                        state
                    };
                    let r = update(prm, base, &insitu, &kin, p);
                    let (new_state, mask) = if !self.partly_open {
                        let m = if matches!(r.state, JointState::Open(_)) {
                            7
                        } else {
                            0
                        };
                        (r.state, m)
                    } else {
                        self.contact_states(model, j, base, &insitu, r.state)
                    };
                    let before = self.spring_kind(j);
                    let was_sliding = before == SpringKind::Sliding;
                    if self.spring_kind_of(&new_state) != before || mask != self.solved_mask(j) {
                        *flip += 1;
                        if *flip >= MAX_FLIPS && self.partly_open {
                            // Held with every sub-contact open that was open on either
                            // side of its last flip (module docs, "Partly open joints").
                            let m = self.solved_mask(j) | mask;
                            let (st, m) = self.contact_states_masked(&new_state, m);
                            self.joint_state[j] = st;
                            self.contact_open[j] = m;
                            changed.push(j);
                            continue;
                        }
                        if *flip >= MAX_FLIPS {
                            // Held closed (stick): its springs carry the (small) contact.
                            self.joint_state[j] = close(&self.joint_state[j]);
                            self.contact_open[j] = 0;
                            if self.spring_kind(j) != before || self.op.contact_open[j] != 0 {
                                changed.push(j);
                            }
                            if self.coulomb_slip {
                                self.joint_slip_k[j] = [0.0; 3];
                                self.joint_extra[j] = self.stick_offset(model, j);
                            } else {
                                self.hold_frictionless(model, j, &insitu);
                                if changed.last() != Some(&j) {
                                    changed.push(j);
                                }
                            }
                            continue;
                        }
                        changed.push(j);
                        if !self.coulomb_slip && self.spring_kind_of(&new_state) == SpringKind::Open
                        {
                            // A joint held frictionless is stuck again once it has opened.
                            self.joint_slip_k[j] = [0.0; 3];
                            self.joint_extra[j] = [0.0; 3];
                        }
                    }
                    self.joint_state[j] = new_state;
                    self.contact_open[j] = mask;
                    if self.coulomb_slip {
                        if self.set_slip_stiffness(j, &r) && changed.last() != Some(&j) {
                            changed.push(j);
                        } else if self.joint_slip_k[j] != [0.0; 3] {
                            restiffen.push(j);
                        }
                        let slides = matches!(r.state, JointState::Slip(_));
                        let mut e = self.law_offset(model, j, &r, &kin);
                        let d = [0, 1, 2].map(|a| e[a] - self.joint_extra[j][a]);
                        if slides && was_sliding {
                            // Under-relaxed while it goes on sliding (module docs).
                            e = [0, 1, 2].map(|a| self.joint_extra[j][a] + SLIP_RELAXATION * d[a]);
                        }
                        sliding |= slides
                            && (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() > SLIP_TOLERANCE;
                        self.joint_extra[j] = e;
                    }
                }
            }
        }
        (violators, changed, sliding, restiffen)
    }

    /// Re-evaluate intact joint `j` with a softening law (module docs, "Softening") on
    /// its mean kinematics: past its peak and opening it is cohesive (no springs; its
    /// law's traction at the solved opening, from the damage committed at the call's
    /// start, is a load); otherwise it carries its elastic springs. `changed` gets it if
    /// that changes; `violators` gets it at the end of the softening branch (tension) or
    /// when a sub-contact exceeds the shear strength while elastic. Returns whether its
    /// cohesive traction moved by more than [`COHESIVE_TOLERANCE`].
    fn scan_cohesive(
        &mut self,
        model: &BlockModel,
        j: usize,
        flip: &mut u8,
        changed: &mut Vec<usize>,
        violators: &mut Vec<(f64, usize, FailureMode)>,
    ) -> bool {
        let prm = &self.joint_params[j];
        let insitu = self.joint_insitu(model, j);
        let kin = self.joint_kinematics(model, j);
        let delta = normal_opening(prm, &insitu, &kin);
        let (d0, t) = (prm.softening_peak_opening(), prm.tensile_strength);
        let dc = prm.softening_final_opening().unwrap_or(f64::INFINITY);
        if delta >= dc {
            violators.push((t * (delta - dc) / (dc - d0), j, FailureMode::Tension));
            return false;
        }
        if !self.joint_cohesive[j] {
            if let Some((FailureMode::Shear, excess)) = self.worst_contact(model, j) {
                violators.push((excess, j, FailureMode::Shear));
                return false;
            }
        }
        let hist = IntactHistory {
            max_opening: self.committed_opening[j],
        };
        let r = intact_trial(prm, &hist, &insitu, &kin, self.joint_pressure[j]);
        let cohesive = is_cracked(prm, &r.state) && delta > 0.0;
        let was = self.joint_cohesive[j];
        if cohesive != was {
            if *flip >= MAX_FLIPS {
                // Held as it is for the rest of the call (an active set that cycles).
                return false;
            }
            *flip += 1;
            self.joint_cohesive[j] = cohesive;
            changed.push(j);
        }
        self.joint_state[j] = r.state;
        if !cohesive {
            self.joint_extra[j] = [0.0; 3];
            return false;
        }
        // The law's traction, tension-positive on `blocks[0]`'s face.
        let target = self.frame_to_global(model, j, -r.sigma_n_eff, [0.0; 2]);
        let d = [0, 1, 2].map(|a| target[a] - self.joint_extra[j][a]);
        self.joint_extra[j] = target;
        was && (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() > COHESIVE_TOLERANCE * t
    }

    /// Hold closed broken joint `j` (at the [`MAX_FLIPS`] limit, slip not iterated)
    /// frictionless: its normal springs carry the contact, its shear springs keep
    /// [`SLIP_STIFFNESS`] `ks` (no mechanism) and its in-situ shear traction is taken off
    /// (`joint_extra`), so it carries no shear but what that small stiffness gives. It
    /// stays so, closed, until it opens (module docs, "Held joints").
    fn hold_frictionless(&mut self, model: &BlockModel, j: usize, insitu: &InSitu) {
        let e = SLIP_STIFFNESS * self.joint_params[j].ks;
        self.joint_slip_k[j] = [e, 0.0, e];
        self.joint_extra[j] =
            self.frame_to_global(model, j, 0.0, [-insitu.tau0[0], -insitu.tau0[1]]);
    }

    /// Set joint `j`'s sliding shear stiffness from its law's response `r`: the
    /// symmetric part of its consistent tangent `d tau / d du_s` plus [`SLIP_STIFFNESS`]
    /// `ks` (so that the joint is no mechanism along the slip), or zero unless it slides.
    /// Returns whether it started or stopped sliding.
    fn set_slip_stiffness(&mut self, j: usize, r: &Response) -> bool {
        let old = self.joint_slip_k[j];
        let new = if self.spring_kind_of(&r.state) == SpringKind::Sliding {
            let t = &r.tangent;
            let eps = SLIP_STIFFNESS * self.joint_params[j].ks;
            [t[1][1] + eps, 0.5 * (t[1][2] + t[2][1]), t[2][2] + eps]
        } else {
            [0.0; 3]
        };
        self.joint_slip_k[j] = new;
        (new == [0.0; 3]) != (old == [0.0; 3])
    }

    /// The shear stiffness matrix (Pa/m, 2 x 2 in the joint's `(s, t)` frame) of closed
    /// joint `j`'s springs: `ks I`, or its sliding stiffness
    /// ([`Mechanics::set_slip_stiffness`]).
    fn shear_stiffness(&self, j: usize) -> [[f64; 2]; 2] {
        let k = self.joint_slip_k[j];
        if k == [0.0; 3] {
            let ks = self.joint_params[j].ks;
            [[ks, 0.0], [0.0, ks]]
        } else {
            [[k[0], k[1]], [k[1], k[2]]]
        }
    }

    /// The traction [`Mechanics::load`] adds to the in-situ one of closed broken joint
    /// `j` when slip is iterated (Pa, tension-positive, on `blocks[0]`'s face, global):
    /// its law's traction `r` at the kinematics `kin` less what the in-situ traction and
    /// the operator's springs give there, so that the operator's traction equals the
    /// law's at `kin` and changes from it with the springs' stiffness (elastic when
    /// stuck, soft along the slip when sliding). Zero when open.
    fn law_offset(&self, model: &BlockModel, j: usize, r: &Response, kin: &Kinematics) -> [f64; 3] {
        if !r.state.is_broken() || matches!(r.state, JointState::Open(_)) {
            return [0.0; 3];
        }
        let prm = &self.joint_params[j];
        let insitu = self.joint_insitu(model, j);
        let k = self.shear_stiffness(j);
        // sigma_n' of the springs: sigma_n0' - kn du_n.
        let normal = -(r.sigma_n_eff - (insitu.sigma_n0_eff() - prm.kn * kin.du_n));
        let shear = [0, 1]
            .map(|a| r.tau[a] - insitu.tau0[a] - k[a][0] * kin.du_s[0] - k[a][1] * kin.du_s[1]);
        self.frame_to_global(model, j, normal, shear)
    }

    /// [`Mechanics::law_offset`] of a closed broken joint held stuck: its history's
    /// offsets (`sigma_n'` raised by `kn` times the dilation, `tau = tau0 + ks (du_s -
    /// plastic_slip)`).
    fn stick_offset(&self, model: &BlockModel, j: usize) -> [f64; 3] {
        let Some(h) = self.joint_state[j].broken() else {
            return [0.0; 3];
        };
        let prm = &self.joint_params[j];
        let shear = [0, 1].map(|a| -prm.ks * h.plastic_slip[a]);
        self.frame_to_global(model, j, -prm.kn * h.dilation, shear)
    }

    /// A traction given in joint `j`'s frame (normal, `(s, t)`) in the global frame.
    fn frame_to_global(
        &self,
        model: &BlockModel,
        j: usize,
        normal: f64,
        shear: [f64; 2],
    ) -> [f64; 3] {
        let f = &model.joints[j].frame;
        [0, 1, 2].map(|a| normal * f.n[a] + shear[0] * f.s[a] + shear[1] * f.t[a])
    }

    /// Iterate the Coulomb slip of closed broken joints (`on`) or let them stick: their
    /// springs and slip tractions follow (evaluated at the current displacement), and the
    /// block-Jacobi factors are refreshed (the coarse level ties their nodes either way).
    pub fn set_coulomb_slip(&mut self, model: &BlockModel, on: bool) -> Result<(), MechError> {
        self.coulomb_slip = on;
        // Called at the start of a call: the states now are its committed ones.
        if on {
            self.joint_committed.clone_from(&self.joint_state);
        } else {
            self.joint_committed = Vec::new();
        }
        let broken: Vec<usize> = (0..self.joint_state.len())
            .filter(|&j| self.joint_state[j].is_broken())
            .collect();
        for &j in &broken {
            self.joint_slip_k[j] = [0.0; 3];
            self.joint_extra[j] = [0.0; 3];
            // Slip is iterated on joints open or closed as a whole.
            let open = matches!(self.joint_state[j], JointState::Open(_));
            self.contact_open[j] = if open { 7 } else { 0 };
            if on {
                let kin = self.joint_kinematics(model, j);
                let r = update(
                    &self.joint_params[j],
                    &self.joint_state[j],
                    &self.joint_insitu(model, j),
                    &kin,
                    self.joint_pressure[j],
                );
                self.set_slip_stiffness(j, &r);
                self.joint_extra[j] = self.law_offset(model, j, &r, &kin);
            }
        }
        self.set_springs(model, &broken);
        self.pre.refresh(&self.op, None)?;
        Ok(())
    }

    /// How joint `j`'s springs are set now.
    fn spring_kind(&self, j: usize) -> SpringKind {
        if self.joint_active[j] {
            self.spring_kind_of(&self.joint_state[j])
        } else {
            SpringKind::Open
        }
    }

    /// How the springs of a joint in `state` are set.
    fn spring_kind_of(&self, state: &JointState) -> SpringKind {
        match state {
            JointState::Open(_) => SpringKind::Open,
            JointState::Slip(_) if self.coulomb_slip => SpringKind::Sliding,
            _ => SpringKind::Closed,
        }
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

    /// The state of broken joint `j` and its open sub-contacts (module docs, "Partly
    /// open joints"), slip not iterated: each sub-contact is evaluated with the law, from
    /// `base`, at its own relative displacement and pressure, and opens on its own. The
    /// joint is `Open` when all three are (mask 7); closed (`Stick`, or `mean`, the law's
    /// state at the mean kinematics, when none is, mask 0) otherwise, with the history
    /// of `mean` and, once a sub-contact has opened, no residual strength.
    fn contact_states(
        &self,
        model: &BlockModel,
        j: usize,
        base: &JointState,
        insitu: &InSitu,
        mean: JointState,
    ) -> (JointState, u8) {
        let prm = &self.joint_params[j];
        let mut mask = 0u8;
        for c in 0..3 {
            let kin = self.contact_kinematics(model, j, c);
            let r = update(prm, base, insitu, &kin, self.contact_pressure[j][c]);
            if matches!(r.state, JointState::Open(_)) {
                mask |= 1 << c;
            }
        }
        self.contact_states_masked(&mean, mask)
    }

    /// The joint state for the open mask `mask` given the law's state at the mean
    /// kinematics (see [`Mechanics::contact_states`]).
    fn contact_states_masked(&self, mean: &JointState, mask: u8) -> (JointState, u8) {
        let mean = *mean;
        let Some(&h) = mean.broken() else {
            return (mean, 0);
        };
        let opened = BrokenHistory {
            has_opened: true,
            ..h
        };
        match (mask, mean) {
            (0, JointState::Open(_)) => (JointState::Stick(h), 0),
            (0, m) => (m, 0),
            (7, _) => (JointState::Open(opened), 7),
            (m, _) => (JointState::Stick(opened), m),
        }
    }

    /// Break the worst violators and apply the new active set. Returns `Ok(false)`: the
    /// pass changed something.
    fn change_active_set(
        &mut self,
        model: &BlockModel,
        settings: &FailureSettings,
        stats: &mut FailureStats,
        mut violators: Vec<(f64, usize, FailureMode)>,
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
            self.contact_open[j] = if matches!(r.state, JointState::Open(_)) {
                7
            } else {
                0
            };
            if std::mem::take(&mut self.joint_cohesive[j]) {
                self.joint_extra[j] = [0.0; 3];
            }
            if self.coulomb_slip {
                self.joint_committed[j] = JointState::Stick(BrokenHistory::fresh(mode));
                self.set_slip_stiffness(j, &r);
                self.joint_extra[j] = self.law_offset(model, j, &r, &kin);
            }
            match mode {
                FailureMode::Tension => stats.broken_tension += 1,
                FailureMode::Shear => stats.broken_shear += 1,
            }
            changed.push(j);
        }
        if self.apply_active_set(model, &changed)? {
            stats.refactors += 1;
        }
        Ok(false)
    }

    /// Make the springs of the joints in `changed` follow their states; rebuild the
    /// preconditioner. Returns whether the coarse level was refactored.
    ///
    /// The coarse level is refactored when the grouping of block nodes changed or a
    /// joint closed (springs added) since it was factored. Otherwise its matrix is
    /// unchanged, since the springs of joints inside a coarse node do not enter it: it
    /// is always that of the current active set. Tried: keeping a stale coarse level
    /// until 200 joints differ or a solve takes 40 CG iterations (still an SPD
    /// correction): on the reference case's first steps after breakdown it took 43, 62
    /// and 76 CG iterations per step against 30, 32 and 46 with one or two
    /// refactorisations, more time than the refactorisations saved.
    fn apply_active_set(
        &mut self,
        model: &BlockModel,
        changed: &[usize],
    ) -> Result<bool, MechError> {
        self.set_springs(model, changed);
        let stiffer = self
            .joint_active
            .iter()
            .zip(&self.coarse_active)
            .any(|(a, c)| *a && !c);
        // A partly open joint's ties and the weights of its open sub-contacts are in the
        // coarse matrix: any change of them refactors it (so that a resumed run, which
        // rebuilds the coarse level from its active set and the current open masks, has
        // the same one).
        let now = ties(&self.joint_active, &self.op.contact_open);
        let coarse = self.pre.coarse();
        let partly = now
            .iter()
            .zip(&coarse.ties)
            .any(|(&t, &c)| t != c && (is_partly_open(t) || is_partly_open(c)));
        if stiffer || partly || Coarse::grouping(model, &now) != coarse.node_coarse {
            self.refactor(model)?;
            return Ok(true);
        }
        self.pre.refresh(&self.op, None)?;
        Ok(false)
    }

    /// The sub-contact spring of joint `j` (N/m, 3 x 3), active or open; an active
    /// joint sliding while slip is iterated has its sliding shear stiffness
    /// ([`Mechanics::shear_stiffness`]) in place of the elastic `ks`.
    fn spring(&self, model: &BlockModel, j: usize, active: bool) -> [f64; 9] {
        let jt = &model.joints[j];
        let prm = &self.joint_params[j];
        // Sliding springs: a sliding joint while slip is iterated, or a joint held
        // frictionless (`hold_frictionless`) while it is not.
        let held = !self.coulomb_slip && self.joint_slip_k[j] != [0.0; 3];
        if !(active && (held || self.spring_kind_of(&self.joint_state[j]) == SpringKind::Sliding)) {
            return joint_spring(jt.frame.n, jt.area, prm.kn, prm.ks, active);
        }
        // The normal spring, plus (area/3) sum_pq k_pq e_p e_q^T over e = (s, t).
        let mut k = joint_spring(jt.frame.n, jt.area, prm.kn, 0.0, true);
        let ksl = self.shear_stiffness(j);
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

    /// Make the active flags and springs of the joints in `changed` follow their states.
    fn set_springs(&mut self, model: &BlockModel, changed: &[usize]) {
        for &j in changed {
            let active =
                !matches!(self.joint_state[j], JointState::Open(_)) && !self.joint_cohesive[j];
            self.joint_active[j] = active;
            self.op.contact_open[j] = if active { self.contact_open[j] } else { 0 };
            self.op.joint_k[j] = self.spring(model, j, active);
        }
    }

    /// Refactor the coarse level and refresh the block-Jacobi factors.
    pub(super) fn refactor(&mut self, model: &BlockModel) -> Result<(), MechError> {
        let coarse = crate::profile::time(crate::profile::Part::Coarse, || {
            Coarse::new(model, &self.op, &self.joint_active)
        })?;
        self.pre.refresh(&self.op, Some(coarse))?;
        self.coarse_active.clone_from(&self.joint_active);
        Ok(())
    }
}
