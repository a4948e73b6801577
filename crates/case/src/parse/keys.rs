//! The keys each table of a case file accepts, in the order of the case-file reference.
//!
//! These lists are the parser's allow-lists: a [`super::reader::TableReader`] reads only
//! keys its table lists and reports every other key as unknown (or, for a key in
//! [`TableKeys::removed`], as removed, with the reason). [`dotted_paths`] flattens them
//! into `crate::schema_keys`.

use std::sync::OnceLock;

use super::values::join_key;

/// One key of a table: a value, or a sub-table (or array of tables) with its own keys.
pub(super) struct Key {
    /// The key as written in the case file.
    pub(super) name: &'static str,
    /// The keys of the sub-table, when the key is a table or an array of tables.
    pub(super) table: Option<&'static TableKeys>,
}

/// The keys a table accepts, and those it refuses with a reason.
pub(super) struct TableKeys {
    /// The accepted keys, in the order of the case-file reference (and of the
    /// "known keys" list in an unknown-key message).
    pub(super) keys: &'static [Key],
    /// Keys that were accepted once and are now refused: (key, why).
    pub(super) removed: &'static [(&'static str, &'static str)],
}

impl TableKeys {
    /// Whether `name` is an accepted key.
    pub(super) fn accepts(&self, name: &str) -> bool {
        self.keys.iter().any(|k| k.name == name)
    }

    /// The accepted keys' names, in order.
    pub(super) fn names(&self) -> Vec<&'static str> {
        self.keys.iter().map(|k| k.name).collect()
    }

    /// The keys of the sub-table `name`, if it is one.
    pub(super) fn sub_table(&self, name: &str) -> Option<&'static TableKeys> {
        self.keys.iter().find(|k| k.name == name)?.table
    }

    /// Why the removed key `name` is refused, if it is one.
    pub(super) fn removal_reason(&self, name: &str) -> Option<&'static str> {
        self.removed
            .iter()
            .find(|(k, _)| *k == name)
            .map(|(_, r)| *r)
    }
}

const fn value(name: &'static str) -> Key {
    Key { name, table: None }
}

const fn table(name: &'static str, keys: &'static TableKeys) -> Key {
    Key {
        name,
        table: Some(keys),
    }
}

const fn plain(keys: &'static [Key]) -> TableKeys {
    TableKeys { keys, removed: &[] }
}

/// The top level of a case file.
pub(super) const CASE: TableKeys = plain(&[
    value("title"),
    table("geometry", &GEOMETRY),
    table("mesh", &MESH),
    table("rock", &ROCK),
    table("blocks", &BLOCKS),
    table("joints", &JOINTS),
    table("stress", &STRESS),
    table("fluid", &FLUID),
    table("wellbore", &WELLBORE),
    table("schedule", &STAGE),
    table("boundary", &BOUNDARY),
    table("solver", &SOLVER),
    table("output", &OUTPUT),
]);

const GEOMETRY: TableKeys = plain(&[
    value("size"),
    value("borehole_diameter"),
    value("axis"),
    value("open_hole"),
]);

/// The built-in generator's keys of `[mesh]`, refused together with `file`.
pub(super) const GENERATOR_KEYS: [&str; 5] = [
    "far_edge",
    "wall_edge",
    "grading_distance",
    "seed",
    "plane_normal",
];

const MESH: TableKeys = plain(&[
    value("file"),
    value(GENERATOR_KEYS[0]),
    value(GENERATOR_KEYS[1]),
    value(GENERATOR_KEYS[2]),
    value(GENERATOR_KEYS[3]),
    value(GENERATOR_KEYS[4]),
]);

const ROCK: TableKeys = plain(&[
    value("youngs_modulus"),
    value("poisson_ratio"),
    value("density"),
    value("tensile_strength"),
    value("cohesion"),
    value("friction_angle"),
    value("fracture_toughness"),
]);

const BLOCKS: TableKeys = plain(&[value("youngs_modulus"), value("poisson_ratio")]);

const JOINTS: TableKeys = plain(&[
    value("calibrate"),
    value("normal_stiffness"),
    value("shear_stiffness"),
    value("normal_stiffness_ratio"),
    value("shear_stiffness_ratio"),
    value("tensile_strength"),
    value("cohesion"),
    value("friction_angle"),
    value("residual_tensile_strength"),
    value("residual_cohesion"),
    value("residual_friction_angle"),
    value("dilation_angle"),
    value("growth"),
    value("fracture_energy"),
    value("aperture_zero_stress"),
    value("aperture_residual"),
    value("aperture_max"),
    value("crack_flow"),
]);

/// The keys of the Andersonian form of `[stress]`.
pub(super) const ANDERSONIAN_KEYS: [&str; 4] = ["sigma_v", "sigma_H", "sigma_h", "azimuth"];
/// The keys of the principal form of `[stress]`.
pub(super) const PRINCIPAL_KEYS: [&str; 2] = ["principal", "rotation"];

const STRESS: TableKeys = plain(&[
    value(ANDERSONIAN_KEYS[0]),
    value(ANDERSONIAN_KEYS[1]),
    value(ANDERSONIAN_KEYS[2]),
    value(ANDERSONIAN_KEYS[3]),
    value(PRINCIPAL_KEYS[0]),
    value(PRINCIPAL_KEYS[1]),
    value("pore_pressure"),
]);

const FLUID: TableKeys = plain(&[
    value("viscosity"),
    value("bulk_modulus"),
    value("density"),
    value("leak_off_coefficient"),
]);

const WELLBORE: TableKeys = plain(&[value("system_volume"), value("initial_pressure")]);

/// One `[[schedule]]` stage.
const STAGE: TableKeys = plain(&[
    value("name"),
    value("duration"),
    value("rate"),
    value("pressure"),
]);

const BOUNDARY: TableKeys = plain(&[
    value("mechanical"),
    value("flow"),
    table("xmin", &FACE),
    table("xmax", &FACE),
    table("ymin", &FACE),
    table("ymax", &FACE),
    table("zmin", &FACE),
    table("zmax", &FACE),
]);

/// One face of `[boundary]`, e.g. `[boundary.zmin]`.
const FACE: TableKeys = plain(&[value("mechanical"), value("flow")]);

const SOLVER: TableKeys = TableKeys {
    keys: &[
        value("mechanics"),
        value("tolerance"),
        value("max_iterations"),
        value("threads"),
        value("pressure_step"),
    ],
    removed: &[(
        "coulomb_slip",
        "the experimental Coulomb slip iteration was removed: it ran away on propagating \
         fractures; closed broken joints stick (delete the key)",
    )],
};

const OUTPUT: TableKeys = plain(&[
    value("vtu_times"),
    value("vtu_interval"),
    value("timeseries_interval"),
]);

/// Every accepted key as a dotted path (`geometry.size`, `schedule.rate`,
/// `boundary.zmin.flow`), in the order of the lists above; sub-tables are not listed
/// themselves, only their keys.
pub(crate) fn dotted_paths() -> &'static [String] {
    static PATHS: OnceLock<Vec<String>> = OnceLock::new();
    PATHS.get_or_init(|| {
        let mut out = Vec::new();
        push_paths(&CASE, "", &mut out);
        out
    })
}

fn push_paths(table: &TableKeys, prefix: &str, out: &mut Vec<String>) {
    for key in table.keys {
        let path = join_key(prefix, key.name);
        match key.table {
            Some(sub) => push_paths(sub, &path, out),
            None => out.push(path),
        }
    }
}
