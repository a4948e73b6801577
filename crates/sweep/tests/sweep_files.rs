//! Sweep files: bad ones are refused naming the key; the designs give the cases they
//! promise; the generated cases are valid case files holding the swept values.

use std::path::{Path, PathBuf};

use blockfrac_case::StressField;
use blockfrac_sweep::{generate, parse_str, GeneratedCase, SweepError};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

fn sweep_of(text: &str) -> Result<Vec<GeneratedCase>, SweepError> {
    let s = parse_str(text, "test.toml", &fixtures())?;
    generate(&s)
}

fn cases(text: &str) -> Vec<GeneratedCase> {
    sweep_of(text).unwrap_or_else(|e| panic!("{e}"))
}

fn case(c: &GeneratedCase) -> blockfrac_case::Case {
    blockfrac_case::parse_str(&c.text, &c.name, &fixtures()).unwrap_or_else(|e| panic!("{e}"))
}

fn sigma_h_max(c: &blockfrac_case::Case) -> f64 {
    match c.stress.field {
        StressField::Andersonian { sigma_h_max, .. } => sigma_h_max,
        StressField::Principal { .. } => panic!("not Andersonian"),
    }
}

/// Every fixture in tests/fixtures/bad is refused; the error names the key its
/// `# expect-key:` line gives and contains each `# expect:` text.
#[test]
fn every_bad_sweep_file_is_refused_naming_the_key() {
    let dir = fixtures().join("bad");
    let mut n = 0;
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let key = text
            .lines()
            .find_map(|l| l.strip_prefix("# expect-key: "))
            .unwrap_or_else(|| panic!("{}: no expect-key line", f.display()));
        let err = blockfrac_sweep::load(&f)
            .and_then(|s| generate(&s))
            .map(|c| c.len())
            .expect_err(&format!("{} was accepted", f.display()));
        assert!(err.is_input(), "{}: {err}", f.display());
        assert!(
            err.problems().iter().any(|p| p.key == key),
            "{}: no problem with key {key}: {err}",
            f.display()
        );
        let msg = err.to_string();
        for want in text.lines().filter_map(|l| l.strip_prefix("# expect: ")) {
            assert!(
                msg.contains(want),
                "{}: '{want}' not in: {msg}",
                f.display()
            );
        }
        n += 1;
    }
    assert!(n >= 15, "only {n} fixtures");
}

#[test]
fn one_at_a_time_is_the_base_and_each_parameter_alone() {
    let c = cases(
        r#"
        base = "tiny.toml"
        [[parameter]]
        key = "stress.sigma_H"
        values = ["36 MPa", "40 MPa", "44 MPa"]
        [[parameter]]
        key = "fluid.viscosity"
        range = { from = "1 cP", to = "100 cP", count = 3, scale = "log" }
        "#,
    );
    // The base (sigma_H 40 MPa, 1 cP), then 36 and 44 MPa (40 is the base), then 10
    // and 100 cP.
    assert_eq!(c.len(), 5);
    assert_eq!(c[0].label, "base");
    assert_eq!(c[0].set, [false, false]);
    assert_eq!(c[0].inputs, [40e6, 1e-3]);
    let want = [
        ([36e6, 1e-3], [true, false]),
        ([44e6, 1e-3], [true, false]),
        ([40e6, 1e-2], [false, true]),
        ([40e6, 1e-1], [false, true]),
    ];
    for (g, (inputs, set)) in c[1..].iter().zip(want) {
        assert_eq!(g.set, set, "{}", g.label);
        for (a, b) in g.inputs.iter().zip(inputs) {
            assert!((a - b).abs() <= 1e-12 * b, "{}: {a} != {b}", g.label);
        }
        let k = case(g);
        assert!((sigma_h_max(&k) - g.inputs[0]).abs() <= 1e-6);
        assert_eq!(
            k.fluid.viscosity.to_bits(),
            g.inputs[1].to_bits(),
            "{}",
            g.label
        );
    }
    assert_eq!(c[1].label, "stress.sigma_H = 36 MPa");
    assert_eq!(c[3].label, "fluid.viscosity = 10 cP");
    assert_eq!(c[4].name, "case-005");
    assert!(case(&c[0]).title.contains("[case-001: base]"));
}

