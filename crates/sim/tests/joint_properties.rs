//! Property tests of the joint law (`blockfrac_sim::joint`, pure functions) over random
//! parameters, in-situ states and load paths: no energy is created, and the tractions are
//! continuous across the state changes where the module docs say the law is continuous.
//!
//! # Energy
//! The springs of every state are elastic with the stored energy
//! `Psi = sigma_n'^2 / (2 kn) + |tau|^2 / (2 ks)` (intact, stick, slip: the normal spring
//! measured from its reference `du_n - dilation`, the shear spring from `plastic_slip`),
//! `Psi = 0` when open, and for the softening law `Psi = -sigma_n' delta / 2` (the secant
//! to the origin of the damaged spring; `kn delta^2 / 2` in compression). Along a path of
//! small steps, each evaluated by [`update`] from the last committed state, the work of the
//! effective traction `t = (-sigma_n', tau_s, tau_t)` (the fluid pressure, constant on a
//! path, does no work over a closed one) is taken at the end of each step,
//! `W = sum t_{k+1} . (u_{k+1} - u_k)`. For a return mapping that ends on the elastic
//! energy's gradient this is an exact discrete statement of dissipation:
//! `W - (Psi_end - Psi_start) >= 0` for any step sizes, when the plastic work of a slip
//! step `dl (c_b + sigma_n' (tan(phi_r) - tan(psi)))` is not negative, i.e. for a dilation
//! angle `psi <= phi_r` (the generators keep to that; `JointParams::validate` does not
//! require it, see the report of issue 9).
//!
//! Over a closed path from the in-situ state with no initial shear traction and a
//! compressive `sigma_n0'`, `Psi_end >= Psi_start` (dilation only adds compression), so
//! `W >= 0`: the joint gives back no more work than it was given. With an initial shear
//! traction the in-situ state stores energy that slip can release, and only the
//! dissipation form holds. An intact joint kept inside its strength is elastic: the work
//! over a closed path (trapezoid rule, exact for a linear spring) is zero.
//!
//! # Continuity
//! Where the law says a state change keeps the traction, the traction just before and
//! just after the change differ by no more than the springs' stiffness times the step:
//! intact to broken in shear when the residual strengths equal the intact ones (the
//! springs are the same, only the strength changes); stick to slip on the Coulomb
//! surface; open to closed once the joint has opened (the residual tension is gone and the
//! shear reference follows the faces, "tau restarts from zero on reclosure"); and the
//! softening law at its peak `delta_0` and at `delta_c`, where it breaks open with zero
//! traction. Brittle failure in tension (and in shear with smaller residual strengths) is a
//! documented jump and is not tested for continuity.

use blockfrac_sim::joint::*;
use proptest::prelude::*;

const MPA: f64 = 1e6;

/// Random joint parameters in the ranges `JointParams::validate` accepts, with
/// `psi <= phi_r`, optionally with a fracture energy (softening).
fn params(softening: bool) -> impl Strategy<Value = JointParams> {
    (
        (9.0..13.0f64, 0.1..1.0f64),
        (0.0..10.0f64, 0.5..20.0f64, 0.0..50.0f64),
        (0.0..1.0f64, 0.0..1.0f64, 0.0..1.0f64, 0.0..1.0f64),
        (proptest::option::of(-5.0..-3.0f64), 1.5..20.0f64),
    )
        .prop_map(
            move |((log_kn, ks_ratio), (t, c, phi), (tr, cr, phir, psi), (limit, gf))| {
                let kn = 10f64.powf(log_kn);
                let mut p = JointParams::new(
                    kn,
                    ks_ratio * kn,
                    t * MPA + if softening { 0.5 * MPA } else { 0.0 },
                    c * MPA,
                    phi.to_radians(),
                );
                p.residual_friction_angle = (phir * 50.0f64).to_radians();
                p.residual_tensile_strength = tr * p.tensile_strength;
                let tan_r = p.residual_friction_angle.tan();
                // c_r in [T_r tan(phi_r), c]: shrink T_r first if c cannot hold it.
                if p.residual_tensile_strength * tan_r > p.cohesion {
                    p.residual_tensile_strength = p.cohesion / tan_r.max(1e-300) * tr;
                }
                let lo = p.residual_tensile_strength * tan_r;
                p.residual_cohesion = lo + cr * (p.cohesion - lo);
                p.dilation_angle = psi * p.residual_friction_angle;
                p.dilation_limit = limit.map_or(f64::INFINITY, |e| 10f64.powf(e));
                if softening {
                    let t = p.tensile_strength;
                    p.fracture_energy = Some(gf * 0.5 * t * t / p.kn);
                }
                p
            },
        )
        .prop_filter("valid parameters", |p| p.validate().is_ok())
}

