//! Synthetic records whose picks are known by construction, with deterministic noise.
//!
//! Each record is built piecewise from closed forms, in MPa and s:
//! - a pressurisation linear in time, `p = p_b + k (t - t_0)`, up to a known departure
//!   point `(t_L, p_L)` (the LOP, or Pr in a reopening cycle), then the parabola
//!   `p = p_L + k tau - c tau^2` (`tau = t - t_L`), tangent to the line at `t_L`, up to its
//!   vertex: the known peak `p_L + k^2 / (4 c)` (FBP) at `tau = k / (2 c)`;
//! - after a breakdown peak, an exponential fall to a known plateau (FPP) while pumping;
//! - a shut-in decline that starts at a known ISIP and closes at a known FCP: either linear
//!   in `sqrt(t - t_si)` with a slope 3 times smaller after closure (the square-root-of-time
//!   model), or Carter's leak-off `p = ISIP - m G(dtD)` with Nolte's G of the same bound
//!   as the interpretation, and a slope 3 times smaller in G after closure.
//!
//! Uniform noise of +-10 kPa from a linear congruential generator is added (and the same
//! records are also interpreted without noise). Every pick must be within 2 % of its known
//! pressure; the errors are printed (run with `--nocapture`).

use blockfrac_xlot::{
    g_function, interpret, Closure, Confidence, GBound, OddityKind, Options, Pick, Picks, Record,
};

const MPA: f64 = 1e6;
/// Sampling interval, s.
const DT: f64 = 0.5;
/// Injection rate, m3/s (6 L/min).
const Q: f64 = 1e-4;

/// Knuth's MMIX linear congruential generator: uniform noise in `[-amp, amp]`.
struct Lcg(u64);

impl Lcg {
    fn noise(&mut self, amp: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        let u = (self.0 >> 11) as f64 / (1u64 << 53) as f64;
        amp * (2.0 * u - 1.0)
    }
}

/// Sample `p(t)` (MPa) and `q(t)` (m3/s) every `DT` from 0 to `t_end`, add noise (Pa).
fn sample(t_end: f64, amp: f64, seed: u64, f: impl Fn(f64) -> (f64, f64)) -> Record {
    let mut rng = Lcg(seed);
    let n = (t_end / DT) as usize + 1;
    let (mut t, mut p, mut q) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..n {
        let ti = i as f64 * DT;
        let (pi, qi) = f(ti);
        t.push(ti);
        p.push(pi * MPA + rng.noise(amp));
        q.push(qi);
    }
    Record::new(t, p, q).unwrap()
}

/// Linear rise from `(t0, p0)` with slope `k`, departing at `p_dep` into a parabola whose
/// vertex is `p_top`; returns `p(t)` (MPa) and the departure time and the vertex time.
fn rise(t0: f64, p0: f64, k: f64, p_dep: f64, p_top: f64) -> (impl Fn(f64) -> f64, f64, f64) {
    let t_dep = t0 + (p_dep - p0) / k;
    let c = k * k / (4.0 * (p_top - p_dep));
    let t_top = t_dep + k / (2.0 * c);
    let f = move |t: f64| {
        if t <= t_dep {
            p0 + k * (t - t0)
        } else if t <= t_top {
            let tau = t - t_dep;
            p_dep + k * tau - c * tau * tau
        } else {
            p_top
        }
    };
    (f, t_dep, t_top)
}

/// Square-root-of-time decline: `ISIP - a sqrt(dt)` to closure at `dt_c`, then a third of
/// the slope; plus a damped water-hammer oscillation of `hammer` MPa.
fn sqrt_decline(isip: f64, fcp: f64, dt_c: f64, hammer: f64) -> impl Fn(f64) -> f64 {
    let a = (isip - fcp) / dt_c.sqrt();
    move |dt: f64| {
        let s = dt.sqrt();
        let p = if dt <= dt_c {
            isip - a * s
        } else {
            fcp - a / 3.0 * (s - dt_c.sqrt())
        };
        p + hammer * (2.0 * std::f64::consts::PI * dt).cos() * (-dt / 0.5).exp()
    }
}

