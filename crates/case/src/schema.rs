//! The case, in SI units, as read and validated from a case file.
//!
//! **Signs.** In the case file and in these types, in-situ stresses, strengths and
//! pressures are given as *positive compressive magnitudes* (Pa). The code convention
//! (tension-positive stress tensors) is produced only by [`Case::stress_tensor`].
//! Injection rates are positive into the well, m3/s.
//!
//! **Frames.** The *global* frame has `z` up (vertical). The *well frame* is the box's own
//! frame: the box spans `x in [-Lx/2, Lx/2]`, `y in [-Ly/2, Ly/2]`, `z in [0, Lz]`, and
//! the borehole axis is the line `x = y = 0`. For a vertical well (`axis = [0, 0, 1]`) the
//! two frames coincide; otherwise the well frame is rotated rigidly about the origin by
//! the minimal rotation taking `+z` to `axis` (see
//! [`blockfrac_mesh::generate::BoreholeBox`]). A Gmsh mesh must follow the same
//! convention (already placed in the global frame).

use std::path::PathBuf;

use blockfrac_mesh::generate::BoreholeBox;
use blockfrac_mesh::BoundaryTag;
use serde::Serialize;

/// A whole case: every quantity in SI units, validated.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Case {
    /// Free text naming the case (default empty).
    pub title: String,
    /// The model box, the borehole and the open-hole interval.
    pub geometry: Geometry,
    /// Where the tetrahedral mesh comes from.
    pub mesh: MeshSpec,
    /// Intact-rock target properties.
    pub rock: Rock,
    /// Block properties, if they differ from the rock's (`[blocks]`).
    pub blocks: Option<Blocks>,
    /// Fictitious-joint properties.
    pub joints: Joints,
    /// In-situ stress and pore pressure.
    pub stress: Stress,
    /// The injected fluid.
    pub fluid: Fluid,
    /// The lumped wellbore (open hole plus surface system).
    pub wellbore: Wellbore,
    /// The injection schedule, in order (at least one stage).
    pub schedule: Vec<ScheduleStage>,
    /// Boundary conditions on the six outer faces of the box.
    pub boundary: Boundary,
    /// Solver settings.
    pub solver: Solver,
    /// What to write, when.
    pub output: OutputSettings,
}

/// The model box, the borehole and the pressurised interval (`[geometry]`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Geometry {
    /// Box edge lengths along the well frame's x, y, z (z along the well), m; each > 0.
    pub size: [f64; 3],
    /// Borehole diameter, m; > 0 and smaller than the box's x and y edges.
    pub borehole_diameter: f64,
    /// Unit direction of the borehole axis in the global frame (normalised from the
    /// case file's value; default `[0, 0, 1]`, a vertical well).
    pub axis: [f64; 3],
    /// The open-hole (pressurised) interval `[s0, s1]`, m: axial coordinate along the
    /// well from the box's bottom face (`s = z` for a vertical well);
    /// `0 <= s0 < s1 <= Lz`. The rest of the wall is cased (no load, no flow).
    pub open_hole: [f64; 2],
}

impl Geometry {
    /// Borehole radius, m.
    pub fn borehole_radius(&self) -> f64 {
        0.5 * self.borehole_diameter
    }
}

/// Where the tetrahedral mesh comes from (`[mesh]`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum MeshSpec {
    /// The built-in graded generator.
    Builtin {
        /// Nominal edge length far from the wall, m; > 0 (paper: 0.20 m).
        far_edge: f64,
        /// Edge length at the wall, m; `0 < wall_edge <= far_edge` and
        /// `ceil(pi d / wall_edge) >= 32`: at least 32 segments around the hole, the
        /// generator placing `ceil(pi d / wall_edge)` of them (0.03 m on a 0.30 m hole
        /// gives 32).
        wall_edge: f64,
        /// Distance from the wall over which the edge length grows linearly from
        /// `wall_edge` to `far_edge`, m; >= 0 (default 0.2 m, `BoreholeBox::paper()`: the grading that gives the paper's block count).
        grading_distance: f64,
        /// Seed of the pseudo-random point placement (default 1).
        seed: u64,
        /// Unit normal, in the well frame, of an optional embedded plane of faces
        /// through the axis (perpendicular to the axis, i.e. zero z component).
        plane_normal: Option<[f64; 3]>,
    },
    /// A Gmsh MSH 4.1 file, path resolved against the case file's folder (its
    /// physical groups name the boundaries: `xmin` ... `zmax`, `wall`).
    Gmsh(PathBuf),
}

