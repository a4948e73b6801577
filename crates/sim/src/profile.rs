//! Wall-time counters of the coupled step's parts, for `BLOCKFRAC_TRACE` (the run's
//! per-step trace): the time spent in CG, in coarse
//! factorisations and updates, in the block-Jacobi factors, in flow steps and in the failure scans.
//! They only count (relaxed atomics, a few per linear solve) and never change a result.

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// A counted part of the work.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// Conjugate gradients (the mechanics' linear solves).
    Cg,
    /// Coarse-level assembly and factorisation.
    Coarse,
    /// Coarse-level updates without a factorisation (a border appended).
    CoarseUpdate,
    /// The block-Jacobi factors.
    Jacobi,
    /// Flow steps (assembly and solve).
    Flow,
    /// The failure passes' scans of the joints.
    Scan,
}

/// Number of parts.
pub const PARTS: usize = 6;

/// Names of the parts, in [`Part`]'s order.
pub const NAMES: [&str; PARTS] = ["cg", "coarse", "update", "jacobi", "flow", "scan"];

static NANOS: [AtomicU64; PARTS] = [const { AtomicU64::new(0) }; PARTS];

/// Runs `f`, adding its wall time to `part`.
pub fn time<R>(part: Part, f: impl FnOnce() -> R) -> R {
    let t = Instant::now();
    let r = f();
    NANOS[part as usize].fetch_add(t.elapsed().as_nanos() as u64, Ordering::Relaxed);
    r
}

/// Seconds counted so far in each part (since the process started).
pub fn seconds() -> [f64; PARTS] {
    std::array::from_fn(|i| NANOS[i].load(Ordering::Relaxed) as f64 * 1e-9)
}

/// Whether `BLOCKFRAC_TRACE_PASSES` is set: the break-and-resolve passes then print one
/// line each to stderr (CG iterations, joints over their strength, springs changed,
/// joints sliding), with the front estimates in brief where growth is by toughness
/// (their number, the largest and median stress intensities, the largest fracture
/// radius) and, in a coupled step, the iteration's well pressure, aperture change and
/// conducting joints.
pub fn pass_trace() -> bool {
    static ON: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *ON.get_or_init(|| std::env::var_os("BLOCKFRAC_TRACE_PASSES").is_some())
}
