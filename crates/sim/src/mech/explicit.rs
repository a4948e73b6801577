//! Explicit dynamic relaxation, 3DEC's scheme: the reference solver for the implicit PCG.
//!
//! It seeks the same equilibrium `A u = b` as [`pcg`](super::pcg::pcg) (`b` from
//! [`Mechanics::load`], `A` the matrix-free [`Operator`]) by pseudo-time stepping a damped
//! dynamic system to rest:
//!
//! ```text
//! f^n       = b - A u^n                                   (unbalanced force, N)
//! f_d^n     = f^n - alpha |f^n| sign(v^{n-1/2})            (local non-viscous damping)
//! v^{n+1/2} = v^{n-1/2} + f_d^n / m                        (central difference, dt = 1)
//! u^{n+1}   = u^n + v^{n+1/2}
//! ```
//!
//! per degree of freedom, with `sign(0) = 0` and `alpha` = 0.8 (3DEC's default local
//! damping). **Mass scaling**: the time step is fixed to 1 (dimensionless) and each free
//! dof `d` gets the fictitious mass
//!
//! ```text
//! m_d = c * R_d,   R_d = sum_k |A_dk|   (Gershgorin row sum, N/m),   c = (1 + alpha) / 4,
//! ```
//!
//! c = 0.45 at alpha = 0.8. Stability: undamped, the central difference at `dt = 1` needs
//! every eigenvalue of `M^{-1} A` at most 4 (`omega dt <= 2`); Gershgorin on the rows of
//! `M^{-1} A` bounds them by `R_d / m_d`. The local damping multiplies the force by
//! `1 + alpha` whenever it opposes the velocity (deceleration), which raises the effective
//! stiffness of the highest modes by that factor, hence `c = (1 + alpha) / 4` rather than
//! 3DEC's undamped `1/4`. Measured on the joint-dominated test model (`kn = 100 E/h`), where
//! the Gershgorin bound is nearly tight (`lambda_max(M^{-1} A) = 0.982 * 4` at `c = 1/4`):
//! `c` = 0.25, 0.30, 0.35, 0.40 diverge within 240-740 steps, 0.45 is stable. The row sums
//! are taken from the block stiffness rows and, for each sub-contact spring `S` (3 x 3) on a
//! node, twice the row sums of `|S|` (its diagonal block and its coupling to the partner
//! node). The masses are given in N/m because the step is 1 (kg = N s^2 / m with s the
//! pseudo-time unit).
//!
//! Convergence is measured exactly as in the implicit solver, by the unbalanced force
//! `||b - A u|| <= tol * reference` with `reference` from [`Mechanics::load_and_reference`],
//! checked every [`ExplicitSettings::check_every`] steps. Every update is per dof and the
//! norms use [`dot`], so the result does not depend on the number of threads.

use std::time::Instant;

use rayon::prelude::*;

use super::operator::{dot, Operator};
use super::Mechanics;
use crate::model::BlockModel;

/// Sentinel for "no joint" in the operator's block-to-joint table.
const NONE: u32 = u32::MAX;

/// Parameters of the dynamic relaxation (defaults: 3DEC's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExplicitSettings {
    /// Relative unbalanced-force tolerance, `||b - A u|| / ||f_ext||` (default 1e-6, as
    /// the implicit solver's).
    pub tolerance: f64,
    /// Step limit (default 1,000,000).
    pub max_steps: usize,
    /// Local damping coefficient `alpha`, dimensionless, in `[0, 1)` (default 0.8, 3DEC's
    /// default local damping).
    pub damping: f64,
    /// Mass-scaling factor `c` in `m_d = c R_d`, dimensionless (default
    /// `(1 + 0.8) / 4 = 0.45`: the Gershgorin bound of the central-difference stability
    /// limit at unit time step, raised by the damping's `1 + alpha`; smaller values
    /// diverge on joint-dominated models, larger ones converge more slowly).
    pub mass_factor: f64,
    /// Check the residual norm every this many steps (default 10; it costs one
    /// dot product).
    pub check_every: usize,
}