/// The mesh the block model is built from, in the form the mesh crate takes.
#[derive(Clone, Debug, PartialEq)]
pub enum MeshSource {
    /// Generate with the built-in generator.
    Builtin(BoreholeBox),
    /// Read this Gmsh file (path already resolved against the case file's folder).
    Gmsh(PathBuf),
}

/// The case-file key, as `[table] key`, that sets the field `field` of the generator's
/// parameters [`BoreholeBox`] built by [`Case::mesh_source`] (the field a
/// `blockfrac_mesh::generate::ParameterError` names): `size` and `axis` are
/// `[geometry]`'s, `radius` is half `[geometry] borehole_diameter`, the edges, grading,
/// seed and plane `[mesh]`'s; a field no case key sets (`size_field`: a case's mesh
/// always has the borehole) is `[mesh]`.
pub fn generator_key(field: &str) -> &'static str {
    match field {
        "size" => "[geometry] size",
        "axis" => "[geometry] axis",
        "radius" => "[geometry] borehole_diameter",
        "far_edge" => "[mesh] far_edge",
        "wall_edge" => "[mesh] wall_edge",
        "grading_distance" => "[mesh] grading_distance",
        "seed" => "[mesh] seed",
        "plane_normal" => "[mesh] plane_normal",
        _ => "[mesh]",
    }
}

/// Intact-rock target properties (`[rock]`): what the assembly of blocks and
/// fictitious joints should reproduce.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Rock {
    /// Young's modulus E, Pa; > 0.
    pub youngs_modulus: f64,
    /// Poisson's ratio nu, dimensionless; 0 < nu < 0.5.
    pub poisson_ratio: f64,
    /// Density, kg/m3; > 0.
    pub density: f64,
    /// Tensile strength T, Pa (positive magnitude); >= 0.
    pub tensile_strength: f64,
    /// Cohesion c, Pa; >= 0.
    pub cohesion: f64,
    /// Friction angle phi, rad; in [0, 90) deg.
    pub friction_angle: f64,
    /// Mode-I fracture toughness K_Ic, Pa m^0.5 (a positive magnitude); > 0 and finite.
    /// `None` (absent): the rock has no toughness and fractures grow by strength only.
    /// When given, fractures grow by it unless `[joints] growth = "strength"`
    /// ([`Joints::growth`]).
    pub fracture_toughness: Option<f64>,
}

impl Rock {
    /// Bulk modulus K = E / (3 (1 - 2 nu)), Pa.
    pub fn bulk_modulus(&self) -> f64 {
        self.youngs_modulus / (3.0 * (1.0 - 2.0 * self.poisson_ratio))
    }
    /// Shear modulus G = E / (2 (1 + nu)), Pa.
    pub fn shear_modulus(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }
    /// P-wave (constrained) modulus K + 4G/3, Pa: the modulus 3DEC's stiffness rule and
    /// [`JointStiffnessSpec::Ratio`] multiply.
    pub fn p_wave_modulus(&self) -> f64 {
        self.bulk_modulus() + 4.0 * self.shear_modulus() / 3.0
    }
}

