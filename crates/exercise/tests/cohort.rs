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

/// A mode's cohort figures do not depend on which other modes run (bit for bit), and they are
/// what `report` computes from the cohort's own logs (the statistics use the logged samples;
/// to 1e-12 relative, the logs storing times in whole nanoseconds).
#[test]
fn cohort_figures_are_mode_independent_and_equal_the_logs_report() {
    use exercise::log::read_session;
    use exercise::report::{mode_summary, session_metrics};
    let cfg = ExerciseConfig {
        repetitions: 2,
        ..ExerciseConfig::default()
    };
    let log = LogOptions::default().every(5).unwrap();
    let subject = SubjectParams::control();
    let dir = tempfile::tempdir().unwrap();
    let all = cohort::run(
        4,
        &subject,
        &[Mode::Easy, Mode::Medium, Mode::Hard],
        &cfg,
        9,
        Some(dir.path()),
        log,
    )
    .unwrap();
    let hard_alone = cohort::run(4, &subject, &[Mode::Hard], &cfg, 9, None, log).unwrap();
    assert_eq!(all[2], hard_alone[0]);
    let from_logs: Vec<_> = (0..4)
        .map(|i| {
            let path = dir.path().join(cohort::log_name(i, Mode::Hard));
            session_metrics(&read_session(&std::fs::read(path).unwrap(), "log").unwrap())
        })
        .collect();
    let refs: Vec<_> = from_logs.iter().collect();
    let (a, b) = (mode_summary(Mode::Hard, &refs), &all[2]);
    let pairs = [
        (a.error_m, b.error_m),
        (a.force_mean_n, b.force_mean_n),
        (a.force_min_n, b.force_min_n),
        (a.force_max_n, b.force_max_n),
        (a.duration_s, b.duration_s),
    ];
    for ((m1, s1), (m2, s2)) in pairs {
        for (x, y) in [(m1, m2), (s1, s2)] {
            assert!((x - y).abs() <= 1e-12 * x.abs().max(1.0), "{x} vs {y}");
        }
    }
    assert_eq!(a.subjects, b.subjects);
}
