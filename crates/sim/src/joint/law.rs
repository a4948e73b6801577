//! The update of the joint law: intact (brittle or softening), broken (open, stick, slip
//! with dilation), failure checks.

use super::aperture::normal_opening;
use super::params::JointParams;
use super::state::{
    BrokenHistory, FailureMode, InSitu, IntactHistory, JointState, Kinematics, Response,
};

/// How far an intact joint's trial traction is beyond its strength, Pa, per mode: positive
/// (or zero) means failure. The mechanics' break-and-resolve loop breaks the sub-contact
/// with the largest excess first (see [`StrengthCheck::worst`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrengthCheck {
    /// Tension: brittle `-sigma_n' - T`; softening `T (delta - delta_c) / (delta_c -
    /// delta_0)` (the traction beyond the end of the softening branch), Pa.
    pub tension: f64,
    /// Shear: `|tau| - (c + sigma_n' tan(phi))`, Pa.
    pub shear: f64,
}

impl StrengthCheck {
    /// The failing mode with the largest excess (ties go to tension), or `None` if both
    /// excesses are negative.
    pub fn worst(&self) -> Option<(FailureMode, f64)> {
        if self.tension >= 0.0 && self.tension >= self.shear {
            Some((FailureMode::Tension, self.tension))
        } else if self.shear >= 0.0 {
            Some((FailureMode::Shear, self.shear))
        } else {
            None
        }
    }
}

fn norm2(v: [f64; 2]) -> f64 {
    v[0].hypot(v[1])
}

/// Intact response without any failure check: `sigma_n' = sigma_n0' - kn du_n` (brittle) or
/// the softening law in tension, `tau = tau0 + ks du_s`; state `Intact` with the updated
/// opening history. Use it to keep a sub-contact intact when the break-and-resolve loop does
/// not break it in this pass; its tractions may lie beyond the strength.
pub fn intact_trial(
    params: &JointParams,
    hist: &IntactHistory,
    insitu: &InSitu,
    kin: &Kinematics,
    p: f64,
) -> Response {
    let (kn, ks) = (params.kn, params.ks);
    let delta = normal_opening(params, insitu, kin);
    let (sig, dsig, max_opening) = match params.fracture_energy {
        None => (-kn * delta, -kn, hist.max_opening.max(delta)),
        Some(_) => {
            let (sig, dsig) = cohesive_normal(params, hist.max_opening, delta);
            (sig, dsig, hist.max_opening.max(delta))
        }
    };
    let tau = [
        insitu.tau0[0] + ks * kin.du_s[0],
        insitu.tau0[1] + ks * kin.du_s[1],
    ];
    Response {
        state: JointState::Intact(IntactHistory { max_opening }),
        sigma_n: sig + p,
        sigma_n_eff: sig,
        tau,
        tangent: [[dsig, 0.0, 0.0], [0.0, ks, 0.0], [0.0, 0.0, ks]],
        d_dp: [1.0, 0.0, 0.0],
        failed_now: None,
    }
}

/// Effective normal stress (compression-positive) and its derivative with respect to the
/// opening for the bilinear cohesive law, given the previous maximum opening. Beyond
/// `delta_c` it returns zero traction (the caller breaks the joint).
fn cohesive_normal(params: &JointParams, max_opening_in: f64, delta: f64) -> (f64, f64) {
    let kn = params.kn;
    let t = params.tensile_strength;
    let d0 = params.softening_peak_opening();
    let dc = params.softening_final_opening().unwrap_or(f64::INFINITY);
    let envelope = |d: f64| t * (dc - d) / (dc - d0);
    if delta <= 0.0 {
        return (-kn * delta, -kn);
    }
    let dmax = max_opening_in.max(delta);
    if dmax <= d0 {
        (-kn * delta, -kn)
    } else if delta >= dc {
        (0.0, 0.0)
    } else if delta >= max_opening_in {
        // Loading on the softening branch.
        (-envelope(delta), t / (dc - d0))
    } else {
        // Unloading / reloading towards the origin with the secant (damaged) stiffness.
        let k_sec = envelope(max_opening_in).max(0.0) / max_opening_in;
        (-k_sec * delta, -k_sec)
    }
}

/// How far the intact joint's trial traction (from [`intact_trial`], with the history
/// `hist`) is beyond failure: see [`StrengthCheck`]. Pure; it does not change the state.
pub fn strength_check(
    params: &JointParams,
    hist: &IntactHistory,
    insitu: &InSitu,
    kin: &Kinematics,
    p: f64,
) -> StrengthCheck {
    let r = intact_trial(params, hist, insitu, kin, p);
    let sig = r.sigma_n_eff;
    let shear = norm2(r.tau) - (params.cohesion + sig * params.friction_angle.tan());
    let tension = match params.softening_final_opening() {
        None => -sig - params.tensile_strength,
        Some(dc) => {
            let delta = normal_opening(params, insitu, kin);
            let d0 = params.softening_peak_opening();
            params.tensile_strength * (delta - dc) / (dc - d0)
        }
    };
    StrengthCheck { tension, shear }
}

