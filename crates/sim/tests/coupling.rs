//! The coupled XLOT on a small borehole model: breakdown in the impermeable limit
//! against Hubbert-Willis, and the volume balance.

use blockfrac_analytical::wellbore::hubbert_willis;
use blockfrac_mesh::generate::{generate, BoreholeBox};
use blockfrac_sim::coupling::{fracture_geometry, Coupled, FractureGeometry, Settings};
use blockfrac_sim::flow::{FlowNetwork, FlowParams, OuterBoundary, WellControl};
use blockfrac_sim::joint::{JointParams, Toughness};
use blockfrac_sim::mech::fracture::FailureSettings;
use std::sync::OnceLock;

use blockfrac_sim::calibration::{calibrate, Calibrated, Settings as CalSettings, Targets};
use blockfrac_sim::checkpoint::{Reader, Writer};
use blockfrac_sim::mech::{MechInput, Mechanics};
use blockfrac_sim::testing::{mech_input, small_borehole, water};
use blockfrac_sim::{BlockModel, Well};

const MPA: f64 = 1e6;

/// The small borehole box (1.2 x 1.2 x 0.6 m, 0.2 m hole, 13,125 blocks, wall edge
/// 1.75 cm: 36 segments around the hole) with the open hole from 0.15 to 0.45 m (cased
/// at both ends, away from the drained top and bottom).
fn model() -> BlockModel {
    borehole_model(small_borehole().wall_edge, 0.6, 0.3)
}

/// [`model`]'s box 1.0 m tall with the open hole 0.6 m long (3 diameters, cased 0.2 m
/// at both ends; 21,845 blocks with the 1.75 cm wall edge): nearer the plane strain of
/// Hubbert-Willis, the cemented casing holding the open hole's ends further apart.
fn plane_strain_model(wall_edge: f64) -> BlockModel {
    borehole_model(wall_edge, 1.0, 0.6)
}

/// [`model`]'s box, `height` (m) tall, with the given edge at the wall (m) and an open
/// hole of length `open` (m) centred in the height.
fn borehole_model(wall_edge: f64, height: f64, open: f64) -> BlockModel {
    let b = small_borehole();
    let p = BoreholeBox {
        wall_edge,
        size: [b.size[0], b.size[1], height],
        ..b
    };
    let mesh = generate(&p).unwrap();
    let z0 = 0.5 * (height - open);
    BlockModel::build(
        &mesh,
        &Well {
            axis: p.axis,
            open_hole: [z0, z0 + open],
        },
    )
    .unwrap()
}

/// sigma_H at `azimuth` (rad, from x toward y), sigma_h = 30 MPa normal to it in the
/// horizontal plane, sigma_v 50 MPa, tension-positive; and the unit sigma_h direction.
fn stress(s_hmax: f64, azimuth: f64) -> ([[f64; 3]; 3], [f64; 3]) {
    let (s, c) = azimuth.sin_cos();
    let (a, b) = (-s_hmax * MPA, -30.0 * MPA);
    (
        [
            [a * c * c + b * s * s, (a - b) * c * s, 0.0],
            [(a - b) * c * s, a * s * s + b * c * c, 0.0],
            [0.0, 0.0, -50.0 * MPA],
        ],
        [-s, c, 0.0],
    )
}

/// The rock (E = 20 GPa, nu = 0.25, T = 5 MPa) calibrated (`calibration::calibrate`,
/// the 3DEC stiffness rule, joint cohesion 25 MPa and 35 deg): the blocks, the joint
/// stiffness and the joint tensile strength T_j the assembly needs.
fn calibrated() -> &'static Calibrated {
    static C: OnceLock<Calibrated> = OnceLock::new();
    C.get_or_init(|| {
        let joint = JointParams::new(1.0, 1.0, 5.0 * MPA, 25.0 * MPA, 35f64.to_radians());
        let targets = Targets {
            youngs_modulus: 20e9,
            poisson_ratio: 0.25,
            tensile_strength: 5.0 * MPA,
        };
        calibrate(targets, &CalSettings::new(0.12, 1, joint)).unwrap()
    })
}

/// The rock's toughness in the growth-by-toughness checks: the reference case's
/// K_Ic = 1.5 MPa m^0.5, E' of E = 20 GPa, nu = 0.25.
const TOUGHNESS: Toughness = Toughness {
    k_ic: 1.5 * MPA,
    plane_modulus: 20e9 / (1.0 - 0.25 * 0.25),
};

