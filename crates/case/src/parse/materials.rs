//! `[rock]` (the intact-rock targets), `[blocks]` (the blocks' own elasticity) and
//! `[joints]` (stiffness, strengths, apertures of the fictitious joints).

use super::problems::Problems;
use super::reader::TableReader;
use super::values::format_in;
use crate::schema::{Blocks, GrowthCriterion, JointStiffnessSpec, Joints, Rock};
use crate::units::Dimension;

/// `youngs_modulus` (a positive pressure) and `poisson_ratio` (0 < nu < 0.5), each
/// reported if wrong; `[rock]` and `[blocks]` share them.
fn elastic_pair(problems: &mut Problems, t: &mut TableReader) -> (Option<f64>, Option<f64>) {
    let e = t.quantity(problems, "youngs_modulus", Dimension::PRESSURE);
    t.check_positive(problems, "youngs_modulus", e, "GPa");
    let nu = t.quantity(problems, "poisson_ratio", Dimension::DIMENSIONLESS);
    if let Some(nu) = nu {
        t.ensure(
            problems,
            nu > 0.0 && nu < 0.5,
            "poisson_ratio",
            format!("must satisfy 0 < nu < 0.5, found {}", format_in(nu, "")),
        );
    }
    (e, nu)
}

/// Read `[rock]`.
pub(super) fn rock(problems: &mut Problems, t: &mut TableReader) -> Option<Rock> {
    let (e, nu) = elastic_pair(problems, t);
    let rho = t.quantity(problems, "density", Dimension::DENSITY);
    t.check_positive(problems, "density", rho, "kg/m3");
    let ts = t.quantity(problems, "tensile_strength", Dimension::PRESSURE);
    t.check_non_negative(problems, "tensile_strength", ts, "MPa");
    let c = t.quantity(problems, "cohesion", Dimension::PRESSURE);
    t.check_non_negative(problems, "cohesion", c, "MPa");
    let phi = t.quantity(problems, "friction_angle", Dimension::ANGLE);
    t.check_angle_below_90(problems, "friction_angle", phi);
    let k_ic = t.optional_quantity(problems, "fracture_toughness", Dimension::TOUGHNESS);
    t.check_positive(problems, "fracture_toughness", k_ic, "MPa m^0.5");
    // A given toughness must be valid; an absent one is None.
    let k_ic = if t.has("fracture_toughness") {
        Some(k_ic.filter(|x| *x > 0.0)?)
    } else {
        None
    };
    Some(Rock {
        youngs_modulus: e.filter(|x| *x > 0.0)?,
        poisson_ratio: nu.filter(|x| *x > 0.0 && *x < 0.5)?,
        density: rho.filter(|x| *x > 0.0)?,
        tensile_strength: ts.filter(|x| *x >= 0.0)?,
        cohesion: c.filter(|x| *x >= 0.0)?,
        friction_angle: phi.filter(|x| (0.0..90.0).contains(&x.to_degrees()))?,
        fracture_toughness: k_ic,
    })
}

/// Read `[blocks]`: the blocks' own elastic properties.
pub(super) fn blocks(problems: &mut Problems, t: &mut TableReader) -> Option<Blocks> {
    let (e, nu) = elastic_pair(problems, t);
    Some(Blocks {
        youngs_modulus: e.filter(|x| *x > 0.0)?,
        poisson_ratio: nu.filter(|x| *x > 0.0 && *x < 0.5)?,
    })
}

/// Whether each key of a pair is given, and its value when read.
type KeyPair = [(bool, Option<f64>); 2];

const ABSOLUTE_KEYS: [&str; 2] = ["normal_stiffness", "shear_stiffness"];
const RATIO_KEYS: [&str; 2] = ["normal_stiffness_ratio", "shear_stiffness_ratio"];