/// Breaks the joint in `mode` and evaluates it as broken at the same kinematics: what
/// [`update`] does when an intact joint fails, for the break-and-resolve loop to call on
/// the sub-contact it chooses. `failed_now` is `Some(mode)`.
pub fn break_joint(
    params: &JointParams,
    mode: FailureMode,
    insitu: &InSitu,
    kin: &Kinematics,
    p: f64,
) -> Response {
    let mut r = broken_update(params, &BrokenHistory::fresh(mode), insitu, kin, p);
    r.failed_now = Some(mode);
    r
}

/// Evaluates the joint law from the committed state `state` at the kinematics `kin` and
/// fluid pressure `p` (Pa, compression-positive; for an intact joint that carries no flow,
/// pass its initial pressure `insitu.p0`).
///
/// - **Intact, brittle**: the elastic trial of [`intact_trial`]; if it violates the strength
///   ([`strength_check`], `>= 0` fails), the joint breaks in the worse mode, is evaluated as
///   broken at the same kinematics (typically `Open` after tension, `Slip` after shear) and
///   `failed_now` says so. The caller's break-and-resolve loop may accept this, or discard it
///   and keep the committed state (using [`intact_trial`]) for the sub-contacts it does not
///   break in this pass.
/// - **Intact, softening** ([`JointParams::fracture_energy`]): with the opening from zero
///   effective stress `delta = du_n - sigma_n0'/kn`, `delta_0 = T/kn`,
///   `delta_c = 2 G_f / T`: `sigma_n' = -kn delta` up to `delta_0`; on first loading beyond
///   it `-sigma_n' = T (delta_c - delta)/(delta_c - delta_0)` (tangent
///   `+T/(delta_c - delta_0)`, negative stiffness); below the largest opening reached it
///   unloads linearly to the origin with the secant stiffness (damage); compression
///   (`delta <= 0`) is elastic with `kn`. The area under the curve is `G_f`. At
///   `delta >= delta_c` the joint breaks in tension. Shear stays brittle (checked with the
///   intact `c`, `phi` on the current `sigma_n'`); `ks` does not degrade.
/// - **Broken**: open when the trial `sigma_n'_tr = sigma_n0' - kn (du_n - dilation) <= -T_b`
///   (no contact; `sigma_n = p`, `tau = 0`, zero tangent; the plastic slip follows `du_s`);
///   otherwise closed with `sigma_n' = sigma_n'_tr` and stick (`tau = tau0 + ks (du_s -
///   plastic_slip)`) or, when `|tau_tr| > c_b + sigma_n'_tr tan(phi_r)`, slip by the
///   closed-form return mapping: with `m = tau_tr/|tau_tr|`, plastic multiplier
///   `dl = f_tr / (ks + kn tan(psi) tan(phi_r))`, `tau = (|tau_tr| - ks dl) m`,
///   `sigma_n' = sigma_n'_tr + kn tan(psi) dl` (dilation while the slip path is below
///   `dilation_limit`). The tangent is the consistent (algorithmic) one.
pub fn update(
    params: &JointParams,
    state: &JointState,
    insitu: &InSitu,
    kin: &Kinematics,
    p: f64,
) -> Response {
    match state {
        JointState::Intact(hist) => {
            let delta = normal_opening(params, insitu, kin);
            if let Some(dc) = params.softening_final_opening() {
                if delta >= dc {
                    return break_joint(params, FailureMode::Tension, insitu, kin, p);
                }
                let r = intact_trial(params, hist, insitu, kin, p);
                let shear =
                    norm2(r.tau) - (params.cohesion + r.sigma_n_eff * params.friction_angle.tan());
                if shear >= 0.0 {
                    return break_joint(params, FailureMode::Shear, insitu, kin, p);
                }
                r
            } else {
                match strength_check(params, hist, insitu, kin, p).worst() {
                    Some((mode, _)) => break_joint(params, mode, insitu, kin, p),
                    None => intact_trial(params, hist, insitu, kin, p),
                }
            }
        }
        JointState::Stick(b) | JointState::Slip(b) | JointState::Open(b) => {
            broken_update(params, b, insitu, kin, p)
        }
    }
}

/// The residual tensile strength and cohesion of a broken joint with history `b`, Pa:
/// none once it has opened.
fn residual_strengths(params: &JointParams, b: &BrokenHistory) -> (f64, f64) {
    if b.has_opened {
        (0.0, 0.0)
    } else {
        (params.residual_tensile_strength, params.residual_cohesion)
    }
}

