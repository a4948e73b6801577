//! The commands. Each returns a [`CliError`] that decides the exit code.

pub mod bench;
pub mod calibrate;
pub mod check;
pub mod checkpoint;
pub mod flow;
pub mod mesh;
pub mod run;
pub mod sweep;
pub mod verify;
pub mod xlot;
pub mod xlot_plots;
pub mod xlot_report;

use std::fmt;
use std::path::{Path, PathBuf};
use std::time::Instant;

use blockfrac_case::{Case, MeshSource};
use blockfrac_case::{FlowBc, MechanicalBc, StageControl};
use blockfrac_mesh::generate::BoreholeBox;
use blockfrac_mesh::BoundaryTag;
use blockfrac_mesh::TetMesh;
use blockfrac_sim::flow::{FlowParams, OuterBoundary, Stage};
use blockfrac_sim::joint::{JointParams, Toughness};
use blockfrac_sim::mech::{MechInput, Support};
use blockfrac_sim::{BlockModel, Well};

/// The terminal a command prints its progress and summary lines to, and how much.
pub struct Console {
    /// Print only errors and the final result.
    pub quiet: bool,
}

impl Console {
    /// Print a progress or summary line unless quiet.
    pub fn say(&self, line: impl fmt::Display) {
        if !self.quiet {
            println!("{line}");
        }
    }
}

/// A command's failure.
#[derive(Debug)]
pub enum CliError {
    /// Bad input: case file, mesh file, arguments. Exit code 2.
    Input(String),
    /// The work could not be done. Exit code 1.
    Failed(String),
    /// A run stopped by a signal at the end of a step, its checkpoint written: it goes
    /// on with `blockfrac run --resume DIR` (`run::interrupt`). Exit code 128 + the
    /// signal's number: 130 for SIGINT, 143 for SIGTERM.
    Interrupted {
        /// The signal's number.
        signal: i32,
        /// The run folder, as given.
        dir: PathBuf,
    },
}

impl CliError {
    /// The process exit code.
    pub fn code(&self) -> u8 {
        match self {
            CliError::Input(_) => 2,
            CliError::Failed(_) => 1,
            CliError::Interrupted { signal, .. } => u8::try_from(128 + signal).unwrap_or(1),
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Input(m) => write!(f, "error: {m}"),
            CliError::Failed(m) => write!(f, "error: {m}"),
            CliError::Interrupted { dir, .. } => write!(
                f,
                "error: interrupted (resume with blockfrac run --resume {})",
                dir.display()
            ),
        }
    }
}

/// Load a case file, or the embedded reference case when `path` is `None`, and start the
/// worker threads its `[solver] threads` asks for. The pool is the process's global one,
/// started once: `--threads`, which starts it before any command, overrides the case,
/// and the first case a command loads sets it for the rest of the process.
pub fn load_case(path: Option<&Path>) -> Result<Case, CliError> {
    let case = match path {
        Some(p) => blockfrac_case::load(p).map_err(|e| CliError::Input(e.to_string()))?,
        None => blockfrac_case::reference(),
    };
    if let Some(n) = case.solver.threads {
        // An error here means the pool is already running (`--threads`): it stays.
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global();
    }
    Ok(case)
}

/// The mesh and block model of a case, with the time each took, s.
pub struct Model {
    /// The continuum mesh.
    pub mesh: TetMesh,
    /// The block model built from it.
    pub blocks: BlockModel,
    /// Where the mesh came from, for reports.
    pub source: String,
    /// Time to generate or read the mesh, s.
    pub mesh_seconds: f64,
    /// Time to build the block model, s.
    pub model_seconds: f64,
}

/// The checks on a case's mesh that need no mesh, made before any work by `mesh`, `run`
/// ([`build_model`], [`run::inputs`]) and `check`: for the built-in generator its checks
/// on its parameters, the estimated block count within its limit
/// ([`generator_estimate`]), `Some(estimate)`; `None` for a Gmsh file, which is checked
/// as it is read and its block model built ([`build_model`]).
pub fn mesh_estimate(case: &Case) -> Result<Option<f64>, CliError> {
    match case.mesh_source() {
        MeshSource::Builtin(params) => generator_estimate(&params).map(Some),
        MeshSource::Gmsh(_) => Ok(None),
    }
}

/// The built-in generator's checks on the parameters `params` of a case
/// ([`blockfrac_mesh::generate::check`]): the estimated number of blocks (one per
/// tetrahedron), or an input error naming the case key at fault and why, e.g.
/// `[mesh] far_edge: far_edge = 0.01 m in a box of [5.0, 5.0, 3.0] m would give about
/// 7.50e8 tetrahedra, more than the generator's limit of 5e7`.
pub fn generator_estimate(params: &BoreholeBox) -> Result<f64, CliError> {
    blockfrac_mesh::generate::check(params).map_err(|e| {
        CliError::Input(format!(
            "{}: {}",
            blockfrac_case::generator_key(e.field),
            e.reason
        ))
    })
}

