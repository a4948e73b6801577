//! Implicit (backward Euler) flow solver with a fixed sparsity pattern and a symbolic
//! Cholesky factorisation built once.

use super::leak_off::LeakOff;
use super::network::{FlowNetwork, OUTER_SIDES};
use super::params::{Balance, FlowParams, OuterBoundary, StepReport, WellControl};
use super::system::{FlowSystem, NONE};
use super::FlowError;
use crate::checkpoint::{check_len, CheckpointError, Reader, Writer};

/// Bound on the active sets (knots at the cavitation pressure, unknowns held at `P0` by
/// the leak-off's bound) tried in one step.
const MAX_ACTIVE_SETS: usize = 50;

/// Water's cavitation pressure, Pa, absolute: its vapour pressure, a few kPa, taken as 0.
/// The bound the coupled runs give [`FlowSolver::set_cavitation`]: water cannot be
/// pulled below it, so a joint that opens faster than fluid reaches it holds this
/// pressure with part of its volume empty, not a suction of hundreds of MPa.
pub const WATER_CAVITATION_PRESSURE: f64 = 0.0;

/// The implicit flow solver on a [`FlowNetwork`].
///
/// # Unknowns
/// The well and the open-hole knots share **one unknown** (unknown 0): they are tied
/// exactly, not through a large conductance, so the system stays well conditioned. Knots
/// on a drained side are held at `P0` and are not unknowns (drained wins over no-flow
/// for a knot on two sides; a knot both on the open hole and on a drained side is an
/// error: the well would be short-circuited to the boundary). Every other knot is one
/// unknown.
///
/// # Step (backward Euler)
/// With `pi = p - P0`, knot storage `S_k = V_k / K_f` (`V_k = sum a A / 3` over its
/// conducting elements, at the step's end apertures), conductance `K = sum T_e G_e`, the
/// step solves for `d = pi^{n+1} - pi^n`:
/// `(S + dt K) d = dt Q - dt K pi^n - (V^{n+1} - V^n)(1 + pi^n / K_f) - l`,
/// summed over the knots of an unknown (the well adds `V_w / K_f` to unknown 0 and the
/// injection rate `Q` to its right-hand side), `l` the volume the unknown leaks off to
/// the rock in the step (Carter's law, bounded at `P0`: the module `leak_off`). This is
/// the exact discrete mass balance of a fluid with the linear equation of state, so the
/// volume balance closes to round-off.
/// The matrix is symmetric positive definite (knots with no conducting element hold
/// their pressure: identity row). The pattern (every element, conducting or not) is fixed;
/// the symbolic factorisation is built once and each step refactors numerically.
pub struct FlowSolver {
    net: FlowNetwork,
    params: FlowParams,
    /// The unknowns, the fixed pattern of `S + dt K` and its factorisation.
    sys: FlowSystem,
    /// Pressure of every knot minus `P0`, Pa.
    pi: Vec<f64>,
    /// Well pressure minus `P0`, Pa.
    pi_well: f64,
    apertures: Vec<f64>,
    /// Every element's storage aperture at each of its three knots, m: the element's
    /// pore volume at knot `c` is `knot_apertures[e][c] A / 3`
    /// ([`FlowSolver::set_apertures_at_knots`]).
    knot_apertures: Vec<[f64; 3]>,
    conducts: Vec<bool>,
    /// Pore volume of every knot at the last accepted step, m3.
    volume_old: Vec<f64>,
    /// Pore volume of every knot at the current apertures, m3.
    volume: Vec<f64>,
    time: f64,
    balance: Balance,
    rhs: Vec<f64>,
    flux: Vec<f64>,
    delta: Vec<f64>,
    /// Whether each unknown had no storage in the last step (held its pressure).
    inactive: Vec<bool>,
    /// Fixed-stress storage of every knot, m3/Pa ([`FlowSolver::set_split_storage`]).
    split_storage: Vec<f64>,
    /// Pressure minus `P0` of every knot at the coupling iterate, Pa
    /// ([`FlowSolver::set_iterate`]); `None`: the step's start.
    iterate: Option<Vec<f64>>,
    /// Aperture up to which elements that start conducting come full of fluid from the
    /// rock, m ([`FlowSolver::fill_from_rock`]); `None`: off.
    fill: Option<f64>,
    /// Cavitation pressure minus `P0`, Pa ([`FlowSolver::set_cavitation`]); `None`: off.
    cavitation: Option<f64>,
    /// Fluid missing from every knot's pore volume (its pressure is then the cavitation
    /// pressure), m3 (as volume at `P0`), at the last accepted step.
    void: Vec<f64>,
    /// Carter leak-off: the elements' opening times and a step's active set.
    leak: LeakOff,
}

