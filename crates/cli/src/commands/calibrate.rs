//! `blockfrac calibrate [CASE] [--out DIR]`: the fictitious-joint calibration
//! (`blockfrac_sim::calibration`), and the block and joint properties every other command
//! uses ([`properties`]).
//!
//! A case with `joints.calibrate = true` is calibrated when it runs; the result is cached
//! under `$BLOCKFRAC_CACHE` (default `$XDG_CACHE_HOME/blockfrac`, else
//! `$HOME/.cache/blockfrac`, else the system's temporary folder), named by a hash of the
//! inputs that decide it (targets, joint law, stiffness ratios, sample, the calibration's
//! version): any change of those calibrates again.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use blockfrac_case::{Case, JointStiffnessSpec, MeshSpec};
use blockfrac_sim::calibration::{calibrate, Calibrated, Settings, Targets};
use blockfrac_sim::joint::JointParams;
use blockfrac_sim::mech::element::Elastic;
use blockfrac_sim::mech::JointStiffness;

use super::{joint_law, load_case, run_folder_named, write_text, CliError, Console};

/// Bump when the calibration's method changes: cached results of another version are not
/// reused.
const VERSION: u32 = 1;

/// The block and joint properties a run uses.
#[derive(Clone, Debug, PartialEq)]
pub struct Properties {
    /// The blocks' elasticity.
    pub elastic: Elastic,
    /// The joints' stiffness.
    pub joints: JointStiffness,
    /// The joints' tensile strength, Pa.
    pub tensile_strength: f64,
    /// Where they come from (for reports).
    pub source: String,
}

/// The calibration's targets of a case (`[rock]`).
fn targets(case: &Case) -> Targets {
    Targets {
        youngs_modulus: case.rock.youngs_modulus,
        poisson_ratio: case.rock.poisson_ratio,
        tensile_strength: case.rock.tensile_strength,
    }
}

/// The calibration's settings of a case: a sample meshed like the model (the built-in
/// generator's far-field edge and seed; for a Gmsh mesh a nominal 0.2 m edge and seed 1:
/// with the stiffness scaled by the block size, the result does not depend on the
/// edge), the case's stiffness ratios (default 3DEC's rule, 10 and 10), its joint law
/// with growth by strength only.
///
/// Growth by toughness is left out: the direct tension test matches the joints'
/// tensile strength, which with growth by toughness is the strength fractures start by
/// (away from any front), so it is calibrated by strength alone, as without a
/// toughness; the front estimate is calibrated on pre-cut pennies under pressure, not
/// on a sample a few blocks across in direct tension; and a case calibrates to the same
/// (cached) properties whatever its K_Ic.
fn settings(case: &Case) -> Settings {
    let (edge, seed) = match &case.mesh {
        MeshSpec::Builtin { far_edge, seed, .. } => (*far_edge, *seed),
        _ => (0.2, 1),
    };
    let joint = JointParams {
        toughness: None,
        ..joint_law(case, 1.0, 1.0, case.joints.tensile_strength)
    };
    let mut s = Settings::new(edge, seed, joint);
    if let Some(JointStiffnessSpec::Ratio { normal, shear }) = case.joints.stiffness {
        s.stiffness_ratios = (normal, shear);
    }
    s
}