/// Fictitious-joint properties (`[joints]`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Joints {
    /// The joints' stiffness (`normal_stiffness` / `shear_stiffness` in Pa/m, or
    /// `normal_stiffness_ratio` / `shear_stiffness_ratio`). Required unless `calibrate`;
    /// with `calibrate` it is the stiffness level the calibration holds (ratio form only;
    /// default: 3DEC's rule of thumb, both ratios 10).
    pub stiffness: Option<JointStiffnessSpec>,
    /// Find the block properties and the joint strengths by virtual laboratory tests so
    /// that the assembly reproduces `[rock]` (default false). See `sim::calibration`.
    pub calibrate: bool,
    /// Joint tensile strength, Pa (magnitude); >= 0 (default `rock.tensile_strength`).
    pub tensile_strength: f64,
    /// Joint cohesion, Pa; >= 0 (default `rock.cohesion`).
    pub cohesion: f64,
    /// Joint friction angle, rad; in [0, 90) deg (default `rock.friction_angle`).
    pub friction_angle: f64,
    /// Tensile strength after failure, Pa; `0 <= value <= tensile_strength` (default 0).
    pub residual_tensile_strength: f64,
    /// Cohesion after failure, Pa; `0 <= value <= cohesion` (default 0).
    pub residual_cohesion: f64,
    /// Friction angle after failure, rad; in [0, 90) deg (default `friction_angle`).
    pub residual_friction_angle: f64,
    /// Dilation angle, rad; in [0, 90) deg (default 0).
    pub dilation_angle: f64,
    /// How fractures grow through the joints (`growth`), resolved when the case is
    /// read: [`GrowthCriterion::Toughness`] by default when `rock.fracture_toughness` is
    /// given, [`GrowthCriterion::Strength`] otherwise. `Toughness` always comes with
    /// `rock.fracture_toughness` and never with `fracture_energy`.
    pub growth: GrowthCriterion,
    /// Fracture energy G_f, J/m2; > 0. If given, the softening (bilinear cohesive)
    /// variant of the joint law is used; if absent, brittle failure. Not with growth by
    /// toughness (two growth laws).
    pub fracture_energy: Option<f64>,
    /// Hydraulic aperture at zero effective normal stress a0, m; > 0.
    pub aperture_zero_stress: f64,
    /// Residual (smallest) hydraulic aperture a_res, m; `0 < a_res <= a0`.
    pub aperture_residual: f64,
    /// Largest hydraulic aperture a_max, m; `a0 <= a_max`.
    pub aperture_max: f64,
    /// 3DEC's `crack_flow`: when true (the default), only joints that have failed carry
    /// flow and intact joints are sealed; when false, intact joints also carry flow at
    /// their closed aperture, which is how fluid leaks off into the rock.
    pub crack_flow: bool,
}

/// How a fracture grows through the fictitious joints (`growth` in `[joints]`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum GrowthCriterion {
    /// `"strength"`: every joint breaks when its tensile or shear strength is reached,
    /// the paper's criterion (3DEC's). The joint ahead of a fracture's tip carries the
    /// tip's stress averaged over its size h, so a strength lets the fracture grow at an
    /// apparent toughness that grows with sqrt(h) (about 9-11 MPa m^0.5 on the
    /// reference case's 0.2 m blocks). The default without `[rock] fracture_toughness`.
    Strength,
    /// `"toughness"`: a joint on a fracture's front (sharing an edge with a broken
    /// joint) breaks when the stress intensity estimated from the opening behind the
    /// front reaches the rock's K_Ic (`[rock] fracture_toughness`), whatever the block
    /// size; a joint away from every front still breaks by its strength, which is how a
    /// fracture starts (at the borehole wall). The default with `[rock]
    /// fracture_toughness`, which it needs; not with `[joints] fracture_energy`.
    Toughness,
}

impl GrowthCriterion {
    /// The word that selects it in a case file: `"strength"` or `"toughness"`.
    pub fn word(self) -> &'static str {
        match self {
            GrowthCriterion::Strength => "strength",
            GrowthCriterion::Toughness => "toughness",
        }
    }
}

/// How the fictitious joints' stiffness is given (`[joints]`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum JointStiffnessSpec {
    /// The same stiffness on every joint, Pa/m (`normal_stiffness`, `shear_stiffness`).
    Absolute {
        /// kn, Pa/m; > 0.
        normal: f64,
        /// ks, Pa/m; > 0.
        shear: f64,
    },
    /// Scaled with the local block size as 3DEC's rule of thumb is
    /// (`normal_stiffness_ratio`, `shear_stiffness_ratio`, dimensionless):
    /// `kn_j = normal (K + 4G/3) / h_j`, `ks_j = shear (K + 4G/3) / h_j`, with K, G of
    /// `[rock]` (the target) and `h_j` the mean height of the joint's two blocks over it.
    /// The rule of thumb is `normal = shear = 10`. With the compliance per unit length the
    /// same everywhere, a graded mesh softens uniformly and the assembly's moduli do not
    /// depend on the block size.
    Ratio {
        /// kn h / (K + 4G/3); > 0.
        normal: f64,
        /// ks h / (K + 4G/3); > 0.
        shear: f64,
    },
}

