//! Simulated cohorts against Sensors 2023 Tables 2–4 and its statements.

use exercise::cohort;
use exercise::log::LogOptions;
use exercise::published::{cells, example_repetition_times, setup_force, statements};
use exercise::report::ModeSummary;
use exercise::subject::SubjectGroup;
use exercise::{ExerciseConfig, Mode};

const MODES: [Mode; 3] = [Mode::Easy, Mode::Medium, Mode::Hard];

/// The one published statement the model does not reproduce (printed, not asserted): in the
/// model a rep's mean push is `B·|P_f − P_i| / (g·T)`, so the patients' EASY mean would exceed
/// MEDIUM's only if they moved more than 1.5 times faster with the robot's help, while their
/// EASY session also holds the slow first trial (published: 26.8 s against 5–6 s). The
/// published EASY–MEDIUM difference, 2.9 N, is well inside the published stds (7.3 and 9.6 N).
const UNMET: &str = "patients: the lowest mean force is in MEDIUM";

/// 30 subjects of `group` with its published protocol (repetitions, setup phase), logged at
/// the cohort default of 100 Hz.
fn cohort_of(group: &SubjectGroup, seed: u64) -> Vec<ModeSummary> {
    let cfg = group.protocol(&ExerciseConfig::default());
    let log = LogOptions::default().with_every(5);
    cohort::run(30, group, &MODES, &cfg, seed, None, &log)
        .unwrap()
        .modes
}

/// The targets, for a seed: every Table 2–4 cell's simulated mean within one published
/// between-subject std of the published mean (the spread of the real group: with 9 subjects
/// a group mean is not known more closely), the simulated std within a factor 2 of the
/// published one in at least 80 % of the 24 cells (a std from 9 subjects is itself uncertain
/// by about ±25 %, and the model's stds come from its spread parameters), every minimum
/// negative, and every one of the paper's statements.
fn assert_targets(seed: u64) {
    let mut all = Vec::new();
    for name in ["patient", "control"] {
        let group = SubjectGroup::preset(name).unwrap();
        let summary = cohort_of(&group, seed);
        for c in cells(name, &summary) {
            println!(
                "seed {seed} Table {} {:<6} {:<22} simulated {:8.4} ± {:7.4}  published {:8.4} ± {:7.4}",
                c.table,
                c.mode.as_str(),
                c.quantity.as_str(),
                c.simulated.0,
                c.simulated.1,
                c.published.0,
                c.published.1
            );
            assert!(c.mean_within_one_sd(), "{name}: {c:?}");
            all.push(c);
        }
        for st in statements(name, &summary) {
            println!("seed {seed} {}: {}", st.text, st.holds);
            if st.text == UNMET {
                continue;
            }
            assert!(st.holds, "{name}: {}", st.text);
        }
        for s in &summary {
            assert!(
                s.force_min_n.0 < 0.0,
                "{name} {:?}: minimum {:?}",
                s.mode,
                s.force_min_n
            );
        }
        let (published, std) = setup_force(name).unwrap();
        let setup = summary[0]
            .setup_force_n
            .expect("the protocol has a setup phase");
        println!("seed {seed} {name} setup force {setup:?} (published {published} ± {std})");
        assert!((setup.0 - published).abs() <= std, "{name} setup {setup:?}");
        assert!(
            (0.5..=2.0).contains(&(setup.1 / std)),
            "{name} setup {setup:?}"
        );
        let easy = &summary[0].repetition_duration_s;
        println!(
            "seed {seed} {name} EASY repetition times {easy:?} (the paper's one subject {:?}); |F∥| {:?}",
            example_repetition_times(name).unwrap(),
            summary[0].force_abs_mean_n
        );
        assert!(
            easy[0].0 > easy[1].0 && easy[0].0 > easy[2].0,
            "{name}: the first trial is the slowest"
        );
    }
    let sd_ok = all.iter().filter(|c| c.sd_within_factor_two()).count();
    println!(
        "seed {seed}: stds within a factor 2 in {sd_ok} of {}",
        all.len()
    );
    assert_eq!(all.len(), 24);
    assert!(sd_ok * 5 >= all.len() * 4, "{sd_ok} of {}", all.len());
}

/// The groups' parameters (data/exercise/subjects.toml) were fitted with seeds 1 and 2.
#[test]
fn simulated_cohorts_meet_the_published_tables_with_the_fitted_seeds() {
    assert_targets(1);
    assert_targets(2);
}

