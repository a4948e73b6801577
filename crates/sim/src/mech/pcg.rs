//! Preconditioned conjugate gradients with the two-level preconditioner.
//!
//! One application of `M^{-1}` is a symmetric two-level cycle (multiplicative Schwarz):
//! damped block Jacobi `S = w D^{-1}` (`D`: each block's 12 x 12 diagonal block of `A`,
//! [`Operator::diagonal_block`]), the coarse continuum correction on the mesh vertices
//! `Q = P A_c^{-1} P^T` ([`Coarse`]) of the residual left, and block Jacobi again:
//!
//! `z1 = S r`, `z2 = z1 + Q (r - A z1)`, `z = z2 + S (r - A z2)`.
//!
//! It is symmetric, and positive definite while `w lambda_max(D^{-1} A) < 2`.
//! `lambda_max(D^{-1} A) <= 2`, because the springs' part of `A` is at most twice its own
//! block-diagonal part, and the measurements say it is close to 2: undamped, the cycle
//! gains nothing. Hence the damping `w` ([`SMOOTHING_DAMPING`]), which keeps
//! `w lambda_max <= 1.6`. Against the additive form `M^{-1} = Q + D^{-1}` it costs two
//! more operator products per iteration and takes about half the iterations. Measured on
//! the paper model's excavation solve (`blockfrac bench`, two runs each, alternated):
//! 19 against 35 iterations (undamped: 34), solve time 1.89 and 2.10 s against 2.19 and
//! 2.51 s.

use rayon::prelude::*;

use std::sync::Arc;

use super::coarse::Coarse;
use super::operator::{cholesky12, cholesky12_solve_lanes, dot, pack12, Operator, Packed12, LANES};

/// Damping of the block-Jacobi smoother. Measured on the paper model's excavation solve
/// (iterations to 1e-6): 1.0: 34, 0.8: 19, 0.7: 21, 0.6: 22, 0.5: 24.
pub const SMOOTHING_DAMPING: f64 = 0.8;

/// Statistics of one linear solve.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CgStats {
    /// Iterations taken.
    pub iterations: usize,
    /// Final `||r|| / ||b||` (or `||r|| / reference` when a reference norm is given).
    pub ratio: f64,
    /// Wall time of the iterations, s.
    pub seconds: f64,
}

/// Why a linear solve failed.
#[derive(Debug, thiserror::Error)]
pub enum CgError {
    /// Not converged within the iteration limit.
    #[error("conjugate gradients did not converge in {iterations} iterations (residual ratio {ratio:.3e}, tolerance {tol:.1e})")]
    NotConverged {
        /// Iterations taken.
        iterations: usize,
        /// Residual ratio reached.
        ratio: f64,
        /// Tolerance asked.
        tol: f64,
    },
    /// A NaN or a loss of positive definiteness.
    #[error("conjugate gradients broke down at iteration {0} (NaN or non-positive curvature)")]
    Breakdown(usize),
    /// A block's diagonal block is not positive definite.
    #[error("block {0}: its diagonal stiffness block is not positive definite")]
    BadBlock(usize),
}

/// The two-level preconditioner.
pub struct Preconditioner {
    /// Cholesky factors of the blocks' 12 x 12 diagonal blocks, packed in single precision.
    jacobi: Vec<Packed12>,
    coarse: Arc<Coarse>,
}

impl Preconditioner {
    /// Factor the block-Jacobi blocks; take ownership of the factored coarse level.
    pub fn new(op: &Operator, coarse: Coarse) -> Result<Preconditioner, CgError> {
        Ok(Preconditioner {
            jacobi: jacobi_factors(op)?,
            coarse: Arc::new(coarse),
        })
    }

    /// Recompute the block-Jacobi factors (after the springs changed) and, if given,
    /// replace the coarse level.
    pub fn refresh(&mut self, op: &Operator, coarse: Option<Coarse>) -> Result<(), CgError> {
        self.jacobi = crate::profile::time(crate::profile::Part::Jacobi, || jacobi_factors(op))?;
        if let Some(c) = coarse {
            self.coarse = Arc::new(c);
        }
        Ok(())
    }

