//! Clinical metrics of a session (Sensors 2023 §3, Tables 2–4), computed from a log read back.

use crate::law::Line;
use crate::log::SessionLog;
use crate::{Mode, Phase};
use serde::Serialize;

/// How a repetition's guided phase ended, as the log shows it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
#[derive(strum::IntoStaticStr, strum::EnumString, strum::Display, strum::VariantArray)]
#[strum(serialize_all = "lowercase")]
pub enum RepetitionEnd {
    /// The tip reached `P_f` (within the logged arrival tolerance).
    Completed,
    /// The guided phase ran for the logged `max_guided_s` without reaching `P_f`.
    Timeout,
    /// It ended otherwise short of `P_f`, or the log ends during it.
    Aborted,
}

impl RepetitionEnd {
    /// Lower-case name for output.
    pub fn as_str(self) -> &'static str {
        self.into()
    }
}

/// Metrics of one repetition (its guided phase).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RepetitionMetrics {
    /// 1-based.
    pub repetition: u32,
    /// How the guided phase ended.
    pub end: RepetitionEnd,
    /// Duration of the guided phase (s).
    pub duration_s: f64,
    /// Mean distance of the tip from line `r` (m): the trajectory error of Table 2.
    pub mean_error_m: f64,
    /// Largest distance from `r` (m).
    pub max_error_m: f64,
    /// Patient force along `r` (N): mean, min, max (Tables 3–4; negative = braking).
    pub force_parallel_mean_n: f64,
    /// Minimum of the patient force along `r` (N).
    pub force_parallel_min_n: f64,
    /// Maximum of the patient force along `r` (N).
    pub force_parallel_max_n: f64,
    /// Mean magnitude of the patient force along `r` (N): the "average absolute force" of
    /// Sensors 2023 §3 (≈ 6 N in EASY).
    pub force_parallel_abs_mean_n: f64,
    /// Mean magnitude of the robot force (N).
    pub robot_force_mean_n: f64,
    /// Largest robot force (N).
    pub robot_force_max_n: f64,
    /// Time with the robot force saturated (s).
    pub saturated_s: f64,
    /// The robot's peak joint torque share `max |τᵢ| / τ_max,i` over the repetition, where
    /// the log carries the model's torques (a 3-D scene of a robot with link inertials;
    /// docs/loads.md); above 1 a joint was asked for more than its limit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_torque_share: Option<f64>,
}

/// Metrics of a session.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SessionMetrics {
    /// Mode of the session.
    pub mode: Mode,
    /// The largest patient force in the setup phase (N; the maximum voluntary push), `None`
    /// when the log has no setup phase.
    pub setup_max_force_n: Option<f64>,
    /// One entry per repetition.
    pub repetitions: Vec<RepetitionMetrics>,
}

/// A session's metrics with the file they were read from: what `rehab-layout report --json`
/// prints for each log.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SessionReport {
    /// The log's name.
    pub file: String,
    /// Its metrics.
    #[serde(flatten)]
    pub metrics: SessionMetrics,
}

impl SessionReport {
    /// The report of `metrics`, read from `file`.
    pub fn new(file: String, metrics: SessionMetrics) -> Self {
        Self { file, metrics }
    }
}

