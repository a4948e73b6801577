//! `[boundary]` (conditions on the box's faces), `[solver]` and `[output]`.

use toml::de::DeValue;

use super::problems::Problems;
use super::reader::TableReader;
use super::values;
use crate::schema::{
    Boundary, FaceBc, FlowBc, MechanicalBc, MechanicalSolver, OutputSettings, Solver,
};
use crate::units::Dimension;

const MECHANICAL_WORDS: [(&str, MechanicalBc); 2] = [
    ("stress", MechanicalBc::Stress),
    ("roller", MechanicalBc::Roller),
];
const FLOW_WORDS: [(&str, FlowBc); 2] = [("drained", FlowBc::Drained), ("no_flow", FlowBc::NoFlow)];

/// Read `[boundary]`: `mechanical` and `flow` set every face's default, and a sub-table
/// per face (`[boundary.zmin]`) overrides either.
pub(super) fn boundary(problems: &mut Problems, t: &mut TableReader) -> Option<Boundary> {
    let mut ok = true;
    let default = face_bc(problems, t, FaceBc::default(), &mut ok);
    let mut face = |problems: &mut Problems, t: &mut TableReader, k: &'static str| -> FaceBc {
        match t.sub_table(problems, k, false) {
            None => {
                if t.has(k) {
                    ok = false;
                }
                default
            }
            Some(mut f) => {
                let bc = face_bc(problems, &mut f, default, &mut ok);
                f.reject_unknown_keys(problems);
                bc
            }
        }
    };
    let b = Boundary {
        xmin: face(problems, t, "xmin"),
        xmax: face(problems, t, "xmax"),
        ymin: face(problems, t, "ymin"),
        ymax: face(problems, t, "ymax"),
        zmin: face(problems, t, "zmin"),
        zmax: face(problems, t, "zmax"),
    };
    ok.then_some(b)
}

/// `mechanical` and `flow` of table `t`, each defaulting to `default`'s; a wrong word
/// is reported, keeps the default and clears `ok`.
fn face_bc(problems: &mut Problems, t: &mut TableReader, default: FaceBc, ok: &mut bool) -> FaceBc {
    let mut bc = default;
    if t.has("mechanical") {
        match t.optional_word(problems, "mechanical", &MECHANICAL_WORDS) {
            Some(m) => bc.mechanical = m,
            None => *ok = false,
        }
    }
    if t.has("flow") {
        match t.optional_word(problems, "flow", &FLOW_WORDS) {
            Some(f) => bc.flow = f,
            None => *ok = false,
        }
    }
    bc
}

/// Why `mechanics = "explicit"` is refused.
const EXPLICIT_REFUSED: &str = "\"explicit\" is not a solver that run uses: the explicit \
    dynamic-relaxation solver is the reference solver of blockfrac bench and of the tests; \
    use \"implicit\" or leave the key out";

/// `mechanics`: only "implicit" (the default) is accepted.
fn mechanical_solver(problems: &mut Problems, t: &mut TableReader) -> Option<MechanicalSolver> {
    let v = t.get("mechanics")?;
    if matches!(v.get_ref(), DeValue::String(s) if s.as_ref() == "explicit") {
        problems.push(Some(v.span()), t.key_path("mechanics"), EXPLICIT_REFUSED);
        return None;
    }
    t.optional_word(
        problems,
        "mechanics",
        &[("implicit", MechanicalSolver::Implicit)],
    )
}

/// An optional integer `k` of at least 1; `Some(None)` when absent, `None` when wrong.
fn optional_count(
    problems: &mut Problems,
    t: &mut TableReader,
    k: &'static str,
) -> Option<Option<i64>> {
    if t.has(k) {
        t.optional_integer(problems, k, 1).map(Some)
    } else {
        Some(None)
    }
}