fn check_positive(name: &'static str, v: f64) -> Result<(), FlowError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(FlowError::Parameter {
            name,
            value: v,
            reason: "must be finite and > 0",
        })
    }
}

/// The state of a [`FlowSolver`] that a step changes ([`FlowSolver::snapshot`]).
#[derive(Clone, Debug)]
pub struct FlowSnapshot {
    pi: Vec<f64>,
    pi_well: f64,
    apertures: Vec<f64>,
    knot_apertures: Vec<[f64; 3]>,
    conducts: Vec<bool>,
    volume_old: Vec<f64>,
    volume: Vec<f64>,
    void: Vec<f64>,
    opened: Vec<f64>,
    time: f64,
    balance: Balance,
}

impl FlowSolver {
    /// A copy of the state a step changes (a trial step is taken, then undone with
    /// [`FlowSolver::restore`]).
    pub fn snapshot(&self) -> FlowSnapshot {
        FlowSnapshot {
            pi: self.pi.clone(),
            pi_well: self.pi_well,
            apertures: self.apertures.clone(),
            knot_apertures: self.knot_apertures.clone(),
            conducts: self.conducts.clone(),
            volume_old: self.volume_old.clone(),
            volume: self.volume.clone(),
            void: self.void.clone(),
            opened: self.leak.opened.clone(),
            time: self.time,
            balance: self.balance,
        }
    }

    /// Go back to a snapshot.
    pub fn restore(&mut self, s: &FlowSnapshot) {
        self.pi.clone_from(&s.pi);
        self.pi_well = s.pi_well;
        self.apertures.clone_from(&s.apertures);
        self.knot_apertures.clone_from(&s.knot_apertures);
        self.conducts.clone_from(&s.conducts);
        self.volume_old.clone_from(&s.volume_old);
        self.void.clone_from(&s.void);
        self.volume.clone_from(&s.volume);
        self.leak.opened.clone_from(&s.opened);
        self.time = s.time;
        self.balance = s.balance;
    }

    /// Append the state a step changes ([`FlowSolver::snapshot`]) to a checkpoint.
    pub fn checkpoint(&self, w: &mut Writer) {
        w.f64s(&self.pi);
        w.f64(self.pi_well);
        w.f64s(&self.apertures);
        let ka: Vec<f64> = self.knot_apertures.iter().flatten().copied().collect();
        w.f64s(&ka);
        w.bools(&self.conducts);
        w.f64s(&self.volume_old);
        w.f64s(&self.volume);
        w.f64s(&self.void);
        w.f64(self.time);
        let b = &self.balance;
        for x in [
            b.injected,
            b.gross_injected,
            b.well,
            b.joints,
            b.drained,
            b.removed,
            b.from_rock,
            b.leaked,
        ] {
            w.f64(x);
        }
        w.f64s(&self.leak.opened);
    }

    /// Continue from a checkpoint written by [`FlowSolver::checkpoint`] of a solver on the
    /// same network (refused by its vector lengths otherwise).
    pub fn resume(&mut self, r: &mut Reader) -> Result<(), CheckpointError> {
        let (nk, ne) = (self.pi.len(), self.apertures.len());
        let pi = r.f64s("knot pressures")?;
        check_len(&pi, nk, "knot pressures")?;
        let pi_well = r.f64("well pressure")?;
        let apertures = r.f64s("flow apertures")?;
        check_len(&apertures, ne, "flow apertures")?;
        let ka = r.f64s("flow apertures at knots")?;
        check_len(&ka, 3 * ne, "flow apertures at knots")?;
        let knot_apertures = ka.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
        let conducts = r.bools("conducting flags")?;
        check_len(&conducts, ne, "conducting flags")?;
        let volume_old = r.f64s("knot volumes")?;
        check_len(&volume_old, nk, "knot volumes")?;
        let volume = r.f64s("knot volumes")?;
        check_len(&volume, nk, "knot volumes")?;
        let void = r.f64s("knot voids")?;
        check_len(&void, nk, "knot voids")?;
        let time = r.f64("flow time")?;
        let mut b = [0.0; 8];
        for x in &mut b {
            *x = r.f64("volume balance")?;
        }
        let [injected, gross_injected, well, joints, drained, removed, from_rock, leaked] = b;
        let opened = r.f64s("opening times")?;
        check_len(&opened, ne, "opening times")?;
        self.restore(&FlowSnapshot {
            pi,
            pi_well,
            apertures,
            knot_apertures,
            conducts,
            volume_old,
            volume,
            void,
            opened,
            time,
            balance: Balance {
                injected,
                gross_injected,
                well,
                joints,
                drained,
                removed,
                from_rock,
                leaked,
            },
        });
        Ok(())
    }