#[test]
fn full_factorial_is_every_combination_the_last_fastest() {
    let c = cases(
        r#"
        base = "tiny.toml"
        design = "full-factorial"
        [[parameter]]
        key = "stress.sigma_H"
        values = ["36 MPa", "44 MPa"]
        [[parameter]]
        key = "schedule.rate"
        values = ["0.01 L/s", "0.02 L/s", "0.04 L/s"]
        "#,
    );
    assert_eq!(c.len(), 6);
    let rates = [1e-5, 2e-5, 4e-5];
    for (k, g) in c.iter().enumerate() {
        assert_eq!(g.inputs[0], [36e6, 44e6][k / 3]);
        assert!((g.inputs[1] - rates[k % 3]).abs() < 1e-18);
        let cs = case(g);
        // Every injection stage at the rate; the shut-in stays at 0.
        match cs.schedule[0].control {
            blockfrac_case::StageControl::Rate(q) => assert!((q - rates[k % 3]).abs() < 1e-18),
            _ => panic!("not a rate stage"),
        }
        match cs.schedule[1].control {
            blockfrac_case::StageControl::Rate(q) => assert_eq!(q, 0.0),
            _ => panic!("not a rate stage"),
        }
    }
}

#[test]
fn a_latin_hypercube_puts_one_sample_in_each_stratum_and_follows_its_seed() {
    let text = |seed: u64| {
        format!(
            r#"
            base = "tiny.toml"
            design = "latin-hypercube"
            samples = 8
            seed = {seed}
            [[parameter]]
            key = "stress.sigma_H"
            range = {{ from = "36 MPa", to = "44 MPa" }}
            [[parameter]]
            key = "rock.tensile_strength"
            range = {{ from = "3 MPa", to = "7 MPa" }}
            "#
        )
    };
    let a = cases(&text(1));
    assert_eq!(a.len(), 8);
    for (k, (lo, hi)) in [(36e6, 44e6), (3e6, 7e6)].into_iter().enumerate() {
        let mut strata: Vec<usize> = a
            .iter()
            .map(|g| ((g.inputs[k] - lo) / (hi - lo) * 8.0).floor() as usize)
            .collect();
        strata.sort();
        assert_eq!(strata, (0..8).collect::<Vec<_>>(), "parameter {k}");
    }
    assert_eq!(a, cases(&text(1)), "the same seed gives the same cases");
    let b = cases(&text(2));
    assert_ne!(
        a.iter().map(|g| g.inputs.clone()).collect::<Vec<_>>(),
        b.iter().map(|g| g.inputs.clone()).collect::<Vec<_>>()
    );
    // Computed values are written exactly: the case reads back the same bits.
    for g in &a {
        assert_eq!(sigma_h_max(&case(g)).to_bits(), g.inputs[0].to_bits());
        assert_eq!(
            case(g).rock.tensile_strength.to_bits(),
            g.inputs[1].to_bits()
        );
    }
}

#[test]
fn followers_scale_with_their_parameter() {
    let c = cases(
        r#"
        base = "tiny.toml"
        [set]
        "schedule[0].duration" = "4 s"
        [[parameter]]
        key = "rock.T"
        values = ["2.5 MPa", "10 MPa"]
        scale_with = ["joints.tensile_strength"]
        [[parameter]]
        key = "schedule[0].rate"
        values = ["0.04 L/s"]
        scale_with = [{ key = "schedule[0].duration", power = -1 }]
        "#,
    );
    assert_eq!(c.len(), 4);
    let base = case(&c[0]);
    let tj = base.joints.tensile_strength;
    assert!((tj - 6.409472189057673e6).abs() < 1e-3);
    assert_eq!(base.schedule[0].duration, 4.0);
    let half = case(&c[1]);
    assert_eq!(half.rock.tensile_strength, 2.5e6);
    assert!((half.joints.tensile_strength - tj / 2.0).abs() < 1e-6);
    let double = case(&c[2]);
    assert!((double.joints.tensile_strength - 2.0 * tj).abs() < 1e-6);
    // Twice the rate for half the time: the same volume.
    let fast = case(&c[3]);
    assert!((fast.schedule[0].duration - 2.0).abs() < 1e-12);
    assert!(
        c[3].label.contains("schedule[0].duration = 2 s"),
        "{}",
        c[3].label
    );
}