/// Computes the metrics of every repetition of a logged session.
///
/// # Behavior
/// Each repetition's guided samples are taken in time order; each sample stands for the
/// interval to the next logged one (so decimated logs give the same durations). The
/// trajectory error is recomputed from the positions and the logged `P_i`, `P_f`.
pub fn session_metrics(log: &SessionLog) -> SessionMetrics {
    let line = Line::new(log.config.start(), log.config.target()).ok();
    let mut reps: Vec<RepetitionMetrics> = Vec::new();
    let s = &log.samples;
    let setup_max_force_n = s
        .iter()
        .filter(|x| x.phase == Phase::Setup)
        .map(|x| x.f_patient.norm())
        .reduce(f64::max);
    let mut i = 0;
    while i < s.len() {
        if s[i].phase != Phase::Guided {
            i += 1;
            continue;
        }
        let rep = s[i].repetition;
        let start = i;
        while i < s.len() && s[i].phase == Phase::Guided && s[i].repetition == rep {
            i += 1;
        }
        let seg = &s[start..i];
        let end_t = s.get(i).map_or(seg[seg.len() - 1].t, |n| n.t);
        let (mut w_sum, mut err_sum, mut err_max) = (0.0, 0.0, 0.0f64);
        let (mut f_sum, mut f_min, mut f_max) = (0.0, f64::INFINITY, f64::NEG_INFINITY);
        let mut f_abs_sum = 0.0;
        let (mut r_sum, mut r_max, mut sat) = (0.0, 0.0f64, 0.0);
        let mut peak_share: Option<f64> = None;
        for (k, x) in seg.iter().enumerate() {
            let next_t = seg.get(k + 1).map_or(end_t, |n| n.t);
            let w = (next_t - x.t).max(0.0);
            let (err, fpar) = match &line {
                Some(l) => (l.locate(&x.position).0, x.f_patient.dot(&l.dir)),
                None => (0.0, 0.0),
            };
            let fr = x.f_robot.norm();
            w_sum += w;
            err_sum += w * err;
            err_max = err_max.max(err);
            f_sum += w * fpar;
            f_abs_sum += w * fpar.abs();
            f_min = f_min.min(fpar);
            f_max = f_max.max(fpar);
            r_sum += w * fr;
            r_max = r_max.max(fr);
            if x.saturated {
                sat += w;
            }
            if let Some(share) = x.effort_share {
                peak_share = Some(peak_share.map_or(share, |p| p.max(share)));
            }
        }
        let mean = |v: f64| if w_sum > 0.0 { v / w_sum } else { 0.0 };
        let duration_s = end_t - seg[0].t;
        // The first sample after the guided phase is where the tip was when it ended.
        let end = match s.get(i) {
            None => RepetitionEnd::Aborted,
            Some(next) => {
                let to_target = (next.position - log.config.target()).norm();
                if to_target < log.config.arrival_tolerance_m + 1e-9 {
                    RepetitionEnd::Completed
                } else if duration_s >= log.config.max_guided_s - 1e-9 {
                    RepetitionEnd::Timeout
                } else {
                    RepetitionEnd::Aborted
                }
            }
        };
        reps.push(RepetitionMetrics {
            repetition: rep,
            end,
            duration_s,
            mean_error_m: mean(err_sum),
            max_error_m: err_max,
            force_parallel_mean_n: mean(f_sum),
            force_parallel_min_n: f_min,
            force_parallel_max_n: f_max,
            force_parallel_abs_mean_n: mean(f_abs_sum),
            robot_force_mean_n: mean(r_sum),
            robot_force_max_n: r_max,
            saturated_s: sat,
            peak_torque_share: peak_share,
        });
    }
    SessionMetrics {
        mode: log.config.mode,
        setup_max_force_n,
        repetitions: reps,
    }
}

/// Mean and sample standard deviation.
pub fn mean_std(values: &[f64]) -> (f64, f64) {
    if values.is_empty() {
        return (0.0, 0.0);
    }
    let m = values.iter().sum::<f64>() / values.len() as f64;
    let s = if values.len() > 1 {
        (values.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (values.len() - 1) as f64).sqrt()
    } else {
        0.0
    };
    (m, s)
}

/// The cohort summary of one mode, in the shape of Sensors 2023 Tables 2–4: across subjects, the
/// mean ± std of each subject's mean trajectory error and of each subject's mean, min and max
/// longitudinal force (all repetitions pooled per subject).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeSummary {
    /// The mode.
    pub mode: Mode,
    /// Subjects.
    pub subjects: usize,
    /// Trajectory error (m): mean, std.
    pub error_m: (f64, f64),
    /// Mean longitudinal force (N): mean, std.
    pub force_mean_n: (f64, f64),
    /// Min longitudinal force (N): mean, std.
    pub force_min_n: (f64, f64),
    /// Max longitudinal force (N): mean, std.
    pub force_max_n: (f64, f64),
    /// Mean repetition duration (s): mean, std.
    pub duration_s: (f64, f64),
    /// Mean magnitude of the longitudinal force (N): mean, std.
    pub force_abs_mean_n: (f64, f64),
    /// Duration of the k-th repetition (s): mean, std over the subjects that did it.
    pub repetition_duration_s: Vec<(f64, f64)>,
    /// The setup phase's largest force (N): mean, std over the subjects whose logs have one.
    pub setup_force_n: Option<(f64, f64)>,
}

/// The per-mode summaries of sessions of any modes: one per mode that has a session with at
/// least one repetition (each such session counts as one subject), easy, medium, hard.
///
/// # Examples
/// ```
/// use exercise::report::mode_summaries;
/// assert!(mode_summaries(&[]).is_empty());
/// ```
pub fn mode_summaries(sessions: &[&SessionMetrics]) -> Vec<ModeSummary> {
    [Mode::Easy, Mode::Medium, Mode::Hard]
        .into_iter()
        .filter_map(|mode| {
            let of: Vec<&SessionMetrics> = sessions
                .iter()
                .copied()
                .filter(|m| m.mode == mode && !m.repetitions.is_empty())
                .collect();
            (!of.is_empty()).then(|| mode_summary(mode, &of))
        })
        .collect()
}

