//! Preconditioned conjugate gradients with the two-level preconditioner.
//!
//! `M^{-1} = P A_c^{-1} P^T + D^{-1}` (additive two-level Schwarz): the coarse continuum
//! correction on the mesh vertices ([`Coarse`]) plus block Jacobi on each block's 12 x 12
//! diagonal block of `A` ([`Operator::diagonal_block`]).

use rayon::prelude::*;

use super::coarse::Coarse;
use super::operator::{cholesky12, cholesky12_solve, dot, Operator};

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
    /// Cholesky factors of the blocks' 12 x 12 diagonal blocks.
    jacobi: Vec<[f64; 144]>,
    coarse: Coarse,
}

impl Preconditioner {
    /// Factor the block-Jacobi blocks; take ownership of the factored coarse level.
    pub fn new(op: &Operator, coarse: Coarse) -> Result<Preconditioner, CgError> {
        Ok(Preconditioner {
            jacobi: jacobi_factors(op)?,
            coarse,
        })
    }

    /// Recompute the block-Jacobi factors (after the springs changed) and, if given,
    /// replace the coarse level.
    pub fn refresh(&mut self, op: &Operator, coarse: Option<Coarse>) -> Result<(), CgError> {
        self.jacobi = jacobi_factors(op)?;
        if let Some(c) = coarse {
            self.coarse = c;
        }
        Ok(())
    }

    /// The coarse level.
    pub fn coarse(&self) -> &Coarse {
        &self.coarse
    }

    /// `z = M^{-1} r`, zero on fixed dofs.
    pub fn apply(&self, op: &Operator, r: &[f64], z: &mut [f64], work: &mut Vec<f64>) {
        z.par_chunks_mut(12).enumerate().for_each(|(b, zb)| {
            zb.copy_from_slice(&r[12 * b..12 * b + 12]);
            for (i, v) in zb.iter_mut().enumerate() {
                if !op.free[12 * b + i] {
                    *v = 0.0;
                }
            }
            cholesky12_solve(&self.jacobi[b], zb);
        });
        self.coarse.add_correction(r, z, work);
        for (d, v) in z.iter_mut().enumerate() {
            if !op.free[d] {
                *v = 0.0;
            }
        }
    }
}

/// Cholesky factors of every block's 12 x 12 diagonal block.
fn jacobi_factors(op: &Operator) -> Result<Vec<[f64; 144]>, CgError> {
    let n = op.block_k.len();
    let jacobi: Vec<Option<[f64; 144]>> = (0..n)
        .into_par_iter()
        .map(|b| {
            let mut d = op.diagonal_block(b);
            cholesky12(&mut d).map(|_| d)
        })
        .collect();
    jacobi
        .into_iter()
        .enumerate()
        .map(|(b, d)| d.ok_or(CgError::BadBlock(b)))
        .collect()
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
    let mut work = Vec::new();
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
