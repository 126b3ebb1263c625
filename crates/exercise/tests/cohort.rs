//! A simulated cohort against Sensors 2023 Table 2 (mean trajectory error).

use exercise::cohort;
use exercise::log::LogOptions;
use exercise::subject::SubjectParams;
use exercise::{ExerciseConfig, Mode};

/// Table 2: patients 0.016 ± 0.010 (easy), 0.012 ± 0.004, 0.012 ± 0.004 m; controls
/// 0.008 ± 0.004, 0.007 ± 0.001, 0.008 ± 0.002 m. The subject model was tuned to land near
/// these; the test asserts each simulated group mean lies within one published between-subject
/// standard deviation of the published mean (the spread of the real cohort), and that patients
/// err more, and are slower, than controls in every mode. Reached (30 subjects each): patients
/// 0.0115 / 0.0108 / 0.0091 m, controls 0.0073 / 0.0074 / 0.0069 m. The model does not
/// reproduce the paper's larger EASY error for patients (there, EASY came first in the protocol
/// and carried the learning of the first trials; here every mode starts from the same subject).
#[test]
fn simulated_cohort_lands_near_table_2() {
    let modes = [Mode::Easy, Mode::Medium, Mode::Hard];
    let cfg = ExerciseConfig::default();
    let p = cohort::run(
        30,
        &SubjectParams::patient(),
        &modes,
        &cfg,
        1,
        None,
        LogOptions::default(),
    )
    .unwrap();
    let c = cohort::run(
        30,
        &SubjectParams::control(),
        &modes,
        &cfg,
        1,
        None,
        LogOptions::default(),
    )
    .unwrap();
    let published_p = [(0.016, 0.010), (0.012, 0.004), (0.012, 0.004)];
    let published_c = [(0.008, 0.004), (0.007, 0.001), (0.008, 0.002)];
    for k in 0..3 {
        println!(
            "{:?}: patients {:.4} ± {:.4} (published {}), controls {:.4} ± {:.4} (published {})",
            modes[k],
            p[k].error_m.0,
            p[k].error_m.1,
            published_p[k].0,
            c[k].error_m.0,
            c[k].error_m.1,
            published_c[k].0
        );
        assert!(
            (p[k].error_m.0 - published_p[k].0).abs() <= published_p[k].1,
            "patients {:?}",
            p[k]
        );
        assert!(
            (c[k].error_m.0 - published_c[k].0).abs() <= published_c[k].1,
            "controls {:?}",
            c[k]
        );
        assert!(p[k].error_m.0 > c[k].error_m.0);
        assert!(p[k].duration_s.0 > c[k].duration_s.0, "patients are slower");
    }
}

/// The same cohort on 1 and 2 threads gives the same summary (bit for bit).
#[test]
fn cohort_is_deterministic_across_threads() {
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            cohort::run(
                6,
                &SubjectParams::patient(),
                &[Mode::Hard],
                &ExerciseConfig::default(),
                9,
                None,
                LogOptions::default(),
            )
            .unwrap()
        })
    };
    assert_eq!(run(1), run(2));
}