/// The blocks' own elastic properties (`[blocks]`, optional): by default the blocks are
/// the rock (`[rock]`); a calibration makes them stiffer so that the assembly of blocks
/// and joints is the rock.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Blocks {
    /// Young's modulus E_b, Pa; > 0.
    pub youngs_modulus: f64,
    /// Poisson's ratio nu_b, dimensionless; 0 < nu_b < 0.5.
    pub poisson_ratio: f64,
}

/// The far-field in-situ stress (`[stress]`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Stress {
    /// The principal stresses and their directions, as given.
    pub field: StressField,
    /// Initial pore pressure P0, Pa (compression-positive); >= 0 and below the least
    /// principal stress.
    pub pore_pressure: f64,
}

/// The two ways of giving the in-situ stress. Magnitudes are compression-positive, Pa.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum StressField {
    /// Form A: a vertical principal stress and two horizontal ones.
    Andersonian {
        /// Vertical stress, Pa (along global z); >= 0.
        sigma_v: f64,
        /// Largest horizontal stress, Pa; >= sigma_h.
        sigma_h_max: f64,
        /// Least horizontal stress, Pa; >= 0.
        sigma_h_min: f64,
        /// Azimuth of sigma_H, rad, measured from +x toward +y about the vertical
        /// (default 0: sigma_H along x).
        azimuth: f64,
    },
    /// Form B: three principal stresses and their directions.
    Principal {
        /// Principal magnitudes [s1, s2, s3], Pa; each >= 0.
        values: [f64; 3],
        /// Rows are the unit directions (global frame) of the three principal stresses;
        /// orthonormal with determinant +1 (to 1e-6).
        directions: [[f64; 3]; 3],
    },
}

impl Stress {
    /// Principal magnitudes (compression-positive, Pa) and their unit directions (rows,
    /// global frame).
    pub fn principal(&self) -> ([f64; 3], [[f64; 3]; 3]) {
        match self.field {
            StressField::Andersonian {
                sigma_v,
                sigma_h_max,
                sigma_h_min,
                azimuth,
            } => {
                let (s, c) = azimuth.sin_cos();
                (
                    [sigma_h_max, sigma_h_min, sigma_v],
                    [[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]],
                )
            }
            StressField::Principal { values, directions } => (values, directions),
        }
    }

    /// The in-situ stress tensor, global frame, **compression-positive**, Pa:
    /// `S = sum_i s_i d_i d_i^T`.
    pub fn compressive_tensor(&self) -> [[f64; 3]; 3] {
        let (s, d) = self.principal();
        let mut t = [[0.0; 3]; 3];
        for k in 0..3 {
            for i in 0..3 {
                for j in 0..3 {
                    t[i][j] += s[k] * d[k][i] * d[k][j];
                }
            }
        }
        t
    }

    /// The in-situ total stress tensor, global frame, **tension-positive** (the code
    /// convention), Pa: the negative of [`Stress::compressive_tensor`].
    pub fn tensor(&self) -> [[f64; 3]; 3] {
        self.compressive_tensor().map(|r| r.map(|v| -v))
    }

    /// The least principal stress, Pa (compression-positive).
    pub fn least_principal(&self) -> f64 {
        let (s, _) = self.principal();
        s[0].min(s[1]).min(s[2])
    }
}

/// The injected fluid (`[fluid]`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Fluid {
    /// Dynamic viscosity mu, Pa.s; > 0 (water: 1e-3).
    pub viscosity: f64,
    /// Bulk modulus K_f, Pa; > 0 (water: 2.2e9).
    pub bulk_modulus: f64,
    /// Density, kg/m3; > 0 (default 1000).
    pub density: f64,
    /// Carter's leak-off coefficient C_L, m/s^0.5; >= 0 (default 0: no leak-off). Both
    /// faces of a fracture joint opened at t0 lose `2 C_L A / sqrt(t - t0)` (m3/s) to the
    /// rock while its fluid is above the pore pressure (`sim::flow`'s leak-off).
    pub leak_off_coefficient: f64,
}

/// The lumped wellbore (`[wellbore]`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Wellbore {
    /// Volume of fluid under pressure: open hole plus surface system, m3; > 0.
    pub system_volume: f64,
    /// Well pressure before injection, Pa (compression-positive); >= 0
    /// (default `stress.pore_pressure`).
    pub initial_pressure: f64,
}

