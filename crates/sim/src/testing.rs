//! Test helpers and fixtures shared by the simulator's tests, its benchmarks and the
//! verification cases: one central-difference derivative checker for every consistent
//! tangent (joint law, mechanics, flow), a runner on a pool of a given size for the
//! determinism tests, and the small models and mechanics inputs they are run on.

use blockfrac_mesh::generate::{generate, BoreholeBox};
use blockfrac_mesh::quality::{norm, sub};

use crate::flow::{FlowParams, OuterBoundary};
use crate::joint::JointParams;
use crate::mech::element::Elastic;
use crate::mech::{JointStiffness, MechError, MechInput, Mechanics, Support};
use crate::model::{BlockModel, ModelError, Well};

/// Why a fixture model could not be built.
#[derive(Debug, thiserror::Error)]
pub enum FixtureError {
    /// Mesh generation failed.
    #[error(transparent)]
    Mesh(#[from] blockfrac_mesh::MeshError),
    /// Model building failed.
    #[error(transparent)]
    Model(#[from] ModelError),
}

/// `f` run on a fresh rayon pool of `threads` threads (for the tests that compare 1 and
/// 2 threads bit for bit).
pub fn with_threads<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool")
        .install(f)
}

/// Central-difference Jacobian of `f` at `x`, row-major `m x n` (`m = f(x).len()`,
/// `n = x.len()`): entry `[i * n + j] = (f_i(x + h e_j) - f_i(x - h e_j)) / (2 h)`.
/// `h` is an absolute step in the units of `x`.
pub fn central_difference(f: impl Fn(&[f64]) -> Vec<f64>, x: &[f64], h: f64) -> Vec<f64> {
    let n = x.len();
    let m = f(x).len();
    let mut jac = vec![0.0; m * n];
    let mut xp = x.to_vec();
    for j in 0..n {
        xp[j] = x[j] + h;
        let fp = f(&xp);
        xp[j] = x[j] - h;
        let fm = f(&xp);
        xp[j] = x[j];
        assert_eq!(fp.len(), m, "f changed its output length");
        for i in 0..m {
            jac[i * n + j] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    jac
}

/// Checks an analytical Jacobian `jac` (row-major `m x n`, `jac[i * n + j] = d f_i / d x_j`)
/// against central differences of `f` at `x` with step `h`.
///
/// Passes when `max_ij |jac_ij - fd_ij| <= tol * scale`, with `scale` the largest absolute
/// entry of either matrix (so entries that should vanish are judged against the matrix's
/// size, not their own); a zero matrix matches a zero matrix. Choose `h` small against
/// the distance to the nearest kink of `f` and large against round-off (for joint laws with
/// `du ~ 1e-4 m`, `h ~ 1e-9 m` and `tol ~ 1e-6`). The error message names the worst entry
/// and prints both matrices.
pub fn check_jacobian(
    f: impl Fn(&[f64]) -> Vec<f64>,
    x: &[f64],
    jac: &[f64],
    h: f64,
    tol: f64,
) -> Result<(), String> {
    let n = x.len();
    let fd = central_difference(&f, x, h);
    if fd.len() != jac.len() {
        return Err(format!(
            "Jacobian has {} entries, expected {} ({} outputs x {} inputs)",
            jac.len(),
            fd.len(),
            fd.len() / n.max(1),
            n
        ));
    }
    let scale = jac
        .iter()
        .chain(fd.iter())
        .fold(0.0_f64, |s, v| s.max(v.abs()));
    let (mut worst, mut at) = (0.0_f64, 0);
    for (k, (a, b)) in jac.iter().zip(&fd).enumerate() {
        let e = (a - b).abs();
        if e > worst || e.is_nan() {
            worst = e;
            at = k;
        }
    }
    if worst <= tol * scale || (scale == 0.0 && worst == 0.0) {
        return Ok(());
    }
    let show = |v: &[f64]| {
        v.chunks(n.max(1))
            .map(|r| {
                r.iter()
                    .map(|x| format!("{x:12.5e}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            })
            .collect::<Vec<_>>()
            .join("\n  ")
    };
    Err(format!(
        "Jacobian mismatch at ({}, {}): analytical {:e}, central difference {:e}; error {:e} > tol {:e} x scale {:e}\nanalytical:\n  {}\ncentral difference (h = {:e}):\n  {}",
        at / n.max(1),
        at % n.max(1),
        jac[at],
        fd[at],
        worst,
        tol,
        scale,
        show(jac),
        h,
        show(&fd)
    ))
}

/// The reference rock (E = 20 GPa, nu = 0.25), as in `examples/paper_xlot.toml`.
pub const ROCK: Elastic = Elastic {
    youngs_modulus: 20e9,
    poisson_ratio: 0.25,
};

/// A small borehole box for tests: 1.2 x 1.2 x 0.6 m around a 0.2 m hole, 1.75 cm at the
/// wall (36 segments) growing to 12 cm over 0.2 m (about 12k blocks, under a second).
pub fn small_borehole() -> BoreholeBox {
    BoreholeBox {
        size: [1.2, 1.2, 0.6],
        radius: 0.1,
        far_edge: 0.12,
        wall_edge: 0.0175,
        grading_distance: 0.2,
        ..BoreholeBox::paper()
    }
}

/// The block model of a generated borehole box, the whole wall open hole.
pub fn model_of(p: &BoreholeBox) -> Result<BlockModel, FixtureError> {
    let mesh = generate(p)?;
    Ok(BlockModel::build(
        &mesh,
        &Well {
            axis: p.axis,
            open_hole: [0.0, p.size[2]],
        },
    )?)
}

/// The block model of a generated box without a borehole ([`Well::NONE`]: the crack
/// and propagation cases load their joints directly).
pub fn model_without_well(p: &BoreholeBox) -> Result<BlockModel, FixtureError> {
    Ok(BlockModel::build(&generate(p)?, &Well::NONE)?)
}

/// Mechanics input for the verification cases: the reference rock, joints
/// `kn = kn_ratio E / h` with `h` the local block size, `ks = kn / 2.5`, traction on
/// every side (3-2-1 support), the given in-situ stress, tolerance 1e-8.
pub fn mech_input(kn_ratio: f64, stress0: [[f64; 3]; 3], p0: f64) -> MechInput {
    MechInput {
        elastic: ROCK,
        joints: JointStiffness::Scaled {
            kn_ratio,
            ks_ratio: kn_ratio / 2.5,
            modulus: ROCK.youngs_modulus,
        },
        supports: [Support::Traction; 6],
        stress0,
        pore_pressure: p0,
        tolerance: 1e-8,
        max_iterations: 2000,
    }
}

/// The mechanics of a borehole model under sigma_H = 40 MPa along x, sigma_h = 30 MPa,
/// sigma_v = 50 MPa and P0 = 20 MPa ([`mech_input`] with kn = 100 E/h), excavated at P0,
/// with breakable joints: T = 5 MPa, cohesion `cohesion` (Pa) and 35 deg (the fracture
/// and slip tests).
pub fn excavated_breakable(model: &BlockModel, cohesion: f64) -> Result<Mechanics, MechError> {
    const MPA: f64 = 1e6;
    let input = mech_input(100.0, KIRSCH_STRESS, 20.0 * MPA);
    let mut m = Mechanics::new(model, &input, &vec![false; model.joints.len()])?;
    m.excavate(model, 20.0 * MPA)?;
    let params = (0..model.joints.len())
        .map(|j| {
            let (kn, ks) = input.joints.of(model, j);
            JointParams::new(kn, ks, 5.0 * MPA, cohesion, 35f64.to_radians())
        })
        .collect();
    m.set_joint_params(model, params)?;
    Ok(m)
}

/// A penny of radius `radius` (m) cut in the embedded plane normal to y of a cube 8
/// radii across, on blocks of edge `edge` (m) around it: the model and which joints are
/// cut (those on the plane whose centroid lies within `radius` of the cube's centre).
pub fn pre_cut_penny(radius: f64, edge: f64) -> Result<(BlockModel, Vec<bool>), FixtureError> {
    let side = 8.0 * radius;
    let p = BoreholeBox::penny(
        [side; 3],
        [0.0, 1.0, 0.0],
        radius + 2.0 * edge,
        edge,
        (4.0 * edge).max(radius),
        2.0 * radius,
    );
    let model = model_without_well(&p)?;
    let centre = [0.0, 0.0, 0.5 * side];
    let cut = model
        .joints
        .iter()
        .map(|j| j.on_plane && norm(sub(j.centroid, centre)) < radius)
        .collect();
    Ok((model, cut))
}

/// Joint parameters for every joint of `model`, with the stiffness of `input`, T = 5 MPa,
/// cohesion 25 MPa, 35 deg and growth by `toughness` (the front tests and the pre-cut
/// penny's verification).
pub fn toughness_params(
    model: &BlockModel,
    input: &MechInput,
    toughness: crate::joint::Toughness,
) -> Vec<JointParams> {
    (0..model.joints.len())
        .map(|j| {
            let (kn, ks) = input.joints.of(model, j);
            JointParams {
                toughness: Some(toughness),
                ..JointParams::new(kn, ks, 5e6, 25e6, 35f64.to_radians())
            }
        })
        .collect()
}

/// The Kirsch case's in-situ stress (the reference case's): sigma_H = 40 MPa along x,
/// sigma_h = 30 MPa, sigma_v = 50 MPa, as the code's tension-positive tensor, Pa.
pub const KIRSCH_STRESS: [[f64; 3]; 3] = [[-40e6, 0.0, 0.0], [0.0, -30e6, 0.0], [0.0, 0.0, -50e6]];

/// Mechanics input of the Kirsch case (reference rock, [`KIRSCH_STRESS`], P0 = 20 MPa,
/// traction on every side) with the given joints and tolerance: the benchmarks' and the
/// solver comparisons' case.
pub fn kirsch_input(joints: JointStiffness, tolerance: f64) -> MechInput {
    MechInput {
        joints,
        tolerance,
        max_iterations: 5000,
        ..mech_input(100.0, KIRSCH_STRESS, 20e6)
    }
}

/// Water (1 mPa.s, bulk modulus 2.2 GPa) at pore pressure `pore_pressure` (Pa), a well
/// of `well_volume` (m3) and the outer sides' `boundary` (xmin, xmax, ymin, ymax, zmin,
/// zmax), no leak-off: the flow of the coupled tests and benchmarks.
pub fn water(pore_pressure: f64, well_volume: f64, boundary: [OuterBoundary; 6]) -> FlowParams {
    FlowParams {
        viscosity: 1e-3,
        bulk_modulus: 2.2e9,
        pore_pressure,
        well_volume,
        boundary,
        leak_off_coefficient: 0.0,
    }
}

/// A right-hand side on every free dof of `op` (`sin(0.37 d)` at dof `d`, zero on the
/// fixed ones), touching every scale of the solver tests' operators.
pub fn sine_load(op: &crate::mech::operator::Operator) -> Vec<f64> {
    (0..op.len())
        .map(|d| {
            if op.free[d] {
                (0.37 * d as f64).sin()
            } else {
                0.0
            }
        })
        .collect()
}
