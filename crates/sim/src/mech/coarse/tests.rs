use super::*;
use crate::mech::operator::is_partly_open;
use crate::mech::Mechanics;
use crate::testing::{mech_input, model_of, sine_load, small_borehole};
use faer::linalg::solvers::Solve;
use faer::Side;

/// The small borehole model with the joints within 0.15 m of the well axis open (so
/// that vertices split and residual springs join coarse nodes), its mechanics and
/// the active flags.
fn setup() -> (BlockModel, Mechanics, Vec<bool>) {
    let model = model_of(&small_borehole()).expect("model");
    let stress0 = [[-40e6, 1e6, 0.0], [1e6, -30e6, 0.0], [0.0, 0.0, -50e6]];
    let input = mech_input(100.0, stress0, 20e6);
    let open: Vec<bool> = model
        .joints
        .iter()
        .map(|j| j.centroid[0].hypot(j.centroid[1]) < 0.15)
        .collect();
    assert!(open.iter().any(|&o| o) && !open.iter().all(|&o| o));
    let mech = Mechanics::new(&model, &input, &open).expect("mechanics");
    (model, mech, open.iter().map(|&o| !o).collect())
}

/// `y = A x` from the lower triangle.
fn sym_mul(a: &Csc, x: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; x.len()];
    for j in 0..x.len() {
        for k in a.col_ptr[j]..a.col_ptr[j + 1] {
            let i = a.row_idx[k];
            y[i] += a.values[k] * x[j];
            if i != j {
                y[j] += a.values[k] * x[i];
            }
        }
    }
    y
}

fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// `A_c v = P^T A P v` (to 1e-9) with open joints, partly open ones (the operator's
/// weight on their open sub-contacts) and springs to the ground.
#[test]
fn coarse_matrix_is_the_galerkin_product() {
    let (model, mut mech, active) = setup();
    // Springs to the ground (as the casing's) on a few nodes: symmetric 3 x 3.
    let ground = [3usize, 41, 400, 401, 2001]
        .iter()
        .map(|&n| {
            let m: [f64; 9] = std::array::from_fn(|i| {
                let (a, b) = (i / 3, i % 3);
                1e9 * (1.0 + (a + b) as f64 + if a == b { 5.0 } else { 0.0 })
            });
            (n as u32, m)
        })
        .collect();
    mech.op.set_ground(ground);
    // Partly open joints around the open ones: one or two open sub-contacts, whose
    // residual springs (the operator's weight on them) must join the groups they
    // separate.
    for (j, jt) in model.joints.iter().enumerate() {
        let r = jt.centroid[0].hypot(jt.centroid[1]);
        if active[j] && (0.15..0.25).contains(&r) {
            mech.op.contact_open[j] = [1, 2, 4, 3, 6][j % 5];
        }
    }
    let op = mech.operator();
    let tie = ties(&active, &op.contact_open);
    assert!(
        tie.iter().any(|&t| is_partly_open(t)),
        "no partly open joint"
    );
    let node_coarse = Coarse::grouping(&model, &tie);
    let knots = model
        .node_knot
        .iter()
        .map(|k| k.0 as usize + 1)
        .max()
        .unwrap();
    let count = node_coarse.iter().map(|&c| c as usize + 1).max().unwrap();
    assert!(count > knots, "the open joints split vertices");
    let (free_index, nfree, a) = Coarse::assemble(&model, op, &op.joint_k, &tie, &node_coarse);
    let v: Vec<f64> = (0..nfree).map(|i| (0.7 * i as f64).sin()).collect();
    let y = sym_mul(&a, &v);
    // P^T A P v.
    let dof = |d: usize| free_index[3 * node_coarse[d / 3] as usize + d % 3];
    let u: Vec<f64> = (0..op.len())
        .map(|d| {
            if dof(d) == u32::MAX {
                0.0
            } else {
                v[dof(d) as usize]
            }
        })
        .collect();
    let mut au = vec![0.0; op.len()];
    op.apply(&u, &mut au);
    let mut y_ref = vec![0.0; nfree];
    for (d, &f) in au.iter().enumerate() {
        if dof(d) != u32::MAX {
            y_ref[dof(d) as usize] += f;
        }
    }
    let diff: Vec<f64> = y.iter().zip(&y_ref).map(|(a, b)| a - b).collect();
    assert!(
        max_abs(&diff) <= 1e-9 * max_abs(&y_ref),
        "{} vs {}",
        max_abs(&diff),
        max_abs(&y_ref)
    );
}

/// Against faer's own double-precision factorisation (AMD ordering) of the same
/// matrix, in the energy norm (what matters for a preconditioner). With the joints
/// around the well open, blocks held only by residual springs make `A_c` so
/// ill-conditioned that even the double-precision residual is 6e-9 of `b`; the
/// single-precision entries then leave an energy-norm error of 4e-5.
#[test]
fn solve_matches_a_double_precision_factorisation() {
    let (model, mech, active) = setup();
    let op = mech.operator();
    let coarse = Coarse::new(&model, op, &active).expect("factor");
    let (_, n, a) = Coarse::assemble(&model, op, &op.joint_k, &coarse.ties, &coarse.node_coarse);
    assert_eq!(n, coarse.unknowns());
    let b: Vec<f64> = (0..n).map(|i| (0.37 * i as f64).sin()).collect();
    let mut x = b.clone();
    let mut scratch = vec![0.0; coarse.factor.scratch_len()];
    coarse.factor.solve_in_place(&mut x, &mut scratch);
    let sym = faer::sparse::SymbolicSparseColMat::new_checked(
        n,
        n,
        a.col_ptr.clone(),
        None,
        a.row_idx.clone(),
    );
    let llt = faer::sparse::SparseColMat::new(sym, a.values.clone())
        .sp_cholesky(Side::Lower)
        .expect("positive definite");
    let mut x_ref = b.clone();
    llt.solve_in_place(faer::MatMut::from_column_major_slice_mut(&mut x_ref, n, 1));
    let e: Vec<f64> = x.iter().zip(&x_ref).map(|(x, r)| x - r).collect();
    let energy = |v: &[f64]| {
        let av = sym_mul(&a, v);
        v.iter().zip(&av).map(|(v, av)| v * av).sum::<f64>().sqrt()
    };
    let ratio = energy(&e) / energy(&x_ref);
    assert!(ratio < 1e-3, "energy-norm error {ratio:.3e}");
}