/// Carter leak-off decline: `ISIP - m G(dt / tp)` to closure at `dtd_c`, then a third of the
/// slope in G.
fn carter_decline(isip: f64, fcp: f64, tp: f64, dtd_c: f64, b: GBound) -> impl Fn(f64) -> f64 {
    let g_c = g_function(dtd_c, b);
    let m = (isip - fcp) / g_c;
    move |dt: f64| {
        let g = g_function(dt / tp, b);
        if g <= g_c {
            isip - m * g
        } else {
            fcp - m / 3.0 * (g - g_c)
        }
    }
}

struct Known {
    name: &'static str,
    expected: f64,
}

/// The relative error of `pick` against `expected` MPa, printed with its confidence.
fn error(what: &str, pick: &Option<Pick>, expected: f64) -> (f64, Pick) {
    let p = pick
        .as_ref()
        .unwrap_or_else(|| panic!("{what}: no pick (expected {expected} MPa)"));
    let err = (p.pressure / MPA - expected) / expected;
    println!(
        "  {what:<22} {:9.4} MPa (known {expected:7.3}) error {:+.3} % at t = {:.1} s, {}: {}",
        p.pressure / MPA,
        100.0 * err,
        p.time,
        p.confidence,
        p.reason
    );
    (err, p.clone())
}

/// Assert that `pick` is within 2 % of `expected` MPa; print the error.
fn check(what: &str, pick: &Option<Pick>, expected: f64) -> f64 {
    let (err, p) = error(what, pick, expected);
    assert!(err.abs() <= 0.02, "{what}: {p:?} vs {expected} MPa");
    assert!(!p.reason.is_empty(), "{what}: no reason");
    err
}

/// The pick of a reached closure.
fn reached(c: &Option<Closure>) -> Option<Pick> {
    c.as_ref().and_then(Closure::pick).cloned()
}

/// Assert that a closure is reached, `clear` and within 2 % of `expected` MPa.
fn check_clear(what: &str, c: &Option<Closure>, expected: f64) {
    check(what, &reached(c), expected);
    let c = c.as_ref().unwrap();
    assert_eq!(c.confidence(), Confidence::Clear, "{what}: {c:?}");
}

/// Two-cycle XLOT: breakdown in cycle 1, reopening in cycle 2, square-root-of-time
/// declines, water hammer at the last shut-in.
fn xlot(amp: f64) -> Record {
    // Cycle 1: from 20 MPa at 20 s, 0.1 MPa/s; LOP 30 MPa; FBP 32 MPa; FPP 27 MPa.
    let (rise1, _, t_fbp) = rise(20.0, 20.0, 0.1, 30.0, 32.0);
    let decline1 = sqrt_decline(26.0, 24.0, 100.0, 0.0);
    let p_end1 = decline1(300.0);
    // Cycle 2 from 700 s: reopening at 26.5 MPa, plateau 27.5 MPa; shut-in at 900 s.
    let (rise2, _, _) = rise(700.0, p_end1, 0.1, 26.5, 27.5);
    let decline2 = sqrt_decline(26.5, 24.0, 144.0, 0.15);
    sample(2100.0, amp, 7, move |t| {
        if t < 20.0 {
            (20.0, 0.0)
        } else if t < 400.0 {
            let p = if t <= t_fbp {
                rise1(t)
            } else {
                27.0 + 5.0 * (-(t - t_fbp) / 8.0).exp()
            };
            (p, Q)
        } else if t < 700.0 {
            (decline1(t - 400.0), 0.0)
        } else if t < 900.0 {
            (rise2(t), Q)
        } else {
            (decline2(t - 900.0), 0.0)
        }
    })
}

/// One-cycle test with a Carter leak-off decline: pumping 20-320 s (tp = 300 s), LOP 30
/// MPa, FBP 31.5 MPa, FPP 29 MPa, ISIP 28 MPa, closure at dtD = 0.5 at 25 MPa.
fn carter(amp: f64, b: GBound) -> Record {
    let (rise1, _, t_fbp) = rise(20.0, 20.0, 0.08, 30.0, 31.5);
    let decline = carter_decline(28.0, 25.0, 300.0, 0.5, b);
    sample(1820.0, amp, 11, move |t| {
        if t < 20.0 {
            (20.0, 0.0)
        } else if t < 320.0 {
            let p = if t <= t_fbp {
                rise1(t)
            } else {
                29.0 + 2.5 * (-(t - t_fbp) / 5.0).exp()
            };
            (p, Q)
        } else {
            (decline(t - 320.0), 0.0)
        }
    })
}

