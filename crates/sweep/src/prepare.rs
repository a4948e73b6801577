//! The base case made ready for a sweep: `[set]` applied, `mesh.file` made absolute,
//! the base case validated, and each parameter's (and follower's) base value found in it.

use std::path::Path;

use blockfrac_case::units::{parse_quantity, Dimension};
use toml::{Table, Value};

use crate::definition::{Problems, Sweep};
use crate::keypath::Location;

/// Apply `[set]`, make `mesh.file` absolute, validate the base case, and find each
/// parameter's (and follower's) locations and base value. Problems are pushed with
/// their sweep-file keys.
pub(crate) fn prepare(sweep: &mut Sweep, p: &mut Problems) {
    let base = &mut sweep.base;
    for (kp, v) in &sweep.set {
        match kp.locate(&base.table) {
            Ok(locs) => {
                for loc in locs {
                    if let Err(e) = loc.set(&mut base.table, v.clone()) {
                        p.push(format!("set.{kp}"), e);
                    }
                }
            }
            Err(e) => p.push(format!("set.{kp}"), e),
        }
    }
    absolute_mesh_file(&mut base.table, &base.dir);
    let text = toml::to_string(&base.table).unwrap_or_default();
    if let Err(e) = blockfrac_case::parse_str(&text, &base.origin, &base.dir) {
        let set_keys: Vec<String> = sweep.set.iter().map(|(k, _)| k.to_string()).collect();
        for pr in e.problems() {
            let key = if set_keys.iter().any(|k| pr.key.starts_with(k.as_str())) {
                format!("set.{}", pr.key)
            } else {
                "base".to_string()
            };
            p.push(key, format!("{}: {}: {}", base.origin, pr.key, pr.reason));
        }
        if e.problems().is_empty() {
            p.push("base", e.to_string());
        }
        return;
    }
    for par in &mut sweep.parameters {
        let at = par.sweep_key();
        let locs = match par.key.locate(&base.table) {
            Ok(l) => l,
            Err(e) => {
                p.push(format!("{at}.key"), e);
                continue;
            }
        };
        match base_value(&base.table, &locs) {
            Ok(Some((si, dim))) => {
                if par.base.is_none() {
                    par.base = Some(si);
                }
                if par.dim.is_none() {
                    par.dim = dim;
                }
            }
            Ok(None) => {
                // Not in the base case: is it a key the case knows at all?
                if let Some(v) = par.levels().first() {
                    let mut probe = base.table.clone();
                    for loc in &locs {
                        let _ = loc.set(&mut probe, v.toml.clone());
                    }
                    let text = toml::to_string(&probe).unwrap_or_default();
                    if let Err(e) = blockfrac_case::parse_str(&text, &base.origin, &base.dir) {
                        for pr in e.problems() {
                            if pr.reason.starts_with("unknown key")
                                && locs.iter().any(|l| pr.key == l.to_string())
                            {
                                p.push(format!("{at}.key"), format!("{}: {}", pr.key, pr.reason));
                            }
                        }
                    }
                }
            }
            Err(e) => p.push(format!("{at}.key"), format!("'{}': {e}", par.key)),
        }
        for (j, f) in par.followers.iter().enumerate() {
            let k = format!("{at}.scale_with[{j}]");
            match f.key.locate(&base.table) {
                Ok(l) => match base_value(&base.table, &l) {
                    Ok(Some(_)) => {}
                    Ok(None) => p.push(
                        k,
                        format!("the base case has no value for '{}' to scale", f.key),
                    ),
                    Err(e) => p.push(k, format!("'{}': {e}", f.key)),
                },
                Err(e) => p.push(k, e),
            }
        }
        if !par.followers.is_empty() && par.base.is_none_or(|b| b == 0.0) {
            p.push(
                format!("{at}.scale_with"),
                format!(
                    "'{}' needs a non-zero base value for its followers to scale with it",
                    par.key
                ),
            );
        }
    }
}

/// A relative `mesh.file` is made absolute (against the base case's folder): the
/// generated cases are written elsewhere.
fn absolute_mesh_file(table: &mut Table, dir: &Path) {
    let Some(Value::Table(mesh)) = table.get_mut("mesh") else {
        return;
    };
    let Some(Value::String(file)) = mesh.get("file") else {
        return;
    };
    let path = Path::new(file);
    if path.is_relative() {
        let joined = dir.join(path);
        let abs = std::path::absolute(&joined).unwrap_or(joined);
        mesh.insert(
            "file".into(),
            Value::String(abs.to_string_lossy().into_owned()),
        );
    }
}

/// The value at the locations, SI, with its dimension when a unit gives it; `None` when
/// absent. Every location must hold the same value.
pub(crate) fn base_value(
    table: &Table,
    locs: &[Location],
) -> Result<Option<(f64, Option<Dimension>)>, String> {
    let mut found: Option<(f64, Option<Dimension>, String)> = None;
    for loc in locs {
        let Some(v) = loc.get(table) else {
            if locs.len() == 1 {
                return Ok(None);
            }
            continue;
        };
        let (si, dim) = match v {
            Value::Integer(i) => (*i as f64, None),
            Value::Float(f) => (*f, None),
            Value::String(s) => {
                let q = parse_quantity(s).map_err(|e| format!("{loc}: {e}"))?;
                (
                    q.value,
                    Some(q.dim).filter(|d| *d != Dimension::DIMENSIONLESS),
                )
            }
            other => return Err(format!("{loc} is not a number ({other})")),
        };
        match &found {
            None => found = Some((si, dim, loc.to_string())),
            Some((s0, _, l0)) if *s0 != si => {
                return Err(format!(
                    "{l0} and {loc} differ in the base case: name one of them with an index"
                ))
            }
            Some(_) => {}
        }
    }
    Ok(found.map(|(si, dim, _)| (si, dim)))
}
