//! Hydro-mechanical coupling: one time step of the XLOT's injection stages.
//!
//! One time step of length `dt` under a well control is a staggered iteration in which
//! every iteration costs one linear mechanical solve:
//! 1. the flow takes the step with the current iterate of the joint apertures (backward
//!    Euler from the last accepted state, which is restored before every iteration);
//! 2. the mechanics takes the new pressures: every conducting joint's fluid pressure (the
//!    mean of its three knots) on both faces, the well pressure on the open-hole wall;
//!    one pass of the break-and-resolve loop ([`Mechanics::failure_pass`]) solves and
//!    then updates the broken joints' open/closed states and breaks what exceeds its
//!    strength;
//! 3. the joints' hydraulic apertures follow from the mechanics.
//!
//! The failure passes and the coupling iterations are one loop: a pass that changed the
//! active set is followed by another iteration (with the flow re-solved on the new
//! apertures), so no solve is spent only on the flow or only on the failure (a full
//! break-and-resolve loop inside every coupling iteration costs about twice the CG
//! iterations for the same joints broken).
//!
//! The step ends at a pass that changed nothing, when the largest change of a conducting
//! aperture is below `aperture_tolerance` of the largest aperture or the well pressure
//! changed by less than `pressure_tolerance` since the last iteration. Joints broken
//! during the step start conducting at the next one (with `crack_flow`, intact joints
//! are sealed), and the hydraulic fractures among the conducting joints (cracked, their
//! aperture above `a0`) start leaking off then, at the next step's start
//! (`FlowSolver::set_fracture`, Carter's law in the flow). The aperture iterate is
//! relaxed with Aitken's dynamic factor (Irons & Tuck), starting at `relaxation`, and
//! restarted whenever the active set changes (the map it extrapolates is then another
//! one). Fluid volume is conserved exactly whatever
//! the iterate: the flow's balance charges a change of aperture to the step in which it
//! takes effect.
//!
//! **Linear shortcut.** While no joint is broken and no joint conducts (`crack_flow` on,
//! before breakdown), the only load that changes is the well pressure and the model is
//! linear: the displacement is `u_exc + (p_w - p_w0) u_1`, with `u_1` the response to a
//! unit well-pressure change, solved once. A step then costs a flow step and a strength
//! check; the first violation hands over to the full iteration.
//!
//! **Propagation** ([`Settings::fracture_split`]). With only broken joints conducting,
//! a step may instead be the fixed-stress split with Anderson's acceleration (as with
//! intact joints conducting), each broken joint's storage that of a crack of its own
//! size, and the active set held until the pressures have converged with it
//! ([`Coupled::step`]'s `attempt_split`); the propagation cases of
//! `blockfrac-verification` use it; the reference case does not.
//!
//! **Failure of a step.** If the iteration does not converge, or the flow or the
//! mechanics fail, both are restored to the step's start and the step is retried at half
//! the length, up to `max_cuts` times; then the error is returned and the state is the
//! last accepted one.

pub mod anderson;
pub mod geometry;

use crate::checkpoint::{check_len, CheckpointError, Reader, Writer};
use crate::flow::{
    conducting, FlowError, FlowNetwork, FlowParams, FlowSolver, StepReport, WellControl,
};
use crate::joint::{hydraulic_aperture, is_cracked, JointParams};
use crate::mech::fracture::{ContactModel, FailureSettings, FailureStats};
use crate::mech::operator::contact_is_open;
use crate::mech::{MechError, Mechanics};
use crate::model::BlockModel;
use anderson::Anderson;

pub use geometry::{fracture_geometry, in_fracture, FractureGeometry};

/// What an attempt at a step left unsettled when it gave up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Unsettled {
    /// The joint failure: `passes` break-and-resolve passes each changed the active set.
    Failure {
        /// Passes that changed the active set.
        passes: usize,
    },
    /// The coupling iteration: its last relative change (apertures, or pressures with
    /// the split).
    Coupling {
        /// The last relative change.
        change: f64,
    },
}

impl std::fmt::Display for Unsettled {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Unsettled::Failure { passes } => write!(
                f,
                "the joint failure did not settle in {passes} break-and-resolve passes (each broke, opened or closed joints)"
            ),
            Unsettled::Coupling { change } => write!(
                f,
                "the coupling iteration did not converge (last relative change {change:.2e})"
            ),
        }
    }
}