#[test]
fn an_inline_base_case_and_its_relative_mesh_file() {
    let tiny = std::fs::read_to_string(fixtures().join("tiny.toml")).unwrap();
    let mut doc: toml::Table = tiny.parse().unwrap();
    let mut inline = toml::Table::new();
    inline.insert("base_case".into(), toml::Value::Table(doc.clone()));
    let mut p = toml::Table::new();
    p.insert("key".into(), "stress.azimuth".into());
    p.insert(
        "values".into(),
        toml::Value::try_from(["30 deg", "60 deg"]).unwrap(),
    );
    inline.insert("parameter".into(), toml::Value::Array(vec![p.into()]));
    let c = cases(&toml::to_string(&inline).unwrap());
    assert_eq!(c.len(), 3);
    match case(&c[2]).stress.field {
        StressField::Andersonian { azimuth, .. } => {
            assert!((azimuth - 60f64.to_radians()).abs() < 1e-12)
        }
        StressField::Principal { .. } => panic!(),
    }
    // A case reading a mesh file relative to the base case: the generated cases name it
    // by its absolute path (they are written elsewhere).
    let case_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../case/tests/fixtures");
    let mesh = doc["mesh"].as_table_mut().unwrap();
    mesh.clear();
    mesh.insert("file".into(), "model.msh".into());
    let tmp = tempfile::tempdir().unwrap();
    let moved = tmp.path().join("case.toml");
    std::fs::copy(case_dir.join("model.msh"), tmp.path().join("model.msh")).unwrap();
    std::fs::write(&moved, toml::to_string(&doc).unwrap()).unwrap();
    let sweep = tmp.path().join("s.toml");
    std::fs::write(
        &sweep,
        "base = \"case.toml\"\n[[parameter]]\nkey = \"stress.sigma_H\"\nvalues = [\"38 MPa\"]\n",
    )
    .unwrap();
    let s = blockfrac_sweep::load(&sweep).unwrap_or_else(|e| panic!("{e}"));
    let g = generate(&s).unwrap_or_else(|e| panic!("{e}"));
    let abs = tmp.path().join("model.msh");
    assert!(g[1].text.contains(&*abs.to_string_lossy()), "{}", g[1].text);
    // It validates wherever it is read from.
    blockfrac_case::parse_str(&g[1].text, "moved", Path::new("/"))
        .unwrap_or_else(|e| panic!("{e}"));
}

/// The sweeps of examples/sensitivity are valid and have the cases their README counts.
#[test]
fn the_example_sweeps_are_valid() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/sensitivity");
    let want = [
        ("all_factors.toml", 12),
        ("azimuth.toml", 3),
        ("rate.toml", 3),
        ("sigma_H.toml", 3),
        ("sigma_h.toml", 3),
        ("tensile_strength.toml", 3),
        ("throughput.toml", 4),
        ("viscosity.toml", 3),
    ];
    let mut found: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml") && n != "base.toml")
        .collect();
    found.sort();
    assert_eq!(found, want.map(|w| w.0.to_string()));
    for (name, n) in want {
        let s = blockfrac_sweep::load(&dir.join(name)).unwrap_or_else(|e| panic!("{e}"));
        let c = generate(&s).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(c.len(), n, "{name}");
    }
}