    /// Build the solver: unknowns, the fixed pattern and its symbolic factorisation.
    /// Starts at time 0 with every pressure at `P0` and the initial aperture field:
    /// `apertures[e]`, m, and `conducts[e]` per element (as in
    /// [`FlowSolver::set_apertures`]; the initial pore volume is full of fluid at `P0`).
    pub fn new(
        net: FlowNetwork,
        params: FlowParams,
        apertures: &[f64],
        conducts: &[bool],
    ) -> Result<FlowSolver, FlowError> {
        let at_knots: Vec<[f64; 3]> = apertures.iter().map(|&a| [a; 3]).collect();
        Self::with_apertures_at_knots(net, params, apertures, &at_knots, conducts)
    }

    /// [`FlowSolver::new`] with the storage apertures at the knots apart from the
    /// conducting ones (as in [`FlowSolver::set_apertures_at_knots`]).
    pub fn with_apertures_at_knots(
        net: FlowNetwork,
        params: FlowParams,
        apertures: &[f64],
        at_knots: &[[f64; 3]],
        conducts: &[bool],
    ) -> Result<FlowSolver, FlowError> {
        check_positive("viscosity", params.viscosity)?;
        check_positive("bulk_modulus", params.bulk_modulus)?;
        check_positive("well_volume", params.well_volume)?;
        let c_l = params.leak_off_coefficient;
        if !(c_l.is_finite() && c_l >= 0.0) {
            return Err(FlowError::Parameter {
                name: "leak_off_coefficient",
                value: c_l,
                reason: "must be finite and >= 0",
            });
        }
        if !params.pore_pressure.is_finite() {
            return Err(FlowError::Parameter {
                name: "pore_pressure",
                value: params.pore_pressure,
                reason: "must be finite",
            });
        }
        let nk = net.knot_count();
        let drained_mask: u8 = (0..OUTER_SIDES)
            .filter(|&s| params.boundary[s] == OuterBoundary::Drained)
            .fold(0, |m, s| m | (1 << s));
        let sys = FlowSystem::new(&net, drained_mask)?;
        let n = sys.n;
        let ne = net.element_count();
        let mut s = FlowSolver {
            sys,
            pi: vec![0.0; nk],
            pi_well: 0.0,
            apertures: vec![0.0; ne],
            knot_apertures: vec![[0.0; 3]; ne],
            conducts: vec![false; ne],
            volume_old: vec![0.0; nk],
            volume: vec![0.0; nk],
            time: 0.0,
            balance: Balance::default(),
            rhs: vec![0.0; n],
            flux: vec![0.0; nk],
            delta: vec![0.0; nk],
            inactive: vec![false; n],
            split_storage: vec![0.0; nk],
            iterate: None,
            fill: None,
            cavitation: None,
            void: vec![0.0; nk],
            leak: LeakOff::new(c_l, ne, n),
            net,
            params,
        };
        s.set_apertures_at_knots(apertures, at_knots, conducts)?;
        s.volume_old.clone_from(&s.volume);
        Ok(s)
    }

    /// The fixed-stress split's storage (Kim, Tchelepi and Juanes 2011): `beta[e][c]`
    /// (m3/Pa, >= 0) is the pore volume element `e` gives its knot `c` per unit rise of
    /// that knot's pressure through the mechanics (about `A / (3 kn)` for an intact
    /// joint). The next steps then add to each knot the volume
    /// `dV = beta (p - p_it) / (1 + (p - P0) / K_f)` (so that its fluid mass is
    /// `beta (p - p_it)`), `p_it` being the coupling iterate's pressure
    /// ([`FlowSolver::set_iterate`]): the flow anticipates how the mechanics will answer
    /// its pressure, which stabilises the staggered iteration where the fluid is much
    /// stiffer than the pore space. `dV` is pore volume like any other (the balance holds
    /// to round-off); it is the difference between the flow's pore volume and the
    /// mechanics', and vanishes as the iterate converges. All zero (the default): the
    /// drained split.
    pub fn set_split_storage(&mut self, beta: &[[f64; 3]]) {
        self.split_storage.iter_mut().for_each(|v| *v = 0.0);
        for (t, b) in self.net.elements.iter().zip(beta) {
            for (&k, &v) in t.iter().zip(b) {
                self.split_storage[k as usize] += v;
            }
        }
    }

