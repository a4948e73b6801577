//! Hydraulic aperture of a joint and the paper's hydraulic-fracture criterion.

use super::params::JointParams;
use super::state::{InSitu, JointState, Kinematics};

/// Hydraulic aperture and its derivative.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aperture {
    /// Hydraulic aperture `a`, m, in `[a_res, a_max]`.
    pub value: f64,
    /// `da / d du_n`, dimensionless: 1 between the bounds, 0 where clamped.
    pub d_du_n: f64,
}

/// Normal opening from the zero-effective-stress state, `u_n = du_n - sigma_n0'/kn`, m,
/// opening-positive. For a closed joint this is `-sigma_n'/kn + dilation` (so the in-situ
/// compression closes it below `a0`); for an open one it is the opening gap.
pub fn normal_opening(params: &JointParams, insitu: &InSitu, kin: &Kinematics) -> f64 {
    kin.du_n - insitu.sigma_n0_eff() / params.kn
}

/// Hydraulic aperture `a = clamp(a0 + u_n, a_res, a_max)`, m, with `u_n` from
/// [`normal_opening`]. It does not depend on the state or on the current
/// fluid pressure at fixed kinematics (the springs carry effective stress, so `du_n` alone
/// fixes the opening); whether an intact joint carries flow at this aperture is the flow
/// model's `crack_flow` decision.
pub fn hydraulic_aperture(params: &JointParams, insitu: &InSitu, kin: &Kinematics) -> Aperture {
    let a = params.a0 + normal_opening(params, insitu, kin);
    if a <= params.a_res {
        Aperture {
            value: params.a_res,
            d_du_n: 0.0,
        }
    } else if a >= params.a_max {
        Aperture {
            value: params.a_max,
            d_du_n: 0.0,
        }
    } else {
        Aperture {
            value: a,
            d_du_n: 1.0,
        }
    }
}

/// Whether a joint is cracked: broken, or intact but past the peak of its softening law
/// ([`JointParams::fracture_energy`]; its faces part under a cohesive traction that falls
/// as they open). A cracked joint carries the fluid when only cracks conduct: the fluid
/// enters the cohesive zone, as the pressure acts on the whole of a crack in the
/// toughness solutions it stands for.
pub fn is_cracked(params: &JointParams, state: &JointState) -> bool {
    match state {
        JointState::Intact(h) => {
            params.fracture_energy.is_some() && h.max_opening > params.softening_peak_opening()
        }
        _ => true,
    }
}

/// The paper's criterion: a joint is a hydraulic fracture once it has failed (`state` is
/// broken; with a softening law, once it is past its peak: [`is_cracked`]) and its
/// hydraulic aperture exceeds `a0`, the aperture at zero effective normal stress (it has
/// opened against its in-situ closure).
pub fn is_hydraulic_fracture(
    params: &JointParams,
    state: &JointState,
    insitu: &InSitu,
    kin: &Kinematics,
) -> bool {
    is_cracked(params, state) && hydraulic_aperture(params, insitu, kin).value > params.a0
}
