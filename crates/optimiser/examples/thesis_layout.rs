//! Runs the embedded thesis scenario and prints each plane's grid and refined optima.
//!
//! `cargo run --release -p optimiser --example thesis_layout`
use optimiser::layout::optimise;
use optimiser::layout::scenario::Scenario;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sc = Scenario::thesis();
    let t0 = std::time::Instant::now();
    let station = sc.station()?;
    let problem = sc.problem(&station);
    for plane in optimise(&problem)? {
        for o in &plane.objectives {
            let r = o.refined.as_ref();
            println!(
                "plane {:>2} {:8}: grid {:?} {:.4}; refined {:?} {:.4} ({} evaluations)",
                plane.map.plane.name,
                o.name,
                o.grid.base,
                o.grid.value,
                r.map(|r| r.base),
                r.map_or(0.0, |r| r.value),
                r.and_then(|r| r.evaluations).unwrap_or(0)
            );
        }
    }
    println!("elapsed {:?}", t0.elapsed());
    Ok(())
}