    /// The knot pressures (Pa, compression-positive) of the coupling iterate the next
    /// step's split storage refers to; `None`: the step's start pressures.
    pub fn set_iterate(&mut self, pressures: Option<&[f64]>) {
        let p0 = self.params.pore_pressure;
        match (pressures, &mut self.iterate) {
            (None, it) => *it = None,
            (Some(p), Some(v)) => {
                for (a, b) in v.iter_mut().zip(p) {
                    *a = b - p0;
                }
            }
            (Some(p), it) => *it = Some(p.iter().map(|x| x - p0).collect()),
        }
    }

    fn update_volumes(&mut self) {
        self.volume.iter_mut().for_each(|v| *v = 0.0);
        for (e, t) in self.net.elements.iter().enumerate() {
            if self.conducts[e] {
                for (&k, a) in t.iter().zip(self.knot_apertures[e]) {
                    self.volume[k as usize] += a * self.net.areas[e] / 3.0;
                }
            }
        }
    }

    /// Set the hydraulic aperture of every element, m, and whether it conducts (with
    /// `crack_flow` on, intact joints do not: see [`super::conducting`]). A
    /// non-conducting element carries neither flow nor storage. Conducting apertures must
    /// be finite and > 0. They hold from the next step on (the change of pore volume is
    /// charged to that step's balance: new pore volume is filled from the network at the
    /// knot's pressure, lost pore volume pushes its fluid into the network).
    pub fn set_apertures(&mut self, apertures: &[f64], conducts: &[bool]) -> Result<(), FlowError> {
        let at_knots: Vec<[f64; 3]> = apertures.iter().map(|&a| [a; 3]).collect();
        self.set_apertures_at_knots(apertures, &at_knots, conducts)
    }

    /// [`FlowSolver::set_apertures`] with the storage apart from the conductance: element
    /// `e` conducts with `apertures[e]` (the cubic law) and stores `at_knots[e][c] A / 3`
    /// at its knot `c` (m). The mechanics gives a cracked joint's faces each knot's own
    /// pressure, so its pore volume at a knot is its opening there: the volume that knot's
    /// pressure works on (`coupling`'s module docs). Conducting apertures at the knots
    /// must be finite and > 0 too.
    pub fn set_apertures_at_knots(
        &mut self,
        apertures: &[f64],
        at_knots: &[[f64; 3]],
        conducts: &[bool],
    ) -> Result<(), FlowError> {
        let ne = self.net.element_count();
        if apertures.len() != ne || conducts.len() != ne || at_knots.len() != ne {
            return Err(FlowError::Network(format!(
                "{ne} elements but {} apertures, {} apertures at knots and {} conduct flags",
                apertures.len(),
                at_knots.len(),
                conducts.len()
            )));
        }
        let bad = |a: f64| !(a.is_finite() && a > 0.0);
        if let Some(e) = (0..ne).find(|&e| conducts[e] && bad(apertures[e])) {
            return Err(FlowError::Aperture {
                element: e,
                value: apertures[e],
            });
        }
        if let Some(e) = (0..ne).find(|&e| conducts[e] && at_knots[e].iter().any(|&a| bad(a))) {
            let value = at_knots[e]
                .into_iter()
                .find(|&a| bad(a))
                .unwrap_or(f64::NAN);
            return Err(FlowError::Aperture { element: e, value });
        }
        if let Some(cap) = self.fill {
            let kf = self.params.bulk_modulus;
            for e in (0..ne).filter(|&e| conducts[e] && !self.conducts[e]) {
                for (&k, a) in self.net.elements[e].iter().zip(at_knots[e]) {
                    let v = a.min(cap) * self.net.areas[e] / 3.0;
                    let k = k as usize;
                    self.volume_old[k] += v;
                    let m = v * (1.0 + self.pi[k] / kf);
                    self.balance.from_rock += m;
                    self.balance.joints += m;
                }
            }
        }
        self.apertures.copy_from_slice(apertures);
        self.knot_apertures.copy_from_slice(at_knots);
        self.conducts.copy_from_slice(conducts);
        self.update_volumes();
        Ok(())
    }

    /// Which elements are fracture faces (the coupled model: joints that are hydraulic
    /// fractures, failed and opened past `a0`): each flagged element that conducts
    /// ([`FlowSolver::set_apertures`], so call this after it) and has not opened before
    /// opens now, at [`FlowSolver::time`]; from then on it leaks off while it conducts
    /// (Carter's law, the module `leak_off`). An element once opened keeps its opening
    /// time whatever the flags say later. Leak-off needs
    /// [`FlowParams::leak_off_coefficient`] > 0.
    pub fn set_fracture(&mut self, fracture: &[bool]) -> Result<(), FlowError> {
        let ne = self.net.element_count();
        if fracture.len() != ne {
            return Err(FlowError::Network(format!(
                "{ne} elements but {} fracture flags",
                fracture.len()
            )));
        }
        self.leak.open(fracture, &self.conducts, self.time);
        Ok(())
    }

