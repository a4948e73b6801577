//! The fields of a mechanical state that the output files carry, computed from the
//! solver's state and the joint law (the report crate writes them; it knows no physics).

use crate::joint::{hydraulic_aperture, update, FailureMode, JointParams, JointState};
use crate::mech::element::principal_values;
use crate::mech::Mechanics;
use crate::model::BlockModel;

/// Per-node, per-block and per-joint results of a mechanical state.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StageFields {
    /// Displacement of every block node from the in-situ state, m.
    pub displacement: Vec<[f64; 3]>,
    /// Block stress tensor, Pa, **tension-positive**, row-major 3 x 3.
    pub stress: Vec<[f64; 9]>,
    /// Block principal stresses, Pa, **compression-positive**, `s1 >= s2 >= s3`.
    pub principal: Vec<[f64; 3]>,
    /// Joint total normal stress, Pa, compression-positive.
    pub joint_normal_stress: Vec<f64>,
    /// Joint shear stress magnitude, Pa.
    pub joint_shear_stress: Vec<f64>,
    /// Joint normal displacement from the in-situ state, m, opening-positive.
    pub joint_opening: Vec<f64>,
    /// Joint hydraulic aperture `clamp(a0 + u_n, a_res, a_max)`, m.
    pub joint_aperture: Vec<f64>,
    /// Joint state code (`JointState::code`: 0 intact, then stick, slip, open).
    pub joint_state: Vec<i32>,
    /// How each joint first failed: 0 intact, 1 in tension, 2 in shear
    /// ([`failure_mode_code`]).
    pub joint_failure_mode: Vec<i32>,
}

/// The output code of how a joint first failed: 0 intact, 1 in tension, 2 in shear.
pub fn failure_mode_code(state: &JointState) -> i32 {
    match state.broken().map(|h| h.mode) {
        None => 0,
        Some(FailureMode::Tension) => 1,
        Some(FailureMode::Shear) => 2,
    }
}

/// Evaluate the fields; `params(j)` gives joint `j`'s law parameters (its stiffness,
/// strength and apertures) and `states[j]` its state.
pub fn stage_fields(
    model: &BlockModel,
    mech: &Mechanics,
    params: &dyn Fn(usize) -> JointParams,
    states: &[JointState],
) -> StageFields {
    let displacement = mech.u.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
    let mut stress = Vec::with_capacity(model.blocks.len());
    let mut principal = Vec::with_capacity(model.blocks.len());
    for b in 0..model.blocks.len() {
        let s = mech.block_stress(b);
        stress.push([s[0], s[5], s[4], s[5], s[1], s[3], s[4], s[3], s[2]]);
        let e = principal_values(&s);
        principal.push([-e[2], -e[1], -e[0]]);
    }
    let mut f = StageFields {
        displacement,
        stress,
        principal,
        ..StageFields::default()
    };
    for (j, state) in states.iter().enumerate().take(model.joints.len()) {
        let prm = params(j);
        let insitu = mech.joint_insitu(model, j);
        let kin = mech.joint_kinematics(model, j);
        let r = update(&prm, state, &insitu, &kin, mech.joint_pressure[j]);
        f.joint_normal_stress.push(r.sigma_n);
        f.joint_shear_stress.push(r.tau[0].hypot(r.tau[1]));
        f.joint_opening.push(kin.du_n);
        f.joint_aperture
            .push(hydraulic_aperture(&prm, &insitu, &kin).value);
        f.joint_state.push(state.code());
        f.joint_failure_mode.push(failure_mode_code(state));
    }
    f
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::joint::BrokenHistory;

    /// The output code tells intact joints, joints broken in tension and in shear apart,
    /// whatever the broken joint's contact state.
    #[test]
    fn failure_mode_codes_follow_how_the_joint_first_failed() {
        assert_eq!(failure_mode_code(&JointState::default()), 0);
        let t = BrokenHistory::fresh(FailureMode::Tension);
        let s = BrokenHistory::fresh(FailureMode::Shear);
        for (state, code) in [
            (JointState::Open(t), 1),
            (JointState::Stick(t), 1),
            (JointState::Slip(s), 2),
            (JointState::Open(s), 2),
        ] {
            assert_eq!(failure_mode_code(&state), code, "{state:?}");
        }
    }
}
