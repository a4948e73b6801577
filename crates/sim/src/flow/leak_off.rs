//! Carter leak-off from the fracture faces into the rock (Carter 1957, in Howard & Fast,
//! "Optimum fluid characteristics for fracture extension", API Drilling and Production
//! Practice; the law Nolte's G-function analysis of a shut-in assumes).
//!
//! **Law.** A fracture element `e` (area `A_e` of one face) wetted since its opening time
//! `t0_e` loses fluid through its two faces at `q_L = 2 C_L A_e / sqrt(t - t0_e)`, m3/s,
//! positive out of the fracture into the rock; `C_L` is the leak-off coefficient, m/s^0.5
//! ([`super::FlowParams::leak_off_coefficient`]). A step `[t_n, t_{n+1}]` takes its exact
//! integral `L_e = 2 C_L A_e (sqrt(t_{n+1} - t0_e) - sqrt(t_n - t0_e))`, computed as
//! `2 C_L A_e dt / (sqrt(t_{n+1} - t0_e) + sqrt(t_n - t0_e))` (no cancellation once
//! `t_n - t0_e >> dt`), a third from each of its knots, as its storage is lumped. The
//! volumes telescope: an element of fixed area has lost `2 C_L A_e sqrt(t - t0_e)` at `t`,
//! whatever the steps, while the bound below is not reached.
//!
//! **Opening time.** `t0_e` is the start of the first step in which the element conducts
//! and is flagged a fracture face ([`super::FlowSolver::set_fracture`]; the coupled model
//! flags the joints that are hydraulic fractures, failed and opened past `a0`): the time
//! the fracture's fluid reaches it. It is set once and never changes (a fracture that
//! closes goes on leaking from its `t0`); an element leaks while it conducts.
//!
//! **Bound.** The filtrate enters the rock only under a pressure above the pore pressure
//! `P0`, and the rock gives nothing back. Per unknown of the flow system (a free knot, or
//! the well with its open-hole knots) with Carter's volume `L` in the step, the volume
//! leaked is `l = L` if `p^{n+1} > P0`, `0 <= l <= L` at `p^{n+1} = P0`, `l = 0` if
//! `p^{n+1} < P0`: implicit like the rest of the step, found by an active set within it
//! (an unknown at `P0` is held there and leaks what reaches it). Drained knots (at `P0`)
//! and knots held at the cavitation pressure (dry) leak nothing; a prescribed well
//! pressure leaks Carter's volume at the well's unknown when it is above `P0`.
//!
//! **Invariants.** The volume leaked is a term of the step's mass balance
//! ([`super::Balance::leaked`]): `injected + from_rock = well + joints + drained +
//! leaked` to round-off. Leak-off takes no pressure below `P0`. With `C_L = 0`, or
//! before any element opens, a step is the step without leak-off, bit for bit. The
//! opening times are state (snapshots, checkpoints); the active set is found anew in every
//! step from the pressures.

use super::network::FlowNetwork;
use super::system::NONE;

/// Half-width of the band around `P0` in which an unknown's pressure counts as at `P0`
/// when its regime is chosen, Pa (as the cavitation bound's).
const PORE_BAND: f64 = 1.0;

/// The volume Carter's law takes over `[t, t + dt]` from both faces of an element of area
/// `area` (m2, one face) opened at `t0 <= t` (s), with the coefficient `c_l` (m/s^0.5),
/// m3: `2 c_l area (sqrt(t + dt - t0) - sqrt(t - t0))`, without cancellation.
pub(super) fn carter_volume(c_l: f64, area: f64, t0: f64, t: f64, dt: f64) -> f64 {
    let s = (t - t0).max(0.0);
    2.0 * c_l * area * dt / ((s + dt).sqrt() + s.sqrt())
}

/// How an unknown leaks off in a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Regime {
    /// Above `P0`: Carter's volume.
    Carter,
    /// Held at `P0`: what reaches it, between 0 and Carter's volume.
    AtPore,
    /// Below `P0`, dry or with nothing to leak: none.
    Dry,
}

impl Regime {
    /// The first guess from the unknown's pressure at the step's start, `pi = p - P0`, Pa.
    fn from_start(pi: f64) -> Regime {
        if pi > PORE_BAND {
            Regime::Carter
        } else if pi < -PORE_BAND {
            Regime::Dry
        } else {
            Regime::AtPore
        }
    }