/// The coupled model after excavation at P0 = 20 MPa: the calibrated rock (T = 5 MPa),
/// joint cohesion 25 MPa, 35 deg; a 0.01 m3 wellbore; crack_flow on; outer sides
/// drained; the casing cemented (as `blockfrac run` does); growth by toughness when
/// `growth` is `Some`.
fn coupled_growth(
    model: &BlockModel,
    stress0: [[f64; 3]; 3],
    growth: Option<Toughness>,
) -> Coupled<'_> {
    let settings = Settings {
        failure: FailureSettings {
            max_passes: 500,
            ..FailureSettings::coupled()
        },
        ..Settings::default()
    };
    coupled_full(model, stress0, true, settings, growth, 0.0)
}

/// [`coupled_growth`] without growth by toughness, with intact joints conducting too
/// when `crack_flow` is off.
fn coupled_with(model: &BlockModel, stress0: [[f64; 3]; 3], crack_flow: bool) -> Coupled<'_> {
    coupled_leaking(model, stress0, crack_flow, 0.0)
}

/// [`coupled_with`] with Carter's leak-off coefficient `c_l`, m/s^0.5.
fn coupled_leaking(
    model: &BlockModel,
    stress0: [[f64; 3]; 3],
    crack_flow: bool,
    c_l: f64,
) -> Coupled<'_> {
    let settings = Settings {
        // As `blockfrac run`, with more passes before a step is cut.
        failure: FailureSettings {
            max_passes: 500,
            ..FailureSettings::coupled()
        },
        ..Settings::default()
    };
    coupled_full(model, stress0, crack_flow, settings, None, c_l)
}

/// [`coupled_with`] with the coupling's `settings`.
fn coupled_settings(
    model: &BlockModel,
    stress0: [[f64; 3]; 3],
    crack_flow: bool,
    settings: Settings,
) -> Coupled<'_> {
    coupled_full(model, stress0, crack_flow, settings, None, 0.0)
}

/// [`coupled_settings`] with the joints' growth by toughness `growth` and Carter's
/// leak-off coefficient `c_l` (m/s^0.5).
fn coupled_full(
    model: &BlockModel,
    stress0: [[f64; 3]; 3],
    crack_flow: bool,
    settings: Settings,
    growth: Option<Toughness>,
    c_l: f64,
) -> Coupled<'_> {
    let cal = calibrated();
    let input = MechInput {
        elastic: cal.blocks,
        joints: cal.joints(),
        ..mech_input(100.0, stress0, 20.0 * MPA)
    };
    let mut m = Mechanics::new(model, &input, &vec![false; model.joints.len()]).unwrap();
    m.excavate(model, 20.0 * MPA).unwrap();
    let params: Vec<JointParams> = (0..model.joints.len())
        .map(|j| {
            let (kn, ks) = input.joints.of(model, j);
            JointParams {
                toughness: growth,
                ..JointParams::new(
                    kn,
                    ks,
                    cal.joint_tensile_strength,
                    25.0 * MPA,
                    35f64.to_radians(),
                )
            }
        })
        .collect();
    m.set_joint_params(model, params).unwrap();
    m.cement_casing(model).unwrap();
    let net = FlowNetwork::from_model(model).unwrap();
    let fp = FlowParams {
        leak_off_coefficient: c_l,
        ..water(20.0 * MPA, 0.01, [OuterBoundary::Drained; 6])
    };
    let mut c = Coupled::new(model, m, net, fp, crack_flow, settings).unwrap();
    // As `blockfrac run`: no knot below water's cavitation pressure.
    c.flow
        .set_cavitation(Some(blockfrac_sim::flow::WATER_CAVITATION_PRESSURE));
    c
}

