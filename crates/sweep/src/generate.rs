//! The cases of a sweep: the base case's TOML tree edited at the parameters' key paths,
//! each generated case validated by `blockfrac_case` before any case runs.

use std::fmt::Write as _;
use std::path::Path;

use blockfrac_case::units::{parse_quantity, Dimension};
use toml::{Table, Value};

use crate::definition::{write_si, CaseValue, Design, Sweep, Values};
use crate::error::{Problem, SweepError};
use crate::keypath::KeyPath;
use crate::prepare::base_value;

/// One case of a sweep, ready to run.
#[derive(Clone, Debug, PartialEq)]
pub struct GeneratedCase {
    /// Position in the sweep, from 0.
    pub index: usize,
    /// Its name and folder name, `case-007`.
    pub name: String,
    /// Each parameter's value in this case, SI (the base value where the case keeps it).
    pub inputs: Vec<f64>,
    /// Which parameters this case sets (false: at the base, one-at-a-time only).
    pub set: Vec<bool>,
    /// `stress.sigma_H = 36 MPa, fluid.viscosity = 10 cP`, or `base`.
    pub label: String,
    /// The case file's text.
    pub text: String,
}

/// SplitMix64: a small, fixed pseudo-random generator, so that a seed gives the same
/// cases on every machine and version.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn uniform(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in 0..n (n > 0), by rejection (no modulo bias).
    fn below(&mut self, n: usize) -> usize {
        let n = n as u64;
        let zone = u64::MAX - u64::MAX % n;
        loop {
            let x = self.next();
            if x < zone {
                return (x % n) as usize;
            }
        }
    }
}

/// The parameter values of each case: `None` keeps the base value.
fn points(sweep: &Sweep) -> Vec<Vec<Option<CaseValue>>> {
    let pars = &sweep.parameters;
    match &sweep.design {
        Design::OneAtATime => {
            let mut out = vec![vec![None; pars.len()]];
            for (i, par) in pars.iter().enumerate() {
                for v in par.levels() {
                    if Some(v.si) == par.base {
                        continue;
                    }
                    let mut pt = vec![None; pars.len()];
                    pt[i] = Some(v);
                    out.push(pt);
                }
            }
            out
        }
        Design::FullFactorial => {
            let levels: Vec<Vec<CaseValue>> = pars.iter().map(|p| p.levels()).collect();
            let mut out: Vec<Vec<Option<CaseValue>>> = vec![Vec::new()];
            for lv in &levels {
                out = out
                    .into_iter()
                    .flat_map(|pt| {
                        lv.iter().map(move |v| {
                            let mut q = pt.clone();
                            q.push(Some(v.clone()));
                            q
                        })
                    })
                    .collect();
            }
            out
        }
        Design::LatinHypercube { samples, seed } => {
            let n = *samples;
            let mut rng = SplitMix(*seed);
            let columns: Vec<Vec<CaseValue>> = pars
                .iter()
                .map(|par| {
                    let mut perm: Vec<usize> = (0..n).collect();
                    for i in (1..n).rev() {
                        let j = rng.below(i + 1);
                        perm.swap(i, j);
                    }
                    let levels = match par.values {
                        Values::Range { count: None, .. } => None,
                        _ => Some(par.levels()),
                    };
                    perm.iter()
                        .map(|&s| {
                            let t = (s as f64 + rng.uniform()) / n as f64;
                            match &levels {
                                None => par.at(t).unwrap_or(CaseValue {
                                    toml: Value::Float(f64::NAN),
                                    si: f64::NAN,
                                    computed: true,
                                }),
                                Some(l) => {
                                    let k = ((t * l.len() as f64) as usize).min(l.len() - 1);
                                    l[k].clone()
                                }
                            }
                        })
                        .collect()
                })
                .collect();
            (0..n)
                .map(|s| columns.iter().map(|c| Some(c[s].clone())).collect())
                .collect()
        }
    }
}

/// A value for messages and labels: as written when it was written, else in the
/// dimension's usual unit.
pub fn show(v: &CaseValue, dim: Option<Dimension>) -> String {
    match &v.toml {
        Value::String(s) if !v.computed => s.clone(),
        Value::Integer(i) if !v.computed => i.to_string(),
        Value::Float(f) if !v.computed => format!("{f}"),
        _ => {
            let (factor, unit) = display_unit(dim);
            let x = v.si / factor;
            format!("{} {unit}", significant(x, 5)).trim().to_string()
        }
    }
}

