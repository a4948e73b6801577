//! The casing under the cased wall: it holds a wall block that a pressurised fracture
//! pushes into the hole, and lets go where the wall moves away from it.

use blockfrac_mesh::generate::{generate, BoreholeBox};
use blockfrac_sim::mech::fracture::FailureSettings;
use blockfrac_sim::mech::Mechanics;
use blockfrac_sim::model::{FaceTag, Well};
use blockfrac_sim::verification::{mech_input, small_borehole};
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
/// `dp A n` (A, n: its wall face; the wall face keeps the excavation's 20 MPa), and the
/// casing under its wall nodes carries that force (to 1 %: the residual springs of the
/// open joints take 1e-8 of it). Without the casing only those residual springs hold
/// it, and it moves a million times as far.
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
    // The casing's force on the block along n, N, and the block's mean displacement
    // toward the hole, m.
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
        // A plain solve: the open joints stay open and the supports in contact (the
        // release is the next test's).
        m.solve(&model).unwrap();
        let force: f64 = m
            .casing_state()
            .iter()
            .filter(|c| nodes.iter().any(|n| n.0 == c.node))
            .map(|c| c.force * (0..3).map(|a| c.normal[a] * face.normal[a]).sum::<f64>())
            .sum();
        let moved = nodes
            .iter()
            .map(|n| {
                (0..3)
                    .map(|a| face.normal[a] * (m.u[3 * n.idx() + a] - before[3 * n.idx() + a]))
                    .sum::<f64>()
            })
            .sum::<f64>()
            / 4.0;
        (force, moved)
    };
    let (force, held) = push(true);
    let expected = dp * face.area;
    assert!(
        (force - expected).abs() <= 0.01 * expected,
        "the casing carries {force:.4e} N, dp A = {expected:.4e} N"
    );
    let (_, free) = push(false);
    assert!(
        held > 0.0 && free >= 1e6 * held,
        "without the casing the block moves {free:.4e} m into the hole, with it {held:.4e} m"
    );
}

/// Pressurising the open hole to 35 MPa pushes its wall out, and the cased wall next to
/// it follows away from the casing: those supports let go (no spring pulls on the rock),
/// the others stay in contact and push (none pulls).
#[test]
fn the_casing_lets_go_where_the_wall_moves_away() {
    let (_, model) = model();
    let input = mech_input(100.0, stress0(), 20.0 * MPA);
    let mut m = Mechanics::new(&model, &input, &vec![false; model.joints.len()]).unwrap();
    m.solve(&model).unwrap();
    m.excavate(&model, 20.0 * MPA).unwrap();
    m.cement_casing(&model).unwrap();
    let at_cementing = m.casing_state();
    assert!(!at_cementing.is_empty());
    assert!(at_cementing.iter().all(|c| c.contact && c.gap == 0.0));
    m.set_well_pressure(&model, 35.0 * MPA);
    m.solve_with_failure(&model, &FailureSettings::default())
        .unwrap();
    let state = m.casing_state();
    let released = state.iter().filter(|s| !s.contact).count();
    assert!(
        released > 0 && released < state.len(),
        "{released} of {} supports released",
        state.len()
    );
    let worst_pull = state
        .iter()
        .filter(|s| s.contact)
        .map(|s| s.gap)
        .fold(f64::INFINITY, f64::min);
    assert!(
        worst_pull >= 0.0,
        "a support in contact pulls: gap {worst_pull:.3e} m"
    );
    let worst_overlap = state
        .iter()
        .filter(|s| !s.contact)
        .map(|s| s.gap)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        worst_overlap <= 0.0,
        "a released node moved into the casing by {worst_overlap:.3e} m"
    );
}