/// The joint stiffness: the absolute pair (Pa/m) or the ratio pair (of `(K + 4G/3) / h`),
/// not both; required unless `calibrate` (which takes the ratio form only). `None` is an
/// error (reported); `Some(None)` means not given.
fn joint_stiffness(
    problems: &mut Problems,
    t: &mut TableReader,
    calibrate: Option<bool>,
) -> Option<Option<JointStiffnessSpec>> {
    let abs = ABSOLUTE_KEYS.map(|k| {
        (
            t.has(k),
            t.optional_quantity(problems, k, Dimension::STIFFNESS),
        )
    });
    let ratio = RATIO_KEYS.map(|k| {
        (
            t.has(k),
            t.optional_quantity(problems, k, Dimension::DIMENSIONLESS),
        )
    });
    for (k, (_, v)) in ABSOLUTE_KEYS.iter().zip(abs) {
        t.check_positive(problems, k, v, "GPa/m");
    }
    for (k, (_, v)) in RATIO_KEYS.iter().zip(ratio) {
        t.check_positive(problems, k, v, "");
    }
    let any_abs = abs.iter().any(|x| x.0);
    let any_ratio = ratio.iter().any(|x| x.0);
    let first_abs = ABSOLUTE_KEYS[if abs[0].0 { 0 } else { 1 }];
    if any_abs && any_ratio {
        problems.push(
            t.span_of(first_abs),
            t.key_path(first_abs),
            "give the stiffness either in Pa/m (normal_stiffness, shear_stiffness) or as \
             ratios (normal_stiffness_ratio, shear_stiffness_ratio), not both",
        );
        return None;
    }
    if calibrate == Some(true) && any_abs {
        problems.push(
            t.span_of(first_abs),
            t.key_path(first_abs),
            "with calibrate = true the stiffness is given as ratios \
             (normal_stiffness_ratio, shear_stiffness_ratio; default 10, 3DEC's rule), \
             because the calibrated assembly must not depend on the block size",
        );
        return None;
    }
    if any_abs {
        let [normal, shear] = stiffness_pair(problems, t, ABSOLUTE_KEYS, abs, "\"4000 GPa/m\"")?;
        return Some(Some(JointStiffnessSpec::Absolute { normal, shear }));
    }
    if any_ratio {
        let [normal, shear] = stiffness_pair(problems, t, RATIO_KEYS, ratio, "10")?;
        return Some(Some(JointStiffnessSpec::Ratio { normal, shear }));
    }
    if calibrate == Some(false) {
        t.report_missing(
            problems,
            "normal_stiffness",
            "a stiffness per unit area, e.g. \"10000 GPa/m\", or normal_stiffness_ratio; \
             or set calibrate = true",
        );
        return None;
    }
    Some(None)
}

/// Both keys of a stiffness pair, positive; reports the one missing when only the other
/// is given (`example` shows a value for it).
fn stiffness_pair(
    problems: &mut Problems,
    t: &TableReader,
    names: [&str; 2],
    v: KeyPair,
    example: &str,
) -> Option<[f64; 2]> {
    if v[0].0 != v[1].0 {
        let k = names[if v[0].0 { 1 } else { 0 }];
        t.report_missing(
            problems,
            k,
            &format!(
                "{} is given, so is this ({example})",
                names[if v[0].0 { 0 } else { 1 }]
            ),
        );
        return None;
    }
    Some([v[0].1.filter(|x| *x > 0.0)?, v[1].1.filter(|x| *x > 0.0)?])
}

/// The joints' strengths before and after failure, and their dilation angle.
struct Strengths {
    tensile: Option<f64>,
    cohesion: Option<f64>,
    friction: Option<f64>,
    residual_tensile: Option<f64>,
    residual_cohesion: Option<f64>,
    residual_friction: Option<f64>,
    dilation: Option<f64>,
}

