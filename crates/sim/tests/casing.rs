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

/// A block of the cased wall, cut out by open joints on all its faces, whose fluid
/// pressure rises by `dp` = 20 MPa over the excavation's: the fluid reaches the casing
/// at those joints' knots, which are all its wall face's nodes, so the wall face carries
/// the joints' pressure too (`Mechanics::add_fracture_on_casing`) and the block is in
/// balance. The casing under it carries under 1 % of `dp A` (A: its wall face) and its
/// wall face moves under 1 % of `dp / k_c` (k_c = [`CASING_STIFFNESS`]): the force
/// `dp A` that the casing would take if the wall face kept the excavation's pressure,
/// and the displacement it would give.
#[test]
fn fluid_that_reaches_the_casing_balances_a_cut_out_wall_block() {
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
    let unbalanced = dp * face.area;
    assert!(
        force.abs() <= 0.01 * unbalanced,
        "the casing carries {force:.4e} N, dp A = {unbalanced:.4e} N"
    );
    let unbalanced_move = dp / CASING_STIFFNESS;
    assert!(
        held.abs() <= 0.01 * unbalanced_move,
        "the block moves {held:.4e} m toward the hole, dp / k_c = {unbalanced_move:.4e} m"
    );
}