/// An in-situ state with a compressive effective normal stress of 1 to 50 MPa and a pore
/// pressure of 0 to 30 MPa, no shear traction yet (see [`with_shear`]), and the fraction
/// and direction of the shear traction to give it.
fn insitu() -> impl Strategy<Value = (InSitu, f64, f64)> {
    (
        1.0..50.0f64,
        0.0..30.0f64,
        0.0..1.0f64,
        0.0..std::f64::consts::TAU,
    )
        .prop_map(|(eff, p0, frac, angle)| {
            let ins = InSitu {
                sigma_n0: (eff + p0) * MPA,
                tau0: [0.0; 2],
                p0: p0 * MPA,
            };
            (ins, frac, angle)
        })
}

/// `ins` with an initial shear traction of `frac` times 0.95 of the intact strength at the
/// in-situ normal stress, in the direction `angle` (so the in-situ state is intact).
fn with_shear(pa: &JointParams, ins: &InSitu, frac: f64, angle: f64) -> InSitu {
    let strength = pa.cohesion + ins.sigma_n0_eff() * pa.friction_angle.tan();
    let tau = 0.95 * frac * strength;
    InSitu {
        tau0: [tau * angle.cos(), tau * angle.sin()],
        ..*ins
    }
}

/// Vertices of a load path in units of the elastic limits (scaled per case), the first of
/// which goes far beyond the strength so that every path breaks the joint.
fn path_vertices() -> impl Strategy<Value = Vec<[f64; 3]>> {
    (
        prop_oneof![
            // Opening well beyond the tensile strength (and the softening length).
            (1.5..4.0f64, -1.0..1.0f64, -1.0..1.0f64).prop_map(|(n, s, t)| [n, s, t]),
            // Shear at the in-situ normal stress to at least twice the intact strength.
            (2.0..4.0f64, -1.0..1.0f64).prop_map(|(s, t)| [0.0, s, t]),
        ],
        proptest::collection::vec([-1.0..2.5f64, -3.0..3.0f64, -3.0..3.0f64], 1..6),
    )
        .prop_map(|(first, mut rest)| {
            rest.insert(0, first);
            rest
        })
}

/// Stored elastic energy of a response (see the module docs), J/m2.
fn stored_energy(pa: &JointParams, ins: &InSitu, r: &Response, kin: &Kinematics) -> f64 {
    let shear = (r.tau[0] * r.tau[0] + r.tau[1] * r.tau[1]) / (2.0 * pa.ks);
    match r.state {
        JointState::Open(_) => 0.0,
        JointState::Intact(_) if pa.fracture_energy.is_some() => {
            let delta = kin.du_n - ins.sigma_n0_eff() / pa.kn;
            0.5 * (-r.sigma_n_eff) * delta + shear
        }
        _ => r.sigma_n_eff * r.sigma_n_eff / (2.0 * pa.kn) + shear,
    }
}