/// Errors of the coupled run.
#[derive(Debug, thiserror::Error)]
pub enum CouplingError {
    /// The flow failed.
    #[error(transparent)]
    Flow(#[from] FlowError),
    /// The mechanics failed.
    #[error(transparent)]
    Mech(#[from] MechError),
    /// The staggered iteration did not converge, even with cut steps.
    #[error("coupling: no convergence at t = {time:.4} s with dt = {dt:.3e} s after {cuts} step cuts: {why}")]
    NotConverged {
        /// Time of the step's start, s.
        time: f64,
        /// The last step length tried, s.
        dt: f64,
        /// Step cuts done.
        cuts: usize,
        /// What the last attempt did not settle.
        why: Unsettled,
    },
    /// A value became NaN or infinite.
    #[error("coupling: non-finite {0} at t = {1:.4} s")]
    NonFinite(&'static str, f64),
    /// A checkpoint that cannot be resumed.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
}

/// Settings of the coupled iteration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Largest conducting-aperture change, relative to the largest aperture, at which
    /// the iteration stops.
    pub aperture_tolerance: f64,
    /// Change of the well pressure between two iterations (Pa) at which the iteration also
    /// stops: near breakdown the active set of opening joints keeps changing the
    /// apertures from one iteration to the next by more than `aperture_tolerance` while
    /// the well pressure, the coupled quantity that matters, has settled.
    pub pressure_tolerance: f64,
    /// Bound on the iterations per step whose failure pass changed nothing (the
    /// coupling iterations proper); the passes that change the active set are bounded by
    /// `failure.max_passes`.
    pub max_iterations: usize,
    /// First relaxation factor (Aitken adapts it), in (0, 1].
    pub relaxation: f64,
    /// The break-and-resolve loop's settings.
    pub failure: FailureSettings,
    /// Step cuts before giving up.
    pub max_cuts: usize,
    /// Multiple `c` of the fixed-stress split's storage `c A / kn` of every conducting
    /// intact joint (used when intact joints conduct, `crack_flow` off; see
    /// [`Coupled::step`]).
    pub split_factor: f64,
    /// Iterates (differences) the Anderson acceleration of the fixed-stress split keeps.
    pub anderson_depth: usize,
    /// Multiple `c` of the fixed-stress storage `c A^(3/2) / E'` of every conducting
    /// broken joint when only broken joints conduct (`crack_flow`); 0 (the default): the
    /// `crack_flow` steps iterate on the apertures with Aitken's relaxation instead. A
    /// broken joint opens under its own pressure about as a crack of its own size
    /// `sqrt(A)` does (`w ~ p sqrt(A) / E'`), so this is the volume it gains per unit
    /// pressure. With it a `crack_flow` step is the fixed-stress split with Anderson's
    /// acceleration ([`Coupled::step`]), and the active set changes only at converged
    /// pressures. The propagation cases need it: there the fluid in an open joint is one
    /// to two orders of magnitude stiffer than the rock around it, the aperture iteration
    /// oscillates, and joints broken or opened at an unconverged iterate's pressure break
    /// the whole plane or flip closed.
    pub fracture_split: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            aperture_tolerance: 1e-2,
            pressure_tolerance: 0.01e6,
            max_iterations: 20,
            relaxation: 0.5,
            failure: FailureSettings::default(),
            max_cuts: 6,
            split_factor: 1.0,
            anderson_depth: 8,
            fracture_split: 0.0,
        }
    }
}

/// What one accepted step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoupledStep {
    /// The flow's report of the accepted iteration.
    pub flow: StepReport,
    /// Step length taken, s (after cuts).
    pub dt: f64,
    /// Step cuts before it was accepted.
    pub cuts: usize,
    /// Linear solves (one per staggered iteration; 0: the linear shortcut), CG
    /// iterations, joints broken, of the accepted attempt.
    pub mech: FailureStats,
    /// Whether the linear shortcut served the step.
    pub linear: bool,
}

impl CoupledStep {
    /// A step the coupled iteration served (no cuts yet).
    fn iterated(flow: StepReport, dt: f64, mech: FailureStats) -> CoupledStep {
        CoupledStep {
            flow,
            dt,
            cuts: 0,
            mech,
            linear: false,
        }
    }
}

