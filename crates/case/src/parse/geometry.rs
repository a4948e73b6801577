//! `[geometry]` (the box, the borehole, the open-hole interval) and `[mesh]` (a Gmsh
//! file or the built-in generator's settings).

use std::io::{BufRead, BufReader, Read};
use std::path::Path;

use super::keys::GENERATOR_KEYS;
use super::problems::Problems;
use super::reader::TableReader;
use super::values::{array, format_in, quantity, unit_vector, vec3};
use crate::schema::{Geometry, MeshSpec};
use crate::units::Dimension;

/// Read `[geometry]`.
pub(super) fn geometry(problems: &mut Problems, t: &mut TableReader) -> Option<Geometry> {
    let size = box_size(problems, t);
    let d = t.quantity(problems, "borehole_diameter", Dimension::LENGTH);
    t.check_positive(problems, "borehole_diameter", d, "m");
    let d = d.filter(|d| *d > 0.0);
    if let (Some(d), Some(s)) = (d, size) {
        t.ensure(
            problems,
            d < s[0].min(s[1]),
            "borehole_diameter",
            format!(
                "the borehole ({}) does not fit in the box ({} x {} across the well)",
                format_in(d, "m"),
                format_in(s[0], "m"),
                format_in(s[1], "m")
            ),
        );
    }
    let axis = match t.get("axis") {
        Some(v) => {
            let key = t.key_path("axis");
            vec3(problems, &key, v, Dimension::DIMENSIONLESS)
                .and_then(|a| unit_vector(problems, &key, Some(v.span()), a))
        }
        None => Some([0.0, 0.0, 1.0]),
    };
    let open_hole = open_hole(problems, t, size);
    Some(Geometry {
        size: size?,
        borehole_diameter: d?,
        axis: axis?,
        open_hole: open_hole?,
    })
}

/// `size`: three positive lengths.
fn box_size(problems: &mut Problems, t: &mut TableReader) -> Option<[f64; 3]> {
    const EXPECTED: &str = "three lengths [Lx, Ly, Lz], e.g. [\"5 m\", \"5 m\", \"3 m\"]";
    let v = t.get_required(problems, "size", EXPECTED)?;
    let key = t.key_path("size");
    let s = vec3(problems, &key, v, Dimension::LENGTH);
    if let Some(s) = s {
        for (i, x) in s.iter().enumerate() {
            if *x <= 0.0 {
                let item = array(problems, &key, v, Some(3)).map(|a| a[i].span());
                problems.push(
                    item,
                    format!("{key}[{i}]"),
                    format!("box edges must be positive, found {}", format_in(*x, "m")),
                );
            }
        }
    }
    s.filter(|s| s.iter().all(|x| *x > 0.0))
}

/// `open_hole`: the interval `[s0, s1]`, upward and inside the box's axial extent.
fn open_hole(
    problems: &mut Problems,
    t: &mut TableReader,
    size: Option<[f64; 3]>,
) -> Option<[f64; 2]> {
    const EXPECTED: &str =
        "the pressurised interval [s0, s1] along the well, e.g. [\"1 m\", \"2 m\"]";
    let v = t.get_required(problems, "open_hole", EXPECTED)?;
    let key = t.key_path("open_hole");
    let a = array(problems, &key, v, Some(2));
    let vals = a.map(|a| {
        [
            quantity(problems, &format!("{key}[0]"), &a[0], Dimension::LENGTH),
            quantity(problems, &format!("{key}[1]"), &a[1], Dimension::LENGTH),
        ]
    });
    let Some([Some(s0), Some(s1)]) = vals else {
        return None;
    };
    let mut ok = true;
    if s0 >= s1 {
        problems.push(
            Some(v.span()),
            key.clone(),
            format!(
                "the interval must run upward, s0 < s1; found [{}, {}]",
                format_in(s0, "m"),
                format_in(s1, "m")
            ),
        );
        ok = false;
    }
    if let Some(s) = size {
        if s0 < 0.0 || s1 > s[2] {
            problems.push(
                Some(v.span()),
                key.clone(),
                format!(
                    "the interval [{}, {}] lies outside the model, whose axial extent is [0, {}]",
                    format_in(s0, "m"),
                    format_in(s1, "m"),
                    format_in(s[2], "m")
                ),
            );
            ok = false;
        }
    }
    ok.then_some([s0, s1])
}

/// Read `[mesh]`: a Gmsh file (`file`, resolved against `base_dir`) or the generator's
/// keys, not both.
pub(super) fn mesh(
    problems: &mut Problems,
    t: &mut TableReader,
    base_dir: &Path,
    geometry: Option<&Geometry>,
) -> Option<MeshSpec> {
    if let Some(file) = t.optional_str(problems, "file") {
        let given: Vec<&str> = GENERATOR_KEYS.into_iter().filter(|k| t.has(k)).collect();
        if let Some(first) = given.first() {
            problems.push(
                t.span_of(first),
                t.key_path(first),
                format!(
                    "the generator's keys ({}) are not allowed together with mesh.file: give either a Gmsh file or the generator's keys",
                    given.join(", ")
                ),
            );
        }
        return gmsh_file(problems, t, &base_dir.join(file));
    }
    if t.has("file") {
        // Wrong type: already reported by optional_str. Mark the generator keys as read.
        for k in GENERATOR_KEYS {
            t.has(k);
        }
        return None;
    }
    generator(problems, t, geometry)
}