/// Summarises sessions of one mode (one per subject).
pub fn mode_summary(mode: Mode, sessions: &[&SessionMetrics]) -> ModeSummary {
    let per_subject =
        |f: &dyn Fn(&RepetitionMetrics) -> f64, pool: &dyn Fn(&[f64]) -> f64| -> Vec<f64> {
            sessions
                .iter()
                .filter(|s| !s.repetitions.is_empty())
                .map(|s| pool(&s.repetitions.iter().map(f).collect::<Vec<_>>()))
                .collect()
        };
    let avg = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let most_repetitions = sessions
        .iter()
        .map(|s| s.repetitions.len())
        .max()
        .unwrap_or(0);
    ModeSummary {
        mode,
        subjects: sessions.len(),
        error_m: mean_std(&per_subject(&|r| r.mean_error_m, &avg)),
        force_mean_n: mean_std(&per_subject(&|r| r.force_parallel_mean_n, &avg)),
        force_min_n: mean_std(&per_subject(&|r| r.force_parallel_min_n, &min)),
        force_max_n: mean_std(&per_subject(&|r| r.force_parallel_max_n, &max)),
        duration_s: mean_std(&per_subject(&|r| r.duration_s, &avg)),
        force_abs_mean_n: mean_std(&per_subject(&|r| r.force_parallel_abs_mean_n, &avg)),
        repetition_duration_s: (0..most_repetitions)
            .map(|k| {
                let d: Vec<f64> = sessions
                    .iter()
                    .filter_map(|s| s.repetitions.get(k).map(|r| r.duration_s))
                    .collect();
                mean_std(&d)
            })
            .collect(),
        setup_force_n: {
            let f: Vec<f64> = sessions
                .iter()
                .filter_map(|s| s.setup_max_force_n)
                .collect();
            (!f.is_empty()).then(|| mean_std(&f))
        },
    }
}

/// A sink that keeps the samples needed for [`session_metrics`], without any file: every
/// control step, or every `n`-th as an MCAP log decimated the same way keeps them
/// ([`MetricsSink::decimated`]), so that the metrics equal `report`'s on that log.
#[derive(Debug)]
pub struct MetricsSink {
    config: Option<crate::ExerciseConfig>,
    samples: Vec<crate::log::LoggedSample>,
    every: u64,
    step: u64,
}

impl Default for MetricsSink {
    fn default() -> Self {
        Self::decimated(1)
    }
}

impl MetricsSink {
    /// Keeps every `every`-th control step (and the last one), the rule of
    /// [`crate::log::LogOptions::every`]; `every` = 0 counts as 1.
    pub fn decimated(every: u32) -> Self {
        Self {
            config: None,
            samples: Vec::new(),
            every: u64::from(every.max(1)),
            step: 0,
        }
    }

    /// The metrics of the session simulated into this sink.
    pub fn metrics(self) -> SessionMetrics {
        let log = SessionLog {
            config: self.config.unwrap_or_default(),
            samples: self.samples,
            start_ns: 0,
            messages: 0,
        };
        session_metrics(&log)
    }
}

impl crate::session::SampleSink for MetricsSink {
    fn begin(
        &mut self,
        config: &crate::ExerciseConfig,
        _: &crate::subject::SubjectParams,
        _: u64,
    ) -> crate::Result<()> {
        self.config = Some(config.clone());
        Ok(())
    }
    fn sample(&mut self, s: &crate::Sample) -> crate::Result<()> {
        let keep = self.step.is_multiple_of(self.every) || s.phase == Phase::Done;
        self.step += 1;
        if !keep {
            return Ok(());
        }
        self.samples.push(crate::log::LoggedSample {
            t: s.t,
            position: s.position,
            f_patient: s.f_patient,
            f_robot: s.f_robot,
            phase: s.phase,
            repetition: s.repetition,
            effort_share: None,
            saturated: s.law.saturated,
        });
        Ok(())
    }
    fn event(&mut self, _: f64, _: Phase, _: Phase, _: u32) -> crate::Result<()> {
        Ok(())
    }
}

/// Forwards everything to two sinks (for example an MCAP log and a [`MetricsSink`]).
pub struct Tee<'a>(
    pub &'a mut dyn crate::session::SampleSink,
    pub &'a mut dyn crate::session::SampleSink,
);

impl crate::session::SampleSink for Tee<'_> {
    fn begin(
        &mut self,
        c: &crate::ExerciseConfig,
        s: &crate::subject::SubjectParams,
        seed: u64,
    ) -> crate::Result<()> {
        self.0.begin(c, s, seed)?;
        self.1.begin(c, s, seed)
    }
    fn sample(&mut self, s: &crate::Sample) -> crate::Result<()> {
        self.0.sample(s)?;
        self.1.sample(s)
    }
    fn event(&mut self, t: f64, from: Phase, to: Phase, r: u32) -> crate::Result<()> {
        self.0.event(t, from, to, r)?;
        self.1.event(t, from, to, r)
    }
    fn recorded(&mut self, t: f64, robot: &crate::session::RecordedRobot) -> crate::Result<()> {
        self.0.recorded(t, robot)?;
        self.1.recorded(t, robot)
    }
}