    /// The next guess after a solve that gave the end pressure `pi_end = p^{n+1} - P0`
    /// (Pa) and left `reaching` (m3) of the fluid that came to the unknown over its own
    /// storage change: what it leaks when held at `P0`.
    fn next(self, carter: f64, pi_end: f64, reaching: f64) -> Regime {
        match self {
            Regime::Carter if pi_end < -PORE_BAND => Regime::AtPore,
            Regime::AtPore if reaching > carter => Regime::Carter,
            Regime::AtPore if reaching < 0.0 => Regime::Dry,
            Regime::Dry if pi_end > PORE_BAND => Regime::AtPore,
            r => r,
        }
    }

    /// The volume leaked, m3.
    fn leaked(self, carter: f64, reaching: f64) -> f64 {
        match self {
            Regime::Carter => carter,
            Regime::AtPore => reaching,
            Regime::Dry => 0.0,
        }
    }
}

/// The leak-off of a [`super::FlowSolver`]: the opening times and a step's active set.
pub(super) struct LeakOff {
    /// Carter's coefficient `C_L`, m/s^0.5.
    coefficient: f64,
    /// Opening time `t0` of every element, s; infinite: not opened.
    pub(super) opened: Vec<f64>,
    /// Carter's volume of the step at every unknown, m3.
    pub(super) carter: Vec<f64>,
    /// Regime of every unknown in the step.
    pub(super) regime: Vec<Regime>,
    /// The fluid that reached every unknown over its storage change in the last solve, m3.
    pub(super) reaching: Vec<f64>,
    /// Whether any unknown has a Carter volume in the step.
    pub(super) active: bool,
}

impl LeakOff {
    /// No element opened, for `elements` elements and `unknowns` unknowns.
    pub(super) fn new(coefficient: f64, elements: usize, unknowns: usize) -> LeakOff {
        LeakOff {
            coefficient,
            opened: vec![f64::INFINITY; elements],
            carter: vec![0.0; unknowns],
            regime: vec![Regime::Dry; unknowns],
            reaching: vec![0.0; unknowns],
            active: false,
        }
    }

    /// Open at `time` (s) every element flagged in `fracture` that conducts and has not
    /// opened before.
    pub(super) fn open(&mut self, fracture: &[bool], conducts: &[bool], time: f64) {
        for ((t0, &f), &c) in self.opened.iter_mut().zip(fracture).zip(conducts) {
            if f && c && *t0 == f64::INFINITY {
                *t0 = time;
            }
        }
    }

    /// Carter's volume at every unknown for the step `[time, time + dt]` (s), and whether
    /// any unknown has one ([`LeakOff::active`]).
    pub(super) fn step_volumes(
        &mut self,
        net: &FlowNetwork,
        unknown: &[u32],
        conducts: &[bool],
        (time, dt): (f64, f64),
    ) {
        self.carter.iter_mut().for_each(|v| *v = 0.0);
        self.active = false;
        if self.coefficient == 0.0 {
            return;
        }
        for (e, t) in net.elements.iter().enumerate() {
            let t0 = self.opened[e];
            if !(conducts[e] && t0 <= time) {
                continue;
            }
            let v = carter_volume(self.coefficient, net.areas[e], t0, time, dt) / 3.0;
            for &k in t {
                let u = unknown[k as usize];
                if u != NONE {
                    self.carter[u as usize] += v;
                    self.active = true;
                }
            }
        }
    }

    /// The first guess of the regimes, from the start pressures `pi` of the knots and
    /// `pi_well` of the well (Pa, minus `P0`), or, with a prescribed well pressure
    /// `p_target` (Pa, minus `P0`), from it for the well's unknown; unknowns without a
    /// Carter volume are dry.
    pub(super) fn first_regimes(
        &mut self,
        unknown: &[u32],
        pi: &[f64],
        pi_well: f64,
        p_target: Option<f64>,
    ) {
        for (k, &u) in unknown.iter().enumerate() {
            if u != NONE && u != 0 {
                let u = u as usize;
                self.regime[u] = if self.carter[u] > 0.0 {
                    Regime::from_start(pi[k])
                } else {
                    Regime::Dry
                };
            }
        }
        self.regime[0] = match p_target {
            _ if self.carter[0] == 0.0 => Regime::Dry,
            Some(pt) if pt > 0.0 => Regime::Carter,
            Some(_) => Regime::Dry,
            None => Regime::from_start(pi_well),
        };
    }