/// One stage of the injection schedule (`[[schedule]]`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScheduleStage {
    /// Optional name for reports (default none).
    pub name: Option<String>,
    /// Duration, s; > 0.
    pub duration: f64,
    /// What is prescribed during the stage.
    pub control: StageControl,
}

/// What a stage prescribes at the well.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum StageControl {
    /// Injection rate into the well, m3/s: positive injects, 0 is shut-in, negative is
    /// flow-back.
    Rate(f64),
    /// Prescribed well pressure, Pa (compression-positive); >= 0.
    Pressure(f64),
}

/// Mechanical condition on an outer face.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum MechanicalBc {
    /// The face carries the in-situ traction `sigma . n` (default).
    Stress,
    /// Zero normal displacement, free tangential sliding.
    Roller,
}

/// Flow condition on an outer face.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum FlowBc {
    /// Knots on the face held at the pore pressure P0 (default).
    Drained,
    /// No flow across the face.
    NoFlow,
}

/// Conditions on one outer face.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct FaceBc {
    /// Mechanical condition (default stress).
    pub mechanical: MechanicalBc,
    /// Flow condition (default drained).
    pub flow: FlowBc,
}

impl Default for FaceBc {
    fn default() -> Self {
        FaceBc {
            mechanical: MechanicalBc::Stress,
            flow: FlowBc::Drained,
        }
    }
}

/// Conditions on the six outer faces (`[boundary]`), named as the mesh's
/// [`BoundaryTag`]s (in the well frame).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Boundary {
    /// Face x = x_min.
    pub xmin: FaceBc,
    /// Face x = x_max.
    pub xmax: FaceBc,
    /// Face y = y_min.
    pub ymin: FaceBc,
    /// Face y = y_max.
    pub ymax: FaceBc,
    /// Face z = z_min (the bottom, s = 0).
    pub zmin: FaceBc,
    /// Face z = z_max (the top, s = Lz).
    pub zmax: FaceBc,
}

impl Default for Boundary {
    fn default() -> Self {
        let f = FaceBc::default();
        Boundary {
            xmin: f,
            xmax: f,
            ymin: f,
            ymax: f,
            zmin: f,
            zmax: f,
        }
    }
}

impl Boundary {
    /// The conditions on an outer face; `None` for [`BoundaryTag::Wall`] (the wall is
    /// loaded by the well pressure in the open hole, free elsewhere).
    pub fn face(&self, tag: BoundaryTag) -> Option<FaceBc> {
        match tag {
            BoundaryTag::XMin => Some(self.xmin),
            BoundaryTag::XMax => Some(self.xmax),
            BoundaryTag::YMin => Some(self.ymin),
            BoundaryTag::YMax => Some(self.ymax),
            BoundaryTag::ZMin => Some(self.zmin),
            BoundaryTag::ZMax => Some(self.zmax),
            BoundaryTag::Wall => None,
        }
    }
}

/// The mechanical solver a run uses (`mechanics` in `[solver]`).
///
/// Only the implicit solver runs a case. The explicit dynamic-relaxation solver (3DEC's
/// scheme) is the reference the implicit one is checked against, in `blockfrac bench`
/// and in the tests; a case asking for it is refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum MechanicalSolver {
    /// Implicit quasi-static solve, preconditioned CG (`"implicit"`, the default).
    Implicit,
}

/// Solver settings (`[solver]`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Solver {
    /// Mechanical solver (default implicit, the only one accepted).
    pub mechanics: MechanicalSolver,
    /// Convergence tolerance on the relative unbalanced force, dimensionless; in (0, 1)
    /// (default 1e-6).
    pub tolerance: f64,
    /// Cap on the CG iterations of one mechanical solve; >= 1; `None` leaves it to the
    /// solver.
    pub max_iterations: Option<u64>,
    /// Worker threads; >= 1; `None` uses all cores (the CLI's `--threads` overrides).
    pub threads: Option<usize>,
    /// Change of the well pressure per time step that the adaptive step aims at, Pa
    /// (> 0; default 0.25 MPa): the step grows or shrinks by up to a factor 2 to keep
    /// it (`pressure_step` in `[solver]`).
    pub pressure_step: f64,
}

