//! `[fluid]`, `[wellbore]` and the `[[schedule]]` stages: what is injected, into what,
//! and how.

use toml::de::DeValue;

use super::problems::Problems;
use super::reader::TableReader;
use super::values::{array, kind_of};
use crate::schema::{Fluid, ScheduleStage, StageControl, Stress, Wellbore};
use crate::units::Dimension;

/// Read `[fluid]` (density default 1000 kg/m3, leak-off coefficient default 0).
pub(super) fn fluid(problems: &mut Problems, t: &mut TableReader) -> Option<Fluid> {
    let mu = t.quantity(problems, "viscosity", Dimension::VISCOSITY);
    t.check_positive(problems, "viscosity", mu, "cP");
    let kf = t.quantity(problems, "bulk_modulus", Dimension::PRESSURE);
    t.check_positive(problems, "bulk_modulus", kf, "GPa");
    let rho = t
        .optional_quantity(problems, "density", Dimension::DENSITY)
        .or(Some(1000.0));
    t.check_positive(problems, "density", rho, "kg/m3");
    let c_l = t
        .optional_quantity(
            problems,
            "leak_off_coefficient",
            Dimension::LEAK_OFF_COEFFICIENT,
        )
        .or(Some(0.0));
    t.check_non_negative(problems, "leak_off_coefficient", c_l, "m/s^0.5");
    let pos = |x: Option<f64>| x.filter(|v| *v > 0.0);
    Some(Fluid {
        viscosity: pos(mu)?,
        bulk_modulus: pos(kf)?,
        density: pos(rho)?,
        leak_off_coefficient: c_l.filter(|v| *v >= 0.0)?,
    })
}

/// Read `[wellbore]`; the initial pressure defaults to the pore pressure of `stress`.
pub(super) fn wellbore(
    problems: &mut Problems,
    t: &mut TableReader,
    stress: Option<&Stress>,
) -> Option<Wellbore> {
    let v = t.quantity(problems, "system_volume", Dimension::VOLUME);
    t.check_positive(problems, "system_volume", v, "m3");
    let p = match t.optional_quantity(problems, "initial_pressure", Dimension::PRESSURE) {
        Some(p) => Some(p),
        None if t.has("initial_pressure") => None,
        None => stress.map(|s| s.pore_pressure),
    };
    t.check_non_negative(problems, "initial_pressure", p, "MPa");
    Some(Wellbore {
        system_volume: v.filter(|x| *x > 0.0)?,
        initial_pressure: p.filter(|x| *x >= 0.0)?,
    })
}

/// Read the `[[schedule]]` array of the top level `top`: at least one stage.
pub(super) fn schedule(
    problems: &mut Problems,
    top: &mut TableReader,
) -> Option<Vec<ScheduleStage>> {
    let stage_keys = top.sub_table_keys("schedule");
    let Some(v) = top.get("schedule") else {
        problems.push(None, "schedule", "missing the injection schedule: add at least one [[schedule]] stage with a duration and a rate or a pressure");
        return None;
    };
    let a = array(problems, "schedule", v, None)?;
    if a.is_empty() {
        problems.push(
            Some(v.span()),
            "schedule",
            "the schedule is empty: add at least one [[schedule]] stage",
        );
        return None;
    }
    let mut stages = Vec::new();
    let mut ok = true;
    for (i, item) in a.iter().enumerate() {
        let path = format!("schedule[{i}]");
        let DeValue::Table(map) = item.get_ref() else {
            problems.push(
                Some(item.span()),
                path,
                format!("expected a stage table, found {}", kind_of(item.get_ref())),
            );
            ok = false;
            continue;
        };
        let mut t = TableReader::new(path, map, Some(item.span()), stage_keys);
        let stage = stage(problems, &mut t);
        t.reject_unknown_keys(problems);
        match stage {
            Some(s) => stages.push(s),
            None => ok = false,
        }
    }
    ok.then_some(stages)
}

/// One stage: an optional name, a duration and either a rate or a pressure.
fn stage(problems: &mut Problems, t: &mut TableReader) -> Option<ScheduleStage> {
    let name_given = t.has("name");
    let name = t.optional_str(problems, "name").map(str::to_string);
    let d = t.quantity(problems, "duration", Dimension::TIME);
    t.check_positive(problems, "duration", d, "s");
    let has_rate = t.has("rate");
    let has_p = t.has("pressure");
    let control = match (has_rate, has_p) {
        (true, true) => {
            problems.push(
                t.span_of("pressure"),
                t.key_path("pressure"),
                "a stage prescribes either a rate or a pressure, not both",
            );
            None
        }
        (false, false) => {
            problems.push(t.span.clone(), t.key_path("rate"), "missing: a stage needs a rate (e.g. \"0.5 L/s\", 0 for shut-in) or a pressure (e.g. \"30 MPa\")");
            None
        }
        (true, false) => t
            .optional_quantity(problems, "rate", Dimension::VOLUME_RATE)
            .map(StageControl::Rate),
        (false, true) => {
            let p = t.optional_quantity(problems, "pressure", Dimension::PRESSURE);
            t.check_non_negative(problems, "pressure", p, "MPa");
            p.filter(|p| *p >= 0.0).map(StageControl::Pressure)
        }
    };
    if name_given && name.is_none() {
        return None;
    }
    Some(ScheduleStage {
        name,
        duration: d.filter(|d| *d > 0.0)?,
        control: control?,
    })
}