/// FNV-1a, 64 bit: a hash that stays the same across Rust versions and platforms.
fn fnv1a(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The cache folder.
fn cache_dir() -> PathBuf {
    if let Some(d) = std::env::var_os("BLOCKFRAC_CACHE") {
        return PathBuf::from(d);
    }
    if let Some(d) = std::env::var_os("XDG_CACHE_HOME") {
        return PathBuf::from(d).join("blockfrac");
    }
    if let Some(h) = std::env::var_os("HOME") {
        return PathBuf::from(h).join(".cache").join("blockfrac");
    }
    std::env::temp_dir().join("blockfrac")
}

/// The properties of a case: calibrated (cached) when `joints.calibrate`, otherwise as
/// the case gives them (blocks from `[blocks]` or `[rock]`).
pub fn properties(case: &Case, out: &Console) -> Result<Properties, CliError> {
    if case.joints.calibrate {
        return calibrated(case, out);
    }
    let elastic = match case.blocks {
        Some(b) => Elastic {
            youngs_modulus: b.youngs_modulus,
            poisson_ratio: b.poisson_ratio,
        },
        None => Elastic {
            youngs_modulus: case.rock.youngs_modulus,
            poisson_ratio: case.rock.poisson_ratio,
        },
    };
    Ok(Properties {
        elastic,
        joints: given_stiffness(case)?,
        tensile_strength: case.joints.tensile_strength,
        source: "as given in the case".into(),
    })
}

/// The joints' stiffness as the case gives it (`[joints]`, when not calibrated): in
/// Pa/m, or as ratios of `(K + 4G/3) / h` of `[rock]`. An input error when none is
/// given.
pub fn given_stiffness(case: &Case) -> Result<JointStiffness, CliError> {
    match case.joints.stiffness {
        Some(JointStiffnessSpec::Absolute { normal, shear }) => Ok(JointStiffness::Uniform {
            kn: normal,
            ks: shear,
        }),
        Some(JointStiffnessSpec::Ratio { normal, shear }) => Ok(JointStiffness::Scaled {
            kn_ratio: normal,
            ks_ratio: shear,
            modulus: case.rock.p_wave_modulus(),
        }),
        None => Err(CliError::Input(
            "[joints] normal_stiffness: no joint stiffness given, and calibrate = false".into(),
        )),
    }
}

/// The calibrated properties of a case, from the cache or calibrated now (and cached).
fn calibrated(case: &Case, out: &Console) -> Result<Properties, CliError> {
    let t = targets(case);
    let s = settings(case);
    let key = format!("v{VERSION} {t:?} {s:?}");
    let path = cache_dir().join(format!("calibration-{:016x}.toml", fnv1a(&key)));
    if let Some(p) = read_fragment(&path, case) {
        out.say(format!("calibration: cached result {}", path.display()));
        return Ok(p);
    }
    out.say(format!(
        "calibration: virtual laboratory tests for E = {:.2} GPa, nu = {:.3}, T = {:.2} MPa ...",
        t.youngs_modulus / 1e9,
        t.poisson_ratio,
        t.tensile_strength / 1e6
    ));
    let c = calibrate(t, &s).map_err(|e| CliError::Failed(e.to_string()))?;
    out.say(summary_line(&c));
    let dir = cache_dir();
    if std::fs::create_dir_all(&dir).is_ok() {
        // A cache that cannot be written only costs a calibration next time.
        if write_text(&path, &fragment(case, &c)).is_err() {
            out.say(format!("calibration: could not cache in {}", dir.display()));
        }
    }
    Ok(properties_of(
        &c,
        format!("calibrated now (cached as {})", path.display()),
    ))
}

fn properties_of(c: &Calibrated, source: String) -> Properties {
    Properties {
        elastic: c.blocks,
        joints: c.joints(),
        tensile_strength: c.joint_tensile_strength,
        source,
    }
}

/// A cached fragment, if present and readable.
fn read_fragment(path: &Path, case: &Case) -> Option<Properties> {
    let text = std::fs::read_to_string(path).ok()?;
    let t: toml::Table = text.parse().ok()?;
    let num = |table: &str, k: &str| t.get(table)?.get(k)?.as_float();
    Some(Properties {
        elastic: Elastic {
            youngs_modulus: num("blocks", "youngs_modulus")?,
            poisson_ratio: num("blocks", "poisson_ratio")?,
        },
        joints: JointStiffness::Scaled {
            kn_ratio: num("joints", "normal_stiffness_ratio")?,
            ks_ratio: num("joints", "shear_stiffness_ratio")?,
            modulus: case.rock.p_wave_modulus(),
        },
        tensile_strength: num("joints", "tensile_strength")?,
        source: format!("calibration cached in {}", path.display()),
    })
}

fn summary_line(c: &Calibrated) -> String {
    let (e, nu, t) = c.achieved();
    format!(
        "calibration: E {:.3} GPa, nu {:.4}, T {:.3} MPa achieved (targets {:.3}, {:.4}, {:.3}) \
         in {} + {} iterations, {:.1} s; blocks E_b {:.3} GPa, nu_b {:.4}; joint T_j {:.3} MPa",
        e / 1e9,
        nu,
        t / 1e6,
        c.targets.youngs_modulus / 1e9,
        c.targets.poisson_ratio,
        c.targets.tensile_strength / 1e6,
        c.elastic.len(),
        c.strength.len(),
        c.seconds,
        c.blocks.youngs_modulus / 1e9,
        c.blocks.poisson_ratio,
        c.joint_tensile_strength / 1e6
    )
}

/// The calibrated parameters as a case-file fragment (bare SI numbers, full precision,
/// with the values in common units in comments).
pub fn fragment(case: &Case, c: &Calibrated) -> String {
    let (e, nu, t) = c.achieved();
    let sample = settings(case).sample;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# blockfrac calibration (version {VERSION}) of \"{}\"\n\
         # targets E = {:.4} GPa, nu = {:.4}, T = {:.4} MPa; achieved {:.4} GPa, {:.4}, {:.4} MPa\n\
         # sample: a cube of {} blocks ({} edges of {} m a side, seed {}); {:.1} s\n\
         # Paste into the case (replacing the stiffness keys of [joints]).",
        case.title,
        c.targets.youngs_modulus / 1e9,
        c.targets.poisson_ratio,
        c.targets.tensile_strength / 1e6,
        e / 1e9,
        nu,
        t / 1e6,
        c.sample_blocks,
        sample.cells,
        sample.edge,
        sample.seed,
        c.seconds
    );
    let _ = writeln!(
        s,
        "\n[blocks]\nyoungs_modulus = {:e}   # {:.4} GPa\npoisson_ratio = {:e}",
        c.blocks.youngs_modulus,
        c.blocks.youngs_modulus / 1e9,
        c.blocks.poisson_ratio
    );
    let _ = writeln!(
        s,
        "\n[joints]\ncalibrate = false\n\
         normal_stiffness_ratio = {:e}   # kn = ratio (K + 4G/3) / h, K + 4G/3 = {:.4} GPa\n\
         shear_stiffness_ratio = {:e}\n\
         tensile_strength = {:e}   # {:.4} MPa",
        c.stiffness_ratios.0,
        c.stiffness_modulus / 1e9,
        c.stiffness_ratios.1,
        c.joint_tensile_strength,
        c.joint_tensile_strength / 1e6
    );
    s
}