/// Inject at 0.02 L/s into the 0.01 m3 well (4.4 MPa/s) until the well pressure falls
/// during a step (the fracture takes fluid faster than the pump gives it: breakdown; the
/// isolated joints that break earlier do not stop the rise): the breakdown pressure, and
/// the largest volume-balance error over the steps (relative to the gross injected
/// volume).
fn breakdown(s_hmax: f64, model: &BlockModel, growth: Option<Toughness>) -> (f64, f64) {
    let mut c = coupled_growth(model, stress(s_hmax, 0.0).0, growth);
    let (mut peak, mut balance): (f64, f64) = (0.0, 0.0);
    for _ in 0..600 {
        let s = c.step(0.05, WellControl::Rate(2e-5)).unwrap();
        let b = s.flow.balance;
        balance = balance.max(b.error().abs() / b.gross_injected);
        peak = peak.max(s.flow.well_pressure);
        if std::env::var("DBG_BD").is_ok() {
            let fe = c.mech.front_estimates(model);
            let broken = c
                .mech
                .joint_states()
                .iter()
                .filter(|x| x.is_broken())
                .count();
            let kmax = fe.iter().map(|e| e.k_face).fold(0.0, f64::max);
            let kimax = fe.iter().map(|e| e.k_i).fold(0.0, f64::max);
            eprintln!(
                "p {:.3} broken {broken} estimates {} kface max {:.3} ki max {:.3}",
                s.flow.well_pressure / MPA,
                fe.len(),
                kmax / MPA,
                kimax / MPA
            );
            if s.flow.well_pressure > 45.0 * MPA {
                panic!("stop");
            }
        }
        if s.flow.well_pressure < peak {
            return (peak, balance);
        }
    }
    panic!("no breakdown below {} MPa", peak / MPA);
}

/// The impermeable limit (crack_flow on, fast injection): the peak well pressure within
/// 5 % of Hubbert-Willis `3 sigma_h - sigma_H - P0 + T` (sigma_h = 30, P0 = 20, T = 5
/// MPa, the rock's T that the calibrated assembly reproduces), and the volume balance to
/// 1e-6 at every step.
fn check(s_hmax: f64, model: &BlockModel) -> bool {
    check_growth(s_hmax, model, None)
}

/// [`check`] with the joints' growth by toughness `growth`.
fn check_growth(s_hmax: f64, model: &BlockModel, growth: Option<Toughness>) -> bool {
    let (pb, balance) = breakdown(s_hmax, model, growth);
    let hw = hubbert_willis(s_hmax * MPA, 30.0 * MPA, 20.0 * MPA, 5.0 * MPA).unwrap();
    println!(
        "sigma_H {s_hmax} MPa, {} blocks, growth by {}: breakdown {:.3} MPa, Hubbert-Willis {:.3} MPa ({:+.2} %), balance {balance:.1e}",
        model.blocks.len(),
        if growth.is_some() { "toughness" } else { "strength" },
        pb / MPA,
        hw / MPA,
        100.0 * (pb / hw - 1.0)
    );
    assert!(balance <= 1e-6, "balance {balance}");
    (pb / hw - 1.0).abs() <= 0.05
}

#[test]
fn breakdown_is_hubbert_willis_sigma_hmax_40() {
    assert!(check(40.0, &model()));
}

/// The other stress ratios of the acceptance (minutes each: `--ignored`). At sigma_H =
/// 45 MPa the wall's tensile zone is the narrowest and its stress gradient the steepest:
/// with 36 segments around the hole the breakdown is 11.8 % above Hubbert-Willis, so
/// that case runs with a 1 cm wall edge (63 segments, 30,607 blocks). Measured: +0.07,
/// -0.07 and +4.97 % (+3.44 % at 45 MPa with the held joints stuck, +5.34 % before the
/// failure waited for the contacts).
#[test]
#[ignore]
fn breakdown_is_hubbert_willis_sigma_hmax_30_35_45() {
    let m = model();
    let ok = [
        check(30.0, &m),
        check(35.0, &m),
        check(45.0, &borehole_model(0.01, 0.6, 0.3)),
    ];
    assert!(ok.iter().all(|x| *x), "{ok:?}");
}

/// The four stress ratios on the 3-diameter open hole ([`plane_strain_model`], sigma_H =
/// 45 MPa with a 1 cm wall edge, 50,776 blocks; half an hour). Measured: 41.04, 38.11,
/// 34.42 and 30.69 MPa, i.e. -8.8, -4.7, -1.7 and +2.3 %: sigma_H = 30 MPa fails. The
/// longer hole removes the end restraint that put sigma_H = 40 and 45 MPa high on
/// [`model`], and lowers every breakdown; most where the hoop tension is the same all
/// round the wall (sigma_H = sigma_h = 30 MPa), which is what a weakest-link effect
/// would do (twice the wall area at the peak tension, and the joints' strength
/// calibrated on a 3,618-block sample) -- a hypothesis, not checked yet.
#[test]
#[ignore]
fn breakdown_on_a_3_diameter_open_hole() {
    let m = plane_strain_model(small_borehole().wall_edge);
    let ok = [
        check(30.0, &m),
        check(35.0, &m),
        check(40.0, &m),
        check(45.0, &plane_strain_model(0.01)),
    ];
    assert!(ok.iter().all(|x| *x), "{ok:?}");
}