/// `file`: an existing file whose first line is `$MeshFormat`.
fn gmsh_file(problems: &mut Problems, t: &TableReader, path: &Path) -> Option<MeshSpec> {
    let fspan = t.span_of("file");
    let fkey = t.key_path("file");
    let f = match std::fs::File::open(path) {
        Ok(f) => f,
        Err(e) => {
            problems.push(
                fspan,
                fkey,
                format!("cannot open the mesh file {}: {e}", path.display()),
            );
            return None;
        }
    };
    let mut first = String::new();
    match BufReader::new(f.take(256)).read_line(&mut first) {
        Ok(_) if first.trim_end().starts_with("$MeshFormat") => {
            Some(MeshSpec::Gmsh(path.to_path_buf()))
        }
        Ok(_) => {
            problems.push(
                fspan,
                fkey,
                format!(
                    "{} is not a Gmsh MSH file (its first line is not $MeshFormat)",
                    path.display()
                ),
            );
            None
        }
        Err(e) => {
            problems.push(
                fspan,
                fkey,
                format!("cannot read the mesh file {}: {e}", path.display()),
            );
            None
        }
    }
}

/// The built-in generator's keys.
fn generator(
    problems: &mut Problems,
    t: &mut TableReader,
    geometry: Option<&Geometry>,
) -> Option<MeshSpec> {
    let far = t.quantity(problems, "far_edge", Dimension::LENGTH);
    let wall = t.quantity(problems, "wall_edge", Dimension::LENGTH);
    let grading = t
        .optional_quantity(problems, "grading_distance", Dimension::LENGTH)
        .or(Some(
            blockfrac_mesh::generate::BoreholeBox::paper().grading_distance,
        ));
    t.check_positive(problems, "far_edge", far, "m");
    t.check_positive(problems, "wall_edge", wall, "m");
    t.check_non_negative(problems, "grading_distance", grading, "m");
    let far = far.filter(|x| *x > 0.0);
    let wall = wall.filter(|x| *x > 0.0);
    if let (Some(f), Some(w)) = (far, wall) {
        t.ensure(
            problems,
            w <= f,
            "wall_edge",
            format!(
                "must not exceed far_edge ({} > {})",
                format_in(w, "m"),
                format_in(f, "m")
            ),
        );
    }
    if let (Some(w), Some(g)) = (wall, geometry) {
        let c = std::f64::consts::PI * g.borehole_diameter;
        let segments = wall_segments(c, w);
        t.ensure(
            problems,
            segments >= 32,
            "wall_edge",
            format!(
                "too coarse for the borehole: ceil(pi d / wall_edge) = {segments} segments around the hole, at least 32 are needed (wall_edge <= {})",
                format_in(c / 32.0, "m")
            ),
        );
    }
    let seed = if t.has("seed") {
        t.optional_integer(problems, "seed", 0).map(|s| s as u64)
    } else {
        Some(1)
    };
    let plane_normal = plane_normal(problems, t);
    Some(MeshSpec::Builtin {
        far_edge: far?,
        wall_edge: wall?,
        grading_distance: grading.filter(|g| *g >= 0.0)?,
        seed: seed?,
        plane_normal: plane_normal?,
    })
}

/// `plane_normal`: a unit vector of the well frame perpendicular to the axis;
/// `Some(None)` when absent.
fn plane_normal(problems: &mut Problems, t: &mut TableReader) -> Option<Option<[f64; 3]>> {
    let Some(v) = t.get("plane_normal") else {
        return Some(None);
    };
    let key = t.key_path("plane_normal");
    let n = vec3(problems, &key, v, Dimension::DIMENSIONLESS)
        .and_then(|a| unit_vector(problems, &key, Some(v.span()), a));
    match n {
        Some(n) if n[2].abs() > 1e-6 => {
            problems.push(Some(v.span()), key, "the embedded plane passes through the well axis, so its normal (well frame) must be perpendicular to it: its z component must be 0");
            None
        }
        Some(n) => Some(Some(n)),
        None => None,
    }
}

/// Number of wall segments the generator places around a hole of circumference `c` for
/// a wall edge `w`: `ceil(c / w)` (with a relative tolerance of 1e-9 against round-off).
pub(crate) fn wall_segments(c: f64, w: f64) -> u64 {
    let n = (c / w * (1.0 - 1e-9)).ceil();
    if n.is_finite() && n >= 0.0 {
        n.min(u64::MAX as f64) as u64
    } else {
        u64::MAX
    }
}