impl Default for ExplicitSettings {
    fn default() -> Self {
        ExplicitSettings {
            tolerance: 1e-6,
            max_steps: 1_000_000,
            damping: 0.8,
            mass_factor: 0.45,
            check_every: 10,
        }
    }
}

/// Statistics of one dynamic-relaxation solve.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ExplicitStats {
    /// Steps taken (each one operator application).
    pub steps: usize,
    /// Final `||b - A u|| / reference`.
    pub ratio: f64,
    /// Wall time of the stepping (mass computation included), s.
    pub seconds: f64,
    /// `(step, ratio)` at every check, for convergence-rate estimates.
    pub history: Vec<(usize, f64)>,
}

impl ExplicitStats {
    /// For a run stopped before `tol`: the steps at which the ratio would reach `tol`,
    /// extrapolated log-linearly from the second half of the history, and the rate there
    /// (decades per 1,000 steps); `None` without enough history. The rate keeps falling
    /// as a run goes on (the slow continuum modes take over), so this is a **lower
    /// bound**.
    pub fn extrapolate_steps(&self, tol: f64) -> Option<(f64, f64)> {
        let h = &self.history;
        if h.len() < 4 {
            return None;
        }
        let (s0, r0) = h[h.len() / 2];
        let (s1, r1) = h[h.len() - 1];
        let rate = (r0.log10() - r1.log10()) / (s1 - s0) as f64;
        if rate.is_nan() || rate <= 0.0 {
            return None;
        }
        let more = (r1.log10() - tol.log10()) / rate;
        Some((s1 as f64 + more.max(0.0), 1000.0 * rate))
    }
}

/// Why a dynamic-relaxation solve failed.
#[derive(Debug, thiserror::Error)]
pub enum ExplicitError {
    /// Not converged within the step limit; the statistics so far are kept (the
    /// displacement is left at the last step).
    #[error("dynamic relaxation did not converge in {} steps (residual ratio {:.3e}, tolerance {tol:.1e})", stats.steps, stats.ratio)]
    NotConverged {
        /// Statistics up to the step limit.
        stats: ExplicitStats,
        /// Tolerance asked.
        tol: f64,
    },
    /// The residual became NaN or infinite (unstable: mass factor too small).
    #[error("dynamic relaxation broke down at step {0} (NaN or infinite unbalanced force)")]
    Breakdown(usize),
    /// Bad settings or inputs.
    #[error("dynamic relaxation: {0}")]
    Input(String),
}

/// Gershgorin row sums `R_d = sum_k |A_dk|` of the operator, N/m (the full rows, fixed
/// columns included, which only overestimates). Computed per block, so deterministic.
pub fn abs_row_sums(op: &Operator) -> Vec<f64> {
    let mut r = vec![0.0; op.len()];
    r.par_chunks_mut(12).enumerate().for_each(|(b, rb)| {
        let k = &op.block_k[b];
        let base = 12 * b;
        for (i, ri) in rb.iter_mut().enumerate() {
            *ri = k[12 * i..12 * i + 12].iter().map(|a| a.abs()).sum();
        }
        for &(j, side) in &op.block_joints[b] {
            if j == NONE {
                break;
            }
            let s = &op.joint_k[j as usize];
            let open = op.contact_open[j as usize];
            for (c, pair) in op.contacts[j as usize].iter().enumerate() {
                let local = 3 * pair[side as usize] as usize - base;
                let w = super::operator::contact_weight(open, c);
                for a in 0..3 {
                    let row: f64 = s[3 * a..3 * a + 3].iter().map(|x| x.abs()).sum();
                    rb[local + a] += 2.0 * w * row;
                }
            }
        }
    });
    r
}

/// Scaled nodal masses `m_d = factor * R_d` for a unit time step, N/m (see the module
/// documentation); 0 on fixed dofs.
pub fn scaled_masses(op: &Operator, factor: f64) -> Vec<f64> {
    let mut m = abs_row_sums(op);
    m.par_iter_mut()
        .zip(op.free.par_iter())
        .for_each(|(mi, &f)| *mi = if f { factor * *mi } else { 0.0 });
    m
}

