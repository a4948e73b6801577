//! The FORGE 16B(78)-32 station 2 microfracture record (tests/data/README.md): read in its
//! own units, interpreted without a crash, every pick finite and physically ordered. The
//! only expected values are those the data's README states (cycle times, the breakdown peak,
//! the injected volumes); the picks themselves are not known and are not asserted, but each
//! carries a confidence and a reason, and the first cycle's peak, reached after its shut-in,
//! is reported as an oddity.

use std::path::Path;

use blockfrac_xlot::units::PSI;
use blockfrac_xlot::{
    interpret, read_csv, Closure, Confidence, CsvUnits, OddityKind, Options, Pick, Record,
};

fn forge() -> Record {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/forge_16B_MF_station2_5495ft.csv");
    read_csv(
        &path,
        &CsvUnits {
            time: None,
            pressure: Some("psi".into()),
            rate: Some("cc/s".into()),
        },
    )
    .expect("the FORGE record reads with psi and cc/s")
}

fn show(name: &str, p: &Option<Pick>) {
    match p {
        Some(p) => println!(
            "{name:>9}: {:8.1} psi {:7.3} MPa at {:7.1} s  ({}) {}: {}",
            p.pressure / PSI,
            p.pressure / 1e6,
            p.time,
            p.method,
            p.confidence,
            p.reason
        ),
        None => println!("{name:>9}: none"),
    }
}

fn show_closure(name: &str, c: &Option<Closure>) {
    match c {
        Some(Closure::Reached(p)) => show(name, &Some(p.clone())),
        Some(Closure::NotReached(b)) => println!(
            "{name:>9}: not reached, below {:8.1} psi at {:7.1} s: {}",
            b.lowest_pressure / PSI,
            b.time,
            b.reason
        ),
        None => println!("{name:>9}: none"),
    }
}

/// A pick's confidence is `clear` or `weak` and its reason is a sentence with numbers.
fn graded(name: &str, p: &Pick) {
    assert!(
        matches!(p.confidence, Confidence::Clear | Confidence::Weak),
        "{name}: {p:?}"
    );
    assert!(
        p.reason.len() > 20 && p.reason.contains("sigma"),
        "{name}: {}",
        p.reason
    );
}

#[test]
fn forge_record_units() {
    let r = forge();
    assert_eq!(r.len(), 26_000);
    assert_eq!(r.time[0], 0.0);
    assert!((r.time[r.len() - 1] - 3249.875).abs() < 1e-9);
    // The gauge starts at about 2360.7 psi (README): 16.28 MPa.
    assert!(
        (r.pressure[0] / PSI - 2360.7).abs() < 0.1,
        "{}",
        r.pressure[0]
    );
    // Rates of about 5 cc/s = 5e-6 m3/s.
    let q_max = r.rate.iter().copied().fold(0.0, f64::max);
    assert!(q_max > 4e-6 && q_max < 7e-6, "{q_max}");
}