    /// The opening time `t0` of every element, s (infinite for an element that has not
    /// opened): [`FlowSolver::set_fracture`].
    pub fn opening_times(&self) -> &[f64] {
        &self.leak.opened
    }

    /// The aperture `cap` (m) up to which an element that starts conducting
    /// ([`FlowSolver::set_apertures`]) comes full of fluid at its knots' pressures,
    /// drawn from the rock (`None`, the default: its whole pore volume is filled from the
    /// network). The rock is taken as saturated: a joint that breaks holds the pore
    /// fluid of its closed aperture (`a0`, the propagation cases' `cap`), while what it
    /// has opened beyond that must be filled by the fracture's fluid (or stays void, at
    /// the cavitation pressure, [`FlowSolver::set_cavitation`]). The fluid given is
    /// [`Balance::from_rock`]. Not written to checkpoints: the caller sets it again on
    /// resume.
    pub fn fill_from_rock(&mut self, cap: Option<f64>) {
        self.fill = cap;
    }

    /// The cavitation pressure, Pa (absolute, compression-positive; `None`, the default:
    /// no bound). With a bound no knot's pressure falls below it: a knot whose pore
    /// volume grows faster than fluid reaches it stays at the cavitation pressure with
    /// part of its volume empty (the fluid lag behind a fracture's tip), and is full
    /// again once the fluid that reached it fills that void. Each step finds the
    /// cavitating knots by an active-set iteration (a knot at the bound is held there by
    /// a penalty on its diagonal; a free knot below the bound is held, a held knot whose
    /// inflow exceeds its void is freed). Not written to checkpoints (the voids are).
    pub fn set_cavitation(&mut self, pressure: Option<f64>) {
        self.cavitation = pressure.map(|p| p - self.params.pore_pressure);
    }

    /// `flux = K pi` per knot (net outflow into the network, m3/s).
    fn flux_into(&mut self, use_delta: bool) {
        let c = 1.0 / (12.0 * self.params.viscosity);
        self.flux.iter_mut().for_each(|f| *f = 0.0);
        for (e, t) in self.net.elements.iter().enumerate() {
            if !self.conducts[e] {
                continue;
            }
            let tr = self.apertures[e].powi(3) * c;
            let g = &self.net.geometric[e];
            let p = t.map(|k| {
                let k = k as usize;
                self.pi[k] + if use_delta { self.delta[k] } else { 0.0 }
            });
            let f = [
                g[0] * p[0] + g[3] * p[1] + g[4] * p[2],
                g[3] * p[0] + g[1] * p[1] + g[5] * p[2],
                g[4] * p[0] + g[5] * p[1] + g[2] * p[2],
            ];
            for i in 0..3 {
                self.flux[t[i] as usize] += tr * f[i];
            }
        }
    }

    /// 3DEC's explicit stability limit `min_k V_k / (K_f sum_j k_kj)`, s, over the knots
    /// that are not drained, with `sum_j k_kj` the diagonal of the conductance matrix at
    /// the current apertures (infinite when nothing conducts).
    pub fn explicit_time_step(&self) -> f64 {
        let c = 1.0 / (12.0 * self.params.viscosity);
        let mut diag = vec![0.0; self.net.knot_count()];
        for (e, t) in self.net.elements.iter().enumerate() {
            if self.conducts[e] {
                let tr = self.apertures[e].powi(3) * c;
                let g = &self.net.geometric[e];
                for i in 0..3 {
                    diag[t[i] as usize] += tr * g[i];
                }
            }
        }
        (0..diag.len())
            .filter(|&k| self.sys.unknown[k] != NONE && diag[k] > 0.0)
            .map(|k| self.volume[k] / (self.params.bulk_modulus * diag[k]))
            .fold(f64::INFINITY, f64::min)
    }

    /// One backward-Euler step of length `dt`, s (> 0), under `control`; commits it.
    pub fn step(&mut self, dt: f64, control: WellControl) -> Result<StepReport, FlowError> {
        crate::profile::time(crate::profile::Part::Flow, || {
            self.step_untimed(dt, control)
        })
    }