/// The unit a dimension is shown in (MPa, deg, L/s, cP, ...) and its SI factor.
pub fn display_unit(dim: Option<Dimension>) -> (f64, String) {
    match dim {
        Some(d) if d != Dimension::DIMENSIONLESS => {
            let unit = d.example_unit();
            match parse_quantity(&format!("1 {unit}")) {
                Ok(q) if q.dim == d => (q.value, unit),
                _ => (1.0, d.to_string()),
            }
        }
        _ => (1.0, String::new()),
    }
}

/// `x` with at most `digits` significant digits, trailing zeros dropped.
pub fn significant(x: f64, digits: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let mag = x.abs().log10().floor() as i32;
    let decimals = (digits as i32 - 1 - mag).clamp(0, 12) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Every case of the sweep, each validated as a case file. Bad values are reported
/// against their parameter (`parameter[0].values: stress.sigma_H = "35 m": ...`);
/// nothing runs unless every case is valid.
pub fn generate(sweep: &Sweep) -> Result<Vec<GeneratedCase>, SweepError> {
    let pts = points(sweep);
    let width = pts.len().to_string().len().max(3);
    let base_title = match sweep.base.table.get("title") {
        Some(Value::String(s)) => s.clone(),
        _ => sweep.title.clone(),
    };
    let mut problems: Vec<Problem> = Vec::new();
    let mut cases = Vec::new();
    let mut other: Option<SweepError> = None;
    for (index, pt) in pts.into_iter().enumerate() {
        let name = format!("case-{:0width$}", index + 1);
        let mut table = sweep.base.table.clone();
        // Which sweep key each case key was set for, for the messages.
        let mut owners: Vec<(String, String, String)> = Vec::new();
        let mut labels = Vec::new();
        let mut inputs = Vec::new();
        for (par, v) in sweep.parameters.iter().zip(&pt) {
            inputs.push(v.as_ref().map_or(par.base.unwrap_or(f64::NAN), |v| v.si));
            let Some(v) = v else { continue };
            let shown = show(v, par.dim);
            let mut label = format!("{} = {shown}", par.key);
            let what = match par.values {
                Values::List(_) => "values",
                Values::Range { .. } => "range",
            };
            let owner = format!("{}.{what}", par.sweep_key());
            set_all(
                &mut table,
                &par.key,
                v.toml.clone(),
                &owner,
                &shown,
                &mut owners,
            );
            let ratio = v.si / par.base.unwrap_or(f64::NAN);
            for (j, f) in par.followers.iter().enumerate() {
                let locs = f.key.locate(&sweep.base.table).unwrap_or_default();
                if let Ok(Some((f_si, f_dim))) = base_value(&sweep.base.table, &locs) {
                    let new = f_si * ratio.powf(f.power);
                    let value = write_si(new, f_dim);
                    let shown_f = show(
                        &CaseValue {
                            toml: value.clone(),
                            si: new,
                            computed: true,
                        },
                        f_dim,
                    );
                    let _ = write!(label, ", so {} = {shown_f}", f.key);
                    set_all(
                        &mut table,
                        &f.key,
                        value,
                        &format!("{}.scale_with[{j}]", par.sweep_key()),
                        &format!("{shown} (so {} = {shown_f})", f.key),
                        &mut owners,
                    );
                }
            }
            labels.push(label);
        }
        let label = if labels.is_empty() {
            "base".to_string()
        } else {
            labels.join(", ")
        };
        table.insert(
            "title".into(),
            Value::String(format!("{base_title} [{name}: {label}]")),
        );
        // File names only: the case text does not depend on how the paths were spelled.
        let text = format!(
            "# Generated by blockfrac sweep from {} (base case {}): {label}\n{}",
            file_name(&sweep.origin),
            file_name(&sweep.base.origin),
            toml::to_string(&table).unwrap_or_default()
        );
        if let Err(e) = blockfrac_case::parse_str(&text, &name, &sweep.base.dir) {
            let mut unexplained = Vec::new();
            for pr in e.problems() {
                match owners
                    .iter()
                    .find(|(loc, _, _)| pr.key.starts_with(loc.as_str()))
                {
                    Some((_, owner, shown)) => {
                        // A key the case does not know is the parameter's key at fault.
                        let key = if pr.reason.starts_with("unknown key") {
                            owner
                                .rsplit_once('.')
                                .map_or(owner.clone(), |(p, _)| format!("{p}.key"))
                        } else {
                            owner.clone()
                        };
                        let problem = Problem {
                            key,
                            reason: format!("{} = {shown}: {}", pr.key, pr.reason),
                        };
                        if !problems.contains(&problem) {
                            problems.push(problem);
                        }
                    }
                    None => unexplained.push(pr.display_with(&name).to_string()),
                }
            }
            if e.problems().is_empty() {
                unexplained.push(e.to_string());
            }
            if !unexplained.is_empty() && other.is_none() {
                other = Some(SweepError::Case {
                    origin: sweep.origin.clone(),
                    case: name.clone(),
                    assignment: label.clone(),
                    message: unexplained.join("\n"),
                });
            }
        }
        cases.push(GeneratedCase {
            index,
            name,
            inputs,
            set: pt.iter().map(Option::is_some).collect(),
            label,
            text,
        });
    }
    if !problems.is_empty() {
        return Err(SweepError::Invalid {
            origin: sweep.origin.clone(),
            problems,
        });
    }
    if let Some(e) = other {
        return Err(e);
    }
    Ok(cases)
}

/// The last component of a path as given (`base.toml` of `examples/x/base.toml`).
fn file_name(path: &str) -> String {
    Path::new(path)
        .file_name()
        .map_or(path.to_string(), |n| n.to_string_lossy().into_owned())
}

/// Whether two case texts are the same case: equal but for their comment lines.
pub fn same_case(a: &str, b: &str) -> bool {
    let body = |t: &str| {
        t.lines()
            .filter(|l| !l.trim_start().starts_with('#'))
            .map(str::to_string)
            .collect::<Vec<_>>()
    };
    body(a) == body(b)
}

/// Set `value` at every location of `key`, recording who set it.
fn set_all(
    table: &mut Table,
    key: &KeyPath,
    value: Value,
    owner: &str,
    shown: &str,
    owners: &mut Vec<(String, String, String)>,
) {
    if let Ok(locs) = key.locate(table) {
        for loc in locs {
            // The locations were checked on the base tree; the shape is the same.
            let _ = loc.set(table, value.clone());
            owners.push((loc.to_string(), owner.to_string(), shown.to_string()));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn si_values_are_written_with_their_dimension_and_read_back_exactly() {
        for (si, dim) in [
            (3.5e7, Dimension::PRESSURE),
            (1.234_567_890_123e-3, Dimension::VISCOSITY),
            (2.0e-5, Dimension::VOLUME_RATE),
            (0.523_598_775_598_298_8, Dimension::ANGLE),
            (4.6, Dimension::TIME),
            (1.2e12, Dimension::STIFFNESS),
        ] {
            let Value::String(s) = write_si(si, Some(dim)) else {
                panic!("not a string")
            };
            let back = blockfrac_case::units::parse_as(&s, dim).unwrap();
            assert_eq!(back.to_bits(), si.to_bits(), "{s}");
            // And the wrong dimension is refused.
            assert!(blockfrac_case::units::parse_as(&s, Dimension::LENGTH).is_err());
        }
    }

    #[test]
    fn shown_values_use_the_usual_units() {
        let v = CaseValue {
            toml: write_si(3.6e7, Some(Dimension::PRESSURE)),
            si: 3.6e7,
            computed: true,
        };
        assert_eq!(show(&v, Some(Dimension::PRESSURE)), "36 MPa");
        let v = CaseValue {
            toml: Value::String("10 cP".into()),
            si: 0.01,
            computed: false,
        };
        assert_eq!(show(&v, Some(Dimension::VISCOSITY)), "10 cP");
        assert_eq!(significant(0.000_123_456_7, 3), "0.000123");
        assert_eq!(significant(36.0, 5), "36");
    }

    #[test]
    fn cases_are_the_same_but_for_comments() {
        assert!(same_case(
            "# from a.toml\nx = 1\n",
            "# from b/a.toml\nx = 1\n"
        ));
        assert!(!same_case("# c\nx = 1\n", "# c\nx = 2\n"));
    }

    #[test]
    fn the_generator_is_fixed_by_its_seed() {
        let mut a = SplitMix(7);
        let mut b = SplitMix(7);
        let xs: Vec<u64> = (0..5).map(|_| a.next()).collect();
        let ys: Vec<u64> = (0..5).map(|_| b.next()).collect();
        assert_eq!(xs, ys);
        assert_ne!(SplitMix(8).next(), xs[0]);
        let mut r = SplitMix(1);
        for _ in 0..1000 {
            let u = r.uniform();
            assert!((0.0..1.0).contains(&u));
            assert!(r.below(3) < 3);
        }
    }
}
