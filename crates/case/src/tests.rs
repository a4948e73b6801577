//! Unit tests of the whole parse: the reference case and targeted faults.

use super::*;
use std::path::Path;

fn parse(text: &str) -> Result<Case, CaseError> {
    parse_str(text, "test.toml", Path::new("."))
}

fn err(text: &str) -> String {
    match parse(text) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

/// The reference text without its growth by toughness, its leak-off and its embedded
/// plane (the keys `fracture_toughness`, `growth`, `leak_off_coefficient` and
/// `plane_normal` made comments, so that every other line keeps its number): the base
/// the tests of those keys add them to.
fn base() -> String {
    let lines: Vec<&str> = REFERENCE_CASE_TOML
        .lines()
        .map(|l| {
            let added = [
                "fracture_toughness =",
                "growth =",
                "leak_off_coefficient =",
                "plane_normal =",
            ];
            if added.iter().any(|k| l.starts_with(k)) {
                "#"
            } else {
                l
            }
        })
        .collect();
    lines.join("\n") + "\n"
}

/// The base text ([`base`]) with `from` replaced by `to` (which must occur).
fn variant(from: &str, to: &str) -> String {
    let b = base();
    assert!(b.contains(from), "{from}");
    b.replacen(from, to, 1)
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * b.abs().max(1e-30)
}

#[test]
fn reference_has_the_design_values() {
    let c = reference();
    let g = &c.geometry;
    assert_eq!(g.size, [5.0, 5.0, 3.0]);
    assert!(close(g.borehole_diameter, 0.30));
    assert_eq!(g.axis, [0.0, 0.0, 1.0]);
    assert_eq!(g.open_hole, [1.0, 2.0]);
    match &c.mesh {
        MeshSpec::Builtin {
            far_edge,
            wall_edge,
            ..
        } => {
            assert!(close(*far_edge, 0.20));
            assert!(close(*wall_edge, 0.03));
        }
        other => panic!("{other:?}"),
    }
    let r = &c.rock;
    assert!(close(r.youngs_modulus, 20e9));
    assert!(close(r.poisson_ratio, 0.25));
    assert!(close(r.density, 2500.0));
    assert!(close(r.tensile_strength, 5e6));
    assert!(close(r.cohesion, 25e6));
    assert!(close(r.friction_angle, 35f64.to_radians()));
    let (s, _) = c.stress.principal();
    assert!(close(s[0], 40e6) && close(s[1], 30e6) && close(s[2], 50e6));
    assert!(close(c.stress.pore_pressure, 20e6));
    let t = c.stress_tensor();
    assert!(close(t[0][0], -40e6) && close(t[1][1], -30e6) && close(t[2][2], -50e6));
    assert!(t[0][1].abs() < 1e-6 && t[0][2].abs() < 1e-6 && t[1][2].abs() < 1e-6);
    let j = &c.joints;
    assert!(close(j.aperture_zero_stress, 10e-6));
    assert!(close(j.aperture_residual, 1e-6));
    assert!(close(j.aperture_max, 5e-3));
    assert!(j.crack_flow);
    assert!(close(c.fluid.viscosity, 1e-3));
    assert!(close(c.fluid.bulk_modulus, 2.2e9));
    assert!(close(c.fluid.leak_off_coefficient, 3e-6));
    assert!(close(r.fracture_toughness.expect("K_Ic"), 1.5e6));
    assert_eq!(c.joints.growth, GrowthCriterion::Toughness);
    assert!(close(c.wellbore.system_volume, 0.05));
    assert!(close(c.wellbore.initial_pressure, 20e6));
    let sched: Vec<(f64, StageControl)> =
        c.schedule.iter().map(|s| (s.duration, s.control)).collect();
    assert_eq!(sched.len(), 4);
    assert!(close(sched[0].0, 30.0) && sched[0].1 == StageControl::Rate(0.02e-3));
    assert!(close(sched[1].0, 180.0) && sched[1].1 == StageControl::Rate(0.0));
    assert!(close(sched[2].0, 15.0) && sched[2].1 == StageControl::Rate(0.02e-3));
    assert!(close(sched[3].0, 180.0) && sched[3].1 == StageControl::Rate(0.0));
    assert!(close(c.total_duration(), 405.0));
    assert_eq!(c.stage_starts(), vec![0.0, 30.0, 210.0, 225.0]);
    // Hubbert-Willis with these values: 3 sh - sH - P0 + T = 35 MPa.
    assert!(close(
        3.0 * s[1] - s[0] - c.stress.pore_pressure + r.tensile_strength,
        35e6
    ));
    assert_eq!(c.boundary, Boundary::default());
    assert_eq!(c.solver, Solver::default());
}

/// The generator's checks on a case's mesh name the case key: the reference passes with
/// the estimate of `BoreholeBox::paper()`, a far_edge of 0.01 m (about 7.5e8
/// tetrahedra) is over the limit and names `[mesh] far_edge`, a hole too large for the
/// box names `[geometry] borehole_diameter`.
#[test]
fn the_generators_checks_name_the_case_key() {
    use blockfrac_mesh::generate::{check, MAX_TETRAHEDRA};
    let checked = |c: &Case| match c.mesh_source() {
        MeshSource::Builtin(b) => check(&b).map_err(|e| (generator_key(e.field), e.reason)),
        MeshSource::Gmsh(_) => panic!("builtin expected"),
    };
    let estimate = checked(&reference()).expect("the reference meshes");
    assert!((estimate - 93_750.0).abs() < 1e-6, "{estimate}");

    let fine = variant(
        "far_edge = \"0.20 m\"\nwall_edge = \"0.03 m\"",
        "far_edge = \"0.01 m\"\nwall_edge = \"0.01 m\"",
    );
    let (key, reason) = checked(&parse(&fine).unwrap()).unwrap_err();
    assert_eq!(key, "[mesh] far_edge");
    assert!(
        reason.contains("7.50e8") && reason.contains("5e7"),
        "{reason}"
    );
    assert_eq!(MAX_TETRAHEDRA, 5e7);

    // A 4.8 m hole in a 5 m box is a valid case, but not well inside the box for the
    // generator (radius + 2 far_edge <= half width).
    let wide = variant(
        "borehole_diameter = \"0.30 m\"",
        "borehole_diameter = \"4.8 m\"",
    );
    let (key, reason) = checked(&parse(&wide).unwrap()).unwrap_err();
    assert_eq!(key, "[geometry] borehole_diameter");
    assert!(reason.contains("not well inside the box"), "{reason}");
}

#[test]
fn mesh_source_and_borehole() {
    let c = reference();
    match c.mesh_source() {
        MeshSource::Builtin(b) => {
            assert_eq!(b.size, [5.0, 5.0, 3.0]);
            assert!(close(b.radius, 0.15));
            assert_eq!(b.seed, 1);
            assert_eq!(b.plane_normal, Some([0.0, 1.0, 0.0]));
        }
        MeshSource::Gmsh(_) => panic!("builtin expected"),
    }
    let b = c.borehole();
    assert!(close(b.radius, 0.15));
    assert_eq!(b.point_at(1.5), [0.0, 0.0, 1.5]);
    assert!(b.in_open_hole(1.5) && !b.in_open_hole(0.5));
}

#[test]
fn minimal_case_uses_defaults() {
    let text = r#"
[geometry]
size = [5, 5, 3]
borehole_diameter = 0.3
open_hole = [1, 2]
[mesh]
far_edge = 0.2
wall_edge = 0.02
[rock]
youngs_modulus = 2e10
poisson_ratio = 0.2
density = 2500
tensile_strength = 5e6
cohesion = 1e7
friction_angle = "30 deg"
[joints]
calibrate = true
aperture_zero_stress = 1e-5
aperture_residual = 1e-6
aperture_max = 1e-3
[stress]
sigma_v = 5e7
sigma_H = 4e7
sigma_h = 3e7
pore_pressure = 0
[fluid]
viscosity = 1e-3
bulk_modulus = 2.2e9
[wellbore]
system_volume = 0.1
[[schedule]]
rate = 1e-4
duration = 10
"#;
    let c = parse(text).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(c.title, "");
    assert_eq!(c.geometry.axis, [0.0, 0.0, 1.0]);
    assert!(c.joints.calibrate && c.joints.stiffness.is_none());
    assert!(close(c.joints.tensile_strength, 5e6));
    assert!(close(c.joints.residual_friction_angle, 30f64.to_radians()));
    assert_eq!(c.joints.residual_cohesion, 0.0);
    assert!(close(c.fluid.density, 1000.0));
    assert_eq!(c.fluid.leak_off_coefficient, 0.0);
    assert_eq!(c.wellbore.initial_pressure, 0.0);
    match c.mesh {
        MeshSpec::Builtin {
            grading_distance,
            seed,
            ..
        } => {
            assert!(close(grading_distance, 0.2));
            assert_eq!(seed, 1);
        }
        MeshSpec::Gmsh(_) => panic!(),
    }
}

#[test]
fn rotated_stress_forms_agree() {
    // Form B with the directions of form A at azimuth 30 deg gives the same tensor.
    let a = variant("azimuth = \"0 deg\"", "azimuth = \"30 deg\"");
    let ca = parse(&a).unwrap();
    let (c30, s30) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
    let b = REFERENCE_CASE_TOML.replacen(
        "sigma_v = \"50 MPa\"\nsigma_H = \"40 MPa\"\nsigma_h = \"30 MPa\"\nazimuth = \"0 deg\"",
        &format!(
            "principal = [\"40 MPa\", \"30 MPa\", \"50 MPa\"]\nrotation = [[{c30:.17}, {s30:.17}, 0.0], [{:.17}, {c30:.17}, 0.0], [0.0, 0.0, 1.0]]",
            -s30
        ),
        1,
    );
    assert_ne!(b, REFERENCE_CASE_TOML);
    let cb = parse(&b).unwrap_or_else(|e| panic!("{e}"));
    let (ta, tb) = (ca.stress_tensor(), cb.stress_tensor());
    for i in 0..3 {
        for j in 0..3 {
            assert!(
                (ta[i][j] - tb[i][j]).abs() < 1e-3,
                "{i}{j}: {} {}",
                ta[i][j],
                tb[i][j]
            );
        }
    }
    // sigma_H at 30 deg: the xy shear is -(sH - sh) sin cos (tension-positive).
    assert!((ta[0][1] + 10e6 * s30 * c30).abs() < 1e-3);
}

#[test]
fn errors_have_positions_and_keys() {
    let e = err(&variant("poisson_ratio = 0.25", "poisson_ratio = 0.6"));
    assert!(e.starts_with("test.toml:"), "{e}");
    let line = REFERENCE_CASE_TOML
        .lines()
        .position(|l| l.starts_with("poisson_ratio"))
        .unwrap()
        + 1;
    assert!(
        e.contains(&format!(
            "test.toml:{line}:17: rock.poisson_ratio: must satisfy 0 < nu < 0.5"
        )),
        "{e}"
    );
}

#[test]
fn wrong_dimension_message() {
    let e = err(&variant("sigma_H = \"40 MPa\"", "sigma_H = \"40 m\""));
    assert!(
        e.contains("stress.sigma_H: '40 m' is a length, expected a pressure (e.g. \"40 MPa\")"),
        "{e}"
    );
}

#[test]
fn collects_several_problems() {
    let t = variant("poisson_ratio = 0.25", "poisson_ratio = 0.6");
    let t = t.replacen("viscosity = \"1 mPa.s\"", "viscosity = \"1 furlong\"", 1);
    let t = t.replacen("[output]", "[output]\nbogus = 1", 1);
    match parse(&t) {
        Err(e) => {
            let keys: Vec<&str> = e.problems().iter().map(|p| p.key.as_str()).collect();
            assert_eq!(
                keys,
                ["rock.poisson_ratio", "fluid.viscosity", "output.bogus"],
                "{e}"
            );
            assert_eq!(e.to_string().lines().count(), 3);
        }
        Ok(_) => panic!(),
    }
}

#[test]
fn unknown_key_suggests() {
    let e = err(&variant("poisson_ratio", "poison_ratio"));
    assert!(e.contains("rock.poison_ratio: unknown key 'poison_ratio' in [rock]; did you mean 'poisson_ratio'?"), "{e}");
}

#[test]
fn bare_number_angle_hint() {
    let e = err(&variant(
        "friction_angle = \"35 deg\"",
        "friction_angle = 35",
    ));
    assert!(
        e.contains("rock.friction_angle") && e.contains("radians"),
        "{e}"
    );
}

#[test]
fn syntax_error_has_position() {
    let e = err("title = \"x\"\n[geometry\n");
    assert!(e.starts_with("test.toml:2:"), "{e}");
    assert!(e.contains(": syntax: "), "{e}");
}

#[test]
fn gmsh_file_is_resolved_and_checked() {
    let dir = folder_with_a_mesh("test");
    std::fs::write(dir.join("junk.msh"), "hello\n").unwrap();
    let gen =
        "far_edge = \"0.20 m\"\nwall_edge = \"0.03 m\"\ngrading_distance = \"0.2 m\"\nseed = 1\n";
    let text = variant(gen, "file = \"model.msh\"\n");
    std::fs::write(dir.join("case.toml"), &text).unwrap();
    let c = load(&dir.join("case.toml")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(c.mesh_source(), MeshSource::Gmsh(dir.join("model.msh")));
    let bad = parse_str(&variant(gen, "file = \"junk.msh\"\n"), "x", &dir)
        .unwrap_err()
        .to_string();
    assert!(
        bad.contains("mesh.file") && bad.contains("$MeshFormat"),
        "{bad}"
    );
    let both = parse_str(
        &variant(gen, &format!("file = \"model.msh\"\n{gen}")),
        "x",
        &dir,
    )
    .unwrap_err();
    assert!(
        both.to_string().contains("mesh.far_edge: the generator"),
        "{both}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn load_reports_unreadable_and_non_utf8() {
    let e = load(Path::new("/nonexistent/blockfrac/case.toml")).unwrap_err();
    assert!(matches!(e, CaseError::Read { .. }));
    let p = std::env::temp_dir().join(format!("blockfrac-case-utf8-{}.toml", std::process::id()));
    std::fs::write(&p, b"title = \"\xff\"\n").unwrap();
    let e = load(&p).unwrap_err().to_string();
    assert!(
        e.contains(":1:10: syntax: the file is not valid UTF-8"),
        "{e}"
    );
    std::fs::remove_file(&p).ok();
}

#[test]
fn boundary_faces() {
    let block = "mechanical = \"stress\"\nflow = \"drained\"\n";
    let t = variant(
        block,
        "flow = \"no_flow\"\n[boundary.zmin]\nmechanical = \"roller\"\n[boundary.xmax]\nflow = \"drained\"\n",
    );
    let c = parse(&t).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(c.boundary.zmin.mechanical, MechanicalBc::Roller);
    assert_eq!(c.boundary.zmin.flow, FlowBc::NoFlow); // from the [boundary] default
    assert_eq!(c.boundary.xmax.flow, FlowBc::Drained);
    assert_eq!(c.boundary.ymin.flow, FlowBc::NoFlow);
    assert_eq!(c.boundary.face(blockfrac_mesh::BoundaryTag::Wall), None);
}

#[test]
fn case_serializes_to_json_shape() {
    // Serialize is derived so that reports can echo the inputs; check it is usable.
    fn is_serialize<T: serde::Serialize>(_: &T) {}
    is_serialize(&reference());
}

#[test]
fn pressure_step_takes_a_pressure_and_must_be_positive() {
    assert!(close(reference().solver.pressure_step, 0.25e6));
    let c = parse(&variant(
        "pressure_step = \"0.25 MPa\"",
        "pressure_step = \"1 MPa\"",
    ))
    .expect("valid");
    assert!(close(c.solver.pressure_step, 1e6));
    let e = err(&variant(
        "pressure_step = \"0.25 MPa\"",
        "pressure_step = \"-1 MPa\"",
    ));
    assert!(
        e.contains("solver.pressure_step: must be positive, found -1 MPa"),
        "{e}"
    );
    let e = err(&variant(
        "pressure_step = \"0.25 MPa\"",
        "pressure_step = \"1 s\"",
    ));
    assert!(e.contains("solver.pressure_step: '1 s'"), "{e}");
}

#[test]
fn coulomb_slip_is_refused_as_removed() {
    for value in ["true", "false", "\"yes\""] {
        let text = variant(
            "pressure_step = \"0.25 MPa\"",
            &format!("pressure_step = \"0.25 MPa\"\ncoulomb_slip = {value}"),
        );
        let e = parse(&text).expect_err("coulomb_slip is refused");
        assert_eq!(e.problems().len(), 1, "{e}");
        let p = &e.problems()[0];
        assert_eq!(p.key, "solver.coulomb_slip", "{e}");
        assert!(
            p.reason.contains(
                "the experimental Coulomb slip iteration was removed: it ran away on \
                 propagating fractures; closed broken joints stick"
            ),
            "{e}"
        );
    }
    assert!(!schema_keys().contains(&"solver.coulomb_slip"));
}

#[test]
fn explicit_mechanics_is_refused_and_implicit_accepted() {
    assert_eq!(reference().solver.mechanics, MechanicalSolver::Implicit);
    let left_out = parse(&variant("mechanics = \"implicit\"\n", "")).expect("valid");
    assert_eq!(left_out.solver.mechanics, MechanicalSolver::Implicit);
    let e = parse(&variant(
        "mechanics = \"implicit\"",
        "mechanics = \"explicit\"",
    ))
    .expect_err("explicit is refused");
    assert_eq!(e.problems().len(), 1, "{e}");
    let p = &e.problems()[0];
    assert_eq!(p.key, "solver.mechanics", "{e}");
    for part in [
        "the explicit dynamic-relaxation solver is the reference solver of blockfrac bench \
         and of the tests",
        "use \"implicit\" or leave the key out",
    ] {
        assert!(p.reason.contains(part), "{e}");
    }
}

/// A Gmsh file (its first line is all the parser checks) in a fresh folder.
fn folder_with_a_mesh(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("blockfrac-case-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("model.msh"),
        "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n",
    )
    .unwrap();
    dir
}

/// Two valid cases that between them give every key the case file accepts: the
/// reference case with every optional key added, and one with the exclusive
/// alternatives (a Gmsh file, absolute stiffness, principal stresses, vtu_times).
fn cases_with_every_key() -> [String; 2] {
    let faces: String = ["xmin", "xmax", "ymin", "ymax", "zmin", "zmax"]
        .iter()
        .map(|f| format!("[boundary.{f}]\nmechanical = \"roller\"\nflow = \"no_flow\"\n"))
        .collect();
    let edits = [
        (
            "seed = 1\n",
            "seed = 1\nplane_normal = [1, 0, 0]\n".to_string(),
        ),
        (
            "dilation_angle = \"0 deg\"",
            "dilation_angle = \"0 deg\"\nfracture_energy = \"100 J/m2\"".into(),
        ),
        (
            "name = \"cycle 2: shut-in\"\nrate = 0.0",
            "name = \"cycle 2: shut-in\"\npressure = \"20 MPa\"".into(),
        ),
        (
            "flow = \"drained\"\n",
            format!("flow = \"drained\"\n{faces}"),
        ),
        (
            "tolerance = 1e-6",
            "tolerance = 1e-6\nmax_iterations = 100\nthreads = 2".into(),
        ),
        (
            "density = \"1000 kg/m3\"",
            "density = \"1000 kg/m3\"\nleak_off_coefficient = \"3e-6 m/s^0.5\"".into(),
        ),
        (
            "vtu_interval = \"10 s\"",
            "vtu_interval = \"10 s\"\ntimeseries_interval = \"1 s\"".into(),
        ),
    ];
    let alternatives = [
        (
            "far_edge = \"0.20 m\"\nwall_edge = \"0.03 m\"\ngrading_distance = \"0.2 m\"\nseed = 1\n",
            "file = \"model.msh\"\n".to_string(),
        ),
        (
            "normal_stiffness_ratio = 10.0\nshear_stiffness_ratio = 10.0",
            "normal_stiffness = \"4000 GPa/m\"\nshear_stiffness = \"4000 GPa/m\"".into(),
        ),
        (
            "sigma_v = \"50 MPa\"\nsigma_H = \"40 MPa\"\nsigma_h = \"30 MPa\"\nazimuth = \"0 deg\"",
            "principal = [\"40 MPa\", \"30 MPa\", \"50 MPa\"]\n\
             rotation = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]"
                .into(),
        ),
        ("vtu_interval = \"10 s\"", "vtu_times = [\"10 s\", \"20 s\"]".into()),
        (
            "friction_angle = \"35 deg\"",
            "friction_angle = \"35 deg\"\nfracture_toughness = \"1.5 MPa m^0.5\"".into(),
        ),
        (
            "dilation_angle = \"0 deg\"",
            "dilation_angle = \"0 deg\"\ngrowth = \"toughness\"".into(),
        ),
    ];
    let apply = |edits: &[(&str, String)]| {
        edits.iter().fold(base(), |t, (from, to)| {
            assert!(t.contains(from), "{from}");
            t.replacen(from, to, 1)
        })
    };
    [apply(&edits), apply(&alternatives)]
}

/// The dotted paths of the keys given in a TOML table (`schedule.rate` for a stage),
/// each after `prefix` (empty, or ending in a dot).
fn given_keys(prefix: &str, table: &toml::Table, out: &mut std::collections::BTreeSet<String>) {
    for (k, v) in table {
        let path = format!("{prefix}{k}");
        let tables: Vec<&toml::Table> = match v {
            toml::Value::Table(t) => vec![t],
            toml::Value::Array(a) => a.iter().filter_map(toml::Value::as_table).collect(),
            _ => Vec::new(),
        };
        for t in &tables {
            given_keys(&format!("{path}."), t, out);
        }
        if tables.is_empty() {
            out.insert(path);
        }
    }
}

#[test]
fn every_schema_key_is_accepted_in_some_case() {
    let dir = folder_with_a_mesh("schema-keys");
    let mut given = std::collections::BTreeSet::new();
    for text in cases_with_every_key() {
        parse_str(&text, "every-key.toml", &dir).unwrap_or_else(|e| panic!("{e}"));
        let table: toml::Table = text.parse().expect("TOML");
        given_keys("", &table, &mut given);
    }
    std::fs::remove_dir_all(&dir).ok();
    let schema: std::collections::BTreeSet<String> =
        schema_keys().iter().map(|k| k.to_string()).collect();
    assert_eq!(schema.len(), schema_keys().len(), "a key listed twice");
    let unlisted: Vec<&String> = given.difference(&schema).collect();
    let untried: Vec<&String> = schema.difference(&given).collect();
    assert!(
        unlisted.is_empty(),
        "accepted but not in schema_keys: {unlisted:?}"
    );
    assert!(
        untried.is_empty(),
        "in schema_keys but in no case: {untried:?}"
    );
    assert_eq!(schema_keys()[0], "title");
    assert!(schema_keys().contains(&"schedule.rate"));
    assert!(schema_keys().contains(&"boundary.zmin.flow"));
}

#[test]
fn an_unknown_key_is_refused_in_every_table() {
    let dir = folder_with_a_mesh("unknown-keys");
    let [text, _] = cases_with_every_key();
    let mut tables: Vec<&str> = schema_keys()
        .iter()
        .map(|k| k.rsplit_once('.').map_or("", |(table, _)| table))
        .collect();
    tables.dedup();
    assert!(
        tables.len() >= 19 && tables.contains(&"boundary.zmin"),
        "{tables:?}"
    );
    for table in tables {
        let (with_key, path) = match table {
            "" => (format!("zz_unknown = 1\n{text}"), "zz_unknown".to_string()),
            "schedule" => (
                text.replacen("[[schedule]]\n", "[[schedule]]\nzz_unknown = 1\n", 1),
                "schedule[0].zz_unknown".to_string(),
            ),
            _ => {
                let header = format!("[{table}]\n");
                assert!(text.contains(&header), "{header}");
                (
                    text.replacen(&header, &format!("{header}zz_unknown = 1\n"), 1),
                    format!("{table}.zz_unknown"),
                )
            }
        };
        let e = parse_str(&with_key, "unknown.toml", &dir).expect_err("unknown key refused");
        assert_eq!(e.problems().len(), 1, "{e}");
        assert_eq!(e.problems()[0].key, path, "{e}");
        assert!(
            e.problems()[0]
                .reason
                .starts_with("unknown key 'zz_unknown'"),
            "{e}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The reference case with `[rock] fracture_toughness = value` (a TOML value as written).
fn with_toughness(value: &str) -> String {
    variant(
        "friction_angle = \"35 deg\"",
        &format!("friction_angle = \"35 deg\"\nfracture_toughness = {value}"),
    )
}

/// `text` with `[joints] line` added (after the dilation angle).
fn with_joint_key(text: &str, line: &str) -> String {
    let at = "dilation_angle = \"0 deg\"";
    assert!(text.contains(at));
    text.replacen(at, &format!("{at}\n{line}"), 1)
}

/// The one problem of an invalid case: its key and reason.
fn single_problem(text: &str) -> (String, String) {
    let e = parse(text).expect_err("invalid");
    assert_eq!(e.problems().len(), 1, "{e}");
    let p = &e.problems()[0];
    (p.key.clone(), p.reason.clone())
}

#[test]
fn fracture_toughness_in_every_unit_form() {
    // 1 psi in^0.5 = 6894.757 Pa * sqrt(0.0254 m) = 1098.84 Pa m^0.5.
    let psi_sqrt_in = 6_894.757_293_168_361 * 0.0254_f64.sqrt();
    assert!((psi_sqrt_in - 1098.84).abs() < 0.005);
    for (written, si) in [
        ("\"1.5 MPa m^0.5\"", 1.5e6),
        ("\"1.5 MPa.m^0.5\"", 1.5e6),
        ("\"1.5 MPa*m^0.5\"", 1.5e6),
        ("\"1.5 MPa m^1/2\"", 1.5e6),
        ("\"1.5 MPa sqrt(m)\"", 1.5e6),
        ("\"1500 psi in^0.5\"", 1500.0 * psi_sqrt_in),
        ("\"1.4 ksi in^0.5\"", 1.4e3 * psi_sqrt_in),
        ("\"1.5e6 Pa m^0.5\"", 1.5e6),
        ("\"1.5 MN/m^1.5\"", 1.5e6),
        // A bare number is SI, Pa m^0.5.
        ("1.5e6", 1.5e6),
        ("1500000", 1.5e6),
        ("\"1.5e6\"", 1.5e6),
    ] {
        let c = parse(&with_toughness(written)).unwrap_or_else(|e| panic!("{written}: {e}"));
        let k = c.rock.fracture_toughness.expect("given");
        assert!(close(k, si), "{written}: {k} != {si}");
        assert_eq!(c.joints.growth, GrowthCriterion::Toughness, "{written}");
        assert_eq!(c.growth_toughness(), Some(k));
    }
}

#[test]
fn fracture_toughness_must_be_a_positive_finite_toughness() {
    for (written, reason) in [
        (
            "\"-1 MPa m^0.5\"",
            "must be positive, found -1 MPa m^0.5".to_string(),
        ),
        ("0", "must be positive, found 0 MPa m^0.5".into()),
        ("-2e6", "must be positive, found -2 MPa m^0.5".into()),
        ("nan", "must be a finite number".into()),
        ("inf", "must be a finite number".into()),
        (
            "\"1e400 MPa m^0.5\"",
            "'1e400 MPa m^0.5' is not a finite number".into(),
        ),
        (
            "\"1.5 MPa\"",
            "'1.5 MPa' is a pressure, expected a fracture toughness (e.g. \"1.5 MPa m^0.5\")"
                .into(),
        ),
        (
            "\"1.5 MPa m\"",
            "'1.5 MPa m' is an energy per unit area, expected a fracture toughness (e.g. \
             \"1.5 MPa m^0.5\")"
                .into(),
        ),
        (
            "true",
            "expected a fracture toughness (a number in SI units or a string such as \
             \"1 MPa m^0.5\"), found a boolean"
                .into(),
        ),
    ] {
        let e = parse(&with_toughness(written)).expect_err(written);
        // A wrong toughness is the only problem: the joints' growth is not judged on it.
        assert_eq!(e.problems().len(), 1, "{written}: {e}");
        let p = &e.problems()[0];
        assert_eq!(p.key, "rock.fracture_toughness", "{written}: {e}");
        assert!(p.reason.starts_with(&reason), "{written}: {e}");
    }
}

#[test]
fn growth_defaults_to_toughness_only_with_a_toughness() {
    let r = parse(&base()).unwrap();
    assert_eq!(r.rock.fracture_toughness, None);
    assert_eq!(r.joints.growth, GrowthCriterion::Strength);
    assert_eq!(r.growth_toughness(), None);
    let kic = with_toughness("\"1.5 MPa m^0.5\"");
    let c = parse(&kic).unwrap();
    assert_eq!(c.joints.growth, GrowthCriterion::Toughness);
    assert!(close(c.growth_toughness().unwrap(), 1.5e6));
    // Either given explicitly.
    let c = parse(&with_joint_key(&kic, "growth = \"toughness\"")).unwrap();
    assert_eq!(c.joints.growth, GrowthCriterion::Toughness);
    let c = parse(&with_joint_key(&kic, "growth = \"strength\"")).unwrap();
    assert_eq!(c.joints.growth, GrowthCriterion::Strength);
    assert_eq!(c.growth_toughness(), None);
    assert!(close(c.rock.fracture_toughness.unwrap(), 1.5e6));
    let c = parse(&with_joint_key(&base(), "growth = \"strength\"")).unwrap();
    assert_eq!(c, r);
    // Strength growth takes a fracture energy, with or without a toughness.
    for text in [base().as_str(), kic.as_str()] {
        let soft = with_joint_key(
            text,
            "growth = \"strength\"\nfracture_energy = \"100 J/m2\"",
        );
        let c = parse(&soft).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(c.joints.growth, GrowthCriterion::Strength);
        assert_eq!(c.joints.fracture_energy, Some(100.0));
    }
    assert_eq!(GrowthCriterion::Strength.word(), "strength");
    assert_eq!(GrowthCriterion::Toughness.word(), "toughness");
}

#[test]
fn growth_by_toughness_needs_a_toughness() {
    let (key, reason) = single_problem(&with_joint_key(&base(), "growth = \"toughness\""));
    assert_eq!(key, "joints.growth");
    assert_eq!(
        reason,
        "growth = \"toughness\" needs the rock's fracture toughness: give [rock] \
         fracture_toughness (K_Ic, e.g. \"1.5 MPa m^0.5\"), or use growth = \"strength\""
    );
}

#[test]
fn growth_takes_only_its_words() {
    for (written, reason) in [
        (
            "\"3dec\"",
            "unknown value \"3dec\", expected \"strength\" or \"toughness\"",
        ),
        (
            "\"Toughness\"",
            "unknown value \"Toughness\", expected \"strength\" or \"toughness\"",
        ),
        ("1", "expected a string, found an integer"),
    ] {
        let text = with_joint_key(
            &with_toughness("\"1.5 MPa m^0.5\""),
            &format!("growth = {written}"),
        );
        let (key, got) = single_problem(&text);
        assert_eq!(key, "joints.growth", "{written}");
        assert_eq!(got, reason, "{written}");
    }
}

#[test]
fn growth_by_toughness_refuses_a_fracture_energy() {
    let gf = "fracture_energy = \"100 J/m2\"";
    let kic = with_toughness("\"1.5 MPa m^0.5\"");
    // Explicit: the growth key is named.
    let (key, reason) = single_problem(&with_joint_key(
        &kic,
        &format!("growth = \"toughness\"\n{gf}"),
    ));
    assert_eq!(key, "joints.growth");
    for part in ["two growth laws", "choose one", "fracture_energy"] {
        assert!(reason.contains(part), "{reason}");
    }
    // By default (a toughness given): the fracture energy is named.
    let (key, reason) = single_problem(&with_joint_key(&kic, gf));
    assert_eq!(key, "joints.fracture_energy");
    for part in [
        "two growth laws",
        "choose one",
        "[rock] fracture_toughness",
        "growth = \"strength\"",
    ] {
        assert!(reason.contains(part), "{reason}");
    }
    // Explicit without a toughness: both faults of the key are reported.
    let e = parse(&with_joint_key(
        &base(),
        &format!("growth = \"toughness\"\n{gf}"),
    ))
    .expect_err("two faults");
    let keys: Vec<&str> = e.problems().iter().map(|p| p.key.as_str()).collect();
    assert_eq!(keys, ["joints.growth", "joints.growth"], "{e}");
}

/// The reference case with `[fluid] leak_off_coefficient = value` (a TOML value as
/// written).
fn with_leak_off(value: &str) -> String {
    variant(
        "density = \"1000 kg/m3\"",
        &format!("density = \"1000 kg/m3\"\nleak_off_coefficient = {value}"),
    )
}

#[test]
fn leak_off_coefficient_in_every_unit_form() {
    assert_eq!(parse(&base()).unwrap().fluid.leak_off_coefficient, 0.0);
    // 1 ft/min^0.5 = 0.3048 m / sqrt(60 s).
    let ft_min = 0.3048 / 60f64.sqrt();
    for (written, si) in [
        ("\"3e-6 m/s^0.5\"", 3e-6),
        ("\"3e-6 m s^-0.5\"", 3e-6),
        ("\"3e-6 m/sqrt(s)\"", 3e-6),
        ("\"3 um/s^0.5\"", 3e-6),
        ("\"1e-4 ft/min^0.5\"", 1e-4 * ft_min),
        // A bare number is SI, m/s^0.5.
        ("3e-6", 3e-6),
        ("\"3e-6\"", 3e-6),
        ("0", 0.0),
    ] {
        let c = parse(&with_leak_off(written)).unwrap_or_else(|e| panic!("{written}: {e}"));
        let v = c.fluid.leak_off_coefficient;
        assert!(close(v, si) || v == si, "{written}: {v} != {si}");
    }
}

#[test]
fn leak_off_coefficient_must_be_a_finite_non_negative_coefficient() {
    for (written, reason) in [
        (
            "\"-3e-6 m/s^0.5\"",
            "must not be negative, found -3e-6 m/s^0.5",
        ),
        ("-0.5", "must not be negative, found -0.5 m/s^0.5"),
        ("nan", "must be a finite number"),
        ("inf", "must be a finite number"),
        ("\"1e400 m/s^0.5\"", "'1e400 m/s^0.5' is not a finite number"),
        (
            "\"3e-6 m/s\"",
            "'3e-6 m/s' is a quantity in m s^-1, expected a leak-off coefficient (e.g. \"3e-6 m/s^0.5\")",
        ),
        (
            "\"3e-6 MPa\"",
            "'3e-6 MPa' is a pressure, expected a leak-off coefficient",
        ),
        (
            "true",
            "expected a leak-off coefficient (a number in SI units or a string such as \"1 m/s^0.5\"), found a boolean",
        ),
    ] {
        let (key, got) = single_problem(&with_leak_off(written));
        assert_eq!(key, "fluid.leak_off_coefficient", "{written}: {got}");
        assert!(got.starts_with(reason), "{written}: {got}");
    }
}