    fn step_untimed(&mut self, dt: f64, control: WellControl) -> Result<StepReport, FlowError> {
        check_positive("dt", dt)?;
        let kf = self.params.bulk_modulus;
        let nk = self.net.knot_count();
        let (q, p_target) = match control {
            WellControl::Rate(q) if q.is_finite() => (q, None),
            WellControl::Pressure(p) if p.is_finite() => (0.0, Some(p - self.params.pore_pressure)),
            WellControl::Rate(v) | WellControl::Pressure(v) => {
                return Err(FlowError::Parameter {
                    name: "well control",
                    value: v,
                    reason: "must be finite",
                })
            }
        };
        // Knots held at the cavitation pressure: those with a void at the step's start.
        let mut held: Vec<bool> = (0..nk)
            .map(|k| {
                let u = self.sys.unknown[k];
                self.cavitation.is_some() && self.void[k] > 0.0 && u != NONE && u != 0
            })
            .collect();
        self.leak.step_volumes(
            &self.net,
            &self.sys.unknown,
            &self.conducts,
            (self.time, dt),
        );
        if self.leak.active {
            self.leak
                .first_regimes(&self.sys.unknown, &self.pi, self.pi_well, p_target);
        }
        let mut sets = 0usize;
        let max_change = loop {
            let max_change = self.solve_increments(dt, q, p_target, &held)?;
            if self.cavitation.is_none() && !self.leak.active {
                break max_change;
            }
            sets += 1;
            if sets > MAX_ACTIVE_SETS {
                return Err(FlowError::Network(format!(
                    "the cavitating and leaking knots did not settle in {MAX_ACTIVE_SETS} active sets at t = {:.4} s",
                    self.time
                )));
            }
            self.flux_into(true);
            let mut changed = false;
            if let Some(pc) = self.cavitation {
                for (k, h) in held.iter_mut().enumerate() {
                    let u = self.sys.unknown[k];
                    if u == NONE || u == 0 || self.inactive[u as usize] {
                        continue;
                    }
                    let flip = if *h {
                        self.knot_storage_change(k, kf) + dt * self.flux[k] < 0.0
                    } else {
                        self.pi[k] + self.delta[k] < pc - 1.0
                    };
                    if flip {
                        *h = !*h;
                        changed = true;
                    }
                }
            }
            if self.leak.active {
                self.reaching_into(dt, q, p_target.is_some());
                let (pi, delta) = (&self.pi, &self.delta);
                changed |= self.leak.settle(
                    &self.sys.unknown,
                    |k| pi[k] + delta[k],
                    self.pi_well + self.rhs[0],
                    &held,
                    p_target.is_some(),
                );
            }
            if !changed {
                break max_change;
            }
        };
        let dw = self.rhs[0];
        self.flux_into(true);
        let (mut leaked, mut leaked_well) = (0.0, 0.0);
        if self.leak.active {
            for u in 0..self.sys.n {
                leaked += self.leak.leaked(u);
            }
            leaked_well = self.leak.leaked(0);
        }
        let mut joints = 0.0;
        let mut drained = 0.0;
        let mut tied = 0.0;
        let mut removed = 0.0;
        for (k, &held_k) in held.iter().enumerate() {
            let u = self.sys.unknown[k];
            let split = self.split_change(k);
            let mut dm = self.knot_storage_change(k, kf);
            if held_k {
                // At the cavitation pressure: what flowed in is stored, the rest of its
                // volume is void.
                let inflow = -dt * self.flux[k];
                self.void[k] = dm - inflow;
                dm = inflow;
            } else {
                self.void[k] = 0.0;
            }
            if split != 0.0 {
                // The split's storage is pore volume from now on (see set_split_storage).
                self.volume[k] += split / (1.0 + (self.pi[k] + self.delta[k]) / kf);
            }
            if u != NONE && self.inactive[u as usize] {
                // Its elements stopped conducting: their fluid leaves the model.
                removed -= dm;
                continue;
            }
            joints += dm;
            match u {
                NONE => drained -= dt * self.flux[k] + dm,
                0 => tied += dm + dt * self.flux[k],
                _ => {}
            }
        }
        let well = self.params.well_volume * dw / kf;
        let injected = match p_target {
            None => dt * q,
            Some(_) => well + tied + leaked_well,
        };
        for k in 0..nk {
            self.pi[k] += self.delta[k];
        }
        self.pi_well += dw;
        self.volume_old.clone_from(&self.volume);
        self.time += dt;
        let b = &mut self.balance;
        b.injected += injected;
        b.gross_injected += injected.abs();
        b.well += well;
        b.joints += joints;
        b.drained += drained;
        b.removed += removed;
        b.leaked += leaked;
        Ok(StepReport {
            time: self.time,
            dt,
            well_pressure: self.well_pressure(),
            rate: injected / dt,
            max_knot_change: max_change,
            balance: self.balance,
            explicit_ratio: dt / self.explicit_time_step(),
        })
    }