    /// Recompute the block-Jacobi factors of `blocks` only (the blocks whose springs
    /// changed: the others' factors are the same function of the operator) and, if
    /// given, replace the coarse level.
    pub fn refresh_blocks(
        &mut self,
        op: &Operator,
        blocks: &[usize],
        coarse: Option<Coarse>,
    ) -> Result<(), CgError> {
        crate::profile::time(crate::profile::Part::Jacobi, || {
            for &b in blocks {
                self.jacobi[b] = jacobi_factor(op, b)?;
            }
            Ok(())
        })?;
        if let Some(c) = coarse {
            self.coarse = Arc::new(c);
        }
        Ok(())
    }

    /// The coarse level.
    pub fn coarse(&self) -> &Coarse {
        &self.coarse
    }

    /// The coarse level, shared (a snapshot keeps it to go back to it without
    /// refactoring).
    pub fn shared_coarse(&self) -> Arc<Coarse> {
        Arc::clone(&self.coarse)
    }

    /// Put back a coarse level taken with [`Preconditioner::shared_coarse`] (the
    /// block-Jacobi factors are left as they are).
    pub fn set_coarse(&mut self, coarse: Arc<Coarse>) {
        self.coarse = coarse;
    }

    /// `z = M^{-1} r`, zero on fixed dofs: one symmetric two-level cycle (see the
    /// module docs).
    pub fn apply(&self, op: &Operator, r: &[f64], z: &mut [f64], work: &mut Work) {
        let n = r.len();
        work.az.resize(n, 0.0);
        work.t.resize(n, 0.0);
        // Pre-smoothing from zero.
        self.smooth(op, r, z, false);
        // Coarse correction of the residual left.
        residual(op, r, z, &mut work.az, &mut work.t);
        self.coarse.add_correction(&work.t, z, &mut work.coarse);
        zero_fixed(op, z);
        // Post-smoothing of the residual left.
        residual(op, r, z, &mut work.az, &mut work.t);
        self.smooth(op, &work.t, z, true);
    }

    /// `z = w D^{-1} r` (or `z += ...` if `add`), zero on fixed dofs: damped block
    /// Jacobi, [`SMOOTH_CHUNK`] blocks a task.
    fn smooth(&self, op: &Operator, r: &[f64], z: &mut [f64], add: bool) {
        z.par_chunks_mut(12 * SMOOTH_CHUNK)
            .enumerate()
            .for_each(|(c, zc)| {
                let d = 12 * SMOOTH_CHUNK * c..12 * SMOOTH_CHUNK * c + zc.len();
                let blocks = SMOOTH_CHUNK * c..SMOOTH_CHUNK * c + zc.len() / 12;
                smooth_chunk(&self.jacobi[blocks], &op.free[d.clone()], &r[d], zc, add);
            });
    }
}

/// Blocks of one task of [`Preconditioner::smooth`].
const SMOOTH_CHUNK: usize = 64;

crate::wide_kernel! {
    /// `z = w D^{-1} r` (or `z += ...` if `add`) on consecutive blocks with factors
    /// `jacobi`, zero where `free` is false; [`LANES`] blocks at a time.
    fn smooth_chunk(jacobi: &[Packed12], free: &[bool], r: &[f64], z: &mut [f64], add: bool) {
        const IDENTITY: Packed12 = identity_packed();
        for (g, zg) in z.chunks_mut(12 * LANES).enumerate() {
            let first = g * LANES;
            let blocks = zg.len() / 12;
            let factors: [&Packed12; LANES] = std::array::from_fn(|q| {
                if q < blocks {
                    &jacobi[first + q]
                } else {
                    &IDENTITY
                }
            });
            let mut t = [[0.0; LANES]; 12];
            for q in 0..blocks {
                let base = 12 * (first + q);
                for (i, ti) in t.iter_mut().enumerate() {
                    ti[q] = if free[base + i] { r[base + i] } else { 0.0 };
                }
            }
            cholesky12_solve_lanes(&factors, &mut t);
            for (q, zb) in zg.chunks_mut(12).enumerate() {
                let base = 12 * (first + q);
                for (i, zi) in zb.iter_mut().enumerate() {
                    let v = if free[base + i] {
                        SMOOTHING_DAMPING * t[i][q]
                    } else {
                        0.0
                    };
                    *zi = if add { *zi + v } else { v };
                }
            }
        }
    }
}

/// The packed factor of the identity ([`Packed12`]: reciprocal diagonal), for the lanes
/// past the last block.
const fn identity_packed() -> Packed12 {
    let mut p = [0.0f32; 78];
    let mut i = 0;
    while i < 12 {
        p[i * (i + 1) / 2 + i] = 1.0;
        i += 1;
    }
    p
}