/// The effective traction `(-sigma_n', tau_s, tau_t)`, Pa.
fn traction(r: &Response) -> [f64; 3] {
    [-r.sigma_n_eff, r.tau[0], r.tau[1]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// What a walk along a path measured.
struct Walk {
    /// End-of-step work, J/m2.
    work_end: f64,
    /// Trapezoid-rule work, J/m2.
    work_trapezoid: f64,
    /// Sum of |t . du| over the steps (the scale of the rounding), J/m2.
    work_scale: f64,
    /// Stored energy at the start and at the end, J/m2.
    psi_start: f64,
    psi_end: f64,
    /// The largest stored energy met, J/m2.
    psi_max: f64,
    /// The state at the end.
    state: JointState,
    /// Whether any step broke the joint.
    broke: bool,
}

/// Walks the closed or open polyline `0 -> vertices... (-> 0 if closed)` in `steps` equal
/// steps per segment, each evaluated by `update` from the last committed state at the
/// constant fluid pressure `p`.
fn walk(
    pa: &JointParams,
    ins: &InSitu,
    p: f64,
    vertices: &[[f64; 3]],
    closed: bool,
    steps: usize,
) -> Walk {
    let mut state = JointState::default();
    let k0 = Kinematics::default();
    let r0 = update(pa, &state, ins, &k0, p);
    assert!(r0.failed_now.is_none(), "the in-situ state must be intact");
    let psi_start = stored_energy(pa, ins, &r0, &k0);
    let mut w = Walk {
        work_end: 0.0,
        work_trapezoid: 0.0,
        work_scale: 0.0,
        psi_start,
        psi_end: psi_start,
        psi_max: psi_start,
        state,
        broke: false,
    };
    let mut corners = vec![[0.0; 3]];
    corners.extend_from_slice(vertices);
    if closed {
        corners.push([0.0; 3]);
    }
    let (mut u, mut t) = ([0.0; 3], traction(&r0));
    for seg in corners.windows(2) {
        for i in 1..=steps {
            let f = i as f64 / steps as f64;
            // Exactly the corner at the end of a segment (so a closed path closes).
            let next = if i == steps {
                seg[1]
            } else {
                [0, 1, 2].map(|k| seg[0][k] + f * (seg[1][k] - seg[0][k]))
            };
            let kin = Kinematics::from_array(next);
            let r = update(pa, &state, ins, &kin, p);
            let t1 = traction(&r);
            let du = [0, 1, 2].map(|k| next[k] - u[k]);
            w.work_end += dot(t1, du);
            w.work_trapezoid += 0.5 * dot([0, 1, 2].map(|k| t[k] + t1[k]), du);
            w.work_scale += dot(t1, du).abs();
            w.broke |= r.failed_now.is_some();
            let psi = stored_energy(pa, ins, &r, &kin);
            w.psi_max = w.psi_max.max(psi);
            w.psi_end = psi;
            state = r.state;
            (u, t) = (next, t1);
        }
    }
    w.state = state;
    w
}

/// The elastic limits that scale a path: the normal displacement from the in-situ state to
/// zero effective stress plus the tensile strength (and the softening length), and the
/// shear displacement to the intact strength at the in-situ normal stress, m.
fn scales(pa: &JointParams, ins: &InSitu) -> [f64; 2] {
    let normal = (ins.sigma_n0_eff() + pa.tensile_strength) / pa.kn
        + pa.softening_final_opening().unwrap_or(0.0);
    let strength = pa.cohesion + ins.sigma_n0_eff() * pa.friction_angle.tan();
    let shear = (strength + norm2(ins.tau0)) / pa.ks;
    [normal, shear]
}

fn norm2(v: [f64; 2]) -> f64 {
    v[0].hypot(v[1])
}

fn scaled(v: &[[f64; 3]], s: [f64; 2]) -> Vec<[f64; 3]> {
    v.iter()
        .map(|x| [x[0] * s[0], x[1] * s[1], x[2] * s[1]])
        .collect()
}

/// A tolerance for rounding in a sum of works, J/m2.
fn rounding(w: &Walk) -> f64 {
    1e-9 * (w.work_scale + w.psi_max)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    /// Dissipation is never negative along any path, from any in-situ state (with shear),
    /// brittle or softening: `W - (Psi_end - Psi_start) >= 0`.
    #[test]
    fn dissipation_is_never_negative(
        pa in prop_oneof![params(false), params(true)],
        (ins, frac, angle) in insitu(),
        v in path_vertices(),
        closed in any::<bool>(),
        steps in 1..40usize,
        dp in -0.5..0.5f64,
    ) {
        let ins = with_shear(&pa, &ins, frac, angle);
        let p = ins.p0 + dp * ins.sigma_n0_eff();
        let w = walk(&pa, &ins, p, &scaled(&v, scales(&pa, &ins)), closed, steps);
        prop_assert!(w.broke, "the first vertex should break the joint");
        let dissipated = w.work_end - (w.psi_end - w.psi_start);
        prop_assert!(
            dissipated >= -rounding(&w),
            "dissipation {dissipated:e} J/m2 (W = {:e}, Psi {:e} -> {:e}) ending {:?}",
            w.work_end, w.psi_start, w.psi_end, w.state
        );
    }

    /// Over a closed path from an in-situ state without shear traction, the joint gives
    /// back no more work than it was given: `W >= 0`, elastic, broken (open, stick, slip,
    /// with dilation) or softening.
    #[test]
    fn closed_cycle_creates_no_energy(
        pa in prop_oneof![params(false), params(true)],
        (ins, _, _) in insitu(),
        v in path_vertices(),
        steps in 1..40usize,
    ) {
        let w = walk(&pa, &ins, ins.p0, &scaled(&v, scales(&pa, &ins)), true, steps);
        prop_assert!(w.broke);
        prop_assert!(w.state.is_broken());
        prop_assert!(
            w.work_end >= -rounding(&w),
            "W = {:e} J/m2 over a closed cycle (Psi {:e} -> {:e}), ending {:?}",
            w.work_end, w.psi_start, w.psi_end, w.state
        );
    }

    /// An intact joint kept inside its strength is elastic: zero work over a closed path,
    /// and it stays intact.
    #[test]
    fn intact_joint_inside_its_strength_is_elastic(
        pa in params(false),
        (ins, frac, angle) in insitu(),
        v in proptest::collection::vec([-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64], 1..6),
        steps in 1..20usize,
    ) {
        // The in-situ state lies inside the strength and the elastic set is convex, so
        // vertices pulled towards the origin until inside keep the whole path inside.
        let ins = with_shear(&pa, &ins, frac, angle);
        let hist = IntactHistory::default();
        let inside = |u: [f64; 3]| {
            strength_check(&pa, &hist, &ins, &Kinematics::from_array(u), ins.p0)
                .worst()
                .is_none()
        };
        let mut pts = scaled(&v, scales(&pa, &ins));
        for x in &mut pts {
            while !inside(*x) {
                *x = x.map(|c| 0.5 * c);
            }
        }
        let w = walk(&pa, &ins, ins.p0, &pts, true, steps);
        prop_assert!(!w.broke && !w.state.is_broken());
        prop_assert!(
            w.work_trapezoid.abs() <= rounding(&w),
            "W = {:e} J/m2 over a closed elastic cycle (scale {:e})",
            w.work_trapezoid, w.work_scale
        );
        prop_assert!((w.psi_end - w.psi_start).abs() <= rounding(&w));
    }
}

/// The traction jump allowed across a displacement step `du`: the steepest slope of the
/// law (the springs' stiffness, or the softening branch's `T / (delta_c - delta_0)`) times
/// the step, plus rounding of the traction `scale`, Pa.
fn allowed(pa: &JointParams, du: f64, scale: f64) -> f64 {
    let softening = pa.softening_final_opening().map_or(0.0, |dc| {
        pa.tensile_strength / (dc - pa.softening_peak_opening())
    });
    (pa.kn + pa.ks + softening) * du * (1.0 + 1e-6) + 1e-9 * scale
}

fn jump(a: &Response, b: &Response) -> f64 {
    let (ta, tb) = (traction(a), traction(b));
    [0, 1, 2]
        .map(|k| (ta[k] - tb[k]).abs())
        .into_iter()
        .fold(0.0, f64::max)
}

/// The shear displacement along the unit direction `d` at which `|tau0 + ks s d|` reaches
/// `strength`, m (for `|tau0| < strength`).
fn shear_limit(tau0: [f64; 2], ks: f64, d: [f64; 2], strength: f64) -> f64 {
    let b = tau0[0] * d[0] + tau0[1] * d[1];
    let c = tau0[0] * tau0[0] + tau0[1] * tau0[1] - strength * strength;
    (-b + (b * b - c).sqrt()) / ks
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 500, ..ProptestConfig::default() })]

    /// Intact to broken in shear with residual strengths equal to the intact ones (and no
    /// dilation): the springs are the same, so the traction does not jump where the joint
    /// breaks. Then stick to slip on the broken joint's Coulomb surface, the same way.
    #[test]
    fn shear_failure_and_stick_slip_keep_the_traction(
        pa in params(false),
        (ins, frac, tau_angle) in insitu(),
        angle in 0.0..std::f64::consts::TAU,
        dn in -0.5..0.5f64,
        eps in 1e-9..1e-6f64,
    ) {
        let mut pa = pa;
        pa.residual_cohesion = pa.cohesion;
        pa.residual_friction_angle = pa.friction_angle;
        pa.residual_tensile_strength = 0.0;
        pa.dilation_angle = 0.0;
        prop_assert!(pa.validate().is_ok());
        // A normal displacement that keeps the joint closed and in compression.
        let du_n = dn * ins.sigma_n0_eff() / pa.kn;
        let sig = ins.sigma_n0_eff() - pa.kn * du_n;
        let strength = pa.cohesion + sig * pa.friction_angle.tan();
        // An initial shear traction below the strength at this normal stress.
        let tau = 0.95 * frac * strength;
        let tau0 = [tau * tau_angle.cos(), tau * tau_angle.sin()];
        let ins = InSitu { tau0, ..ins };
        let d = [angle.cos(), angle.sin()];
        let s = shear_limit(tau0, pa.ks, d, strength);
        let at = |f: f64| Kinematics { du_n, du_s: [s * f * d[0], s * f * d[1]] };
        let du = 2.0 * eps * s;
        // Intact just inside, failing just beyond.
        let before = update(&pa, &JointState::default(), &ins, &at(1.0 - eps), ins.p0);
        let after = update(&pa, &JointState::default(), &ins, &at(1.0 + eps), ins.p0);
        prop_assert!(before.failed_now.is_none());
        prop_assert_eq!(after.failed_now, Some(FailureMode::Shear));
        prop_assert!(
            jump(&before, &after) <= allowed(&pa, du, strength),
            "intact -> broken in shear: jump {:e} Pa over {:e} m", jump(&before, &after), du
        );
        // A fresh broken joint (closed, not opened): stick just inside, slip just beyond.
        let fresh = JointState::Stick(BrokenHistory::fresh(FailureMode::Shear));
        let stick = update(&pa, &fresh, &ins, &at(1.0 - eps), ins.p0);
        let slip = update(&pa, &fresh, &ins, &at(1.0 + eps), ins.p0);
        prop_assert!(matches!(stick.state, JointState::Stick(_)), "{:?}", stick.state);
        prop_assert!(matches!(slip.state, JointState::Slip(_)), "{:?}", slip.state);
        prop_assert!(
            jump(&stick, &slip) <= allowed(&pa, du, strength),
            "stick -> slip: jump {:e} Pa over {:e} m", jump(&stick, &slip), du
        );
    }

    /// A broken joint that has opened recloses with no jump: the normal traction starts
    /// from zero (no residual tension is left) and so does the shear traction (its
    /// reference followed the faces while open). And it reopens with no jump.
    #[test]
    fn reclosure_after_opening_keeps_the_traction(
        pa in params(false),
        (ins, frac, angle) in insitu(),
        slide in [-2.0..2.0f64, -2.0..2.0f64],
        eps in 1e-9..1e-6f64,
    ) {
        let ins = with_shear(&pa, &ins, frac, angle);
        let [_, shear] = scales(&pa, &ins);
        // Break and open the joint well beyond its strength, sliding on the way.
        let far = 3.0 * (ins.sigma_n0_eff() + pa.tensile_strength) / pa.kn;
        let open = update(&pa, &JointState::default(), &ins,
            &Kinematics { du_n: far, du_s: [slide[0] * shear, slide[1] * shear] }, ins.p0);
        prop_assert!(matches!(open.state, JointState::Open(_)), "{:?}", open.state);
        let JointState::Open(h) = open.state else { unreachable!() };
        // Contact returns where the normal spring's trial stress is zero.
        let contact = ins.sigma_n0_eff() / pa.kn + h.dilation;
        let du = 2.0 * eps * contact;
        let s_at = [slide[0] * shear, slide[1] * shear];
        let k = |f: f64| Kinematics { du_n: contact * f, du_s: s_at };
        let still_open = update(&pa, &open.state, &ins, &k(1.0 + eps), ins.p0);
        prop_assert!(matches!(still_open.state, JointState::Open(_)));
        let closed = update(&pa, &still_open.state, &ins, &k(1.0 - eps), ins.p0);
        prop_assert!(!matches!(closed.state, JointState::Open(_)), "{:?}", closed.state);
        let scale = ins.sigma_n0_eff() + pa.tensile_strength;
        prop_assert!(
            jump(&still_open, &closed) <= allowed(&pa, du, scale),
            "open -> closed: jump {:e} Pa over {:e} m", jump(&still_open, &closed), du
        );
        // And open again from the closed state.
        let reopened = update(&pa, &closed.state, &ins, &k(1.0 + eps), ins.p0);
        prop_assert!(matches!(reopened.state, JointState::Open(_)));
        prop_assert!(jump(&closed, &reopened) <= allowed(&pa, du, scale));
    }

    /// The softening law is continuous at its peak `delta_0` (elastic to softening) and at
    /// `delta_c`, where the joint breaks in tension and opens with zero traction.
    #[test]
    fn softening_law_is_continuous_at_peak_and_at_breakage(
        pa in params(true),
        (ins, _, _) in insitu(),
        eps in 1e-9..1e-6f64,
    ) {
        // In tension the Coulomb line reaches zero strength at sigma_n' = -c / tan(phi): a
        // cohesion of at least T tan(phi) lets the joint reach its tensile peak unbroken.
        let mut pa = pa;
        pa.cohesion = pa.cohesion.max(1.01 * pa.tensile_strength * pa.friction_angle.tan());
        prop_assert!(pa.validate().is_ok());
        let d0 = pa.softening_peak_opening();
        let dc = pa.softening_final_opening().unwrap();
        let offset = ins.sigma_n0_eff() / pa.kn;
        let k = |delta: f64| Kinematics { du_n: offset + delta, du_s: [0.0; 2] };
        let intact = JointState::default();
        let below = update(&pa, &intact, &ins, &k(d0 * (1.0 - eps)), ins.p0);
        let above = update(&pa, &below.state, &ins, &k(d0 * (1.0 + eps)), ins.p0);
        prop_assert!(above.failed_now.is_none());
        prop_assert!(
            jump(&below, &above) <= allowed(&pa, 2.0 * eps * d0, pa.tensile_strength),
            "at delta_0: jump {:e} Pa", jump(&below, &above)
        );
        // Load along the softening branch to just before delta_c, committing on the way.
        let mut state = above.state;
        for i in 1..=10 {
            let delta = d0 + (dc * (1.0 - eps) - d0) * f64::from(i) / 10.0;
            state = update(&pa, &state, &ins, &k(delta), ins.p0).state;
        }
        let last = update(&pa, &state, &ins, &k(dc * (1.0 - eps)), ins.p0);
        prop_assert!(last.failed_now.is_none() && !last.state.is_broken());
        let broken = update(&pa, &last.state, &ins, &k(dc * (1.0 + eps)), ins.p0);
        prop_assert_eq!(broken.failed_now, Some(FailureMode::Tension));
        prop_assert!(matches!(broken.state, JointState::Open(_)));
        prop_assert!(
            jump(&last, &broken) <= allowed(&pa, 2.0 * eps * dc, pa.tensile_strength),
            "at delta_c: jump {:e} Pa", jump(&last, &broken)
        );
    }
}