/// `sign(x)` with `sign(0) = 0` (unlike `f64::signum`).
#[inline]
fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Relax `A u = b` from the current `u` (m) at rest: dynamic relaxation with local
/// damping and mass scaling, as in the module documentation. Converged when
/// `||b - A u|| <= settings.tolerance * reference` (`reference` in N; with
/// `reference = 0` it returns at once). Fixed dofs of `u` are left alone.
pub fn relax(
    op: &Operator,
    b: &[f64],
    u: &mut [f64],
    reference: f64,
    settings: &ExplicitSettings,
) -> Result<ExplicitStats, ExplicitError> {
    let t0 = Instant::now();
    let n = op.len();
    if b.len() != n || u.len() != n {
        return Err(ExplicitError::Input(format!(
            "{n} unknowns, but b has {} and u {}",
            b.len(),
            u.len()
        )));
    }
    if !(0.0..1.0).contains(&settings.damping) || settings.mass_factor <= 0.0 {
        return Err(ExplicitError::Input(format!(
            "damping must be in [0, 1) (got {}) and the mass factor positive (got {})",
            settings.damping, settings.mass_factor
        )));
    }
    let check_every = settings.check_every.max(1);
    let mass = scaled_masses(op, settings.mass_factor);
    // Inverse mass; 0 on fixed dofs (and on any free dof with no stiffness at all,
    // which the operator cannot move either).
    let inv_m: Vec<f64> = mass
        .par_iter()
        .map(|&m| if m > 0.0 { 1.0 / m } else { 0.0 })
        .collect();
    drop(mass);
    let alpha = settings.damping;
    let target = settings.tolerance * reference;
    let mut v = vec![0.0; n];
    let mut f = vec![0.0; n];
    let mut stats = ExplicitStats::default();
    let mut step = 0usize;
    // Steps until the next residual check (a counter rather than `step % check_every`).
    let mut until_check = 0usize;
    loop {
        // f = b - A u (zero on fixed dofs: A writes 0 there, b is zero there).
        op.apply(u, &mut f);
        f.par_iter_mut()
            .zip(b.par_iter())
            .for_each(|(fi, bi)| *fi = bi - *fi);
        if until_check == 0 || step == settings.max_steps {
            until_check = check_every;
            let norm = dot(&f, &f).sqrt();
            if !norm.is_finite() {
                return Err(ExplicitError::Breakdown(step));
            }
            let ratio = if reference > 0.0 {
                norm / reference
            } else {
                0.0
            };
            stats.history.push((step, ratio));
            stats.steps = step;
            stats.ratio = ratio;
            if reference == 0.0 || norm <= target {
                stats.seconds = t0.elapsed().as_secs_f64();
                return Ok(stats);
            }
            if step >= settings.max_steps {
                stats.seconds = t0.elapsed().as_secs_f64();
                return Err(ExplicitError::NotConverged {
                    stats,
                    tol: settings.tolerance,
                });
            }
        }
        u.par_iter_mut()
            .zip(v.par_iter_mut())
            .zip(f.par_iter().zip(inv_m.par_iter()))
            .for_each(|((ui, vi), (&fi, &im))| {
                let fd = fi - alpha * fi.abs() * sign(*vi);
                *vi += fd * im;
                *ui += *vi;
            });
        step += 1;
        until_check -= 1;
    }
}

impl Mechanics {
    /// Solve for equilibrium under the current loads by explicit dynamic relaxation
    /// (the reference solver; see [`relax`]), from the current displacement at rest.
    /// Same equilibrium and convergence measure as [`Mechanics::solve`].
    pub fn solve_explicit(
        &mut self,
        model: &BlockModel,
        settings: &ExplicitSettings,
    ) -> Result<ExplicitStats, ExplicitError> {
        let (b, reference) = self.load_and_reference(model);
        relax(&self.op, &b, &mut self.u, reference, settings)
    }
}