fn run(r: &Record, o: &Options) -> Picks {
    interpret(r, o).expect("interpretation")
}

#[test]
fn xlot_picks_within_two_percent() {
    for amp in [0.0, 1e4] {
        println!("two-cycle XLOT, noise +-{} kPa:", amp / 1e3);
        let o = Options {
            pore_pressure: Some(20.0 * MPA),
            ..Options::default()
        };
        let picks = run(&xlot(amp), &o);
        assert_eq!(picks.cycles.len(), 2, "cycles: {:?}", picks.cycles);
        assert_eq!(picks.breakdown_cycle, Some(1));
        assert_eq!(picks.decline_cycle, Some(2));
        let known = [
            Known {
                name: "LOP",
                expected: 30.0,
            },
            Known {
                name: "FBP",
                expected: 32.0,
            },
            Known {
                name: "FPP",
                expected: 27.0,
            },
            Known {
                name: "ISIP",
                expected: 26.5,
            },
            Known {
                name: "FCP sqrt(t)",
                expected: 24.0,
            },
            Known {
                name: "Pr",
                expected: 26.5,
            },
        ];
        let got = [
            &picks.lop,
            &picks.fbp,
            &picks.fpp,
            &picks.isip,
            &reached(&picks.fcp_sqrt),
            &picks.pr,
        ];
        for (k, p) in known.iter().zip(got) {
            check(k.name, p, k.expected);
        }
        check_clear("FCP sqrt(t)", &picks.fcp_sqrt, 24.0);
        // The first shut-in: ISIP 26 MPa, closure 24 MPa at 100 s.
        let c1 = &picks.cycles[0];
        check("ISIP cycle 1", &c1.isip, 26.0);
        check_clear("FCP sqrt(t) cycle 1", &c1.fcp_sqrt, 24.0);
        // FBP at the parabola's vertex, 160 s; closure of cycle 2 at 900 + 144 s.
        assert!((picks.fbp.as_ref().unwrap().time - 160.0).abs() <= 2.0);
        let t_c = picks.fcp_sqrt.as_ref().unwrap().time();
        assert!((t_c - 1044.0).abs() <= 10.0, "closure at {t_c} s");
        // Estimates follow from the picks.
        let (fbp, pr) = (
            picks.fbp.as_ref().unwrap().pressure,
            picks.pr.as_ref().unwrap().pressure,
        );
        let t = picks.tensile_strength.as_ref().unwrap();
        assert_eq!(t.value, fbp - pr);
        assert!((t.value / MPA - 5.5).abs() < 0.02 * 32.0, "T = {}", t.value);
        let sh = picks.sigma_h.as_ref().unwrap().value;
        let s_hmax = picks.sigma_hmax.as_ref().unwrap().value;
        assert!((s_hmax - (3.0 * sh - pr - 20.0 * MPA)).abs() < 1e-6);
        println!(
            "  (not asserted: FCP G on this sqrt(t) record {:?} MPa, {:?})",
            picks
                .fcp_g
                .as_ref()
                .and_then(Closure::pressure)
                .map(|p| p / MPA),
            picks.fcp_g.as_ref().map(Closure::confidence)
        );
        // Nothing odd in this record.
        assert!(picks.oddities.is_empty(), "{:?}", picks.oddities);
    }
}

