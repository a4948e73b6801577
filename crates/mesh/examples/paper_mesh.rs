//! Generate the paper's mesh and print its statistics.
//!
//! `cargo run -p blockfrac-mesh --release --example paper_mesh [seed] [grading_distance]`
use blockfrac_mesh::generate::{edge_stats, generate_with_stats, quality_stats, BoreholeBox};

fn main() {
    let mut p = BoreholeBox::paper();
    let args: Vec<String> = std::env::args().collect();
    if let Some(s) = args.get(1) {
        p.seed = s.parse().expect("seed");
    }
    if let Some(s) = args.get(2) {
        p.grading_distance = s.parse().expect("grading distance");
    }
    if args.get(3).map(|s| s == "plane").unwrap_or(false) {
        p.plane_normal = Some([0.0, 1.0, 0.0]);
    }
    let (m, st) = match generate_with_stats(&p) {
        Ok(x) => x,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    let q = quality_stats(&m).unwrap();
    let near = edge_stats(&m, p.axis, 0.0, 0.5).unwrap();
    let far = edge_stats(&m, p.axis, 1.5, f64::INFINITY).unwrap();
    let below = (0..m.tets.len())
        .filter(|&t| blockfrac_mesh::quality::radius_ratio(&m.tet_points(t)) < 0.2)
        .count();
    println!("grading_distance {} m, seed {}", p.grading_distance, p.seed);
    println!(
        "tets {} vertices {} wall segments {}",
        m.tets.len(),
        m.points.len(),
        st.wall_segments
    );
    println!(
        "radius ratio min {:.4} median {:.4} p99 {:.4}; {} tets below 0.2",
        q.min, q.median, q.p99, below
    );
    println!(
        "edges within 0.5 m of axis:min {:.4} median {:.4} p99 {:.4} max {:.4} m ({} edges)",
        near.min, near.median, near.p99, near.max, near.count
    );
    println!(
        "edges beyond r = 1.5 m:     min {:.4} median {:.4} p99 {:.4} max {:.4} m ({} edges)",
        far.min, far.median, far.p99, far.max, far.count
    );
    println!(
        "time {:.3} s, quality passes {}",
        st.seconds, st.quality_passes
    );
}