/// The mean fracture normal a few steps after breakdown (sigma_H = 40 MPa at
/// `azimuth_deg`), and its angle to the sigma_h direction, deg.
fn orientation(azimuth_deg: f64, growth: Option<Toughness>) -> (FractureGeometry, f64) {
    let model = model();
    let (s0, sh_dir) = stress(40.0, azimuth_deg.to_radians());
    let mut c = coupled_growth(&model, s0, growth);
    let on_boundary = FlowNetwork::from_model(&model)
        .unwrap()
        .joints_on_boundary(model.joints.len());
    let (mut peak, mut after) = (0.0f64, None);
    for _ in 0..600 {
        let s = c.step(0.05, WellControl::Rate(2e-5)).unwrap();
        peak = peak.max(s.flow.well_pressure);
        if after.is_none() && s.flow.well_pressure < peak {
            after = Some(0);
        }
        if let Some(k) = after.as_mut() {
            *k += 1;
            if *k == 4 {
                break;
            }
        }
    }
    let a = c.joint_apertures();
    let g = fracture_geometry(
        &model,
        c.mech.joint_states(),
        &a,
        |j| c.params()[j].a0,
        sh_dir,
        [0.0, 0.0, 1.0],
        &on_boundary,
    );
    println!(
        "sigma_H azimuth {azimuth_deg} deg: breakdown {:.3} MPa; fracture {} joints, {:.4} m2, normal ({:.3}, {:.3}, {:.3}), {:.2} deg from sigma_h",
        peak / MPA,
        g.joints,
        g.area,
        g.normal[0],
        g.normal[1],
        g.normal[2],
        g.angle_to_sigma_h
    );
    (g, g.angle_to_sigma_h)
}

/// The fracture opens against sigma_h: its mean normal within 10 deg of the sigma_h
/// direction, with sigma_H at 30 deg from the mesh's x axis (the mesh is not aligned
/// with the stresses).
#[test]
fn fracture_normal_follows_sigma_h_azimuth_30() {
    let (g, angle) = orientation(30.0, None);
    assert!(g.joints >= 3, "fracture of {} joints", g.joints);
    assert!(angle <= 10.0, "{angle} deg");
}

/// The other azimuths of the acceptance (`--ignored`). Measured: 1.24 and 6.15 deg
/// (30 deg: 5.79).
#[test]
#[ignore]
fn fracture_normal_follows_sigma_h_azimuth_0_60() {
    let angles = [0.0, 60.0].map(|a| orientation(a, None).1);
    assert!(angles.iter().all(|a| *a <= 10.0), "{angles:?}");
}

/// Growth by toughness (nucleation unchanged): the breakdown within 5 % of
/// Hubbert-Willis at sigma_H = 40 MPa, the volume balance to 1e-6 (`--ignored`, about
/// 3 minutes). Measured: 34.65 MPa (-1.01 %).
#[test]
#[ignore]
fn breakdown_with_toughness_growth_is_hubbert_willis_sigma_hmax_40() {
    assert!(check_growth(40.0, &model(), Some(TOUGHNESS)));
}

/// The other stress ratios with growth by toughness (`--ignored`, 6 minutes; 45 MPa on
/// the 1 cm wall edge, as with strength). Measured: 44.84, 38.97 and 29.14 MPa, i.e.
/// -0.36, -2.57 and -2.88 % (with strength alone at 45 MPa, +4.97 %).
#[test]
#[ignore]
fn breakdown_with_toughness_growth_is_hubbert_willis_sigma_hmax_30_35_45() {
    let m = model();
    let ok = [
        check_growth(30.0, &m, Some(TOUGHNESS)),
        check_growth(35.0, &m, Some(TOUGHNESS)),
        check_growth(45.0, &borehole_model(0.01, 0.6, 0.3), Some(TOUGHNESS)),
    ];
    assert!(ok.iter().all(|x| *x), "{ok:?}");
}

