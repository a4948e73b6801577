//! The casing under the cased wall: it holds a wall block that a pressurised fracture
//! pushes into the hole, with its radial stiffness.

use blockfrac_mesh::generate::{generate, BoreholeBox};
use blockfrac_sim::mech::{Mechanics, CASING_STIFFNESS};
use blockfrac_sim::model::{FaceTag, Well};
use blockfrac_sim::testing::{mech_input, small_borehole};
use blockfrac_sim::BlockModel;

const MPA: f64 = 1e6;

/// The small borehole model with the open hole from 0.15 to 0.45 m (cased below and
/// above).
fn model() -> (BoreholeBox, BlockModel) {
    let p = small_borehole();
    let mesh = generate(&p).unwrap();
    let m = BlockModel::build(
        &mesh,
        &Well {
            axis: p.axis,
            open_hole: [0.15, 0.45],
        },
    )
    .unwrap();
    (p, m)
}

fn stress0() -> [[f64; 3]; 3] {
    [
        [-40.0 * MPA, 0.0, 0.0],
        [0.0, -30.0 * MPA, 0.0],
        [0.0, 0.0, -50.0 * MPA],
    ]
}

/// A block of the cased wall, cut out by open joints on all its faces: raising the
/// pressure in those joints by `dp` = 20 MPa pushes it into the hole with the force
/// `dp A n` (A, n: its wall face; the wall face keeps the excavation's 20 MPa). The
/// casing under its wall nodes carries that force (to 1 %: the residual springs of the
/// open joints take about 1e-6 of it), and its wall face moves `dp / k_c` toward the hole
/// (k_c = [`CASING_STIFFNESS`], to 1 %: the springs the solver sees have the casing's
/// stiffness). Without the casing only those residual springs hold it, and it moves a
/// thousand times as far or more.
#[test]
fn the_casing_holds_a_cut_out_wall_block() {
    let (_, model) = model();
    let face = model
        .boundary
        .iter()
        .filter(|f| f.tag == FaceTag::Cased)
        .min_by(|a, b| {
            (a.centroid[2] - 0.07)
                .abs()
                .total_cmp(&(b.centroid[2] - 0.07).abs())
        })
        .copied()
        .unwrap();
    let block = face.block;
    let cut: Vec<usize> = (0..model.joints.len())
        .filter(|&j| model.joints[j].blocks.contains(&block))
        .collect();
    assert!(cut.len() >= 3, "a wall block has three joints or more");
    let open: Vec<bool> = (0..model.joints.len()).map(|j| cut.contains(&j)).collect();
    let input = mech_input(100.0, stress0(), 20.0 * MPA);
    let dp = 20.0 * MPA;
    let nodes = model.blocks[block.idx()].nodes;
    // The casing's force on the block along n, N, and the mean displacement of its wall
    // face's nodes toward the hole (from the solve), m.
    let push = |cement: bool| {
        let mut m = Mechanics::new(&model, &input, &open).unwrap();
        m.solve(&model).unwrap();
        m.excavate(&model, 20.0 * MPA).unwrap();
        if cement {
            m.cement_casing(&model).unwrap();
        }
        let before = m.u.clone();
        for &j in &cut {
            m.set_joint_pressure(j, 20.0 * MPA + dp);
        }
        // A plain solve: the open joints stay open.
        m.solve(&model).unwrap();
        let force: f64 = m
            .casing_state()
            .iter()
            .filter(|c| nodes.iter().any(|n| n.0 == c.node))
            .map(|c| c.force * (0..3).map(|a| c.normal[a] * face.normal[a]).sum::<f64>())
            .sum();
        let moved = face
            .nodes
            .iter()
            .map(|n| {
                (0..3)
                    .map(|a| face.normal[a] * (m.u[3 * n.idx() + a] - before[3 * n.idx() + a]))
                    .sum::<f64>()
            })
            .sum::<f64>()
            / 3.0;
        (force, moved)
    };
    let (force, held) = push(true);
    let expected = dp * face.area;
    assert!(
        (force - expected).abs() <= 0.01 * expected,
        "the casing carries {force:.4e} N, dp A = {expected:.4e} N"
    );
    let expected_move = dp / CASING_STIFFNESS;
    assert!(
        (held - expected_move).abs() <= 0.01 * expected_move,
        "the block moves {held:.4e} m toward the hole, dp / k_c = {expected_move:.4e} m"
    );
    let (_, free) = push(false);
    assert!(
        free >= 1e3 * held,
        "without the casing the block moves {free:.4e} m into the hole, with it {held:.4e} m"
    );
}