impl Default for Solver {
    fn default() -> Self {
        Solver {
            mechanics: MechanicalSolver::Implicit,
            tolerance: 1e-6,
            max_iterations: None,
            threads: None,
            pressure_step: 0.25e6,
        }
    }
}

/// What to write, when (`[output]`).
#[derive(Clone, Debug, PartialEq, Default, Serialize)]
pub struct OutputSettings {
    /// Times at which to write ParaView snapshots, s from the start of the schedule;
    /// sorted ascending, each in `[0, total duration]` (default none).
    pub vtu_times: Vec<f64>,
    /// Interval between ParaView snapshots, s; > 0 (exclusive with `vtu_times`;
    /// default none). With neither, snapshots are left to the report's own choice
    /// (breakdown, shut-in, end).
    pub vtu_interval: Option<f64>,
    /// Interval between rows of `timeseries.csv`, s; > 0 (default none: every step).
    pub timeseries_interval: Option<f64>,
}

/// The borehole as the block-model builder needs it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Borehole {
    /// Radius, m.
    pub radius: f64,
    /// Unit axis direction, global frame. The axis is the line `s * axis` through the
    /// origin (the centre of the box's bottom face).
    pub axis: [f64; 3],
    /// The open-hole interval `[s0, s1]` along the axis, m.
    pub open_hole: [f64; 2],
}

impl Borehole {
    /// The point of the axis at axial coordinate `s` (m), global frame, m.
    pub fn point_at(&self, s: f64) -> [f64; 3] {
        self.axis.map(|a| a * s)
    }

    /// Whether the axial coordinate `s` (m) lies in the open-hole interval.
    pub fn in_open_hole(&self, s: f64) -> bool {
        s >= self.open_hole[0] && s <= self.open_hole[1]
    }
}

impl Case {
    /// The mesh to build the block model from.
    pub fn mesh_source(&self) -> MeshSource {
        match &self.mesh {
            MeshSpec::Gmsh(p) => MeshSource::Gmsh(p.clone()),
            MeshSpec::Builtin {
                far_edge,
                wall_edge,
                grading_distance,
                seed,
                plane_normal,
            } => {
                // The functional update keeps this compiling if the mesh crate adds
                // fields with defaults.
                #[allow(clippy::needless_update)]
                let b = BoreholeBox {
                    size: self.geometry.size,
                    axis: self.geometry.axis,
                    radius: self.geometry.borehole_radius(),
                    far_edge: *far_edge,
                    wall_edge: *wall_edge,
                    grading_distance: *grading_distance,
                    seed: *seed,
                    plane_normal: *plane_normal,
                    ..BoreholeBox::paper()
                };
                MeshSource::Builtin(b)
            }
        }
    }

    /// The borehole: radius, axis and open-hole interval.
    pub fn borehole(&self) -> Borehole {
        Borehole {
            radius: self.geometry.borehole_radius(),
            axis: self.geometry.axis,
            open_hole: self.geometry.open_hole,
        }
    }

    /// The in-situ total stress tensor in the global frame, **tension-positive** (code
    /// convention), Pa. The case file gives compressive magnitudes, so e.g. a vertical
    /// stress of 50 MPa appears here as `t[2][2] = -50e6`.
    pub fn stress_tensor(&self) -> [[f64; 3]; 3] {
        self.stress.tensor()
    }

    /// The rock's fracture toughness K_Ic, Pa m^0.5, when fractures grow by it
    /// ([`GrowthCriterion::Toughness`]); `None` when they grow by strength.
    pub fn growth_toughness(&self) -> Option<f64> {
        match self.joints.growth {
            GrowthCriterion::Toughness => self.rock.fracture_toughness,
            GrowthCriterion::Strength => None,
        }
    }

    /// Total duration of the schedule, s.
    pub fn total_duration(&self) -> f64 {
        self.schedule.iter().map(|s| s.duration).sum()
    }

    /// Start times of the stages, s from the start of the schedule.
    pub fn stage_starts(&self) -> Vec<f64> {
        let mut t = 0.0;
        self.schedule
            .iter()
            .map(|s| {
                let start = t;
                t += s.duration;
                start
            })
            .collect()
    }
}