    /// Assemble `S + dt K` and the right-hand side of one step with the knots `held` at
    /// the cavitation pressure, factor and solve: the increments go to `delta` (and the
    /// well's to `rhs[0]`). Returns the largest knot increment off the well, Pa.
    fn solve_increments(
        &mut self,
        dt: f64,
        q: f64,
        p_target: Option<f64>,
        held: &[bool],
    ) -> Result<f64, FlowError> {
        let kf = self.params.bulk_modulus;
        let nk = self.net.knot_count();
        // Matrix S + dt K.
        self.sys.values.iter_mut().for_each(|v| *v = 0.0);
        self.sys.values[self.sys.diag_slot[0]] += self.params.well_volume / kf;
        for k in 0..nk {
            let u = self.sys.unknown[k];
            if u != NONE {
                self.sys.values[self.sys.diag_slot[u as usize]] +=
                    self.volume[k] / kf + self.split_storage[k];
            }
        }
        let c = dt / (12.0 * self.params.viscosity);
        for (e, s) in self.sys.slots.iter().enumerate() {
            if !self.conducts[e] {
                continue;
            }
            let tr = self.apertures[e].powi(3) * c;
            let g = &self.net.geometric[e];
            for i in 0..3 {
                if s[i] != NONE {
                    self.sys.values[s[i] as usize] += tr * g[i];
                }
            }
            let t = &self.net.elements[e];
            for (i, (a, b)) in [(0usize, 1usize), (0, 2), (1, 2)].into_iter().enumerate() {
                let si = s[3 + i];
                if si != NONE {
                    let same = self.sys.unknown[t[a] as usize] == self.sys.unknown[t[b] as usize];
                    self.sys.values[si as usize] += tr * g[3 + i] * if same { 2.0 } else { 1.0 };
                }
            }
        }
        // Right-hand side dt Q - dt K pi^n - dV (1 + pi^n / K_f).
        self.flux_into(false);
        self.rhs.iter_mut().for_each(|r| *r = 0.0);
        self.rhs[0] = dt * q;
        for k in 0..nk {
            let u = self.sys.unknown[k];
            if u != NONE {
                self.rhs[u as usize] -= dt * self.flux[k]
                    + (self.volume[k] - self.volume_old[k]) * (1.0 + self.pi[k] / kf)
                    + self.void[k]
                    + self.split_storage[k] * (self.pi[k] - self.iterate_at(k));
            }
        }
        if self.leak.active {
            // Carter's volume off the unknowns above P0.
            for (u, r) in self.rhs.iter_mut().enumerate() {
                *r -= self.leak.carter_sink(u);
            }
        }
        // Knots with no storage (no conducting element) hold their pressure.
        for u in 0..self.sys.n {
            let d = self.sys.diag_slot[u];
            if self.sys.values[d] == 0.0 {
                self.sys.values[d] = 1.0;
                self.rhs[u] = 0.0;
                self.inactive[u] = true;
            } else {
                self.inactive[u] = false;
            }
        }
        // Cavitating knots are held at the cavitation pressure.
        if let Some(pc) = self.cavitation {
            for (k, &h) in held.iter().enumerate() {
                let u = self.sys.unknown[k] as usize;
                if h && !self.inactive[u] {
                    self.hold(u, pc - self.pi[k]);
                }
            }
        }
        // Unknowns at the leak-off's bound are held at P0.
        for k in 0..nk {
            let u = self.sys.unknown[k];
            if u != NONE && u != 0 && !self.inactive[u as usize] && self.leak.at_pore(u as usize) {
                self.hold(u as usize, -self.pi[k]);
            }
        }
        if p_target.is_none() && self.leak.at_pore(0) {
            self.hold(0, -self.pi_well);
        }
        // Prescribed well pressure: unknown 0 is known; move its column to the right.
        if let Some(pt) = p_target {
            let dw = pt - self.pi_well;
            for s in self.sys.col_ptr[0]..self.sys.col_ptr[1] {
                let r = self.sys.row_idx[s];
                if r != 0 {
                    self.rhs[r] -= self.sys.values[s] * dw;
                    self.sys.values[s] = 0.0;
                }
            }
            self.sys.values[self.sys.diag_slot[0]] = 1.0;
            self.rhs[0] = dw;
        }
        self.sys.factor_solve(&mut self.rhs)?;
        // Increments per knot, balance at the new pressures.
        let mut max_change: f64 = 0.0;
        for k in 0..nk {
            let u = self.sys.unknown[k];
            self.delta[k] = if u == NONE { 0.0 } else { self.rhs[u as usize] };
            if u != 0 && u != NONE {
                max_change = max_change.max(self.delta[k].abs());
            }
        }
        Ok(max_change)
    }