/// The normal opening `du_n` (m, from the in-situ state) below which a broken joint with
/// history `b` is closed by [`update`]: `(sigma_n0' + T_res) / kn + dilation`.
pub fn closing_opening(params: &JointParams, b: &BrokenHistory, insitu: &InSitu) -> f64 {
    let (t_b, _) = residual_strengths(params, b);
    (insitu.sigma_n0_eff() + t_b) / params.kn + b.dilation
}

fn broken_update(
    params: &JointParams,
    b: &BrokenHistory,
    insitu: &InSitu,
    kin: &Kinematics,
    p: f64,
) -> Response {
    let (kn, ks) = (params.kn, params.ks);
    let (t_b, c_b) = residual_strengths(params, b);
    let sig_tr = insitu.sigma_n0_eff() - kn * (kin.du_n - b.dilation);
    if sig_tr <= -t_b {
        // Open: no contact. The shear reference follows the faces so that tau restarts
        // from zero on reclosure.
        let mut h = *b;
        h.has_opened = true;
        h.plastic_slip = [
            kin.du_s[0] + insitu.tau0[0] / ks,
            kin.du_s[1] + insitu.tau0[1] / ks,
        ];
        return Response {
            state: JointState::Open(h),
            sigma_n: p,
            sigma_n_eff: 0.0,
            tau: [0.0; 2],
            tangent: [[0.0; 3]; 3],
            d_dp: [1.0, 0.0, 0.0],
            failed_now: None,
        };
    }
    let tau_tr = [
        insitu.tau0[0] + ks * (kin.du_s[0] - b.plastic_slip[0]),
        insitu.tau0[1] + ks * (kin.du_s[1] - b.plastic_slip[1]),
    ];
    let tan_phi = params.residual_friction_angle.tan();
    let strength = c_b + sig_tr * tan_phi;
    let tn = norm2(tau_tr);
    let f = tn - strength;
    if f <= 0.0 {
        return Response {
            state: JointState::Stick(*b),
            sigma_n: sig_tr + p,
            sigma_n_eff: sig_tr,
            tau: tau_tr,
            tangent: [[-kn, 0.0, 0.0], [0.0, ks, 0.0], [0.0, 0.0, ks]],
            d_dp: [1.0, 0.0, 0.0],
            failed_now: None,
        };
    }
    // Slip: closed-form return mapping (f > 0 and strength >= 0 imply tn > 0).
    let m = [tau_tr[0] / tn, tau_tr[1] / tn];
    let tan_psi = params.dilation_angle.tan();
    let dil_room = (params.dilation_limit - b.slip_path).max(0.0);
    let h_full = ks + kn * tan_psi * tan_phi;
    let dl_full = f / h_full;
    // d|tau|/d(du) and d sigma_n'/d(du), as rows over (du_n, du_s, du_t).
    let (dl, sig, dil_inc, dsig, dtn): (f64, f64, f64, [f64; 3], [f64; 3]);
    if tan_psi == 0.0 || dl_full <= dil_room {
        dl = dl_full;
        dil_inc = tan_psi * dl;
        sig = sig_tr + kn * dil_inc;
        let a = kn * tan_psi * ks / h_full;
        dsig = [
            -kn + kn * tan_psi * kn * tan_phi / h_full,
            a * m[0],
            a * m[1],
        ];
        let g = ks * (1.0 - ks / h_full);
        dtn = [-ks * kn * tan_phi / h_full, g * m[0], g * m[1]];
    } else {
        // Dilation ends inside this step: it adds the fixed amount tan(psi) * dil_room.
        dil_inc = tan_psi * dil_room;
        sig = sig_tr + kn * dil_inc;
        dl = (tn - c_b - sig * tan_phi) / ks;
        dsig = [-kn, 0.0, 0.0];
        dtn = [-kn * tan_phi, 0.0, 0.0];
    }
    let t_abs = tn - ks * dl;
    let tau = [t_abs * m[0], t_abs * m[1]];
    // d tau / d du = m (x) d|tau|/d du + |tau| dm/d du, dm/d du_s = ks (I - m m^T) / tn.
    let r = t_abs * ks / tn;
    let mut tangent = [[0.0; 3]; 3];
    tangent[0] = dsig;
    for i in 0..2 {
        tangent[1 + i][0] = m[i] * dtn[0];
        for j in 0..2 {
            let delta_ij = if i == j { 1.0 } else { 0.0 };
            tangent[1 + i][1 + j] = m[i] * dtn[1 + j] + r * (delta_ij - m[i] * m[j]);
        }
    }
    let h = BrokenHistory {
        plastic_slip: [b.plastic_slip[0] + dl * m[0], b.plastic_slip[1] + dl * m[1]],
        slip_path: b.slip_path + dl,
        dilation: b.dilation + dil_inc,
        ..*b
    };
    Response {
        state: JointState::Slip(h),
        sigma_n: sig + p,
        sigma_n_eff: sig,
        tau,
        tangent,
        d_dp: [1.0, 0.0, 0.0],
        failed_now: None,
    }
}
