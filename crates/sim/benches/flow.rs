//! Flow hot path on the paper's model: one backward-Euler step (assembly, numeric
//! Cholesky refactorisation on the fixed pattern, solve, volume balance) on the whole
//! network, every joint conducting at a0 = 10 um, water (mu = 1e-3 Pa.s,
//! K_f = 2.2e9 Pa), open hole 1-2 m, outer sides drained. Target: <= 50 ms per solve.
//!
//! Run: `cargo bench -p blockfrac-sim --bench flow`.

use std::hint::black_box;
use std::time::Duration;

use blockfrac_mesh::generate::{generate, BoreholeBox};
use blockfrac_sim::flow::{FlowNetwork, FlowParams, FlowSolver, OuterBoundary, WellControl};
use blockfrac_sim::{BlockModel, Well};
use criterion::{criterion_group, criterion_main, Criterion};

fn bench_flow(c: &mut Criterion) {
    let mesh = generate(&BoreholeBox::paper()).expect("paper mesh");
    let model = BlockModel::build(
        &mesh,
        &Well {
            axis: [0.0, 0.0, 1.0],
            open_hole: [1.0, 2.0],
        },
    )
    .expect("paper model");
    let net = FlowNetwork::from_model(&model).expect("network");
    let ne = net.element_count();
    let params = FlowParams {
        viscosity: 1e-3,
        bulk_modulus: 2.2e9,
        pore_pressure: 20e6,
        well_volume: 0.05,
        boundary: [OuterBoundary::Drained; 6],
        leak_off_coefficient: 0.0,
    };
    let t0 = std::time::Instant::now();
    let mut solver =
        FlowSolver::new(net, params, &vec![10e-6; ne], &vec![true; ne]).expect("solver");
    eprintln!(
        "flow network: {ne} elements, {} unknowns, {} lower-triangle entries; setup (pattern + symbolic) {:.3} s",
        solver.unknowns(),
        solver.pattern_entries(),
        t0.elapsed().as_secs_f64()
    );
    let mut g = c.benchmark_group("flow");
    g.sample_size(20).measurement_time(Duration::from_secs(10));
    g.bench_function("step_paper_network", |b| {
        b.iter(|| {
            black_box(
                solver
                    .step(black_box(0.1), WellControl::Rate(1e-4))
                    .expect("step"),
            )
        })
    });
    g.finish();
    let r = solver.step(0.1, WellControl::Rate(1e-4)).expect("step");
    eprintln!(
        "after {:.1} s: p_w = {:.4e} Pa, balance error {:.2e}, dt / explicit limit {:.2e}",
        r.time,
        r.well_pressure,
        r.balance.relative_error(),
        r.explicit_ratio
    );
}

criterion_group!(benches, bench_flow);
criterion_main!(benches);