#[test]
fn carter_decline_g_function_closure_within_two_percent() {
    for b in [GBound::AlphaHalf, GBound::AlphaOne] {
        for amp in [0.0, 1e4] {
            println!("Carter decline, {b:?}, noise +-{} kPa:", amp / 1e3);
            let o = Options {
                g_bound: b,
                ..Options::default()
            };
            let picks = run(&carter(amp, b), &o);
            assert_eq!(picks.cycles.len(), 1);
            assert_eq!(picks.breakdown_cycle, Some(1));
            check("LOP", &picks.lop, 30.0);
            check("FBP", &picks.fbp, 31.5);
            check("FPP", &picks.fpp, 29.0);
            check("ISIP", &picks.isip, 28.0);
            check_clear("FCP G", &picks.fcp_g, 25.0);
            // Closure at dtD = 0.5: 150 s after the shut-in at 320 s.
            let t_c = picks.fcp_g.as_ref().unwrap().time();
            assert!((t_c - 470.0).abs() <= 15.0, "closure at {t_c} s");
            // One cycle: no reopening, no T, no sigma_H; sigma_h is the G closure.
            assert!(picks.pr.is_none() && picks.tensile_strength.is_none());
            assert!(picks.sigma_hmax.is_none());
            let sh = picks.sigma_h.as_ref().unwrap();
            assert_eq!(sh.value, picks.fcp_g.as_ref().unwrap().pressure().unwrap());
            println!(
                "  (not asserted: FCP sqrt(t) on this Carter record {:?} MPa, {:?})",
                picks
                    .fcp_sqrt
                    .as_ref()
                    .and_then(Closure::pressure)
                    .map(|p| p / MPA),
                picks.fcp_sqrt.as_ref().map(Closure::confidence)
            );
            assert!(picks.oddities.is_empty(), "{:?}", picks.oddities);
        }
    }
}

/// A leak-off test stopped at leak-off: no breakdown, so no FBP, FPP or Pr, but a LOP.
#[test]
fn lot_without_breakdown() {
    let (rise1, _, _) = rise(20.0, 20.0, 0.1, 30.0, 31.0);
    let decline = sqrt_decline(30.5, 29.0, 200.0, 0.0);
    let r = sample(1000.0, 1e4, 3, |t| {
        if t < 20.0 {
            (20.0, 0.0)
        } else if t < 200.0 {
            (rise1(t), Q)
        } else {
            (decline(t - 200.0), 0.0)
        }
    });
    let picks = run(&r, &Options::default());
    assert_eq!(picks.breakdown_cycle, None);
    assert!(picks.fbp.is_none() && picks.fpp.is_none() && picks.pr.is_none());
    check("LOP (no breakdown)", &picks.lop, 30.0);
    check("ISIP (no breakdown)", &picks.isip, 30.5);
    check_clear("FCP sqrt (no breakdown)", &picks.fcp_sqrt, 29.0);
}

/// A record that ends while pumping has no shut-in: no ISIP, no closure, no error.
#[test]
fn record_ending_while_pumping() {
    let (rise1, _, _) = rise(20.0, 20.0, 0.1, 30.0, 31.0);
    let r = sample(150.0, 1e4, 5, |t| {
        if t < 20.0 {
            (20.0, 0.0)
        } else {
            (rise1(t), Q)
        }
    });
    let picks = run(&r, &Options::default());
    assert_eq!(picks.cycles.len(), 1);
    assert_eq!(picks.cycles[0].shut_in, None);
    assert!(picks.isip.is_none() && picks.fcp_sqrt.is_none() && picks.fcp_g.is_none());
    assert!(picks.sigma_h.is_none());
    check("LOP (still pumping)", &picks.lop, 30.0);
    // Reported: no shut-in from the start of the injection at 20 s to the end at 150 s.
    let odd: Vec<_> = picks
        .oddities
        .iter()
        .filter(|o| o.kind == OddityKind::NoShutIn)
        .collect();
    assert_eq!(odd.len(), 1, "{:?}", picks.oddities);
    assert_eq!((odd[0].from, odd[0].to), (20.0, 150.0));
    assert!(odd[0].message.contains("no shut-in"), "{}", odd[0].message);
}

#[test]
fn bad_options_and_no_injection_are_errors() {
    let r = xlot(0.0);
    let o = Options {
        decline_band: [0.3, 0.2],
        ..Options::default()
    };
    let e = interpret(&r, &o).unwrap_err().to_string();
    assert!(e.contains("decline_band"), "{e}");
    let o = Options {
        pore_pressure: Some(f64::NAN),
        ..Options::default()
    };
    assert!(interpret(&r, &o)
        .unwrap_err()
        .to_string()
        .contains("pore_pressure"));
    let flat = Record::new(r.time.clone(), r.pressure.clone(), vec![0.0; r.time.len()]).unwrap();
    let e = interpret(&flat, &Options::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("no injection cycle"), "{e}");
}

