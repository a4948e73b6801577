use blockfrac_sim::verification::{run_all, Size};
fn main() {
    let full = std::env::args().any(|a| a == "--full");
    let t = std::time::Instant::now();
    let rows = run_all(if full { Size::Full } else { Size::Smoke }).unwrap();
    for r in &rows {
        println!("{r}");
    }
    println!("{:.1} s", t.elapsed().as_secs_f64());
}
