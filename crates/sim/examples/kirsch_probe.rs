use blockfrac_mesh::generate::{generate, BoreholeBox};
use blockfrac_sim::mech::element::Elastic;
use blockfrac_sim::mech::{MechInput, Mechanics, Support};
use blockfrac_sim::{BlockModel, Well};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let knr: f64 = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(100.0);
    let t = Instant::now();
    let p = BoreholeBox::paper();
    let mesh = generate(&p).unwrap();
    let model = BlockModel::build(
        &mesh,
        &Well {
            axis: [0.0, 0.0, 1.0],
            open_hole: [0.0, 3.0],
        },
    )
    .unwrap();
    println!(
        "mesh+model {:.2} s, {} blocks",
        t.elapsed().as_secs_f64(),
        model.blocks.len()
    );
    let e = Elastic {
        youngs_modulus: 20e9,
        poisson_ratio: 0.25,
    };
    let kn = knr * 20e9 / 0.2;
    let input = MechInput {
        elastic: e,
        joints: blockfrac_sim::mech::JointStiffness::Uniform { kn, ks: kn / 2.5 },
        supports: [Support::Traction; 6],
        stress0: [[-40e6, 0.0, 0.0], [0.0, -30e6, 0.0], [0.0, 0.0, -50e6]],
        pore_pressure: 20e6,
        tolerance: 1e-6,
        max_iterations: 2000,
    };
    let t = Instant::now();
    let open = vec![false; model.joints.len()];
    let mut m = Mechanics::new(&model, &input, &open).unwrap();
    println!("setup {:.2} s {:?}", t.elapsed().as_secs_f64(), m.setup);
    let r = m.unbalanced(&model);
    let rn = blockfrac_sim::mech::operator::dot(&r, &r).sqrt();
    println!(
        "in-situ unbalanced ratio {:.3e}",
        rn / m.applied_norm(&model)
    );
    let t = Instant::now();
    let s = m.excavate(&model, 20e6).unwrap();
    println!("excavate {:.2} s {:?}", t.elapsed().as_secs_f64(), s);
    // hoop stress along x (theta = 0, sigma_H direction) and y at mid-height
    let a = 0.15;
    for (name, dir) in [("x", [1.0, 0.0]), ("y", [0.0, 1.0])] {
        let mut rows = vec![];
        for (b, blk) in model.blocks.iter().enumerate() {
            let c = [0, 1, 2].map(|k| {
                blk.nodes
                    .iter()
                    .map(|n| model.node_positions[n.idx()][k])
                    .sum::<f64>()
                    / 4.0
            });
            if (c[2] - 1.5).abs() > 0.3 {
                continue;
            }
            let r = (c[0] * c[0] + c[1] * c[1]).sqrt();
            let along = (c[0] * dir[0] + c[1] * dir[1]) / r;
            if along < 0.97 {
                continue;
            }
            let s = m.block_stress(b);
            // hoop: component along the perpendicular direction
            let tdir = [-c[1] / r, c[0] / r];
            let rdir = [c[0] / r, c[1] / r];
            let comp =
                |u: [f64; 2]| s[0] * u[0] * u[0] + s[1] * u[1] * u[1] + 2.0 * s[5] * u[0] * u[1];
            rows.push((r, -comp(tdir), -comp(rdir)));
        }
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        for &(r, tt, rr) in rows.iter().step_by((rows.len() / 15).max(1)) {
            let th: f64 = if name == "x" {
                0.0
            } else {
                std::f64::consts::FRAC_PI_2
            };
            let q = (a / r) * (a / r);
            let (sh_, sh) = (40e6, 30e6);
            let pw = 20e6;
            let ktt = -pw * q + (sh_ + sh) / 2.0 * (1.0 + q)
                - (sh_ - sh) / 2.0 * (1.0 + 3.0 * q * q) * (2.0 * th).cos();
            let krr = pw * q
                + (sh_ + sh) / 2.0 * (1.0 - q)
                + (sh_ - sh) / 2.0 * (1.0 - 4.0 * q + 3.0 * q * q) * (2.0 * th).cos();
            println!(
                "{name} r/a {:.2}  tt {:.2} (K {:.2})  rr {:.2} (K {:.2}) MPa",
                r / a,
                tt / 1e6,
                ktt / 1e6,
                rr / 1e6,
                krr / 1e6
            );
        }
    }
}