/// `r` cut to its samples before `t_end`, s.
fn cut(r: &Record, t_end: f64) -> Record {
    let n = r.time.iter().take_while(|&&t| t < t_end).count();
    Record::new(
        r.time[..n].to_vec(),
        r.pressure[..n].to_vec(),
        r.rate[..n].to_vec(),
    )
    .unwrap()
}

/// The lowest pressure of `r` at or after `t_from`, Pa.
fn lowest_after(r: &Record, t_from: f64) -> f64 {
    r.time
        .iter()
        .zip(&r.pressure)
        .filter(|(&t, _)| t >= t_from)
        .map(|(_, &p)| p)
        .fold(f64::INFINITY, f64::min)
}

/// Assert that a closure is not reached and bounded by the lowest pressure after `t_si`.
fn check_not_reached(what: &str, c: &Option<Closure>, r: &Record, t_si: f64) {
    let c = c
        .as_ref()
        .unwrap_or_else(|| panic!("{what}: no closure result"));
    let b = c
        .bound()
        .unwrap_or_else(|| panic!("{what}: reached, expected not reached: {c:?}"));
    println!(
        "  {what:<22} not reached, below {:.4} MPa at {:.1} s: {}",
        b.lowest_pressure / MPA,
        b.time,
        b.reason
    );
    assert_eq!(c.confidence(), Confidence::NotReached);
    assert_eq!(b.confidence, Confidence::NotReached);
    assert_eq!(b.lowest_pressure, lowest_after(r, t_si), "{what}");
    assert!(c.pressure().is_none());
}

/// The same records cut before closure (the first XLOT shut-in at 80 of its 100 s to
/// closure, the Carter decline at 120 of its 150 s): the closure is `not reached`, with the
/// lowest pressure of the shut-in as the bound, and no pressure; the JSON has no
/// `pressure` for it, and, with neither closure reached, sigma_h is that bound, said to be
/// an upper bound.
#[test]
fn cut_before_closure_is_not_reached_with_a_bound() {
    for amp in [0.0, 1e4] {
        println!("XLOT cut at 480 s, noise +-{} kPa:", amp / 1e3);
        let r = cut(&xlot(amp), 480.0);
        let picks = run(&r, &Options::default());
        assert_eq!(picks.decline_cycle, Some(1));
        check_not_reached("FCP sqrt(t)", &picks.fcp_sqrt, &r, 400.0);
        check_not_reached("FCP sqrt(t) cycle 1", &picks.cycles[0].fcp_sqrt, &r, 400.0);
        check("ISIP (cut)", &picks.isip, 26.0);
        let json = serde_json::to_value(&picks).unwrap();
        assert!(json["fcp_sqrt"].get("pressure").is_none(), "{json}");
        assert_eq!(json["fcp_sqrt"]["confidence"], "not_reached");
        assert_eq!(
            json["fcp_sqrt"]["lowest_pressure"].as_f64(),
            Some(lowest_after(&r, 400.0))
        );
        // The JSON reads back to the same picks (the diagnostics are not in it).
        let back: Picks = serde_json::from_value(json).unwrap();
        assert_eq!(back.fcp_sqrt, picks.fcp_sqrt);
        assert_eq!(back.fbp, picks.fbp);

        for b in [GBound::AlphaHalf, GBound::AlphaOne] {
            println!("Carter cut at 440 s, {b:?}, noise +-{} kPa:", amp / 1e3);
            let r = cut(&carter(amp, b), 440.0);
            let o = Options {
                g_bound: b,
                ..Options::default()
            };
            let picks = run(&r, &o);
            check_not_reached("FCP G", &picks.fcp_g, &r, 320.0);
            check_not_reached("FCP sqrt(t)", &picks.fcp_sqrt, &r, 320.0);
            let sh = picks.sigma_h.as_ref().unwrap();
            assert_eq!(sh.value, lowest_after(&r, 320.0));
            assert!(sh.method.contains("upper bound"), "{}", sh.method);
        }
    }
}