/// With growth by toughness the fracture opens against sigma_h: its mean normal within
/// 10 deg of the sigma_h direction at sigma_H azimuths 0, 30 and 60 deg (`--ignored`).
#[test]
#[ignore]
fn fracture_normal_with_toughness_growth_follows_sigma_h() {
    let angles = [0.0, 30.0, 60.0].map(|a| orientation(a, Some(TOUGHNESS)));
    for (g, _) in &angles {
        assert!(g.joints >= 3, "fracture of {} joints", g.joints);
    }
    assert!(
        angles.iter().all(|a| a.1 <= 10.0),
        "{:?}",
        angles.map(|a| a.1)
    );
}

/// Bit patterns of what a step leaves: the well pressure, the displacements, the joint
/// states and the whole checkpoint.
fn fingerprint(c: &Coupled) -> (u64, Vec<u64>, Vec<i32>, Vec<u8>) {
    let mut w = Writer::new();
    c.checkpoint(&mut w);
    (
        c.flow.well_pressure().to_bits(),
        c.mech.u.iter().map(|x| x.to_bits()).collect(),
        c.mech.joint_states().iter().map(|s| s.code()).collect(),
        w.into_bytes(),
    )
}

/// A run resumed from a checkpoint taken past breakdown (joints broken, open and
/// conducting, the fracture's faces leaking off with the reference case's C_L = 3e-6
/// m/s^0.5) continues bit for bit as the uninterrupted run does; a truncated checkpoint
/// is refused, naming the field. With leak-off on, the volume balance (injected = well +
/// joints + drained + leaked) holds to 1e-6 of the injected volume at every step.
#[test]
fn a_resumed_run_repeats_the_uninterrupted_one() {
    let model = model();
    let s0 = stress(40.0, 0.0).0;
    let c_l = 3e-6;
    let mut c = coupled_leaking(&model, s0, true, c_l);
    let (mut broken_steps, mut checkpoint, mut balance) = (0, None, 0.0f64);
    let mut step = |c: &mut Coupled| {
        let b = c.step(0.05, WellControl::Rate(2e-5)).unwrap().flow.balance;
        balance = balance.max(b.error().abs() / b.gross_injected.max(f64::MIN_POSITIVE));
    };
    for _ in 0..600 {
        step(&mut c);
        if c.mech.joint_states().iter().any(|s| s.is_broken()) {
            broken_steps += 1;
        }
        let leaking = c.flow.opening_times().iter().any(|t| t.is_finite());
        if broken_steps >= 2 && leaking {
            let mut w = Writer::new();
            c.checkpoint(&mut w);
            checkpoint = Some(w.into_bytes());
            break;
        }
    }
    let checkpoint = checkpoint.expect("no breakdown");
    let mut continued = Vec::new();
    for _ in 0..4 {
        step(&mut c);
        continued.push(fingerprint(&c));
    }
    let b = c.flow.balance();
    let faces = c
        .flow
        .opening_times()
        .iter()
        .filter(|t| t.is_finite())
        .count();
    eprintln!(
        "leak-off: {faces} fracture faces leaking, {:.3e} m3 leaked of {:.3e} m3 injected; largest balance error {balance:.1e}",
        b.leaked, b.injected
    );
    assert!(
        b.leaked > 0.0,
        "nothing leaked: the test would not test leak-off"
    );
    assert!(balance <= 1e-6, "{balance}");
    let open = c
        .mech
        .joint_states()
        .iter()
        .filter(|s| s.name() == "open")
        .count();
    assert!(
        open >= 3,
        "only {open} open joints: the test would not test the fracture"
    );
    let closed = c
        .mech
        .joint_states()
        .iter()
        .filter(|s| matches!(s.name(), "stick" | "slip"))
        .count();
    eprintln!("{open} open and {closed} closed broken joints");

    let mut resumed = coupled_leaking(&model, s0, true, c_l);
    let mut r = Reader::new(&checkpoint);
    resumed.resume(&mut r).unwrap();
    r.finish().unwrap();
    for (k, want) in continued.iter().enumerate() {
        resumed.step(0.05, WellControl::Rate(2e-5)).unwrap();
        let got = fingerprint(&resumed);
        assert_eq!(got.0, want.0, "well pressure after step {k}");
        assert!(got.1 == want.1, "displacements after step {k}");
        assert!(got.2 == want.2, "joint states after step {k}");
        assert!(got.3 == want.3, "checkpoint after step {k}");
    }

    let mut fresh = coupled_leaking(&model, s0, true, c_l);
    let cut = &checkpoint[..checkpoint.len() / 2];
    let e = fresh.resume(&mut Reader::new(cut)).expect_err("refused");
    assert!(e.to_string().contains("checkpoint: truncated in"), "{e}");
}

