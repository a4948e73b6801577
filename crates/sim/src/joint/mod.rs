//! The joint constitutive law of blockfrac's fictitious and broken joints, per sub-contact,
//! as pure functions of (parameters, state, kinematics).
//!
//! # Kinematics, frame and signs
//! - The joint frame is `(n, s, t)` of [`crate::Frame`]: `n` points from `blocks[0]` into
//!   `blocks[1]`. The relative displacement is `[u] = u(blocks[1]) - u(blocks[0])`.
//! - [`Kinematics`] holds the **increment** of `[u]` from the initialised in-situ state (as
//!   in 3DEC: joints start with the block stresses and zero relative displacement):
//!   `du_n = [u] . n - [u]_0 . n`, **opening-positive**, and `du_s = ([u] . s, [u] . t)`
//!   (minus their initial values), m.
//! - Normal stresses and pressures are **compression-positive** (ARCHITECTURE.md): `sigma_n`
//!   total, `sigma_n' = sigma_n - p` effective, `p` the fluid pressure in the joint, Pa.
//! - Shear traction `tau = (tau_s, tau_t)`, Pa, has the sign of the tension-positive
//!   stress tensor: `tau_s = s . sigma . n`. A positive `du_s` makes `tau` grow positive.
//!   So `(-sigma_n, tau_s, tau_t)` is the Cauchy traction `sigma . n` (tension-positive
//!   tensor `sigma`) on the joint plane in the joint frame, see [`Response::traction_vector`].
//! - [`InSitu`] is the initial state: `sigma_n0 = -n . sigma_0 . n` (total,
//!   compression-positive), `tau0 = (s . sigma_0 . n, t . sigma_0 . n)`, and the initial
//!   fluid pressure `p0` (the pore pressure the in-situ effective stress refers to).
//!
//! # The model (3DEC's)
//! The joint's springs carry the **effective** (contact) stress; the fluid pressure `p`
//! acts on both faces in every state, so the total normal traction is
//! `sigma_n = sigma_n' + p`:
//! - Intact (bonded): `sigma_n' = sigma_n0' - kn du_n` with `sigma_n0' = sigma_n0 - p0`,
//!   `tau = tau0 + ks du_s`. Fails in tension when `-sigma_n' >= T`, in shear when
//!   `|tau| >= c + sigma_n' tan(phi)`. Failure is irreversible: the joint becomes broken with
//!   residual strengths `T_r`, `c_r`, `phi_r`. With `p = p0` this is `sigma_n = sigma_n0 -
//!   kn du_n`; a change of `p` at fixed `du` adds `p - p0` to the total traction (the fluid
//!   pushes the faces apart) and leaves `sigma_n'` unchanged until the blocks move.
//! - Broken: with the spring's trial effective stress
//!   `sigma_n'_tr = sigma_n0' - kn (du_n - dilation)`, the joint is **open** when
//!   `sigma_n'_tr <= -T_b` (`T_b = T_r` until it first opens, then 0): no contact traction,
//!   total `sigma_n = p`, `tau = 0`. Otherwise **closed**: `sigma_n' = sigma_n'_tr` and
//!   Coulomb friction: stick (`tau = tau0 + ks (du_s - plastic_slip)`) or slip (return
//!   mapping onto `|tau| = c_b + sigma_n' tan(phi_r)`, with optional dilation `psi`).
//! - Optional bilinear softening in tension ([`JointParams::fracture_energy`]), see
//!   [`update`].
//! - Optional growth by toughness ([`JointParams::toughness`]): an intact joint on a
//!   fracture's front breaks when the stress intensity there, estimated from the opening
//!   behind the front, reaches `K_Ic` (energy release rate `G = K^2 / E'` against
//!   `G_c = K_Ic^2 / E'`), in place of its strength. It needs the neighbouring joints'
//!   kinematics, so it is not a function of one joint: the derivation, its calibration and
//!   its assumptions are in `crate::mech::fracture` (`toughness.rs`).
//!
//! # How the mechanics uses it
//! The force that the joint exerts, per sub-contact of tributary area `A_c`, is
//! `f = A_c (sigma . n)` **on `blocks[0]`'s node** and `-A_c (sigma . n)` on `blocks[1]`'s
//! node, with `sigma . n = -sigma_n n + tau_s s + tau_t t` from
//! [`Response::traction_vector`] (total traction: it already includes the fluid pressure
//! `p` on the faces, so do not add `p` on joint faces again). Compression pushes the blocks
//! apart. In the residual `r = f_int - f_ext`, the internal force on `blocks[1]`'s node is
//! `+A_c (sigma . n)` and on `blocks[0]`'s `-A_c (sigma . n)`; the stiffness is
//! `A_c R^T K R` coupling `[u]`, with `K` = [`Response::stiffness`] (symmetric positive
//! semi-definite except in softening and non-associated slip) and `R` the rows `n, s, t`.
//! Derivative with respect to the fluid pressure at fixed `du`: [`Response::d_dp`].

mod aperture;
mod law;
mod params;
mod state;

pub use aperture::{
    hydraulic_aperture, is_cracked, is_hydraulic_fracture, normal_opening, Aperture,
};
pub use law::{break_joint, closing_opening, intact_trial, strength_check, update, StrengthCheck};
pub use params::{JointParamError, JointParams, Toughness};
pub use state::{
    BrokenHistory, FailureMode, InSitu, IntactHistory, JointState, Kinematics, Response,
};