/// With noise of +-100 kPa, ten times that of the other tests, every pick is within 5 % of
/// its known value or says it is `weak`.
#[test]
fn ten_times_the_noise_within_five_percent_or_weak() {
    let amp = 1e5;
    let within_or_weak = |what: &str, pick: &Option<Pick>, expected: f64| {
        let (err, p) = error(what, pick, expected);
        assert!(
            err.abs() <= 0.05 || p.confidence == Confidence::Weak,
            "{what}: {:.2} % off and {}: {p:?}",
            100.0 * err,
            p.confidence
        );
    };
    println!("two-cycle XLOT, noise +-{} kPa:", amp / 1e3);
    let picks = run(&xlot(amp), &Options::default());
    within_or_weak("LOP", &picks.lop, 30.0);
    within_or_weak("FBP", &picks.fbp, 32.0);
    within_or_weak("FPP", &picks.fpp, 27.0);
    within_or_weak("ISIP", &picks.isip, 26.5);
    within_or_weak("FCP sqrt(t)", &reached(&picks.fcp_sqrt), 24.0);
    within_or_weak("Pr", &picks.pr, 26.5);
    within_or_weak("ISIP cycle 1", &picks.cycles[0].isip, 26.0);
    within_or_weak(
        "FCP sqrt(t) cycle 1",
        &reached(&picks.cycles[0].fcp_sqrt),
        24.0,
    );
    for b in [GBound::AlphaHalf, GBound::AlphaOne] {
        println!("Carter decline, {b:?}, noise +-{} kPa:", amp / 1e3);
        let o = Options {
            g_bound: b,
            ..Options::default()
        };
        let picks = run(&carter(amp, b), &o);
        within_or_weak("LOP", &picks.lop, 30.0);
        within_or_weak("FBP", &picks.fbp, 31.5);
        within_or_weak("FPP", &picks.fpp, 29.0);
        within_or_weak("ISIP", &picks.isip, 28.0);
        within_or_weak("FCP G", &reached(&picks.fcp_g), 25.0);
    }
}

/// The plot data are those of the picks: the departure points are the closure picks, the
/// G tangent's slope is the line's, and before closure the noise-free `G dp/dG` lies on the
/// tangent through the origin.
#[test]
fn diagnostics_are_the_fits_of_the_picks() {
    let b = GBound::AlphaHalf;
    let o = Options {
        g_bound: b,
        ..Options::default()
    };
    let picks = run(&carter(0.0, b), &o);
    let c = &picks.cycles[0];
    let d = c.diagnostics.as_ref().expect("diagnostics");
    assert_eq!(d.cycle, 1);
    assert_eq!(Some(d.shut_in), c.decline_start);
    assert!((d.pumping_time - 300.0).abs() <= 0.5, "{}", d.pumping_time);
    let g = d.g_function.as_ref().expect("G plot");
    let fcp = reached(&c.fcp_g).unwrap();
    let [g_c, p_c] = g.closure.expect("closure point");
    assert_eq!(p_c, fcp.pressure);
    assert!((g_c - g_function(0.5, b)).abs() < 0.02, "G_c = {g_c}");
    let line = g.line.expect("line");
    assert_eq!(g.tangent_slope, Some(line.slope));
    // p = 28 MPa - m G before closure with m = 3 MPa / G(0.5).
    let m = 3.0 * MPA / g_function(0.5, b);
    assert!(
        (line.slope + m).abs() < 1e-3 * m,
        "{} vs {}",
        line.slope,
        -m
    );
    assert!(line.x_range[0] < line.x_range[1] && line.x_range[1] < g_c);
    let inside: Vec<_> = g
        .points
        .iter()
        .filter(|q| q.g > 0.2 * g_c && q.g < 0.8 * g_c)
        .collect();
    assert!(inside.len() > 20);
    for q in inside {
        assert!((q.dp_dg + m).abs() < 1e-3 * m, "{q:?}");
        assert!(
            (q.g_dp_dg - line.slope * q.g).abs() < 1e-3 * m * q.g,
            "{q:?}"
        );
    }
    assert_eq!(g.points.len(), d.sqrt_time.points.len());
    // The square-root-of-time plot of the two-cycle XLOT: its departure is the pick.
    let picks = run(&xlot(0.0), &Options::default());
    for c in &picks.cycles {
        let s = &c.diagnostics.as_ref().unwrap().sqrt_time;
        let pick = reached(&c.fcp_sqrt).unwrap();
        let [x, p] = s.departure.unwrap();
        assert_eq!(p, pick.pressure);
        let t_si = c.decline_start.unwrap();
        assert!((x - (pick.time - t_si).sqrt()).abs() < 1e-12);
        assert!(s.line.unwrap().slope < 0.0 && s.isip_line.is_some());
    }
}