/// What an injection at a constant rate gave, up to its stop.
struct Injection {
    /// Well pressure at the end of the first step that broke a joint in tension (the
    /// fracture's initiation), Pa.
    initiation: Option<f64>,
    /// Highest well pressure before it fell during a step (breakdown), Pa, if the
    /// injection went on to it.
    peak: Option<f64>,
    /// Largest volume-balance error over the steps, relative to the gross injected volume.
    balance: f64,
}

/// Inject at `rate` (m3/s) with steps that change the well pressure by about 0.05 MPa
/// (the step doubles or halves toward it, from 0.05 MPa of the well's own storage), until
/// the fracture initiates, or with `to_breakdown` until the pressure falls during a step
/// (the breakdown of [`breakdown`]); at most `max_steps` steps.
fn inject(c: &mut Coupled, rate: f64, to_breakdown: bool, max_steps: usize) -> Injection {
    let mut out = Injection {
        initiation: None,
        peak: None,
        balance: 0.0,
    };
    let (mut dt, mut top) = (0.05 * MPA * 0.01 / 2.2e9 / rate, 0.0f64);
    for _ in 0..max_steps {
        let p_before = c.flow.well_pressure();
        let s = c.step(dt, WellControl::Rate(rate)).unwrap();
        let b = s.flow.balance;
        out.balance = out.balance.max(b.error().abs() / b.gross_injected);
        let p = s.flow.well_pressure;
        if std::env::var_os("COUPLING_TRACE").is_some() {
            println!(
                "  t {:.4} s p_w {:.4} MPa passes {} broken {}+{}",
                s.flow.time,
                p / MPA,
                s.mech.passes,
                s.mech.broken_tension,
                s.mech.broken_shear
            );
        }
        if s.mech.broken_tension > 0 && out.initiation.is_none() {
            out.initiation = Some(p);
            if !to_breakdown {
                break;
            }
        }
        if p < top {
            out.peak = Some(top);
            break;
        }
        top = top.max(p);
        let dp = (p - p_before).abs().max(1.0);
        dt = (s.dt * (0.05 * MPA / dp)).clamp(0.5 * s.dt, 2.0 * s.dt);
    }
    out
}

/// The permeable limit: with intact joints conducting (`crack_flow` off; the fixed-stress
/// split with Anderson acceleration) and an injection slow enough for the fluid to fill
/// the joints around the well (1e-4 m3/s into the 0.01 m3 well; a steady state would hold
/// it at 31.4 MPa, the pressure diffusing to the drained sides), the fracture initiates
/// at (3 sigma_h - sigma_H + T) / 2 = 27.5 MPa within 10 % (Haimson-Fairhurst with
/// eta = 0: the wall's joints carry the well pressure), far below the impermeable
/// Hubbert-Willis 35 MPa; the volume balance holds to 1e-6 at every step.
#[test]
fn permeable_breakdown_is_the_leaky_limit() {
    let model = model();
    let mut c = coupled_with(&model, stress(40.0, 0.0).0, false);
    let r = inject(&mut c, 1e-4, false, 400);
    let pi = r.initiation.expect("no joint failed in tension");
    let leaky = (3.0 * 30.0 - 40.0 + 5.0) / 2.0 * MPA;
    println!(
        "permeable: initiation {:.3} MPa, (3 sh - sH + T)/2 {:.3} MPa ({:+.2} %), balance {:.1e}",
        pi / MPA,
        leaky / MPA,
        100.0 * (pi / leaky - 1.0),
        r.balance
    );
    assert!(r.balance <= 1e-6, "balance {}", r.balance);
    assert!(
        (pi / leaky - 1.0).abs() <= 0.10,
        "initiation {} MPa",
        pi / MPA
    );
}