/// Generate (or read) the case's mesh and build its block model. A generated mesh is
/// checked first ([`generator_estimate`]); a Gmsh file's errors, as it is read or its
/// block model built, name `[mesh] file`.
pub fn build_model(case: &Case) -> Result<Model, CliError> {
    let t0 = Instant::now();
    // What a block-model error is prefixed with: the key of a mesh given as input.
    let (mesh, source, key) = match case.mesh_source() {
        MeshSource::Builtin(params) => {
            generator_estimate(&params)?;
            let mesh = blockfrac_mesh::generate::generate(&params)
                .map_err(|e| CliError::Input(e.to_string()))?;
            (
                mesh,
                format!("built-in generator, seed {}", params.seed),
                "",
            )
        }
        MeshSource::Gmsh(path) => {
            let mesh = blockfrac_mesh::msh::read_msh(&path)
                .map_err(|e| CliError::Input(format!("[mesh] file: {e}")))?;
            (
                mesh,
                format!("Gmsh file {}", path.display()),
                "[mesh] file: ",
            )
        }
    };
    let mesh_seconds = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let hole = case.borehole();
    let well = Well {
        axis: hole.axis,
        open_hole: hole.open_hole,
    };
    let blocks =
        BlockModel::build(&mesh, &well).map_err(|e| CliError::Input(format!("{key}{e}")))?;
    Ok(Model {
        mesh,
        blocks,
        source,
        mesh_seconds,
        model_seconds: t1.elapsed().as_secs_f64(),
    })
}

/// The mechanics input of a case with block and joint properties `props`
/// ([`calibrate::properties`]): supports from `[boundary]`, the in-situ stress tensor
/// (tension-positive) and P0, the solver tolerance.
pub fn mech_input(case: &Case, props: &calibrate::Properties) -> MechInput {
    let supports = [0, 1, 2, 3, 4, 5].map(|i| {
        match case
            .boundary
            .face(BoundaryTag::ALL[i])
            .map(|f| f.mechanical)
        {
            Some(MechanicalBc::Roller) => Support::Roller,
            _ => Support::Traction,
        }
    });
    MechInput {
        elastic: props.elastic,
        joints: props.joints,
        supports,
        stress0: case.stress_tensor(),
        pore_pressure: case.stress.pore_pressure,
        tolerance: case.solver.tolerance,
        max_iterations: case.solver.max_iterations.map_or(5000, |n| n as usize),
    }
}

/// The flow parameters of a case: fluid, P0, the wellbore system volume, each outer
/// side drained or no-flow.
pub fn flow_params(case: &Case) -> FlowParams {
    let boundary =
        [0, 1, 2, 3, 4, 5].map(
            |i| match case.boundary.face(BoundaryTag::ALL[i]).map(|f| f.flow) {
                Some(FlowBc::NoFlow) => OuterBoundary::NoFlow,
                _ => OuterBoundary::Drained,
            },
        );
    FlowParams {
        viscosity: case.fluid.viscosity,
        bulk_modulus: case.fluid.bulk_modulus,
        pore_pressure: case.stress.pore_pressure,
        well_volume: case.wellbore.system_volume,
        boundary,
        leak_off_coefficient: case.fluid.leak_off_coefficient,
    }
}

/// The injection schedule of a case as flow stages.
pub fn stages(case: &Case) -> Vec<Stage> {
    case.schedule
        .iter()
        .map(|s| match s.control {
            StageControl::Rate(rate) => Stage::Rate {
                rate,
                duration: s.duration,
            },
            StageControl::Pressure(pressure) => Stage::Pressure {
                pressure,
                duration: s.duration,
            },
        })
        .collect()
}

/// The run folder: `out_dir`, or `runs/<case file stem>` (`runs/paper_xlot` for the
/// embedded case). An existing one is an input error unless `force`.
pub fn run_folder(
    case: Option<&Path>,
    out_dir: Option<&Path>,
    force: bool,
) -> Result<PathBuf, CliError> {
    run_folder_named(case, out_dir, force, "")
}

/// [`run_folder`] with `suffix` after the case name in the default folder
/// (`runs/<case name><suffix>`).
pub fn run_folder_named(
    case: Option<&Path>,
    out_dir: Option<&Path>,
    force: bool,
    suffix: &str,
) -> Result<PathBuf, CliError> {
    let stem = case
        .and_then(|p| p.file_stem())
        .map_or("paper_xlot".to_string(), |s| {
            s.to_string_lossy().into_owned()
        });
    let dir: PathBuf = out_dir.map_or_else(
        || Path::new("runs").join(format!("{stem}{suffix}")),
        Path::to_path_buf,
    );
    if dir.exists() && !force {
        return Err(CliError::Input(format!(
            "{} exists: choose another --out or pass --force to write over it",
            dir.display()
        )));
    }
    std::fs::create_dir_all(&dir)
        .map_err(|e| CliError::Failed(format!("cannot create {}: {e}", dir.display())))?;
    Ok(dir)
}

