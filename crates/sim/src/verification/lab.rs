//! Virtual laboratory: uniaxial compression of a cube of blocks.
//!
//! The cube (no borehole, the built-in irregular generator with a uniform edge) sits on
//! rollers on xmin, ymin and zmin; zmax carries a uniform compression `sigma`, xmax and
//! ymax are free. The apparent modulus is `sigma / eps_zz` and the apparent Poisson ratio
//! `-eps_xx / eps_zz`, with the strains from the area-weighted mean displacements of the
//! loaded and free faces.
//!
//! **Effective joint spacing.** Under a uniform stress `sigma e_z`, a joint of unit normal
//! `n` and area `A` carries the normal traction `sigma n_z^2` and the shear
//! `sigma n_z sqrt(1 - n_z^2)`; its opening and slip add the strain
//! `(A / V) (n_z^4 / kn + n_z^2 (1 - n_z^2) / ks)` per unit stress. Summed over the joints
//! (the uniform-stress, Reuss estimate), `1/E_m = 1/E_b + 1/(kn s)` with
//! `1 / (kn s) = (1/V) sum_j A_j (n_z^4 / kn_j + n_z^2 (1 - n_z^2) / ks_j)`. For
//! `kn = ks` uniform this is `s = V / sum_j A_j n_z^2`: the spacing of a joint family normal
//! to the load has `sum A n_z^2 / V = 1 / s`, and the irregular mesh's joints count by how
//! much of their area faces the load. It uses only the mesh and the joint stiffness,
//! nothing computed by the solver.

use blockfrac_mesh::generate::{generate, BoreholeBox};
use blockfrac_mesh::BoundaryTag;

use super::{Row, Size, VerifyError, ROCK};
use crate::mech::{JointStiffness, MechInput, Mechanics, Support};
use crate::model::{BlockModel, FaceTag, Well};

/// Result of one virtual uniaxial test.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Uniaxial {
    /// Apparent Young's modulus, Pa.
    pub modulus: f64,
    /// Apparent Poisson's ratio.
    pub poisson: f64,
    /// `1 / (kn s)` of the effective-spacing estimate, 1/Pa.
    pub joint_compliance: f64,
}

/// The cube of the size: 1 m with 0.1 m edges (smoke), 2 m with 0.1 m edges (full).
pub fn cube(size: Size) -> Result<(f64, BlockModel), VerifyError> {
    let l = match size {
        Size::Smoke => 1.0,
        Size::Full => 2.0,
    };
    let mesh = generate(&BoreholeBox::plain([l; 3], 0.1))?;
    let model = BlockModel::build(
        &mesh,
        &Well {
            axis: [0.0, 0.0, 1.0],
            open_hole: [0.0, 0.0],
        },
    )?;
    Ok((l, model))
}

/// Uniaxial compression of `model` (a box of edge `l`, m) with the given joints.
pub fn uniaxial(
    model: &BlockModel,
    l: f64,
    joints: JointStiffness,
) -> Result<Uniaxial, VerifyError> {
    let sigma = 10e6;
    use Support::{Roller, Traction};
    let input = MechInput {
        elastic: ROCK,
        joints,
        supports: [Roller, Traction, Roller, Traction, Roller, Traction],
        stress0: [[0.0; 3]; 3],
        pore_pressure: 0.0,
        tolerance: 1e-9,
        max_iterations: 2000,
    };
    let mut mech = Mechanics::new(model, &input, &vec![false; model.joints.len()])?;
    mech.load_outer_sides(model, &[[0.0; 3], [0.0; 3], [0.0, 0.0, -sigma]])?;
    let mean = |tag: BoundaryTag, a: usize| {
        let (mut s, mut w) = (0.0, 0.0);
        for f in model
            .boundary
            .iter()
            .filter(|f| f.tag == FaceTag::Outer(tag))
        {
            let u: f64 = f.nodes.iter().map(|n| mech.u[3 * n.idx() + a]).sum::<f64>() / 3.0;
            s += f.area * u;
            w += f.area;
        }
        s / w
    };
    let ezz = mean(BoundaryTag::ZMax, 2) / l;
    let exx = mean(BoundaryTag::XMax, 0) / l;
    let eyy = mean(BoundaryTag::YMax, 1) / l;
    let volume = model.volume();
    let mut c = 0.0;
    for (j, jt) in model.joints.iter().enumerate() {
        let (kn, ks) = joints.of(model, j);
        let nz2 = jt.frame.n[2] * jt.frame.n[2];
        c += jt.area * (nz2 * nz2 / kn + nz2 * (1.0 - nz2) / ks);
    }
    Ok(Uniaxial {
        modulus: -sigma / ezz,
        poisson: -0.5 * (exx + eyy) / ezz,
        joint_compliance: c / volume,
    })
}

/// The acceptance rows: with `kn = 1000 E/h` (ks = kn / 2.5), E and nu within 1 % of the
/// block material's; with 3DEC's rule `kn = ks = 10 (K + 4G/3) / h`, the modulus drop
/// `1 - E_m/E_b` within 10 % of the effective-spacing estimate.
pub fn rows(size: Size) -> Result<Vec<Row>, VerifyError> {
    let (l, model) = cube(size)?;
    let name = format!(
        "uniaxial cube {l} m, {} blocks ({})",
        model.blocks.len(),
        if size == Size::Full { "full" } else { "smoke" }
    );
    let e = ROCK.youngs_modulus;
    let stiff = uniaxial(
        &model,
        l,
        JointStiffness::Scaled {
            kn_ratio: 1000.0,
            ks_ratio: 400.0,
            modulus: e,
        },
    )?;
    let rule = uniaxial(
        &model,
        l,
        JointStiffness::Scaled {
            kn_ratio: 10.0,
            ks_ratio: 10.0,
            modulus: ROCK.p_wave_modulus(),
        },
    )?;
    let predicted = 1.0 - 1.0 / (1.0 + e * rule.joint_compliance);
    let drop = 1.0 - rule.modulus / e;
    Ok(vec![
        Row {
            case: name.clone(),
            quantity: "E, GPa, kn = 1000 E/h".into(),
            reference: e / 1e9,
            computed: stiff.modulus / 1e9,
            error: (stiff.modulus / e - 1.0).abs(),
            tolerance: 0.01,
        },
        Row {
            case: name.clone(),
            quantity: "nu, kn = 1000 E/h".into(),
            reference: ROCK.poisson_ratio,
            computed: stiff.poisson,
            error: (stiff.poisson / ROCK.poisson_ratio - 1.0).abs(),
            tolerance: 0.01,
        },
        Row {
            case: name,
            quantity: "modulus drop 1 - E_m/E_b, kn = ks = 10 (K+4G/3)/h vs 1/E_b + 1/(kn s)"
                .into(),
            reference: predicted,
            computed: drop,
            error: (drop / predicted - 1.0).abs(),
            tolerance: 0.10,
        },
    ])
}