#[test]
fn solve_is_independent_of_the_thread_count() {
    let (model, mech, active) = setup();
    let op = mech.operator();
    let r: Vec<f64> = (0..op.len()).map(|d| (0.37 * d as f64).sin()).collect();
    let run = |threads: usize| {
        crate::testing::with_threads(threads, || {
            let coarse = Coarse::new(&model, op, &active).expect("factor");
            let mut z = vec![0.0; op.len()];
            coarse.add_correction(&r, &mut z, &mut Vec::new());
            z.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        })
    };
    assert!(run(1) == run(2), "1 and 2 threads differ");
}

#[test]
fn nested_dissection_orders_every_node_once() {
    let (model, mech, active) = setup();
    let tie = ties(&active, &mech.operator().contact_open);
    let node_coarse = Coarse::grouping(&model, &tie);
    let count = node_coarse.iter().map(|&c| c as usize + 1).max().unwrap();
    let mut pos = vec![[0.0; 3]; count];
    for (n, &c) in node_coarse.iter().enumerate() {
        pos[c as usize] = model.node_positions[n];
    }
    let (ptr, adj) = Coarse::graph(&model, &node_coarse, count, &tie);
    // Every third node, as if the others were fixed.
    let nodes: Vec<u32> = (0..count as u32).filter(|c| c % 3 != 1).collect();
    let mut order = nested_dissection(&nodes, &pos, &ptr, &adj);
    assert_eq!(order, nested_dissection(&nodes, &pos, &ptr, &adj));
    order.sort_unstable();
    assert_eq!(order, nodes);
}

/// `z^T A z` of a block-node vector, with the fine operator.
fn energy_fine(op: &Operator, z: &[f64]) -> f64 {
    let mut az = vec![0.0; z.len()];
    op.apply(z, &mut az);
    z.iter().zip(&az).map(|(a, b)| a * b).sum::<f64>().sqrt()
}

/// Opening joints that split vertices, twice (two shells around a point): the coarse
/// level updated with a border (no refactorisation) spans the space of the coarse level
/// factored afresh for the new active set and gives its coarse correction, to the
/// single-precision factors' rounding (energy norm); the same bits with 1 and 2
/// threads. The opened joints keep a hundredth of their springs, so that no block is
/// held only by residual springs (which would leave the comparison to the rounding of
/// near-singular modes).
#[test]
fn a_bordered_update_equals_a_fresh_factorisation() {
    let model = model_of(&small_borehole()).expect("model");
    let stress0 = [[-40e6, 1e6, 0.0], [1e6, -30e6, 0.0], [0.0, 0.0, -50e6]];
    let input = mech_input(100.0, stress0, 20e6);
    let mut active = vec![true; model.joints.len()];
    let mut mech = Mechanics::new(&model, &input, &vec![false; active.len()]).expect("mechanics");
    let mut current = Coarse::new(&model, mech.operator(), &active).expect("factor");
    let mut appended = 0;
    let at = |c: [f64; 3]| ((c[0] - 0.17).powi(2) + c[1].powi(2) + (c[2] - 0.3).powi(2)).sqrt();
    for shell in [0.0..0.03, 0.03..0.045] {
        for (j, jt) in model.joints.iter().enumerate() {
            if active[j] && shell.contains(&at(jt.centroid)) {
                active[j] = false;
                mech.op.joint_k[j] = mech.op.joint_k[j].map(|v| 0.01 * v);
            }
        }
        let op = mech.operator();
        let tie = ties(&active, &op.contact_open);
        current = match current.updated(&model, op, &tie) {
            Update::Updated(c) => *c,
            Update::Same => panic!("the shell split no vertex"),
            Update::Refactor => panic!("refactor asked for"),
        };
        assert!(current.border_unknowns() > appended);
        appended = current.border_unknowns();
    }
    let op = mech.operator();
    let fresh = Coarse::new(&model, op, &active).expect("factor");
    assert_eq!(
        fresh.unknowns(),
        current.unknowns(),
        "the same coarse space"
    );
    let r = sine_load(op);
    let solve = |c: &Coarse| {
        let mut z = vec![0.0; op.len()];
        c.add_correction(&r, &mut z, &mut Vec::new());
        z
    };
    let (zb, zf) = (solve(&current), solve(&fresh));
    let e: Vec<f64> = zb.iter().zip(&zf).map(|(a, b)| a - b).collect();
    let ratio = energy_fine(op, &e) / energy_fine(op, &zf);
    assert!(ratio < 1e-4, "energy-norm difference {ratio:.3e}");
    let bits = |threads: usize| {
        crate::testing::with_threads(threads, || {
            solve(&current)
                .iter()
                .map(|v| v.to_bits())
                .collect::<Vec<_>>()
        })
    };
    assert!(bits(1) == bits(2), "1 and 2 threads differ");
}