/// A shut-in during which the pressure keeps rising for 20 s (by 0.5 MPa), as in the first
/// cycle of the FORGE record, and a gap of 60 s in the record's time: reported as oddities
/// (peak after shut-in, rise during shut-in, gap), not hidden; the picks are still made.
#[test]
fn peak_after_shut_in_rise_and_gap_are_oddities() {
    let (rise1, _, _) = rise(20.0, 20.0, 0.1, 30.0, 31.0);
    let decline = sqrt_decline(31.5, 29.0, 200.0, 0.0);
    let mut r = sample(800.0, 1e4, 13, |t| {
        if t < 20.0 {
            (20.0, 0.0)
        } else if t < 130.0 {
            (rise1(t), Q)
        } else if t < 150.0 {
            // Shut in at 130 s: the pressure rises from rise1(130) to 31.5 MPa at 150 s.
            let p0 = rise1(130.0);
            (p0 + (31.5 - p0) * (t - 130.0) / 20.0, 0.0)
        } else {
            (decline(t - 150.0), 0.0)
        }
    });
    // A gap: no sample between 600 and 660 s.
    let k = r.time.iter().position(|&t| t > 600.0).unwrap();
    for t in &mut r.time[k..] {
        *t += 60.0;
    }
    let picks = run(&r, &Options::default());
    for o in &picks.oddities {
        println!("  {:?} {:.1}-{:.1} s: {}", o.kind, o.from, o.to, o.message);
    }
    let find = |kind| {
        picks
            .oddities
            .iter()
            .find(|o| o.kind == kind)
            .unwrap_or_else(|| panic!("no {kind:?}: {:?}", picks.oddities))
    };
    let peak = find(OddityKind::PeakAfterShutIn);
    assert_eq!(peak.cycle, Some(1));
    assert_eq!(peak.from, 130.0);
    assert!((peak.to - 150.0).abs() <= 1.0, "{}", peak.to);
    assert!(peak.message.contains("130.0 s"), "{}", peak.message);
    let rise = find(OddityKind::RiseDuringShutIn);
    assert!(rise.from >= 130.0 && rise.from <= 133.0, "{rise:?}");
    assert!((rise.to - 150.0).abs() <= 2.0, "{rise:?}");
    let gap = find(OddityKind::TimeGap);
    assert_eq!((gap.from, gap.to), (600.0, 660.5));
    assert_eq!(picks.oddities.len(), 3, "{:?}", picks.oddities);
    check_clear("FCP sqrt (rise)", &picks.fcp_sqrt, 29.0);
}

/// Time that goes back is an error naming the sample and saying it is non-monotonic.
#[test]
fn non_monotonic_time_is_an_error_at_its_sample() {
    let r = xlot(0.0);
    let mut t = r.time.clone();
    t[7] = t[5];
    let e = Record::new(t, r.pressure.clone(), r.rate.clone())
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("sample 7, column `time`: non-monotonic time"),
        "{e}"
    );
}

/// A closure seen only in the last 8 s of the record (16 samples, fewer than
/// `CLEAR_SAMPLES`) is picked where it is, but `weak`.
#[test]
fn closure_at_the_end_of_the_record_is_weak() {
    for amp in [0.0, 1e4] {
        println!("XLOT cut at 508 s, noise +-{} kPa:", amp / 1e3);
        let r = cut(&xlot(amp), 508.0);
        let picks = run(&r, &Options::default());
        check("FCP sqrt(t) (cut late)", &reached(&picks.fcp_sqrt), 24.0);
        let c = picks.fcp_sqrt.as_ref().unwrap();
        assert_eq!(c.confidence(), Confidence::Weak, "{c:?}");
        assert!(c.reason().contains("samples follow the pick"), "{c:?}");
    }
}
