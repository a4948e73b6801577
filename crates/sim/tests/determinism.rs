//! Determinism: the same model solved with 1 and with 2 threads gives bit-identical
//! displacements and stresses.

use blockfrac_sim::mech::Mechanics;
use blockfrac_sim::testing::with_threads;
use blockfrac_sim::testing::{mech_input, model_of, small_borehole};

fn solve() -> (Vec<u64>, usize) {
    let model = model_of(&small_borehole()).unwrap();
    let stress0 = [[-40e6, 1e6, 0.0], [1e6, -30e6, 0.0], [0.0, 0.0, -50e6]];
    let input = mech_input(100.0, stress0, 20e6);
    let mut m = Mechanics::new(&model, &input, &vec![false; model.joints.len()]).unwrap();
    let s = m.excavate(&model, 25e6).unwrap();
    let mut bits: Vec<u64> = m.u.iter().map(|x| x.to_bits()).collect();
    for b in 0..model.blocks.len() {
        bits.extend(m.block_stress(b).map(f64::to_bits));
    }
    (bits, s.iterations)
}

#[test]
fn one_and_two_threads_give_identical_results() {
    let (a, ia) = with_threads(1, solve);
    let (b, ib) = with_threads(2, solve);
    assert!(ia > 0);
    assert_eq!(ia, ib, "CG iteration counts differ");
    assert!(a == b, "results differ between 1 and 2 threads");
}