/// The Markdown report of a calibration.
fn report(case: &Case, c: &Calibrated, s: &Settings) -> String {
    let (e, nu, t) = c.achieved();
    let tg = &c.targets;
    let mut r = String::new();
    let _ = writeln!(
        r,
        "# Calibration of the fictitious joints: {}\n",
        case.title
    );
    let _ = writeln!(
        r,
        "Virtual laboratory tests on a cube of {} blocks ({} edges of {} m a side, mesh seed \
         {}; the model's generator and far-field edge). {:.1} s.\n",
        c.sample_blocks, s.sample.cells, s.sample.edge, s.sample.seed, c.seconds
    );
    let _ = writeln!(r, "| quantity | target | achieved | error | tolerance |");
    let _ = writeln!(r, "| --- | --- | --- | --- | --- |");
    let row = |r: &mut String, q: &str, a: f64, b: f64, scale: f64, tol: f64| {
        let _ = writeln!(
            r,
            "| {q} | {:.4} | {:.4} | {:.3} % | {:.1} % |",
            a / scale,
            b / scale,
            100.0 * (b / a - 1.0).abs(),
            100.0 * tol
        );
    };
    row(
        &mut r,
        "E, GPa",
        tg.youngs_modulus,
        e,
        1e9,
        s.elastic_tolerance,
    );
    row(&mut r, "nu", tg.poisson_ratio, nu, 1.0, s.elastic_tolerance);
    row(
        &mut r,
        "T, MPa",
        tg.tensile_strength,
        t,
        1e6,
        s.strength_tolerance,
    );
    let _ = writeln!(
        r,
        "\nThe tension test's load steps are {:.1} % of the first-break load: T is resolved to \
         that step.\n",
        100.0 * s.tension.step
    );
    let _ = writeln!(r, "## Calibrated parameters\n");
    let _ = writeln!(
        r,
        "- blocks: E_b = {:.4} GPa, nu_b = {:.4} (the rock: {:.4} GPa, {:.4})\n\
         - joints: kn = {} (K + 4G/3) / h, ks = {} (K + 4G/3) / h with K + 4G/3 = {:.3} GPa \
         and h the local block size (at h = {} m: kn = {:.1} GPa/m, ks = {:.1} GPa/m)\n\
         - joint tensile strength T_j = {:.4} MPa (target rock T = {:.4} MPa)\n\
         - joint cohesion {:.3} MPa and friction {:.1} deg as the case gives them (not \
         calibrated: see the method)\n",
        c.blocks.youngs_modulus / 1e9,
        c.blocks.poisson_ratio,
        tg.youngs_modulus / 1e9,
        tg.poisson_ratio,
        c.stiffness_ratios.0,
        c.stiffness_ratios.1,
        c.stiffness_modulus / 1e9,
        s.sample.edge,
        c.stiffness_ratios.0 * c.stiffness_modulus / s.sample.edge / 1e9,
        c.stiffness_ratios.1 * c.stiffness_modulus / s.sample.edge / 1e9,
        c.joint_tensile_strength / 1e6,
        tg.tensile_strength / 1e6,
        s.joint.cohesion / 1e6,
        s.joint.friction_angle.to_degrees()
    );
    let _ = writeln!(r, "## Iterations\n");
    let _ = writeln!(
        r,
        "Rule of thumb (blocks = the rock, joints at the stiffness above): E_m = {:.4} GPa \
         ({:+.2} %), nu_m = {:.4}.\nClosed-form start (effective joint spacing): E_b = {:.4} \
         GPa, nu_b = {:.4}.\n",
        c.uncalibrated.0 / 1e9,
        100.0 * (c.uncalibrated.0 / tg.youngs_modulus - 1.0),
        c.uncalibrated.1,
        c.closed_form.youngs_modulus / 1e9,
        c.closed_form.poisson_ratio
    );
    let _ = writeln!(
        r,
        "| # | E_b, GPa | nu_b | E achieved, GPa | nu achieved | CG its |"
    );
    let _ = writeln!(r, "| --- | --- | --- | --- | --- | --- |");
    for (i, it) in c.elastic.iter().enumerate() {
        let _ = writeln!(
            r,
            "| {} | {:.4} | {:.4} | {:.4} | {:.4} | {} |",
            i + 1,
            it.blocks.youngs_modulus / 1e9,
            it.blocks.poisson_ratio,
            it.achieved.0 / 1e9,
            it.achieved.1,
            it.cg_iterations
        );
    }
    let _ = writeln!(
        r,
        "\n| # | T_j, MPa | first break, MPa | T achieved, MPa | joints broken (tension, shear) | solves | failure |"
    );
    let _ = writeln!(r, "| --- | --- | --- | --- | --- | --- | --- |");
    for (i, it) in c.strength.iter().enumerate() {
        let _ = writeln!(
            r,
            "| {} | {:.4} | {:.4} | {:.4} | {:?} | {} | {} |",
            i + 1,
            it.joint_strength / 1e6,
            it.test.first_break / 1e6,
            it.test.strength / 1e6,
            it.test.broken,
            it.test.solves,
            it.test.failure
        );
    }
    let _ = writeln!(r, "\n## Method\n\n{}", METHOD);
    r
}