/// Scratch vectors of [`Preconditioner::apply`].
#[derive(Default)]
pub struct Work {
    coarse: Vec<f64>,
    az: Vec<f64>,
    t: Vec<f64>,
}

/// `t = r - A z` on the free dofs (zero on fixed ones); `az` is scratch.
fn residual(op: &Operator, r: &[f64], z: &[f64], az: &mut [f64], t: &mut [f64]) {
    op.apply(z, az);
    t.par_iter_mut()
        .zip(r.par_iter().zip(az.par_iter()))
        .zip(op.free.par_iter())
        .for_each(|((ti, (ri, ai)), fi)| *ti = if *fi { ri - ai } else { 0.0 });
}

/// Zero the fixed dofs of `z`.
fn zero_fixed(op: &Operator, z: &mut [f64]) {
    z.par_iter_mut().zip(op.free.par_iter()).for_each(|(v, f)| {
        if !f {
            *v = 0.0;
        }
    });
}

/// Cholesky factors of every block's 12 x 12 diagonal block.
fn jacobi_factors(op: &Operator) -> Result<Vec<Packed12>, CgError> {
    // Collected in block order, so that the block reported is the first bad one.
    let factors: Vec<Result<Packed12, CgError>> = (0..op.block_k.len())
        .into_par_iter()
        .map(|b| jacobi_factor(op, b))
        .collect();
    factors.into_iter().collect()
}

/// The Cholesky factor of block `b`'s 12 x 12 diagonal block.
fn jacobi_factor(op: &Operator, b: usize) -> Result<Packed12, CgError> {
    let mut d = op.diagonal_block(b);
    cholesky12(&mut d)
        .map(|_| pack12(&d))
        .ok_or(CgError::BadBlock(b))
}

/// Solve `A x = b` for the free dofs, starting from `x` (fixed dofs of `x` are left
/// alone and read as zero by `A`). Converged when `||b - A x|| <= tol * reference`.
pub fn pcg(
    op: &Operator,
    pre: &Preconditioner,
    b: &[f64],
    x: &mut [f64],
    reference: f64,
    tol: f64,
    max_iterations: usize,
) -> Result<CgStats, CgError> {
    let t0 = std::time::Instant::now();
    let n = b.len();
    let mut r = vec![0.0; n];
    op.apply(x, &mut r);
    for d in 0..n {
        r[d] = if op.free[d] { b[d] - r[d] } else { 0.0 };
    }
    let target = tol * reference;
    let mut rnorm = dot(&r, &r).sqrt();
    if reference == 0.0 || rnorm <= target {
        return Ok(CgStats {
            iterations: 0,
            ratio: if reference > 0.0 {
                rnorm / reference
            } else {
                0.0
            },
            seconds: t0.elapsed().as_secs_f64(),
        });
    }
    let mut work = Work::default();
    let mut z = vec![0.0; n];
    pre.apply(op, &r, &mut z, &mut work);
    let mut p = z.clone();
    let mut rz = dot(&r, &z);
    let mut q = vec![0.0; n];
    for it in 1..=max_iterations {
        op.apply(&p, &mut q);
        let pq = dot(&p, &q);
        if pq.is_nan() || pq <= 0.0 {
            return Err(CgError::Breakdown(it));
        }
        let alpha = rz / pq;
        x.par_iter_mut()
            .zip(r.par_iter_mut())
            .zip(p.par_iter().zip(q.par_iter()))
            .for_each(|((xi, ri), (pi, qi))| {
                *xi += alpha * pi;
                *ri -= alpha * qi;
            });
        rnorm = dot(&r, &r).sqrt();
        if rnorm.is_nan() {
            return Err(CgError::Breakdown(it));
        }
        if rnorm <= target {
            return Ok(CgStats {
                iterations: it,
                ratio: rnorm / reference,
                seconds: t0.elapsed().as_secs_f64(),
            });
        }
        pre.apply(op, &r, &mut z, &mut work);
        let rz_new = dot(&r, &z);
        let beta = rz_new / rz;
        rz = rz_new;
        p.par_iter_mut()
            .zip(z.par_iter())
            .for_each(|(pi, zi)| *pi = zi + beta * *pi);
    }
    Err(CgError::NotConverged {
        iterations: max_iterations,
        ratio: rnorm / reference,
        tol,
    })
}