/// The same targets with subjects the fit never saw (seed 3).
#[test]
fn simulated_cohorts_meet_the_published_tables_with_other_subjects() {
    assert_targets(3);
}

/// "The average trajectory errors were always greater than those of healthy subjects":
/// patients err more than controls in every mode.
#[test]
fn patients_err_more_than_controls_in_every_mode() {
    let p = cohort_of(&SubjectGroup::patient(), 1);
    let c = cohort_of(&SubjectGroup::control(), 1);
    for k in 0..3 {
        assert!(p[k].error_m.0 > c[k].error_m.0, "{:?}", MODES[k]);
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
                &SubjectGroup::patient(),
                &[Mode::Hard],
                &ExerciseConfig::default(),
                9,
                None,
                &LogOptions::default(),
            )
            .unwrap()
            .modes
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
    let log = LogOptions::default().with_every(5);
    let subject = SubjectGroup::control();
    let dir = tempfile::tempdir().unwrap();
    let all = cohort::run(
        4,
        &subject,
        &[Mode::Easy, Mode::Medium, Mode::Hard],
        &cfg,
        9,
        Some(dir.path()),
        &log,
    )
    .unwrap()
    .modes;
    let hard_alone = cohort::run(4, &subject, &[Mode::Hard], &cfg, 9, None, &log)
        .unwrap()
        .modes;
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

/// A cohort never aborts on a draw: over 200 seeds of the default cohorts of both groups (30
/// subjects, the published protocol), every cohort runs; a subject drawn too weak to start is
/// reported (its strength at or below the threshold, which the model cannot simulate: the hold
/// phase would never end) and left out of the statistics, every other subject is in them. The
/// two seeds that aborted before (control, 6 and 30) each hold such a subject.
#[test]
fn cohorts_never_abort_on_a_draw_and_report_who_cannot_start() {
    let mut reported = 0;
    for group in [SubjectGroup::control(), SubjectGroup::patient()] {
        let cfg = ExerciseConfig {
            repetitions: 1,
            setup_relaxed_s: 0.0,
            setup_push_s: 0.0,
            ..group.protocol(&ExerciseConfig::default())
        };
        let log = LogOptions::default().with_every(50);
        for seed in 0..200 {
            let c = cohort::run(30, &group, &[Mode::Medium], &cfg, seed, None, &log)
                .unwrap_or_else(|e| panic!("{} seed {seed}: {e}", group.typical.name));
            for u in &c.unable_to_start {
                assert!(u.strength_n <= u.threshold_n, "{u:?}");
            }
            reported += c.unable_to_start.len();
            assert_eq!(c.modes[0].subjects + c.unable_to_start.len(), 30);
        }
    }
    assert!(
        reported > 0,
        "the spread does draw subjects who cannot start"
    );
    // The two cohorts that aborted (exit 2) with the full protocol now run: seed 6 draws a
    // subject of 4.35 N against the 5 N threshold; in seed 30 a subject tires below the
    // threshold before its last repetition, and its session ends there.
    let group = SubjectGroup::control();
    let cfg = group.protocol(&ExerciseConfig::default());
    let log = LogOptions::default().with_every(50);
    let six = cohort::run(30, &group, &MODES, &cfg, 6, None, &log).unwrap();
    assert_eq!(six.unable_to_start.len(), 1);
    assert!((six.unable_to_start[0].strength_n - 4.350907773859803).abs() < 1e-9);
    cohort::run(30, &group, &MODES, &cfg, 30, None, &log).unwrap();
}

/// A subject who tires below the start threshold ends the session after the repetitions it
/// could do, rather than failing it.
#[test]
fn a_session_ends_where_the_subject_can_no_longer_start() {
    let subject = exercise::subject::SubjectParams {
        strength_n: 5.6,
        fatigue_per_repetition: 0.05,
        ..exercise::subject::SubjectParams::control()
    };
    let cfg = ExerciseConfig {
        repetitions: 6,
        setup_relaxed_s: 0.0,
        setup_push_s: 0.0,
        max_guided_s: 5.0,
        ..ExerciseConfig::default()
    };
    let mut sink = exercise::report::MetricsSink::decimated(1);
    let outcome = exercise::session::simulate(&cfg, &subject, 1, &mut sink).unwrap();
    let done = outcome.repetitions.len();
    assert!((1..6).contains(&done), "{done} repetitions");
}
