//! Partly open joints ([`super::ContactModel::PartlyOpen`]): a broken joint's
//! sub-contacts open and close on their own.
//!
//! With whole joints (the default) a broken joint opens and closes on its mean
//! kinematics, loaded by the mean of its knots' pressures. Here:
//! - each sub-contact `c` of a broken joint is evaluated with the law, from the joint's
//!   state, at its own relative displacement and its own knot's pressure, and opens on
//!   its own (bit `c` of the joint's open mask): its spring is the residual
//!   [`crate::mech::operator::OPEN_STIFFNESS`] one (the operator's `contact_open` mask)
//!   and its third of the faces carries only its pressure;
//! - the joint's state is `Open` when all three are open (mask 7), closed otherwise, with
//!   the history of the law at the mean kinematics and, once a sub-contact has opened, no
//!   residual strength;
//! - the coupling loads each sub-contact of a cracked joint with its own knot's pressure
//!   ([`crate::mech::Mechanics::set_contact_pressures`]), stores at each knot the
//!   hydraulic aperture of the sub-contact there (the volume that knot's pressure works
//!   on) and gives a closed sub-contact of a partly open joint its spring's split storage;
//! - a joint whose open set cycles ([`super::MAX_FLIPS`] changes) is held with every
//!   sub-contact open that was open on either side of its last change (held closed, as a
//!   whole joint is, a cycling joint is left with tension in its springs);
//! - the coarse level ties the nodes of a partly open joint's closed sub-contacts only,
//!   and joins the groups its open ones separate by their residual springs, as the
//!   operator weighs them ([`crate::mech::coarse::ties`]); any change of a partly open
//!   joint's open set refactors it.
//!
//! Invariant: a broken joint's state is `Open` exactly when its mask is 7; a mask of 1
//! to 6 goes with a closed state. The masks are in the checkpoint: a run stopped while
//! joints are partly open resumes bit for bit.

use crate::joint::{update, BrokenHistory, InSitu, JointParams, JointState, Kinematics};

/// The state of a broken joint and its open sub-contacts: each sub-contact `c` evaluated
/// with the law `prm`, from `base`, at its own kinematics `kins[c]` and pressure
/// `pressures[c]` (Pa), and `mean`, the law's state at the mean kinematics (module docs).
pub(super) fn contact_states(
    prm: &JointParams,
    base: &JointState,
    insitu: &InSitu,
    kins: &[Kinematics; 3],
    pressures: [f64; 3],
    mean: JointState,
) -> (JointState, u8) {
    let mut mask = 0u8;
    for (c, kin) in kins.iter().enumerate() {
        let r = update(prm, base, insitu, kin, pressures[c]);
        if matches!(r.state, JointState::Open(_)) {
            mask |= 1 << c;
        }
    }
    masked(&mean, mask)
}

/// A joint at the flip limit, held with every sub-contact open that is open in `solved`
/// (the last solve's mask) or in `mask` (the new one), from `mean`, the state the law
/// gave.
pub(super) fn held(mean: &JointState, solved: u8, mask: u8) -> (JointState, u8) {
    masked(mean, solved | mask)
}

/// The joint state for the open mask `mask` given `mean`, the law's state at the mean
/// kinematics: `Open` when all three sub-contacts are (mask 7); closed otherwise (`mean`,
/// or `Stick` if `mean` is open, when none is), with the history of `mean` and, once a
/// sub-contact has opened, no residual strength.
fn masked(mean: &JointState, mask: u8) -> (JointState, u8) {
    let mean = *mean;
    let Some(&h) = mean.broken() else {
        return (mean, 0);
    };
    let opened = BrokenHistory {
        has_opened: true,
        ..h
    };
    match (mask, mean) {
        (0, JointState::Open(_)) => (JointState::Stick(h), 0),
        (0, m) => (m, 0),
        (7, _) => (JointState::Open(opened), 7),
        (m, _) => (JointState::Stick(opened), m),
    }
}