#[test]
fn forge_record_interpreted() {
    let r = forge();
    let picks = interpret(&r, &Options::default()).expect("interpretation");
    for c in &picks.cycles {
        println!(
            "cycle {}: {:.2}-{:?} s, decline from {:?} s, {:.0} cm3, base {:.1} psi, peak {:.1} psi at {:.2} s, drop {:.1} psi",
            c.number,
            c.injection_start,
            c.shut_in,
            c.decline_start,
            c.injected_volume * 1e6,
            c.base_pressure / PSI,
            c.peak.pressure / PSI,
            c.peak.time,
            c.drop_while_pumping / PSI
        );
        show("peak", &Some(c.peak.clone()));
        show("departure", &c.departure);
        show("isip", &c.isip);
        show_closure("fcp sqrt", &c.fcp_sqrt);
        show_closure("fcp G", &c.fcp_g);
    }
    for (name, p) in [
        ("LOP", &picks.lop),
        ("FBP", &picks.fbp),
        ("FPP", &picks.fpp),
        ("ISIP", &picks.isip),
        ("Pr", &picks.pr),
    ] {
        show(name, p);
    }
    show_closure("FCP sqrt", &picks.fcp_sqrt);
    show_closure("FCP G", &picks.fcp_g);
    println!("sigma_h: {:?}", picks.sigma_h);
    for o in &picks.oddities {
        println!(
            "oddity {:?} {:.1}-{:.1} s: {}",
            o.kind, o.from, o.to, o.message
        );
    }

    // README: two cycles, 214.0-324.875 s and 614.25-1130.375 s (shut-in from 1130.5 s).
    assert_eq!(picks.cycles.len(), 2);
    let (c1, c2) = (&picks.cycles[0], &picks.cycles[1]);
    assert!(
        (c1.injection_start - 214.0).abs() < 0.5,
        "{}",
        c1.injection_start
    );
    assert!((c1.shut_in.unwrap() - 325.0).abs() < 0.5);
    assert!(
        (c2.injection_start - 614.25).abs() < 0.5,
        "{}",
        c2.injection_start
    );
    assert!((c2.shut_in.unwrap() - 1130.5).abs() < 0.5);
    // README: about 536 cm3 and 2680 cm3 injected (the rate in cc/s converted).
    assert!(
        (c1.injected_volume / 536e-6 - 1.0).abs() < 0.02,
        "{}",
        c1.injected_volume
    );
    assert!(
        (c2.injected_volume / 2680e-6 - 1.0).abs() < 0.02,
        "{}",
        c2.injected_volume
    );

    // README: breakdown in cycle 2, peak 3531.2 psi at 766.0 s.
    assert_eq!(picks.breakdown_cycle, Some(2));
    let fbp = picks.fbp.as_ref().expect("FBP");
    assert!(
        (fbp.pressure / PSI - 3531.2).abs() < 0.5,
        "{}",
        fbp.pressure / PSI
    );
    assert!((fbp.time - 766.0).abs() < 1.0, "{}", fbp.time);

    // No cycle after the breakdown cycle: no reopening pressure, so no T and no sigma_H.
    assert!(picks.pr.is_none() && picks.tensile_strength.is_none());
    assert!(picks.sigma_hmax.is_none());

    // Every pick present, finite, inside the record, and in physical order.
    let t_end = r.time[r.len() - 1];
    let p_min = r.pressure.iter().copied().fold(f64::INFINITY, f64::min);
    let lop = picks.lop.as_ref().expect("LOP");
    let fpp = picks.fpp.as_ref().expect("FPP");
    let isip = picks.isip.as_ref().expect("ISIP");
    let fcp_sqrt = picks
        .fcp_sqrt
        .as_ref()
        .and_then(Closure::pick)
        .expect("FCP (sqrt)");
    let fcp_g = picks
        .fcp_g
        .as_ref()
        .and_then(Closure::pick)
        .expect("FCP (G)");
    for p in [lop, fbp, fpp, isip, fcp_sqrt, fcp_g] {
        assert!(p.pressure.is_finite() && p.time.is_finite(), "{p:?}");
        assert!(p.time >= 0.0 && p.time <= t_end, "{p:?}");
        assert!(p.pressure >= p_min && p.pressure <= fbp.pressure, "{p:?}");
    }
    assert!(lop.pressure <= fbp.pressure && lop.time <= fbp.time);
    assert!(fpp.pressure < fbp.pressure && fpp.time > fbp.time);
    assert!(isip.pressure <= fbp.pressure && isip.time > fbp.time);
    for fcp in [fcp_sqrt, fcp_g] {
        assert!(
            fcp.pressure <= isip.pressure && fcp.time > isip.time,
            "{fcp:?}"
        );
    }
    let sh = picks.sigma_h.as_ref().expect("sigma_h");
    assert_eq!(sh.value, fcp_g.pressure);

    // Every pick, of the test and of each cycle, is graded with its reason.
    for (name, p) in [
        ("LOP", lop),
        ("FBP", fbp),
        ("FPP", fpp),
        ("ISIP", isip),
        ("FCP sqrt", fcp_sqrt),
        ("FCP G", fcp_g),
    ] {
        graded(name, p);
    }
    for c in &picks.cycles {
        graded("peak", &c.peak);
        for p in [&c.departure, &c.isip].into_iter().flatten() {
            graded("cycle pick", p);
        }
        for cl in [&c.fcp_sqrt, &c.fcp_g].into_iter().flatten() {
            assert!(cl.reason().len() > 20, "{cl:?}");
            if let Some(p) = cl.pick() {
                graded("cycle closure", p);
            }
        }
    }

    // Cycle 1 peaks at 358.6 s, after its shut-in at 325.0 s (the pressure kept rising with
    // the pump stopped): an oddity naming both times.
    let odd = picks
        .oddities
        .iter()
        .find(|o| o.kind == OddityKind::PeakAfterShutIn)
        .expect("the peak after shut-in is reported");
    assert_eq!(odd.cycle, Some(1));
    assert!((odd.to - 358.6).abs() < 0.5, "{odd:?}");
    assert!((odd.from - 325.0).abs() < 0.5, "{odd:?}");
    assert!(
        odd.message.contains("325.0 s") && odd.message.contains("358.6 s"),
        "{}",
        odd.message
    );
    assert!((c1.peak.time - 358.6).abs() < 0.5, "{}", c1.peak.time);
    // Only cycle 1 peaks after its shut-in; the FORGE record has no gap in time.
    assert_eq!(
        picks
            .oddities
            .iter()
            .filter(|o| o.kind == OddityKind::PeakAfterShutIn)
            .count(),
        1
    );
    assert!(picks
        .oddities
        .iter()
        .all(|o| o.kind != OddityKind::TimeGap && o.kind != OddityKind::NoShutIn));
}
