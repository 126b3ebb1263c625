//! A 5 cm Yoshikawa map of the Panda's reachable box for the paper's flange orientation
//! (CAD&A 2023: R = [[0,0,1],[0,1,0],[−1,0,0]]), and its best z slice.
//!
//! `cargo run --release -p optimiser --example panda_map`
use kinematics::preset;
use optimiser::workspace::{build_map, Axis, MapSpec};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let panda = preset::load("panda")?;
    let spec = MapSpec::panda_5cm();
    let t0 = std::time::Instant::now();
    let map = build_map(&panda, &spec)?;
    let best = map.best().unwrap();
    println!(
        "{} points, {} reachable, best m = {:.4} at {:?}, in {:?}",
        map.points.len(),
        map.reachable(),
        best.index.unwrap(),
        best.position,
        t0.elapsed()
    );
    if let Some((_, z, n)) = map.best_slice(Axis::Z, 0.5) {
        println!("best z slice: z = {z:.2} m with {n} points at >= 50 % of the best");
    }
    Ok(())
}