/// The breakdown pressure against the injection rate between the two limits, written to
/// `verification/permeable/` (`pb_vs_rate.csv`, `pb_vs_rate.png`): with intact joints
/// conducting, the initiation at 1e-4 to 1e-1 m3/s; with them sealed (`crack_flow`, the
/// impermeable limit), the initiation and the peak at 1e-4 and 1e-2 m3/s. Run with `cargo test --release -p blockfrac-sim --test coupling
/// breakdown_against_injection_rate -- --ignored --nocapture`.
#[test]
#[ignore]
fn breakdown_against_injection_rate() {
    use blockfrac_report::{line_chart, Axes, Series, SeriesStyle};
    let model = model();
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../verification/permeable");
    std::fs::create_dir_all(&dir).unwrap();
    let mut csv = String::from("crack_flow,rate_m3_s,initiation_MPa,peak_MPa,balance\n");
    let (mut init, mut peaks) = (Vec::new(), Vec::new());
    let cases: Vec<(bool, f64)> = [1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 1e-1]
        .iter()
        .map(|&q| (false, q))
        .chain([(true, 1e-4), (true, 1e-2)])
        .collect();
    for (crack_flow, rate) in cases {
        let mut c = coupled_with(&model, stress(40.0, 0.0).0, crack_flow);
        // Where intact joints conduct the initiation is the breakdown (the pressure may
        // rise on after it, to the steady state of the leak-off: ARCHITECTURE.md); where
        // they are sealed, the injection goes on to the peak.
        let r = inject(&mut c, rate, crack_flow, 1500);
        let f = |v: Option<f64>| v.map_or("".to_string(), |p| format!("{:.4}", p / MPA));
        println!(
            "crack_flow {crack_flow} rate {rate:.0e}: initiation {} MPa, peak {} MPa, balance {:.1e}",
            f(r.initiation),
            f(r.peak),
            r.balance
        );
        csv += &format!(
            "{crack_flow},{rate:e},{},{},{:.1e}\n",
            f(r.initiation),
            f(r.peak),
            r.balance
        );
        if let (false, Some(p)) = (crack_flow, r.initiation) {
            init.push((rate.log10(), p / MPA));
        }
        if let (true, Some(p)) = (crack_flow, r.peak) {
            peaks.push((rate.log10(), p / MPA));
        }
    }
    std::fs::write(dir.join("pb_vs_rate.csv"), csv).unwrap();
    let (x0, x1) = (-4.2, -0.8);
    let hw = [(x0, 35.0), (x1, 35.0)];
    let leaky = [(x0, 27.5), (x1, 27.5)];
    line_chart(
        &dir.join("pb_vs_rate.png"),
        &Axes::new(
            "Breakdown against injection rate (small model, sigma_H 40, sigma_h 30, P0 20 MPa)",
            "log10 injection rate (m3/s)",
            "well pressure (MPa)",
        ),
        &[
            Series::new(
                "intact joints conducting: initiation (first tensile failure)",
                &init,
                SeriesStyle::points(0),
            ),
            Series::new(
                "intact joints sealed (crack_flow): peak",
                &peaks,
                SeriesStyle::points(1),
            ),
            Series::new("Hubbert-Willis (impermeable)", &hw, SeriesStyle::dashed(2)),
            Series::new(
                "(3 sh - sH + T)/2 (permeable)",
                &leaky,
                SeriesStyle::dashed(3),
            ),
        ],
        &[],
    )
    .unwrap();
}

/// A step whose joint failure does not settle within the passes allowed (one here, and
/// no step cut) fails with a message that says so, not with the aperture iteration's
/// change.
#[test]
fn an_unsettled_failure_is_named_in_the_error() {
    let model = model();
    let settings = Settings {
        failure: FailureSettings {
            max_passes: 1,
            ..FailureSettings::coupled()
        },
        max_cuts: 0,
        ..Settings::default()
    };
    let mut c = coupled_settings(&model, stress(40.0, 0.0).0, true, settings);
    let e = (0..600)
        .find_map(|_| c.step(0.05, WellControl::Rate(2e-5)).err())
        .expect("the first joints to break need more than one pass");
    let msg = e.to_string();
    assert!(
        msg.contains("the joint failure did not settle in 1 break-and-resolve passes"),
        "{msg}"
    );
}
