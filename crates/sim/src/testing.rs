//! Test helpers shared by the simulator's tests (STYLE habit 5): one central-difference
//! derivative checker for every consistent tangent (joint law, mechanics, flow), and a
//! runner on a pool of a given size for the determinism tests.

/// `f` run on a fresh rayon pool of `threads` threads (for the tests that compare 1 and
/// 2 threads bit for bit).
pub fn with_threads<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool")
        .install(f)
}

/// Central-difference Jacobian of `f` at `x`, row-major `m x n` (`m = f(x).len()`,
/// `n = x.len()`): entry `[i * n + j] = (f_i(x + h e_j) - f_i(x - h e_j)) / (2 h)`.
/// `h` is an absolute step in the units of `x`.
pub fn central_difference(f: impl Fn(&[f64]) -> Vec<f64>, x: &[f64], h: f64) -> Vec<f64> {
    let n = x.len();
    let m = f(x).len();
    let mut jac = vec![0.0; m * n];
    let mut xp = x.to_vec();
    for j in 0..n {
        xp[j] = x[j] + h;
        let fp = f(&xp);
        xp[j] = x[j] - h;
        let fm = f(&xp);
        xp[j] = x[j];
        assert_eq!(fp.len(), m, "f changed its output length");
        for i in 0..m {
            jac[i * n + j] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    jac
}

/// Checks an analytical Jacobian `jac` (row-major `m x n`, `jac[i * n + j] = d f_i / d x_j`)
/// against central differences of `f` at `x` with step `h`.
///
/// Passes when `max_ij |jac_ij - fd_ij| <= tol * scale`, with `scale` the largest absolute
/// entry of either matrix (so entries that should vanish are judged against the matrix's
/// size, not their own); a zero matrix matches a zero matrix. Choose `h` small against
/// the distance to the nearest kink of `f` and large against round-off (for joint laws with
/// `du ~ 1e-4 m`, `h ~ 1e-9 m` and `tol ~ 1e-6`). The error message names the worst entry
/// and prints both matrices.
pub fn check_jacobian(
    f: impl Fn(&[f64]) -> Vec<f64>,
    x: &[f64],
    jac: &[f64],
    h: f64,
    tol: f64,
) -> Result<(), String> {
    let n = x.len();
    let fd = central_difference(&f, x, h);
    if fd.len() != jac.len() {
        return Err(format!(
            "Jacobian has {} entries, expected {} ({} outputs x {} inputs)",
            jac.len(),
            fd.len(),
            fd.len() / n.max(1),
            n
        ));
    }
    let scale = jac
        .iter()
        .chain(fd.iter())
        .fold(0.0_f64, |s, v| s.max(v.abs()));
    let (mut worst, mut at) = (0.0_f64, 0);
    for (k, (a, b)) in jac.iter().zip(&fd).enumerate() {
        let e = (a - b).abs();
        if e > worst || e.is_nan() {
            worst = e;
            at = k;
        }
    }
    if worst <= tol * scale || (scale == 0.0 && worst == 0.0) {
        return Ok(());
    }
    let show = |v: &[f64]| {
        v.chunks(n.max(1))
            .map(|r| {
                r.iter()
                    .map(|x| format!("{x:12.5e}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            })
            .collect::<Vec<_>>()
            .join("\n  ")
    };
    Err(format!(
        "Jacobian mismatch at ({}, {}): analytical {:e}, central difference {:e}; error {:e} > tol {:e} x scale {:e}\nanalytical:\n  {}\ncentral difference (h = {:e}):\n  {}",
        at / n.max(1),
        at % n.max(1),
        jac[at],
        fd[at],
        worst,
        tol,
        scale,
        show(jac),
        h,
        show(&fd)
    ))
}
