//! Writes `data/rtde/sample-session.csv`: a synthetic recording in the RTDE CSV layout (a
//! simulated control subject, 2 repetitions in EASY mode, logged at 125 Hz, forces with 0.2 N of
//! sensor noise), for tests and for trying `rehab-layout import-rtde`.
//!
//! `cargo run -p exercise --example make_rtde_sample`
use exercise::session::{simulate, Collect};
use exercise::subject::SubjectParams;
use exercise::ExerciseConfig;
use rand::{Rng, SeedableRng};
use std::fmt::Write;

fn main() {
    let cfg = ExerciseConfig {
        repetitions: 2,
        ..Default::default()
    };
    let mut c = Collect::default();
    simulate(&cfg, &SubjectParams::control(), 11, &mut c).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let mut out = String::from("# Synthetic RTDE recording written by crates/exercise/examples/make_rtde_sample.rs (simulated control subject).\n");
    out.push_str("timestamp actual_TCP_pose_0 actual_TCP_pose_1 actual_TCP_pose_2 actual_TCP_pose_3 actual_TCP_pose_4 actual_TCP_pose_5 actual_TCP_force_0 actual_TCP_force_1 actual_TCP_force_2 actual_TCP_force_3 actual_TCP_force_4 actual_TCP_force_5\n");
    for s in c.samples.iter().step_by(4) {
        let n = |r: &mut rand_chacha::ChaCha8Rng| (r.random::<f64>() - 0.5) * 0.4;
        let f = s.f_patient;
        writeln!(
            out,
            "{:.3} {:.6} {:.6} {:.6} 0 3.141593 0 {:.3} {:.3} {:.3} 0 0 0",
            1_700_000_000.0 + s.t,
            s.position.x,
            s.position.y,
            s.position.z,
            f.x + n(&mut rng),
            f.y + n(&mut rng),
            f.z + n(&mut rng)
        )
        .unwrap();
    }
    std::fs::create_dir_all("data/rtde").unwrap();
    std::fs::write("data/rtde/sample-session.csv", out).unwrap();
}
