//! Anderson acceleration of a fixed-point iteration `x = G(x)` (Walker & Ni 2011,
//! "Anderson acceleration for fixed-point iterations", SIAM J. Numer. Anal. 49(4)).
//!
//! With the residual `f_k = G(x_k) - x_k` and the differences of the last `m` iterates
//! and residuals as the columns of `dX` and `dF`, the next iterate is
//! `x_{k+1} = x_k + f_k - (dX + dF) gamma`, `gamma = argmin ||f_k - dF gamma||_2`,
//! solved by a modified Gram-Schmidt QR of `dF` (columns that are nearly dependent on the
//! earlier ones are dropped). On a linear map it is a GMRES in disguise: it converges
//! where the plain iteration stalls or diverges, which is what the coupled flow and
//! mechanics need (their plain staggered iteration contracts only by 0.75 to 0.96 per
//! iteration).

/// The history of an Anderson iteration.
#[derive(Clone, Debug)]
pub struct Anderson {
    depth: usize,
    x_prev: Option<Vec<f64>>,
    f_prev: Vec<f64>,
    dx: Vec<Vec<f64>>,
    df: Vec<Vec<f64>>,
}

/// Relative size below which a new column of `dF` counts as dependent on the others.
const DEPENDENT: f64 = 1e-10;

impl Anderson {
    /// An empty history keeping the last `depth` (>= 1) differences.
    pub fn new(depth: usize) -> Anderson {
        Anderson {
            depth: depth.max(1),
            x_prev: None,
            f_prev: Vec::new(),
            dx: Vec::new(),
            df: Vec::new(),
        }
    }

    /// Forget the history (the map changed).
    pub fn reset(&mut self) {
        self.x_prev = None;
        self.dx.clear();
        self.df.clear();
    }

    /// The next iterate from the iterate `x` and its residual `f = G(x) - x`.
    pub fn next(&mut self, x: &[f64], f: &[f64]) -> Vec<f64> {
        if let Some(xp) = &self.x_prev {
            if self.dx.len() == self.depth {
                self.dx.remove(0);
                self.df.remove(0);
            }
            self.dx.push(x.iter().zip(xp).map(|(a, b)| a - b).collect());
            self.df
                .push(f.iter().zip(&self.f_prev).map(|(a, b)| a - b).collect());
        }
        self.x_prev = Some(x.to_vec());
        self.f_prev = f.to_vec();
        let mut out: Vec<f64> = x.iter().zip(f).map(|(a, b)| a + b).collect();
        // QR of dF by modified Gram-Schmidt; q holds the kept orthonormal columns, r
        // their triangle, kept the indices of the columns of dF they span.
        let mut q: Vec<Vec<f64>> = Vec::new();
        let mut r: Vec<Vec<f64>> = Vec::new();
        let mut kept = Vec::new();
        for (i, col) in self.df.iter().enumerate() {
            let norm0 = dot(col, col).sqrt();
            let mut v = col.clone();
            let mut rc = Vec::with_capacity(q.len() + 1);
            for qj in &q {
                let c = dot(qj, &v);
                v.iter_mut().zip(qj).for_each(|(a, b)| *a -= c * b);
                rc.push(c);
            }
            let n = dot(&v, &v).sqrt();
            if n <= DEPENDENT * norm0 || n == 0.0 {
                continue;
            }
            v.iter_mut().for_each(|a| *a /= n);
            rc.push(n);
            q.push(v);
            r.push(rc);
            kept.push(i);
        }
        if q.is_empty() {
            return out;
        }
        // gamma = R^{-1} Q^T f.
        let qtf: Vec<f64> = q.iter().map(|qj| dot(qj, f)).collect();
        let m = q.len();
        let mut gamma = vec![0.0; m];
        for i in (0..m).rev() {
            let mut s = qtf[i];
            for (j, g) in gamma.iter().enumerate().skip(i + 1) {
                s -= r[j][i] * g;
            }
            gamma[i] = s / r[i][i];
        }
        for (g, &c) in gamma.iter().zip(&kept) {
            for ((o, a), b) in out.iter_mut().zip(&self.dx[c]).zip(&self.df[c]) {
                *o -= g * (a + b);
            }
        }
        out
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `G(x) = M x + c` with a contraction `M` whose slow mode contracts by 0.99 per
    /// iteration (and a fast one at -0.5): the plain iteration needs about 1,400
    /// iterations to 1e-6, Anderson reaches the fixed point `(I - M)^{-1} c` in a handful.
    fn map(x: &[f64]) -> Vec<f64> {
        let m = [[0.99, 0.0, 0.0], [0.0, -0.5, 0.1], [0.0, 0.0, 0.3]];
        let c = [1.0, 2.0, -1.0];
        (0..3)
            .map(|i| (0..3).map(|j| m[i][j] * x[j]).sum::<f64>() + c[i])
            .collect()
    }

    fn solution() -> [f64; 3] {
        // (I - M) x = c, back substitution.
        let x2 = -1.0 / 0.7;
        let x1 = (2.0 + 0.1 * x2) / 1.5;
        let x0 = 1.0 / 0.01;
        [x0, x1, x2]
    }

    #[test]
    fn anderson_solves_a_slowly_contracting_linear_map() {
        let exact = solution();
        let mut a = Anderson::new(5);
        let mut x = vec![0.0; 3];
        let mut its = 0;
        loop {
            let f: Vec<f64> = map(&x).iter().zip(&x).map(|(g, x)| g - x).collect();
            if f.iter().all(|v| v.abs() < 1e-9) {
                break;
            }
            x = a.next(&x, &f);
            its += 1;
            assert!(its < 10, "not converged in 10 iterations: {x:?}");
        }
        for (x, e) in x.iter().zip(exact) {
            assert!((x - e).abs() < 1e-6 * e.abs().max(1.0), "{x} against {e}");
        }
        // The plain iteration is far from it after as many iterations.
        let mut y = vec![0.0; 3];
        for _ in 0..its {
            y = map(&y);
        }
        assert!((y[0] - exact[0]).abs() > 0.5 * exact[0]);
    }

    #[test]
    fn anderson_without_history_is_the_plain_iteration_and_reset_forgets() {
        let mut a = Anderson::new(3);
        let x = [1.0, 2.0, 3.0];
        let f = [0.5, -1.0, 0.0];
        assert_eq!(a.next(&x, &f), vec![1.5, 1.0, 3.0]);
        a.reset();
        assert_eq!(a.next(&x, &f), vec![1.5, 1.0, 3.0]);
        // A repeated residual (a dependent column of dF) is dropped, not divided by 0.
        let y = a.next(&x, &f);
        assert!(y.iter().all(|v| v.is_finite()));
    }
}
