use super::*;
use crate::mech::operator::dot;
use crate::mech::pcg::{pcg, Preconditioner};
use crate::testing::{mech_input, model_of, sine_load, small_borehole};

/// A closed surface of joints held frictionless (soft in shear) ties no nodes in the
/// coarse level: its vertices split, so the coarse level holds the sliding of the ball of
/// blocks it encloses, and a solve needs fewer iterations than with the surface tied (the
/// coarse space before held joints were left untied).
#[test]
fn held_joints_slide_in_the_coarse_level() {
    let model = model_of(&small_borehole()).expect("model");
    let stress0 = [[-40e6, 1e6, 0.0], [1e6, -30e6, 0.0], [0.0, 0.0, -50e6]];
    let input = mech_input(100.0, stress0, 20e6);
    let n = model.joints.len();
    let mut mech = Mechanics::new(&model, &input, &vec![false; n]).expect("mechanics");
    let inside: Vec<bool> = (0..model.blocks.len())
        .map(|b| {
            let c = (0..4).fold([0.0; 3], |c, i| {
                let p = model.node_positions[4 * b + i];
                [c[0] + p[0] / 4.0, c[1] + p[1] / 4.0, c[2] + p[2] / 4.0]
            });
            ((c[0] - 0.35).powi(2) + c[1].powi(2) + (c[2] - 0.3).powi(2)).sqrt() < 0.15
        })
        .collect();
    let surface: Vec<usize> = (0..n)
        .filter(|&j| {
            let [a, b] = model.joints[j].blocks;
            inside[a.idx()] != inside[b.idx()]
        })
        .collect();
    assert!(
        surface.len() > 20,
        "{} joints on the surface",
        surface.len()
    );
    for &j in &surface {
        mech.held_ks[j] = mech.held_stiffness(j);
    }
    mech.set_springs(&model, &surface);
    let tied = Coarse::new(&model, &mech.op, &mech.joint_active).expect("tied");
    mech.refactor(&model).expect("refactor");
    assert!(
        mech.pre.coarse().count > tied.count,
        "held: {} coarse nodes, tied: {}",
        mech.pre.coarse().count,
        tied.count
    );
    let op = &mech.op;
    let b = sine_load(op);
    let reference = dot(&b, &b).sqrt();
    let iterations = |pre: &Preconditioner| {
        let mut x = vec![0.0; op.len()];
        pcg(op, pre, &b, &mut x, reference, 1e-8, 2000)
            .expect("converges")
            .iterations
    };
    let untied = iterations(&mech.pre);
    let with_ties = iterations(&Preconditioner::new(op, tied).expect("preconditioner"));
    assert!(
        untied < with_ties,
        "untied {untied}, tied {with_ties} iterations"
    );
}

/// One face per front edge: on a pressurised pre-cut penny with a toughness every
/// estimate passes, the joints the front checks find over their toughness are exactly
/// each front edge's face of largest `K_face`, and some edge has more than one face
/// over it (so checking every face would break more).
#[test]
fn the_front_checks_one_face_per_edge() {
    use crate::joint::Toughness;
    use std::collections::{BTreeMap, BTreeSet};

    let (model, cut) = crate::testing::pre_cut_penny(0.3, 0.1).expect("model");
    let input = mech_input(12.0, [[0.0; 3]; 3], 0.0);
    let mut mech = Mechanics::new(&model, &input, &cut).expect("mechanics");
    let toughness = Toughness {
        k_ic: 1.0,
        plane_modulus: 20e9 / (1.0 - 0.0625),
    };
    let params = crate::testing::toughness_params(&model, &input, toughness);
    mech.set_joint_params(&model, params).expect("params");
    for j in (0..cut.len()).filter(|&j| cut[j]) {
        mech.set_joint_pressure(j, 10e6);
    }
    mech.solve(&model).expect("solve");

    let estimates = mech.front_estimates(&model);
    // Each front edge (its cracked joint and knots) and the faces ahead of it.
    type Faces = Vec<(f64, usize)>;
    let mut per_edge: BTreeMap<(usize, [crate::ids::KnotId; 2]), Faces> = BTreeMap::new();
    for e in &estimates {
        per_edge
            .entry((e.cracked, e.edge))
            .or_default()
            .push((e.k_face, e.joint));
    }
    let winners: BTreeSet<usize> = per_edge
        .values()
        .filter_map(|faces| {
            let best = faces
                .iter()
                .copied()
                .max_by(|a, b| a.0.total_cmp(&b.0).then(b.1.cmp(&a.1)))?;
            (best.0 >= 1.0).then_some(best.1)
        })
        .collect();
    let several = per_edge
        .values()
        .filter(|faces| faces.iter().filter(|f| f.0 >= 1.0).count() > 1)
        .count();
    assert!(several > 0, "no edge with two faces over the toughness");
    let over: BTreeSet<usize> = mech
        .front_checks(&model)
        .into_iter()
        .filter(|(_, c)| c.excess >= 0.0)
        .map(|(j, _)| j)
        .collect();
    assert_eq!(over, winners, "{several} edges with several faces over");
}