/// Write a text file atomically (temporary file, then rename).
pub fn write_text(path: &Path, text: &str) -> Result<(), CliError> {
    let io = |e: std::io::Error| CliError::Failed(format!("{}: {e}", path.display()));
    blockfrac_mesh::atomic::write_atomically(path, |w| w.write_all(text.as_bytes()).map_err(io), io)
}

/// The joint-law parameters of a case's joints with stiffness `kn`, `ks` (Pa/m) and
/// tensile strength `t` (Pa; calibrated or `[joints]`'s): the cohesion, friction,
/// residuals, dilation, fracture energy and apertures of `[joints]`, and the toughness
/// the joints grow fractures by ([`toughness`]).
pub fn joint_law(case: &Case, kn: f64, ks: f64, t: f64) -> JointParams {
    let j = &case.joints;
    JointParams {
        residual_tensile_strength: j.residual_tensile_strength.min(t),
        residual_cohesion: j.residual_cohesion,
        residual_friction_angle: j.residual_friction_angle,
        dilation_angle: j.dilation_angle,
        fracture_energy: j.fracture_energy,
        toughness: toughness(case),
        a0: j.aperture_zero_stress,
        a_res: j.aperture_residual,
        a_max: j.aperture_max,
        ..JointParams::new(kn, ks, t, j.cohesion, j.friction_angle)
    }
}

/// The toughness a case's joints grow fractures by, when `[joints] growth` is
/// toughness: `[rock]`'s K_Ic with the plane-strain modulus `E' = E / (1 - nu^2)` of
/// `[rock]`, the intact rock the assembly stands for (not of `[blocks]`, which are
/// stiffer when calibrated). `None` when fractures grow by strength.
pub fn toughness(case: &Case) -> Option<Toughness> {
    let rock = &case.rock;
    case.growth_toughness().map(|k_ic| Toughness {
        k_ic,
        plane_modulus: rock.youngs_modulus / (1.0 - rock.poisson_ratio * rock.poisson_ratio),
    })
}

/// One line naming how a case's fractures grow, for the summaries of `check` and `run`
/// and the run's report: `fracture growth: toughness, K_Ic = 1.50 MPa m^0.5 (E' = 21.33
/// GPa); nucleation by strength` or `fracture growth: strength only (the paper's
/// criterion)`.
pub fn growth_line(case: &Case) -> String {
    match toughness(case) {
        Some(k) => format!(
            "fracture growth: toughness, K_Ic = {:.2} MPa m^0.5 (E' = {:.2} GPa); \
             nucleation by strength",
            k.k_ic / 1e6,
            k.plane_modulus / 1e9
        ),
        None => "fracture growth: strength only (the paper's criterion)".to_string(),
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The reference case without its growth by toughness (its `fracture_toughness` and
    /// `growth` lines left out), with `[rock] fracture_toughness` and `[joints] lines`
    /// added.
    pub(crate) fn reference_with(k_ic: Option<&str>, joints: &str) -> Case {
        let mut text: String = blockfrac_case::REFERENCE_CASE_TOML
            .lines()
            .filter(|l| !l.starts_with("fracture_toughness =") && !l.starts_with("growth ="))
            .map(|l| format!("{l}\n"))
            .collect();
        if let Some(k) = k_ic {
            // The first one is [rock]'s.
            let at = "friction_angle = \"35 deg\"\n";
            assert!(text.contains(at));
            text = text.replacen(at, &format!("{at}fracture_toughness = \"{k}\"\n"), 1);
        }
        let at = "dilation_angle = \"0 deg\"\n";
        text = text.replacen(at, &format!("{at}{joints}\n"), 1);
        blockfrac_case::parse_str(&text, "test.toml", Path::new("."))
            .unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn the_joints_grow_by_toughness_with_the_rocks_plane_modulus() {
        let r = reference_with(None, "");
        assert_eq!(joint_law(&r, 1e12, 1e12, 5e6).toughness, None);
        assert_eq!(
            growth_line(&r),
            "fracture growth: strength only (the paper's criterion)"
        );
        let c = reference_with(Some("1.5 MPa m^0.5"), "");
        let p = joint_law(&c, 1e12, 1e12, 5e6);
        p.validate().expect("valid joint law");
        let k = p.toughness.expect("growth by toughness");
        assert_eq!(k.k_ic, 1.5e6);
        // The intact rock's E' ([rock]: 20 GPa, nu 0.25), not the calibrated blocks'.
        let blocks = c.blocks.expect("the reference has calibrated blocks");
        assert!(blocks.youngs_modulus > 23e9);
        assert!((k.plane_modulus - 20e9 / (1.0 - 0.25 * 0.25)).abs() < 1e-3);
        assert_eq!(
            growth_line(&c),
            "fracture growth: toughness, K_Ic = 1.50 MPa m^0.5 (E' = 21.33 GPa); \
             nucleation by strength"
        );
        // Strength growth, chosen with a toughness given: none on the joints.
        let s = reference_with(Some("1.5 MPa m^0.5"), "growth = \"strength\"");
        assert_eq!(joint_law(&s, 1e12, 1e12, 5e6).toughness, None);
        assert_eq!(growth_line(&s), growth_line(&r));
    }
}
