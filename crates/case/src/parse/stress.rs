//! `[stress]`: the in-situ stress in one of two forms (Andersonian, or principal values
//! with a rotation) and the pore pressure, below the least principal stress.

use super::keys::{ANDERSONIAN_KEYS, PRINCIPAL_KEYS};
use super::problems::Problems;
use super::reader::TableReader;
use super::values::{array, format_in, vec3, SpannedValue};
use crate::schema::{Stress, StressField};
use crate::units::Dimension;

/// Read `[stress]`.
pub(super) fn stress(problems: &mut Problems, t: &mut TableReader) -> Option<Stress> {
    let a = ANDERSONIAN_KEYS.iter().fold(false, |acc, k| t.has(k) | acc);
    let b = PRINCIPAL_KEYS.iter().fold(false, |acc, k| t.has(k) | acc);
    let p0 = t.quantity(problems, "pore_pressure", Dimension::PRESSURE);
    t.check_non_negative(problems, "pore_pressure", p0, "MPa");
    let field = match (a, b) {
        (true, true) => {
            let k = PRINCIPAL_KEYS
                .iter()
                .find(|k| t.map.contains_key(**k))
                .copied()
                .unwrap_or("principal");
            problems.push(t.span_of(k), t.key_path(k), "give the stress in one form only: either sigma_v, sigma_H, sigma_h (and azimuth), or principal and rotation");
            None
        }
        (false, false) => {
            problems.push(t.span.clone(), t.path.clone(), "missing the in-situ stress: give sigma_v, sigma_H, sigma_h (and azimuth), or principal and rotation");
            None
        }
        (true, false) => andersonian(problems, t),
        (false, true) => principal(problems, t),
    };
    let stress = Stress {
        field: field?,
        pore_pressure: p0.filter(|p| *p >= 0.0)?,
    };
    let least = stress.least_principal();
    if stress.pore_pressure >= least {
        problems.push(
            t.span_of("pore_pressure"),
            t.key_path("pore_pressure"),
            format!("the pore pressure ({}) must be below the least principal stress ({}), or the rock is in effective tension", format_in(stress.pore_pressure, "MPa"), format_in(least, "MPa")),
        );
        return None;
    }
    Some(stress)
}

/// Form A: `sigma_v`, `sigma_H >= sigma_h` and the azimuth of `sigma_H` (default 0).
fn andersonian(problems: &mut Problems, t: &mut TableReader) -> Option<StressField> {
    let sv = t.quantity(problems, "sigma_v", Dimension::PRESSURE);
    let sh_max = t.quantity(problems, "sigma_H", Dimension::PRESSURE);
    let sh_min = t.quantity(problems, "sigma_h", Dimension::PRESSURE);
    let az = t
        .optional_quantity(problems, "azimuth", Dimension::ANGLE)
        .or(Some(0.0));
    for (k, v) in [("sigma_v", sv), ("sigma_H", sh_max), ("sigma_h", sh_min)] {
        check_compressive(problems, t, k, v);
    }
    match (sh_max, sh_min) {
        (Some(big), Some(small)) if big < small => {
            problems.push(t.span_of("sigma_H"), t.key_path("sigma_H"), format!("sigma_H is the largest horizontal stress, but sigma_H ({}) < sigma_h ({}); swap them and turn the azimuth by 90 deg", format_in(big, "MPa"), format_in(small, "MPa")));
            None
        }
        (Some(big), Some(small)) if big >= 0.0 && small >= 0.0 && sv.is_some_and(|v| v >= 0.0) => {
            Some(StressField::Andersonian {
                sigma_v: sv?,
                sigma_h_max: big,
                sigma_h_min: small,
                azimuth: az?,
            })
        }
        _ => None,
    }
}

/// Form B: three principal values and a rotation whose rows are their directions.
fn principal(problems: &mut Problems, t: &mut TableReader) -> Option<StressField> {
    let values = t
        .get_required(problems, "principal", "three pressures [s1, s2, s3]")
        .and_then(|v| {
            let key = t.key_path("principal");
            let vals = vec3(problems, &key, v, Dimension::PRESSURE);
            if let Some(s) = vals {
                if s.iter().any(|x| *x < 0.0) {
                    problems.push(Some(v.span()), key, "in-situ stresses are positive compressive magnitudes; tension is not supported");
                }
            }
            vals.filter(|s| s.iter().all(|x| *x >= 0.0))
        });
    let rotation = t
        .get_required(
            problems,
            "rotation",
            "a 3x3 array whose rows are the unit directions of the principal stresses",
        )
        .and_then(|v| rotation(problems, &t.key_path("rotation"), v));
    Some(StressField::Principal {
        values: values?,
        directions: rotation?,
    })
}

/// Report the stress `k` if its value `v` (when read) is tensile.
fn check_compressive(problems: &mut Problems, t: &TableReader, k: &str, v: Option<f64>) {
    if let Some(x) = v {
        t.ensure(problems, x >= 0.0, k, format!("in-situ stresses are positive compressive magnitudes; found {} (tension is not supported)", format_in(x, "MPa")));
    }
}

/// A proper rotation (orthonormal rows, determinant +1, each to 1e-6).
fn rotation(problems: &mut Problems, key: &str, v: &SpannedValue) -> Option<[[f64; 3]; 3]> {
    let rows = array(problems, key, v, Some(3))?;
    let mut r = [[0.0; 3]; 3];
    let mut ok = true;
    for (i, row) in rows.iter().enumerate() {
        match vec3(
            problems,
            &format!("{key}[{i}]"),
            row,
            Dimension::DIMENSIONLESS,
        ) {
            Some(x) => r[i] = x,
            None => ok = false,
        }
    }
    if !ok {
        return None;
    }
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    for i in 0..3 {
        let n = dot(r[i], r[i]).sqrt();
        if (n - 1.0).abs() > 1e-6 {
            problems.push(Some(rows[i].span()), format!("{key}[{i}]"), format!("rows must be unit vectors (orthonormal rotation), but row {i} has length {n:.9}"));
            ok = false;
        }
    }
    for (i, j) in [(0, 1), (0, 2), (1, 2)] {
        let d = dot(r[i], r[j]);
        if d.abs() > 1e-6 {
            problems.push(Some(v.span()), key, format!("rows must be orthogonal (orthonormal rotation), but rows {i} and {j} have dot product {d:.3e}"));
            ok = false;
        }
    }
    if ok {
        let c = [
            r[1][1] * r[2][2] - r[1][2] * r[2][1],
            r[1][2] * r[2][0] - r[1][0] * r[2][2],
            r[1][0] * r[2][1] - r[1][1] * r[2][0],
        ];
        let det = dot(r[0], c);
        if (det - 1.0).abs() > 1e-6 {
            problems.push(Some(v.span()), key, format!("must be a proper rotation with determinant +1, found {det:.6} (reverse one row)"));
            ok = false;
        }
    }
    ok.then_some(r)
}