/// The strengths (defaults from `[rock]`; residuals default to 0, the residual friction
/// angle to the friction angle), each reported if out of range.
fn strengths(problems: &mut Problems, t: &mut TableReader, rock: Option<&Rock>) -> Strengths {
    let ts = t
        .optional_quantity(problems, "tensile_strength", Dimension::PRESSURE)
        .or(rock.map(|r| r.tensile_strength));
    t.check_non_negative(problems, "tensile_strength", ts, "MPa");
    let c = t
        .optional_quantity(problems, "cohesion", Dimension::PRESSURE)
        .or(rock.map(|r| r.cohesion));
    t.check_non_negative(problems, "cohesion", c, "MPa");
    let phi = t
        .optional_quantity(problems, "friction_angle", Dimension::ANGLE)
        .or(rock.map(|r| r.friction_angle));
    t.check_angle_below_90(problems, "friction_angle", phi);
    let rts = residual(
        problems,
        t,
        "residual_tensile_strength",
        ts,
        "the tensile strength",
    );
    let rc = residual(problems, t, "residual_cohesion", c, "the cohesion");
    let rphi = t
        .optional_quantity(problems, "residual_friction_angle", Dimension::ANGLE)
        .or(phi);
    t.check_angle_below_90(problems, "residual_friction_angle", rphi);
    let dil = t
        .optional_quantity(problems, "dilation_angle", Dimension::ANGLE)
        .or(Some(0.0));
    t.check_angle_below_90(problems, "dilation_angle", dil);
    if let (Some(d), Some(r)) = (dil, rphi) {
        t.ensure(
            problems,
            d <= r,
            "dilation_angle",
            format!(
                "must not exceed the residual friction angle ({} > {}): slip would then create energy",
                format_in(d, "deg"),
                format_in(r, "deg")
            ),
        );
    }
    Strengths {
        tensile: ts,
        cohesion: c,
        friction: phi,
        residual_tensile: rts,
        residual_cohesion: rc,
        residual_friction: rphi,
        dilation: dil,
    }
}

/// A residual strength `k` (a pressure, default 0), not negative and not above the
/// `peak` strength (`what`, for the message).
fn residual(
    problems: &mut Problems,
    t: &mut TableReader,
    k: &'static str,
    peak: Option<f64>,
    what: &str,
) -> Option<f64> {
    let r = t
        .optional_quantity(problems, k, Dimension::PRESSURE)
        .or(Some(0.0));
    t.check_non_negative(problems, k, r, "MPa");
    if let (Some(r), Some(p)) = (r, peak) {
        t.ensure(
            problems,
            r <= p,
            k,
            format!(
                "must not exceed {what} ({} > {})",
                format_in(r, "MPa"),
                format_in(p, "MPa")
            ),
        );
    }
    r
}

/// The hydraulic apertures `[a0, a_res, a_max]`, positive with `a_res <= a0 <= a_max`.
fn apertures(problems: &mut Problems, t: &mut TableReader) -> Option<[f64; 3]> {
    let a0 = t.quantity(problems, "aperture_zero_stress", Dimension::LENGTH);
    let ares = t.quantity(problems, "aperture_residual", Dimension::LENGTH);
    let amax = t.quantity(problems, "aperture_max", Dimension::LENGTH);
    t.check_positive(problems, "aperture_zero_stress", a0, "um");
    t.check_positive(problems, "aperture_residual", ares, "um");
    t.check_positive(problems, "aperture_max", amax, "um");
    let mut ok = true;
    if let (Some(r), Some(z)) = (ares, a0) {
        if r > z {
            ok = false;
            problems.push(t.span_of("aperture_residual"), t.key_path("aperture_residual"), format!("a_res <= a0 <= a_max is required, but aperture_residual ({}) > aperture_zero_stress ({})", format_in(r, "um"), format_in(z, "um")));
        }
    }
    if let (Some(z), Some(m)) = (a0, amax) {
        if z > m {
            ok = false;
            problems.push(t.span_of("aperture_zero_stress"), t.key_path("aperture_zero_stress"), format!("a_res <= a0 <= a_max is required, but aperture_zero_stress ({}) > aperture_max ({})", format_in(z, "um"), format_in(m, "um")));
        }
    }
    let pos = |x: Option<f64>| x.filter(|v| *v > 0.0);
    let [a0, ares, amax] = [pos(a0), pos(ares), pos(amax)];
    ok.then_some([a0?, ares?, amax?])
}

/// The words of `growth`.
const GROWTH_WORDS: [(&str, GrowthCriterion); 2] = [
    ("strength", GrowthCriterion::Strength),
    ("toughness", GrowthCriterion::Toughness),
];