/// The apertures the mechanics gives every element of a flow network (m): `element`
/// conducts (the hydraulic aperture at the joint's mean relative displacement),
/// `knots` stores, at each of the element's knots (`FlowSolver::set_apertures_at_knots`).
#[derive(Clone, Debug, PartialEq)]
struct Apertures {
    element: Vec<f64>,
    knots: Vec<[f64; 3]>,
}

impl Apertures {
    /// Whether every aperture is finite.
    fn finite(&self) -> bool {
        self.element.iter().all(|x| x.is_finite())
            && self.knots.iter().flatten().all(|x| x.is_finite())
    }
}

/// The apertures, conducting flags and fracture flags the mechanics gives every element
/// of `net`. With `partly_open` (the mechanics' [`ContactModel::PartlyOpen`]) a cracked
/// joint stores at each knot the hydraulic aperture of its sub-contact there: the pore
/// volume its knot's pressure, which loads that sub-contact, works on. Otherwise every
/// knot of an element stores its element's aperture. An element is a fracture face when
/// its joint is a hydraulic fracture: cracked, with its aperture above `a0` (the paper's
/// criterion; the faces Carter's leak-off leaves, `FlowSolver::set_fracture`).
fn mechanical_apertures(
    model: &BlockModel,
    mech: &Mechanics,
    net: &FlowNetwork,
    crack_flow: bool,
    partly_open: bool,
) -> (Apertures, Vec<bool>, Vec<bool>) {
    let params = mech.joint_params();
    let states = mech.joint_states();
    let ne = net.element_count();
    let mut a = Apertures {
        element: Vec::with_capacity(ne),
        knots: Vec::with_capacity(ne),
    };
    let mut broken = Vec::with_capacity(ne);
    let mut fracture = Vec::with_capacity(ne);
    for jid in &net.element_joint {
        let j = jid.idx();
        let insitu = mech.joint_insitu(model, j);
        let kin = mech.joint_kinematics(model, j);
        let mean = hydraulic_aperture(&params[j], &insitu, &kin).value;
        let cracked = is_cracked(&params[j], &states[j]);
        a.element.push(mean);
        a.knots.push(if partly_open && cracked {
            [0, 1, 2].map(|c| {
                let kin = mech.contact_kinematics(model, j, c);
                hydraulic_aperture(&params[j], &insitu, &kin).value
            })
        } else {
            [mean; 3]
        });
        broken.push(cracked);
        fracture.push(cracked && mean > params[j].a0);
    }
    (a, conducting(crack_flow, &broken), fracture)
}

/// The linear pre-breakdown response.
struct Linear {
    u0: Vec<f64>,
    u1: Vec<f64>,
    p0: f64,
}

/// The coupled model: mechanics and flow of one block model.
pub struct Coupled<'m> {
    model: &'m BlockModel,
    /// The mechanics (after the in-situ and excavation stages).
    pub mech: Mechanics,
    /// The flow.
    pub flow: FlowSolver,
    crack_flow: bool,
    pore_pressure: f64,
    /// Hydraulic apertures of every flow element, m.
    apertures: Apertures,
    conducts: Vec<bool>,
    /// Whether each flow element is a fracture face (`mechanical_apertures`), as of the
    /// last accepted step.
    fracture: Vec<bool>,
    linear: Option<Linear>,
    /// Whether the linear shortcut serves the steps (false from breakdown on; a cut step
    /// restores it, with `linear` kept until a step past breakdown is accepted).
    linear_on: bool,
    settings: Settings,
}

impl<'m> Coupled<'m> {
    /// Why an attempt gave up: the failure passes if `failing` reached the passes
    /// allowed, else the coupling iteration with its last relative change.
    fn unsettled(&self, failing: usize, change: f64) -> Unsettled {
        if failing >= self.settings.failure.max_passes {
            Unsettled::Failure { passes: failing }
        } else {
            Unsettled::Coupling { change }
        }
    }