/// Read `[solver]`; absent keys take [`Solver::default`]'s values.
pub(super) fn solver(problems: &mut Problems, t: &mut TableReader) -> Option<Solver> {
    let d = Solver::default();
    let mechanics = if t.has("mechanics") {
        mechanical_solver(problems, t)
    } else {
        Some(d.mechanics)
    };
    let tol = if t.has("tolerance") {
        t.optional_quantity(problems, "tolerance", Dimension::DIMENSIONLESS)
    } else {
        Some(d.tolerance)
    };
    if let Some(x) = tol {
        t.ensure(
            problems,
            x > 0.0 && x < 1.0,
            "tolerance",
            format!("must lie in (0, 1), found {x:e}"),
        );
    }
    let max_iterations = optional_count(problems, t, "max_iterations");
    let threads = optional_count(problems, t, "threads");
    let pressure_step = if t.has("pressure_step") {
        t.optional_quantity(problems, "pressure_step", Dimension::PRESSURE)
    } else {
        Some(d.pressure_step)
    };
    t.check_positive(problems, "pressure_step", pressure_step, "MPa");
    Some(Solver {
        mechanics: mechanics?,
        tolerance: tol.filter(|x| *x > 0.0 && *x < 1.0)?,
        max_iterations: max_iterations?.map(|n| n as u64),
        threads: threads?.and_then(|n| usize::try_from(n).ok()),
        pressure_step: pressure_step.filter(|x| *x > 0.0)?,
    })
}

/// Read `[output]`; `total` is the schedule's duration, s, when known.
pub(super) fn output(
    problems: &mut Problems,
    t: &mut TableReader,
    total: Option<f64>,
) -> Option<OutputSettings> {
    let mut ok = true;
    let times = vtu_times(problems, t, total, &mut ok);
    let interval = t.optional_quantity(problems, "vtu_interval", Dimension::TIME);
    if t.has("vtu_interval") {
        t.check_positive(problems, "vtu_interval", interval, "s");
        ok &= interval.is_some_and(|x| x > 0.0);
        if t.has("vtu_times") {
            problems.push(
                t.span_of("vtu_interval"),
                t.key_path("vtu_interval"),
                "give either vtu_times or vtu_interval, not both",
            );
            ok = false;
        }
    }
    let ts = t.optional_quantity(problems, "timeseries_interval", Dimension::TIME);
    if t.has("timeseries_interval") {
        t.check_positive(problems, "timeseries_interval", ts, "s");
        ok &= ts.is_some_and(|x| x > 0.0);
    }
    ok.then_some(OutputSettings {
        vtu_times: times,
        vtu_interval: interval,
        timeseries_interval: ts,
    })
}

/// `vtu_times`, sorted; each in `[0, total]`. A wrong time is reported and clears `ok`.
fn vtu_times(
    problems: &mut Problems,
    t: &mut TableReader,
    total: Option<f64>,
    ok: &mut bool,
) -> Vec<f64> {
    let mut times = Vec::new();
    let Some(v) = t.get("vtu_times") else {
        return times;
    };
    let key = t.key_path("vtu_times");
    let Some(a) = values::array(problems, &key, v, None) else {
        *ok = false;
        return times;
    };
    for (i, x) in a.iter().enumerate() {
        let k = format!("{key}[{i}]");
        match values::quantity(problems, &k, x, Dimension::TIME) {
            Some(s) if s < 0.0 => {
                problems.push(Some(x.span()), k, format!("times count from the start of the schedule and cannot be negative, found {s} s"));
                *ok = false;
            }
            Some(s) if total.is_some_and(|tt| s > tt * (1.0 + 1e-12)) => {
                problems.push(
                    Some(x.span()),
                    k,
                    format!(
                        "{s} s is after the end of the schedule ({} s)",
                        total.unwrap_or(0.0)
                    ),
                );
                *ok = false;
            }
            Some(s) => times.push(s),
            None => *ok = false,
        }
    }
    times.sort_by(|a, b| a.total_cmp(b));
    times
}