/// The growth criterion, resolved: `growth` as given, by default toughness when `rock`
/// has a fracture toughness and strength otherwise. Growth by toughness needs the
/// rock's toughness and refuses a fracture energy (`fracture_energy`, given when
/// `gf_given`): two growth laws. `None` when wrong (reported) or when it depends on a
/// `[rock]` that could not be read (reported there).
fn growth(
    problems: &mut Problems,
    t: &mut TableReader,
    rock: Option<&Rock>,
    gf_given: bool,
) -> Option<GrowthCriterion> {
    let written = if t.has("growth") {
        Some(t.optional_word(problems, "growth", &GROWTH_WORDS)?)
    } else {
        None
    };
    let has_k_ic = rock.map(|r| r.fracture_toughness.is_some());
    match written {
        Some(GrowthCriterion::Strength) => Some(GrowthCriterion::Strength),
        Some(GrowthCriterion::Toughness) => {
            if has_k_ic == Some(false) {
                problems.push(
                    t.span_of("growth"),
                    t.key_path("growth"),
                    "growth = \"toughness\" needs the rock's fracture toughness: give \
                     [rock] fracture_toughness (K_Ic, e.g. \"1.5 MPa m^0.5\"), or use \
                     growth = \"strength\"",
                );
            }
            if gf_given {
                problems.push(
                    t.span_of("growth"),
                    t.key_path("growth"),
                    "growth = \"toughness\" and fracture_energy (the softening law) are two \
                     growth laws for the same joints: choose one (leave fracture_energy out, \
                     or set growth = \"strength\" to keep the softening law)",
                );
            }
            (has_k_ic == Some(true) && !gf_given).then_some(GrowthCriterion::Toughness)
        }
        None => match has_k_ic? {
            false => Some(GrowthCriterion::Strength),
            true if gf_given => {
                problems.push(
                    t.span_of("fracture_energy"),
                    t.key_path("fracture_energy"),
                    "fracture_energy (the softening law) and growth by toughness (the \
                     default, [rock] fracture_toughness being given) are two growth laws for \
                     the same joints: choose one (leave fracture_energy out, or set growth = \
                     \"strength\" to keep the softening law)",
                );
                None
            }
            true => Some(GrowthCriterion::Toughness),
        },
    }
}

/// Read `[joints]`; strengths not given default to `rock`'s.
pub(super) fn joints(
    problems: &mut Problems,
    t: &mut TableReader,
    rock: Option<&Rock>,
) -> Option<Joints> {
    let calibrate = if t.has("calibrate") {
        t.optional_bool(problems, "calibrate")
    } else {
        Some(false)
    };
    let stiffness = joint_stiffness(problems, t, calibrate);
    let s = strengths(problems, t, rock);
    let gf = t.optional_quantity(problems, "fracture_energy", Dimension::ENERGY_PER_AREA);
    t.check_positive(problems, "fracture_energy", gf, "J/m2");
    let gf_given = t.has("fracture_energy");
    let growth = growth(problems, t, rock, gf_given);
    let apertures = apertures(problems, t);
    let crack_flow = if t.has("crack_flow") {
        t.optional_bool(problems, "crack_flow")
    } else {
        Some(true)
    };
    let nonneg = |x: Option<f64>| x.filter(|v| *v >= 0.0);
    let ang = |x: Option<f64>| x.filter(|v| (0.0..90.0).contains(&v.to_degrees()));
    let calibrate = calibrate?;
    // A given fracture energy must be valid; an absent one is None.
    let gf = if gf_given {
        Some(gf.filter(|v| *v > 0.0)?)
    } else {
        None
    };
    let stiffness = stiffness?;
    let [a0, ares, amax] = apertures?;
    let (ts, c) = (s.tensile, s.cohesion);
    Some(Joints {
        stiffness,
        calibrate,
        tensile_strength: nonneg(ts)?,
        cohesion: nonneg(c)?,
        friction_angle: ang(s.friction)?,
        residual_tensile_strength: nonneg(s.residual_tensile)
            .filter(|r| ts.is_none_or(|p| *r <= p))?,
        residual_cohesion: nonneg(s.residual_cohesion).filter(|r| c.is_none_or(|p| *r <= p))?,
        residual_friction_angle: ang(s.residual_friction)?,
        dilation_angle: ang(s.dilation)?,
        growth: growth?,
        fracture_energy: gf,
        aperture_zero_stress: a0,
        aperture_residual: ares,
        aperture_max: amax,
        crack_flow: crack_flow?,
    })
}