    /// Couple `mech` (in equilibrium after the excavation, with its joint law parameters
    /// already set, [`Mechanics::set_joint_params`]) with the flow on `net` (element `e` on joint
    /// `net.element_joint[e]`), which starts at the mechanics' apertures, full of fluid
    /// at `P0`. `crack_flow`: only cracked joints conduct (broken, or past a softening
    /// law's peak: `joint::is_cracked`).
    pub fn new(
        model: &'m BlockModel,
        mech: Mechanics,
        net: FlowNetwork,
        flow_params: FlowParams,
        crack_flow: bool,
        settings: Settings,
    ) -> Result<Coupled<'m>, CouplingError> {
        let partly = settings.failure.contact == ContactModel::PartlyOpen;
        let (a, k, f) = mechanical_apertures(model, &mech, &net, crack_flow, partly);
        let pore_pressure = flow_params.pore_pressure;
        let mut flow =
            FlowSolver::with_apertures_at_knots(net, flow_params, &a.element, &a.knots, &k)?;
        flow.set_fracture(&f)?;
        let mut c = Coupled {
            model,
            mech,
            flow,
            crack_flow,
            pore_pressure,
            apertures: a,
            conducts: k,
            fracture: f,
            linear: None,
            linear_on: false,
            settings,
        };
        if crack_flow && !c.any_broken() {
            c.linear = Some(c.unit_response()?);
            c.linear_on = true;
        }
        Ok(c)
    }

    fn any_broken(&self) -> bool {
        let params = self.mech.joint_params();
        let states = self.mech.joint_states();
        params.iter().zip(states).any(|(p, s)| is_cracked(p, s))
    }

    /// The response to a unit (1 Pa, applied as 1 MPa and scaled) well-pressure rise.
    fn unit_response(&mut self) -> Result<Linear, CouplingError> {
        let p0 = self.flow.well_pressure();
        let u0 = self.mech.u.clone();
        let dp = 1e6;
        self.mech.set_well_pressure(self.model, p0 + dp);
        self.mech.solve(self.model)?;
        let u1: Vec<f64> = self
            .mech
            .u
            .iter()
            .zip(&u0)
            .map(|(a, b)| (a - b) / dp)
            .collect();
        self.mech.set_well_pressure(self.model, p0);
        self.mech.u.clone_from(&u0);
        Ok(Linear { u0, u1, p0 })
    }

    /// The apertures, conducting and fracture flags the mechanics gives every flow
    /// element.
    fn mechanical_apertures(&self) -> (Apertures, Vec<bool>, Vec<bool>) {
        mechanical_apertures(
            self.model,
            &self.mech,
            self.flow.network(),
            self.crack_flow,
            self.settings.failure.contact == ContactModel::PartlyOpen,
        )
    }

    /// Give the flow the apertures `a`, the conducting set and the fracture faces (those
    /// that conduct open now if they had not, the start of their leak-off).
    fn set_flow_apertures(&mut self, a: &Apertures) -> Result<(), CouplingError> {
        self.flow
            .set_apertures_at_knots(&a.element, &a.knots, &self.conducts)?;
        self.flow.set_fracture(&self.fracture)?;
        Ok(())
    }

    /// Hydraulic aperture of every joint, m (joints outside the flow network: 0).
    pub fn joint_apertures(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.model.joints.len()];
        for (e, jid) in self.flow.network().element_joint.iter().enumerate() {
            out[jid.idx()] = self.apertures.element[e];
        }
        out
    }

    /// The joint law parameters.
    pub fn params(&self) -> &[JointParams] {
        self.mech.joint_params()
    }

    /// Load the mechanics with the flow's current pressures.
    fn load_pressures(&mut self) {
        let pi = self.flow.excess_pressures().to_vec();
        let pw = self.flow.well_pressure();
        self.load_knot_pressures(&pi, self.pore_pressure, pw);
    }

    /// Load the mechanics with the knot pressures `offset + knots[k]` (Pa) and the well
    /// pressure `pw` (Pa). A conducting joint gets the mean of its element's three knots
    /// as its pressure; with [`ContactModel::PartlyOpen`] a cracked one also has each
    /// sub-contact loaded by its own knot's pressure (`mech::fracture`'s
    /// `partly_open.rs`), while an intact one is still loaded by the mean over all
    /// its faces, as the calibration of the fictitious joints has it. Non-conducting
    /// joints get `P0`.
    fn load_knot_pressures(&mut self, knots: &[f64], offset: f64, pw: f64) {
        let net = self.flow.network();
        let mut pe = Vec::new();
        net.element_means_into(knots, offset, &mut pe);
        let params = self.mech.joint_params();
        let states = self.mech.joint_states();
        let partly = self.settings.failure.contact == ContactModel::PartlyOpen;
        let loads: Vec<(usize, f64, Option<[f64; 3]>)> = net
            .element_joint
            .iter()
            .enumerate()
            .map(|(e, jid)| {
                let j = jid.idx();
                if !self.conducts[e] {
                    (j, self.pore_pressure, None)
                } else if partly && is_cracked(&params[j], &states[j]) {
                    let pc = net.elements[e].map(|k| offset + knots[k as usize]);
                    (j, pe[e], Some(pc))
                } else {
                    (j, pe[e], None)
                }
            })
            .collect();
        for (j, p, pc) in loads {
            match pc {
                Some(pc) => self.mech.set_contact_pressures(j, p, pc),
                None => self.mech.set_joint_pressure(j, p),
            }
        }
        self.mech.set_well_pressure(self.model, pw);
    }

    /// Load the mechanics with the iterate `x` of the fixed-stress split: the knot
    /// pressures, then the well pressure (Pa).
    fn load_iterate(&mut self, x: &[f64]) {
        let (knots, pw) = x.split_at(x.len() - 1);
        self.load_knot_pressures(knots, 0.0, pw[0]);
    }

    /// The fixed-stress split's storage of every flow element at each of its three knots
    /// (a third of the element's), m3/Pa: `split_factor A / kn` for a conducting intact
    /// joint, whose aperture follows its own pressure through its spring;
    /// `fracture_split A^(3/2) / E'` for a conducting cracked one, whose opening is
    /// governed by the blocks around it; zero for the others. At a closed sub-contact
    /// of a partly open joint (`mech::fracture`'s `partly_open.rs`) the
    /// spring's `split_factor A / kn`: its knot's pressure barely moves the faces there,
    /// while the open sub-contacts open the element. With the cracked joint's storage
    /// at such a knot, whose volume grows with its neighbours' opening whatever its own
    /// pressure, the iteration's map had a gain of 1 there (`g - x` the same at any
    /// iterate) and it diverged (the radial viscosity case on 50 mm at 0.18 s).
    fn split_storage(&self) -> Vec<[f64; 3]> {
        let net = self.flow.network();
        let params = self.mech.joint_params();
        let states = self.mech.joint_states();
        let e_p = self.mech.elastic().plane_strain_modulus();
        net.element_joint
            .iter()
            .enumerate()
            .map(|(e, jid)| {
                let j = jid.idx();
                let spring = self.settings.split_factor * net.areas[e] / params[j].kn;
                if !self.conducts[e] {
                    [0.0; 3]
                } else if is_cracked(&params[j], &states[j]) {
                    let cracked = self.settings.fracture_split * net.areas[e].powf(1.5) / e_p;
                    match self.mech.open_contacts(j) {
                        0 | 7 => [cracked / 3.0; 3],
                        m => [0, 1, 2].map(|c| {
                            if contact_is_open(m, c) {
                                cracked / 3.0
                            } else {
                                spring / 3.0
                            }
                        }),
                    }
                } else {
                    [spring / 3.0; 3]
                }
            })
            .collect()
    }

    /// Append the state carried from one step to the next to a checkpoint: the
    /// mechanics', the flow's, the apertures of the conducting set and whether the
    /// linear shortcut still serves. (The shortcut's unit response is not written: a
    /// coupled model built as this one was computes the same one.)
    pub fn checkpoint(&self, w: &mut Writer) {
        self.mech.checkpoint(w);
        self.flow.checkpoint(w);
        w.f64s(&self.apertures.element);
        let ak: Vec<f64> = self.apertures.knots.iter().flatten().copied().collect();
        w.f64s(&ak);
        w.bools(&self.conducts);
        w.bools(&self.fracture);
        w.bool(self.linear.is_some());
        w.bool(self.linear_on);
    }

    /// Continue from a checkpoint written by [`Coupled::checkpoint`]. `self` must be
    /// built as the checkpointed model was ([`Coupled::new`] on the same case after the
    /// same stages); the next step then repeats the uninterrupted run's bit for bit.
    pub fn resume(&mut self, r: &mut Reader) -> Result<(), CouplingError> {
        self.mech.resume(self.model, r)?;
        self.flow.resume(r)?;
        let a = r.f64s("apertures")?;
        let ne = self.apertures.element.len();
        check_len(&a, ne, "apertures")?;
        let ak = r.f64s("apertures at knots")?;
        check_len(&ak, 3 * ne, "apertures at knots")?;
        let k = r.bools("conducting set")?;
        check_len(&k, self.conducts.len(), "conducting set")?;
        let f = r.bools("fracture faces")?;
        check_len(&f, self.fracture.len(), "fracture faces")?;
        let has_linear = r.bool("linear shortcut")?;
        let linear_on = r.bool("linear shortcut")?;
        if has_linear && self.linear.is_none() {
            return Err(CheckpointError::Invalid {
                what: "linear shortcut",
                reason: "the checkpoint is before breakdown, the model is past it".into(),
            }
            .into());
        }
        if !has_linear {
            self.linear = None;
        }
        self.linear_on = linear_on;
        self.apertures = Apertures {
            element: a,
            knots: ak.chunks(3).map(|c| [c[0], c[1], c[2]]).collect(),
        };
        self.conducts = k;
        self.fracture = f;
        Ok(())
    }

    /// One step of length `dt` (s) under `control`, with cuts on failure. Returns the
    /// accepted step (its length may be shorter than `dt`).
    pub fn step(&mut self, dt: f64, control: WellControl) -> Result<CoupledStep, CouplingError> {
        let flow0 = self.flow.snapshot();
        let mech0 = self.mech.snapshot();
        let (a0, k0) = (self.apertures.clone(), self.conducts.clone());
        let f0 = self.fracture.clone();
        let linear0 = self.linear_on;
        let mut h = dt;
        let mut last = Unsettled::Coupling { change: f64::NAN };
        for cut in 0..=self.settings.max_cuts {
            match self.attempt(h, control) {
                Ok(Ok(mut s)) => {
                    s.cuts = cut;
                    // Between steps the coarse level is a function of its active set
                    // (what a checkpoint keeps).
                    if self.mech.consolidate(self.model)? {
                        s.mech.refactors += 1;
                    }
                    if !self.linear_on {
                        // Past breakdown for good: the unit response is not needed again.
                        self.linear = None;
                    }
                    return Ok(s);
                }
                Ok(Err(why)) => last = why,
                Err(e) if cut == self.settings.max_cuts => return Err(e),
                Err(_) => {}
            }
            // Restore and cut.
            self.flow.restore(&flow0);
            self.mech.restore(self.model, &mech0)?;
            self.apertures.clone_from(&a0);
            self.conducts.clone_from(&k0);
            self.fracture.clone_from(&f0);
            self.set_flow_apertures(&a0)?;
            self.linear_on = linear0;
            h *= 0.5;
        }
        Err(CouplingError::NotConverged {
            time: self.flow.time(),
            dt: h * 2.0,
            cuts: self.settings.max_cuts,
            why: last,
        })
    }

    /// One attempt at a step: `Ok(Err(why))` when the iteration did not converge.
    fn attempt(
        &mut self,
        dt: f64,
        control: WellControl,
    ) -> Result<Result<CoupledStep, Unsettled>, CouplingError> {
        let snap = self.flow.snapshot();
        if let Some(lin) = self.linear.as_ref().filter(|_| self.linear_on) {
            let r = self.flow.step(dt, control)?;
            let s = r.well_pressure - lin.p0;
            for (u, (a, b)) in self.mech.u.iter_mut().zip(lin.u0.iter().zip(&lin.u1)) {
                *u = a + s * b;
            }
            self.mech.set_well_pressure(self.model, r.well_pressure);
            if !self.mech.any_violation(self.model) {
                return Ok(Ok(CoupledStep {
                    flow: r,
                    dt,
                    cuts: 0,
                    mech: FailureStats::default(),
                    linear: true,
                }));
            }
            // Breakdown starts in this step: the full iteration takes over.
            self.linear_on = false;
            self.flow.restore(&snap);
        }
        if !self.crack_flow || self.settings.fracture_split > 0.0 {
            return self.attempt_split(dt, control, &snap);
        }
        // The conducting set is fixed for the step: joints broken in it conduct from the
        // next one.
        let mut a = self.apertures.clone();
        let mut omega = self.settings.relaxation;
        let mut prev_r: Option<Vec<f64>> = None;
        let mut stats = FailureStats::default();
        let mut flips = self.mech.flip_counters();
        let mut change = f64::INFINITY;
        let mut last_pw = f64::NAN;
        // Iterations whose failure pass settled (the coupling iterations proper), and
        // the passes that changed the active set.
        let (mut settled_its, mut failing) = (0usize, 0usize);
        while settled_its < self.settings.max_iterations
            && failing < self.settings.failure.max_passes
        {
            self.flow.restore(&snap);
            self.set_flow_apertures(&a)?;
            let r = self.flow.step(dt, control)?;
            if !r.well_pressure.is_finite() {
                return Err(CouplingError::NonFinite("well pressure", self.flow.time()));
            }
            self.load_pressures();
            let settled = self.mech.failure_pass(
                self.model,
                &self.settings.failure,
                &mut flips,
                &mut stats,
            )?;
            let (a_new, k_new, f_new) = self.mechanical_apertures();
            if !a_new.finite() {
                return Err(CouplingError::NonFinite("aperture", self.flow.time()));
            }
            let amax = a_new
                .element
                .iter()
                .zip(&k_new)
                .filter(|(_, c)| **c)
                .fold(0.0f64, |m, (x, _)| m.max(*x));
            let res: Vec<f64> = a_new
                .element
                .iter()
                .zip(&a.element)
                .map(|(n, o)| n - o)
                .collect();
            change = res
                .iter()
                .zip(&k_new)
                .filter(|(_, c)| **c)
                .fold(0.0f64, |m, (x, _)| m.max(x.abs()))
                / amax.max(f64::MIN_POSITIVE);
            let dp = (r.well_pressure - last_pw).abs();
            last_pw = r.well_pressure;
            if crate::profile::pass_trace() {
                eprintln!(
                    "iteration: p_w {:.4} MPa, aperture change {change:.2e}, {} conducting",
                    r.well_pressure / 1e6,
                    k_new.iter().filter(|c| **c).count()
                );
            }
            if settled {
                settled_its += 1;
                // Converged apertures (or a settled well pressure) with no joint changing
                // end the step; joints that broke during it start conducting in the next
                // step (a lag of one step in the fracture's advance, bounded by the time
                // step's control of the joints broken per step).
                if change <= self.settings.aperture_tolerance
                    || (stats.passes > 1 && dp <= self.settings.pressure_tolerance)
                {
                    self.apertures = a_new;
                    self.conducts = k_new;
                    self.fracture = f_new;
                    return Ok(Ok(CoupledStep::iterated(r, dt, stats)));
                }
                if let Some(pr) = &prev_r {
                    let (mut num, mut den) = (0.0, 0.0);
                    for (r1, r0) in res.iter().zip(pr) {
                        let d = r1 - r0;
                        num += r0 * d;
                        den += d * d;
                    }
                    if den > 0.0 {
                        omega = (-omega * num / den).clamp(0.05, 1.0);
                    }
                }
            } else {
                failing += 1;
                // The active set changed: the map Aitken extrapolates is another one.
                omega = self.settings.relaxation;
            }
            for ((ai, ri), ci) in a.element.iter_mut().zip(&res).zip(&self.conducts) {
                if *ci {
                    *ai = (*ai + omega * ri).max(f64::MIN_POSITIVE);
                } else {
                    *ai += ri;
                }
            }
            // The storage apertures with the same relaxation (the same operations, so
            // that an element storing its own aperture at its knots keeps it there).
            for ((ak, nk), ci) in a.knots.iter_mut().zip(&a_new.knots).zip(&self.conducts) {
                for (x, n) in ak.iter_mut().zip(nk) {
                    let r = n - *x;
                    if *ci {
                        *x = (*x + omega * r).max(f64::MIN_POSITIVE);
                    } else {
                        *x += r;
                    }
                }
            }
            prev_r = if settled { Some(res) } else { None };
        }
        Ok(Err(self.unsettled(failing, change)))
    }
    /// One attempt at a step while intact joints conduct (`crack_flow` off): the
    /// fixed-stress split, accelerated by Anderson. The iterate `x` is the pressure of
    /// every knot and of the well. An iteration loads the mechanics with `x` (one
    /// failure pass), takes the mechanics' apertures `a(x)` and the flow step with them
    /// and the split's storage against `x` ([`FlowSolver::set_split_storage`]), giving
    /// `G(x)`; Anderson mixes the next `x` from the residuals `G(x) - x` (its history
    /// restarts when the active set changes). The step is accepted when a pass changed
    /// nothing and the largest residual is below `pressure_tolerance`: the mechanics then
    /// carry `x`, and the flow, whose volume balance is exact for any iterate, `G(x)`.
    ///
    /// The drained split (the other path) is unstable here: the fluid in a joint
    /// (`K_f / a0` = 2.2e14 Pa/m) is 20 to 200 times stiffer than its spring.
    ///
    /// With `crack_flow` (only broken joints conduct; [`Settings::fracture_split`] > 0)
    /// the broken joints' storage is `fracture_split A^(3/2) / E'`, and an iteration
    /// whose residual is over the tolerance only solves the mechanics with the active
    /// set as it is: joints open, close or break only at pressures that have converged
    /// with the current set (a failure pass then follows, and the iteration goes on
    /// while it changes the set; `max_iterations` bounds the iterations with each set).
    /// At the end the joints broken in the step join the conducting set.
    fn attempt_split(
        &mut self,
        dt: f64,
        control: WellControl,
        snap: &crate::flow::FlowSnapshot,
    ) -> Result<Result<CoupledStep, Unsettled>, CouplingError> {
        let storage = self.split_storage();
        self.flow.set_split_storage(&storage);
        let mut x = self.flow.pressures();
        x.push(self.flow.well_pressure());
        let n = x.len() - 1;
        let mut a = self.apertures.clone();
        let mut acc = Anderson::new(self.settings.anderson_depth);
        let mut stats = FailureStats::default();
        let mut flips = self.mech.flip_counters();
        // Whether the mechanics carry `x` with a pass that changed nothing.
        let mut settled = false;
        let (mut settled_its, mut failing) = (0usize, 0usize);
        loop {
            self.flow.restore(snap);
            self.set_flow_apertures(&a)?;
            self.flow.set_iterate(Some(&x[..n]));
            let r = self.flow.step(dt, control)?;
            if !r.well_pressure.is_finite() {
                return Err(CouplingError::NonFinite("well pressure", self.flow.time()));
            }
            let mut g = self.flow.pressures();
            g.push(r.well_pressure);
            let f: Vec<f64> = g.iter().zip(&x).map(|(g, x)| g - x).collect();
            let residual = f.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let change = residual / (r.well_pressure - self.pore_pressure).abs().max(1.0);
            let converged = residual <= self.settings.pressure_tolerance;
            if settled && converged {
                let (a_mech, k_mech, f_mech) = self.mechanical_apertures();
                if self.crack_flow {
                    // Joints broken in the step conduct from the next one, at the
                    // mechanics' apertures.
                    (self.apertures, self.conducts) = (a_mech, k_mech);
                } else {
                    self.apertures = a;
                }
                self.fracture = f_mech;
                return Ok(Ok(CoupledStep::iterated(r, dt, stats)));
            }
            if settled_its >= self.settings.max_iterations
                || failing >= self.settings.failure.max_passes
            {
                return Ok(Err(self.unsettled(failing, change)));
            }
            x = acc.next(&x, &f);
            self.load_iterate(&x);
            if self.crack_flow && !converged {
                // Only broken joints conduct: the active set holds until the pressures
                // have converged with it.
                let s = self.mech.solve(self.model)?;
                stats.passes += 1;
                stats.cg_iterations += s.iterations;
                settled = false;
                settled_its += 1;
            } else {
                settled = self.mech.failure_pass(
                    self.model,
                    &self.settings.failure,
                    &mut flips,
                    &mut stats,
                )?;
                if settled {
                    settled_its += 1;
                } else {
                    failing += 1;
                    if self.crack_flow {
                        // `max_iterations` bounds the iterations with each active set.
                        settled_its = 0;
                    }
                    // The active set changed: the map Anderson extrapolates is another
                    // one, and so is the split's storage at partly open joints.
                    acc.reset();
                    if self.settings.failure.contact == ContactModel::PartlyOpen {
                        self.flow.set_split_storage(&self.split_storage());
                    }
                }
            }
            let (a_new, _, _) = self.mechanical_apertures();
            if !a_new.finite() {
                return Err(CouplingError::NonFinite("aperture", self.flow.time()));
            }
            let floor = |v: f64, c: bool| if c { v.max(f64::MIN_POSITIVE) } else { v };
            a = Apertures {
                element: a_new
                    .element
                    .iter()
                    .zip(&self.conducts)
                    .map(|(v, c)| floor(*v, *c))
                    .collect(),
                knots: a_new
                    .knots
                    .iter()
                    .zip(&self.conducts)
                    .map(|(v, c)| v.map(|v| floor(v, *c)))
                    .collect(),
            };
        }
    }
}