/// The method, for the report (the same text as `blockfrac_sim::calibration`'s docs, in
/// short).
const METHOD: &str = "Every block face is a fictitious joint, and every joint adds its \
opening and slip to the blocks' strain, so blocks with the rock's own E and nu make an \
assembly that is too soft: 1/E_m = 1/E_b + 1/(kn s) for a joint family of spacing s \
(3DEC manual). 3DEC's rule of thumb kn = ks = 10 (K + 4G/3)/h makes the joints' \
compliance about a tenth of the blocks' per block, and the irregular mesh has joints in \
every orientation, about two crossings per block length along any line: the assembly \
comes out some 13 % too soft (the rule-of-thumb line above). Stiffer joints shrink the \
error but never remove it.\n\nThe calibration keeps the joint stiffness proportional to \
the local block size (kn_j = ratio (K + 4G/3) / h_j, so the assembly's moduli do not depend \
on the block size) and makes the blocks stiffer instead, so that blocks plus joints equal \
the rock: two targets (E, nu), two unknowns (E_b, nu_b). It starts from the closed-form \
effective-spacing estimate (1/E_b = 1/E - c_zz, nu_b/E_b = nu/E + c_xz, sums over the \
sample's joints) and iterates with Broyden's secant method in the compliance variables \
(1/E_b, nu_b/E_b) on virtual uniaxial compressions. Then the joint tensile strength: a \
load-controlled direct tension test (the break-and-resolve loop at every load step; the \
strength is the last load carried in equilibrium) gives the apparent T, and a secant \
iteration on T_j (first through the origin: a brittle stress criterion scales with T_j) \
makes it the target. Joints break before the rock would, at stress concentrations between \
irregular blocks, so T_j comes out above T.\n\nNot calibrated: the joint cohesion and \
friction. The compression and triaxial tests that would fix them need the Coulomb slip of \
broken closed joints, which the break-and-resolve loop does not iterate yet.";