    /// The next regimes after a solve: `pi_end` of every knot and `pi_well_end` of the
    /// well (Pa, minus `P0`), `held` the knots at the cavitation pressure (dry), `reaching`
    /// as last computed; the well's unknown keeps its regime under a prescribed pressure
    /// (`well_prescribed`). Returns whether a regime changed.
    pub(super) fn settle(
        &mut self,
        unknown: &[u32],
        pi_end: impl Fn(usize) -> f64,
        pi_well_end: f64,
        held: &[bool],
        well_prescribed: bool,
    ) -> bool {
        let mut changed = false;
        for (k, &u) in unknown.iter().enumerate() {
            if u == NONE || u == 0 || self.carter[u as usize] == 0.0 {
                continue;
            }
            let u = u as usize;
            let next = if held[k] {
                Regime::Dry
            } else {
                self.regime[u].next(self.carter[u], pi_end(k), self.reaching[u])
            };
            changed |= next != self.regime[u];
            self.regime[u] = next;
        }
        if !well_prescribed && self.carter[0] > 0.0 {
            let next = self.regime[0].next(self.carter[0], pi_well_end, self.reaching[0]);
            changed |= next != self.regime[0];
            self.regime[0] = next;
        }
        changed
    }

    /// The volume unknown `u` leaks in the step at the current regimes, m3.
    pub(super) fn leaked(&self, u: usize) -> f64 {
        self.regime[u].leaked(self.carter[u], self.reaching[u])
    }

    /// Whether unknown `u` is held at `P0` in the step.
    pub(super) fn at_pore(&self, u: usize) -> bool {
        self.active && self.regime[u] == Regime::AtPore
    }

    /// Carter's volume the right-hand side of unknown `u` loses, m3 (0 unless it is above
    /// `P0`).
    pub(super) fn carter_sink(&self, u: usize) -> f64 {
        if self.regime[u] == Regime::Carter {
            self.carter[u]
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The step volumes telescope to `2 C_L A sqrt(t - t0)` over uneven steps, and the
    /// first step from the opening is `2 C_L A sqrt(dt)`.
    #[test]
    fn carter_volumes_telescope_to_the_square_root_law() {
        let (c, a, t0) = (3e-6, 0.7, 2.5);
        assert!((carter_volume(c, a, t0, t0, 0.04) / (2.0 * c * a * 0.2) - 1.0).abs() < 1e-15);
        let (mut t, mut v, mut dt) = (t0, 0.0, 1e-3);
        while t < 500.0 {
            v += carter_volume(c, a, t0, t, dt);
            t += dt;
            dt *= 1.37;
        }
        let want = 2.0 * c * a * (t - t0).sqrt();
        assert!((v / want - 1.0).abs() < 1e-13, "{v} vs {want}");
    }

    /// The regimes follow the complementarity of the bound: above `P0` Carter's volume,
    /// at `P0` what reaches the unknown, below nothing.
    #[test]
    fn regimes_follow_the_pressure_bound() {
        use Regime::*;
        assert_eq!(Regime::from_start(5.0), Carter);
        assert_eq!(Regime::from_start(0.5), AtPore);
        assert_eq!(Regime::from_start(-5.0), Dry);
        assert_eq!(Carter.next(1.0, -2.0, 0.0), AtPore);
        assert_eq!(Carter.next(1.0, -0.5, 0.0), Carter);
        assert_eq!(AtPore.next(1.0, 0.0, 1.5), Carter);
        assert_eq!(AtPore.next(1.0, 0.0, -0.1), Dry);
        assert_eq!(AtPore.next(1.0, 0.0, 0.4), AtPore);
        assert_eq!(Dry.next(1.0, 2.0, 0.0), AtPore);
        assert_eq!(Dry.next(1.0, -2.0, 0.0), Dry);
        assert_eq!(AtPore.leaked(1.0, 0.4), 0.4);
        assert_eq!(Carter.leaked(1.0, 0.4), 1.0);
        assert_eq!(Dry.leaked(1.0, 0.4), 0.0);
    }
}