    /// Hold unknown `u` at the increment `d` (Pa) in the system being assembled: a penalty
    /// `1e12` times its diagonal.
    fn hold(&mut self, u: usize, d: f64) {
        let slot = self.sys.diag_slot[u];
        let big = 1e12 * self.sys.values[slot];
        self.sys.values[slot] += big;
        self.rhs[u] += big * d;
    }

    /// The fluid that reached every unknown over its storage change in the solve just
    /// made (`delta`, `rhs[0]`, `flux` at the new pressures), m3, into the leak-off's
    /// `reaching`: the inflow from the network less the storage change, and for the
    /// well's unknown under a rate (`well_prescribed` false) the injection less the
    /// well's storage change.
    fn reaching_into(&mut self, dt: f64, q: f64, well_prescribed: bool) {
        let kf = self.params.bulk_modulus;
        self.leak.reaching.iter_mut().for_each(|v| *v = 0.0);
        for k in 0..self.net.knot_count() {
            let u = self.sys.unknown[k];
            if u != NONE {
                let need = self.knot_storage_change(k, kf) + dt * self.flux[k];
                self.leak.reaching[u as usize] -= need;
            }
        }
        if !well_prescribed {
            self.leak.reaching[0] += dt * q - self.params.well_volume * self.rhs[0] / kf;
        }
    }

    /// The fluid in the well and the network, m3 (as volume at `P0`): each knot's pore
    /// volume times `1 + (p - P0) / K_f`, less its void, and the well's likewise.
    pub fn stored_fluid(&self) -> f64 {
        let kf = self.params.bulk_modulus;
        let knots: f64 = (0..self.pi.len())
            .map(|k| self.volume[k] * (1.0 + self.pi[k] / kf) - self.void[k])
            .sum();
        knots + self.params.well_volume * (1.0 + self.pi_well / kf)
    }

    /// Stored fluid knot `k` needs over the step to be full at its new pressure, m3 (at
    /// `P0`): compression, change of pore volume and the void at the step's start, and
    /// the split's storage; `delta` holds the step's increments.
    fn knot_storage_change(&self, k: usize, kf: f64) -> f64 {
        self.volume[k] * self.delta[k] / kf
            + (self.volume[k] - self.volume_old[k]) * (1.0 + self.pi[k] / kf)
            + self.void[k]
            + self.split_change(k)
    }

    /// The fixed-stress split's storage of knot `k` over the step, m3: its storage times
    /// the new pressure's departure from the coupling iterate's (0 for drained knots).
    fn split_change(&self, k: usize) -> f64 {
        if self.sys.unknown[k] == NONE {
            0.0
        } else {
            self.split_storage[k] * (self.pi[k] + self.delta[k] - self.iterate_at(k))
        }
    }

    /// Pressure minus `P0` of knot `k` at the coupling iterate, Pa.
    fn iterate_at(&self, k: usize) -> f64 {
        self.iterate.as_ref().map_or(self.pi[k], |v| v[k])
    }

    /// Well pressure, Pa, compression-positive.
    pub fn well_pressure(&self) -> f64 {
        self.params.pore_pressure + self.pi_well
    }

    /// Pressure of network knot `k`, Pa, compression-positive.
    pub fn knot_pressure(&self, k: usize) -> f64 {
        self.params.pore_pressure + self.pi[k]
    }

    /// Every network knot's pressure less the pore pressure, `p - P0`, Pa,
    /// compression-positive.
    pub fn excess_pressures(&self) -> &[f64] {
        &self.pi
    }

    /// Pressures of all network knots, Pa, compression-positive.
    pub fn pressures(&self) -> Vec<f64> {
        self.pi
            .iter()
            .map(|p| p + self.params.pore_pressure)
            .collect()
    }

    /// Time since the start, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Cumulative volume balance.
    pub fn balance(&self) -> Balance {
        self.balance
    }

    /// The network.
    pub fn network(&self) -> &FlowNetwork {
        &self.net
    }

    /// The parameters.
    pub fn params(&self) -> &FlowParams {
        &self.params
    }

    /// Number of unknowns (the well with its open-hole knots, plus the free knots).
    pub fn unknowns(&self) -> usize {
        self.sys.n
    }

    /// Number of stored entries of the lower triangle of the system matrix.
    pub fn pattern_entries(&self) -> usize {
        self.sys.row_idx.len()
    }
}