/// The stress-strain curves of the calibrated sample (tension positive): the uniaxial
/// compression (linear, intact) and the direct tension up to its strength, against the
/// target rock's line `sigma = E eps`.
fn plot_curves(path: &Path, cal: &Calibrated) -> Result<(), CliError> {
    use blockfrac_report::{line_chart, Axes, Marker, Series, SeriesStyle};
    let (e, _, t) = cal.achieved();
    let me = |pts: &[(f64, f64)]| -> Vec<(f64, f64)> {
        pts.iter().map(|(x, y)| (x * 1e6, y / 1e6)).collect()
    };
    let compression = me(&[(0.0, 0.0), (-10e6 / e, -10e6)]);
    let tension = cal
        .strength
        .last()
        .map_or_else(Vec::new, |s| me(&s.test.curve));
    let e_rock = cal.targets.youngs_modulus;
    let lo = -10e6 / e_rock;
    let hi = 1.1 * cal.targets.tensile_strength / e_rock;
    let rock = me(&[(lo, lo * e_rock), (hi, hi * e_rock)]);
    let peak = tension.last().copied().unwrap_or((0.0, 0.0));
    let axes = Axes::new(
        "Virtual laboratory: calibrated blocks and joints",
        "axial strain, 1e-6 (tension positive)",
        "axial stress, MPa (tension positive)",
    );
    line_chart(
        path,
        &axes,
        &[
            Series::new("target rock, sigma = E eps", &rock, SeriesStyle::dashed(7)),
            Series::new("uniaxial compression", &compression, SeriesStyle::line(1)),
            Series::new(
                "direct tension (load steps)",
                &tension,
                SeriesStyle::points(2),
            ),
        ],
        &[Marker {
            label: &format!("T = {:.2} MPa", t / 1e6),
            x: peak.0,
            y: peak.1,
        }],
    )
    .map_err(|e| CliError::Failed(e.to_string()))
}

/// `blockfrac calibrate`: calibrate a case and write the fragment, the report and the
/// stress-strain curves.
pub fn run(
    case: Option<&Path>,
    out_dir: Option<&Path>,
    force: bool,
    out: &Console,
) -> Result<(), CliError> {
    let c = load_case(case)?;
    let dir = run_folder_named(case, out_dir, force, "-calibration")?;
    let t = targets(&c);
    let s = settings(&c);
    out.say(format!(
        "calibration: sample of {} edges of {} m a side, seed {}; stiffness ratios {} and {}",
        s.sample.cells, s.sample.edge, s.sample.seed, s.stiffness_ratios.0, s.stiffness_ratios.1
    ));
    let cal = calibrate(t, &s).map_err(|e| CliError::Failed(e.to_string()))?;
    out.say(summary_line(&cal));
    write_text(&dir.join("calibration.toml"), &fragment(&c, &cal))?;
    write_text(&dir.join("report.md"), &report(&c, &cal, &s))?;
    let mut csv = String::from("test,strain,stress_pa\n");
    let (e, _, _) = cal.achieved();
    for sigma in [0.0, 10e6] {
        let _ = writeln!(csv, "uniaxial_compression,{:e},{:e}", sigma / e, sigma);
    }
    if let Some(last) = cal.strength.last() {
        for (eps, sigma) in &last.test.curve {
            let _ = writeln!(csv, "direct_tension,{eps:e},{sigma:e}");
        }
    }
    write_text(&dir.join("stress_strain.csv"), &csv)?;
    plot_curves(&dir.join("stress_strain.png"), &cal)?;
    out.say(format!(
        "wrote {}/calibration.toml, report.md, stress_strain.csv, stress_strain.png",
        dir.display()
    ));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::commands::tests::reference_with;

    /// The calibration's joints break by strength alone, so a toughness neither changes
    /// the calibration nor its cache key.
    #[test]
    fn the_calibration_grows_by_strength_whatever_the_toughness() {
        let r = reference_with(None, "");
        let c = reference_with(Some("1.5 MPa m^0.5"), "");
        assert!(joint_law(&c, 1.0, 1.0, 5e6).toughness.is_some());
        let s = settings(&c);
        assert_eq!(s.joint.toughness, None);
        assert_eq!(s, settings(&r));
        assert_eq!(format!("{s:?}"), format!("{:?}", settings(&r)));
    }
}
