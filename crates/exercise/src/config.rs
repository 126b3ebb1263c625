//! Exercise configuration (docs/models.md §9), with the published defaults.

use crate::{Error, Result, Vector3};
use serde::{Deserialize, Serialize};

/// How the robot acts along the line `r` (Sensors 2023 §2.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[derive(strum::IntoStaticStr, strum::EnumString, strum::Display, strum::VariantArray)]
#[strum(serialize_all = "lowercase")]
pub enum Mode {
    /// `F_∥ = c·F_p,∥`: the robot helps.
    #[default]
    Easy,
    /// `F_∥ = 0`: free drive along `r`.
    Medium,
    /// `F_∥ = −c·F_p,∥`: the robot resists.
    Hard,
}

impl Mode {
    /// Lower-case name.
    pub fn as_str(self) -> &'static str {
        self.into()
    }

    /// 0, 1, 2 for EASY, MEDIUM, HARD: the order of difficulty, and the order the published
    /// protocol ran them in.
    pub fn index(self) -> usize {
        match self {
            Mode::Easy => 0,
            Mode::Medium => 1,
            Mode::Hard => 2,
        }
    }

    /// Sign of the parallel gain: +1, 0, −1.
    pub fn sign(self) -> f64 {
        match self {
            Mode::Easy => 1.0,
            Mode::Medium => 0.0,
            Mode::Hard => -1.0,
        }
    }
}

/// Exercise phase (Sensors 2023 §2.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[derive(strum::IntoStaticStr, strum::EnumString, strum::Display, strum::VariantArray)]
#[strum(serialize_all = "lowercase")]
pub enum Phase {
    /// Setup (Sensors 2023 §3): the robot holds the handle at `P_i` while the subject rests
    /// the arm on it, then pushes as hard as possible (the maximum voluntary force).
    Setup,
    /// The robot holds the handle at `P_i` until `|F_p| > F_t`.
    Hold,
    /// The patient moves the handle towards `P_f` under the force law.
    Guided,
    /// The robot brings the hand back to `P_i` along `r`.
    Return,
    /// All repetitions done.
    Done,
}

impl Phase {
    /// Lower-case name (as logged on `/exercise/state`).
    pub fn as_str(self) -> &'static str {
        self.into()
    }
}

/// Everything the exercise and the plant need. Defaults: the published values (Sensors 2023)
/// where published, documented choices otherwise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExerciseConfig {
    /// EASY, MEDIUM or HARD.
    pub mode: Mode,
    /// Number of repetitions `n`.
    pub repetitions: u32,
    /// Start point `P_i` (m, robot frame).
    #[serde(deserialize_with = "kinematics::input::exact_array")]
    pub start: [f64; 3],
    /// Target point `P_f` (m).
    #[serde(deserialize_with = "kinematics::input::exact_array")]
    pub target: [f64; 3],
    /// Parallel gain `c` (published: 0.5).
    pub gain: f64,
    /// Cone aperture `σ`: `ρ = σ·d` (published: 1/3).
    pub sigma: f64,
    /// Largest stiffness `k_max` (N/m; published: 20 N/mm = 20,000 N/m).
    pub k_max_n_per_m: f64,
    /// Saturation of the robot's total force (N; published: 50 N).
    pub saturation_n: f64,
    /// A repetition is complete when the tip is within this distance of `P_f` (m).
    pub arrival_tolerance_m: f64,
    /// Duration of the robot's return to `P_i` (s, minimum-jerk profile).
    pub return_duration_s: f64,
    /// A guided phase longer than this ends the repetition unfinished (s).
    pub max_guided_s: f64,
    /// Virtual mass of the admittance `M` (kg).
    pub mass_kg: f64,
    /// Virtual damping of the admittance `B` (N·s/m).
    pub damping_n_s_per_m: f64,
    /// Control rate (Hz; the UR e-Series runs at 500 Hz).
    pub rate_hz: f64,
    /// Setup phase before the first repetition (s): the arm relaxed on the held handle (the
    /// published protocol: 5 s). With `setup_push_s`, 0 leaves the setup out.
    pub setup_relaxed_s: f64,
    /// Then the subject's maximum push on the held handle (s).
    pub setup_push_s: f64,
}

impl Default for ExerciseConfig {
    fn default() -> Self {
        Self {
            mode: Mode::Easy,
            repetitions: 3,
            start: [0.4, -0.15, 0.2],
            target: [0.4, 0.15, 0.2],
            gain: 0.5,
            sigma: 1.0 / 3.0,
            k_max_n_per_m: 20_000.0,
            saturation_n: 50.0,
            arrival_tolerance_m: 0.01,
            return_duration_s: 2.0,
            max_guided_s: 60.0,
            mass_kg: 4.0,
            damping_n_s_per_m: 150.0,
            rate_hz: 500.0,
            setup_relaxed_s: 0.0,
            setup_push_s: 0.0,
        }
    }
}

impl ExerciseConfig {
    /// `P_i`.
    pub fn start(&self) -> Vector3 {
        Vector3::from(self.start)
    }

    /// `P_f`.
    pub fn target(&self) -> Vector3 {
        Vector3::from(self.target)
    }

    /// Parses a TOML configuration (every field optional); `origin` names it in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self> {
        let c: ExerciseConfig = toml::from_str(text).map_err(|e| Error::InvalidConfig {
            field: origin.to_string(),
            reason: kinematics::input::toml_error(&e, text),
        })?;
        c.validate().map_err(|e| match e {
            Error::InvalidConfig { field, reason } => Error::InvalidConfig {
                field: format!("{origin}: {field}"),
                reason,
            },
            other => other,
        })?;
        Ok(c)
    }

    /// Checks every value; names the first bad field.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, reason: String| {
            Err(Error::InvalidConfig {
                field: field.into(),
                reason,
            })
        };
        for (name, v) in [("start", self.start), ("target", self.target)] {
            if !v.iter().all(|x| x.is_finite()) {
                return bad(name, "must be three finite numbers".into());
            }
        }
        if (self.target() - self.start()).norm() < 1e-3 {
            return bad("target", "P_f must be at least 1 mm away from P_i".into());
        }
        if self.repetitions == 0 {
            return bad("repetitions", "must be at least 1".into());
        }
        let positive = [
            ("gain", self.gain),
            ("sigma", self.sigma),
            ("k_max_n_per_m", self.k_max_n_per_m),
            ("saturation_n", self.saturation_n),
            ("arrival_tolerance_m", self.arrival_tolerance_m),
            ("return_duration_s", self.return_duration_s),
            ("max_guided_s", self.max_guided_s),
            ("mass_kg", self.mass_kg),
            ("damping_n_s_per_m", self.damping_n_s_per_m),
            ("rate_hz", self.rate_hz),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return bad(name, format!("{v} must be a positive number"));
            }
        }
        if self.repetitions > MAX_REPETITIONS {
            return bad(
                "repetitions",
                format!("{} is more than {MAX_REPETITIONS}", self.repetitions),
            );
        }
        if !(MIN_RATE_HZ..=MAX_RATE_HZ).contains(&self.rate_hz) {
            return bad(
                "rate_hz",
                format!(
                    "{} Hz is outside {MIN_RATE_HZ}–{MAX_RATE_HZ} Hz",
                    self.rate_hz
                ),
            );
        }
        for (name, v) in [
            ("setup_relaxed_s", self.setup_relaxed_s),
            ("setup_push_s", self.setup_push_s),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(
                    name,
                    format!("{v} must be zero or a positive number of seconds"),
                );
            }
        }
        for (name, v) in [
            ("return_duration_s", self.return_duration_s),
            ("max_guided_s", self.max_guided_s),
            ("setup_relaxed_s", self.setup_relaxed_s),
            ("setup_push_s", self.setup_push_s),
        ] {
            if v > MAX_PHASE_S {
                return bad(name, format!("{v} s is more than {MAX_PHASE_S} s"));
            }
        }
        let distance = (self.target() - self.start()).norm();
        if self.arrival_tolerance_m >= 0.5 * distance {
            return bad(
                "arrival_tolerance_m",
                format!(
                    "{} m must be less than half the distance P_i–P_f ({distance:.4} m)",
                    self.arrival_tolerance_m
                ),
            );
        }
        let steps = self.worst_case_steps();
        if steps > MAX_SESSION_STEPS as f64 {
            return bad(
                "repetitions",
                format!(
                    "a session of {} repetitions at {} Hz may take {steps:.3e} control steps, more than {MAX_SESSION_STEPS:.0e}",
                    self.repetitions, self.rate_hz
                ),
            );
        }
        Ok(())
    }

    /// The most control steps a session can take: the setup, then each repetition holds and
    /// is guided for at most `max_guided_s` each, then returns in `return_duration_s`.
    pub fn worst_case_steps(&self) -> f64 {
        (self.setup_s()
            + f64::from(self.repetitions) * (2.0 * self.max_guided_s + self.return_duration_s))
            * self.rate_hz
    }

    /// Length of the setup phase (s): `setup_relaxed_s + setup_push_s`.
    pub fn setup_s(&self) -> f64 {
        self.setup_relaxed_s + self.setup_push_s
    }
}

/// Most repetitions in one session.
pub const MAX_REPETITIONS: u32 = 1000;
/// Lowest control rate (Hz).
pub const MIN_RATE_HZ: f64 = 50.0;
/// Highest control rate (Hz).
pub const MAX_RATE_HZ: f64 = 10_000.0;
/// Longest `max_guided_s` and `return_duration_s` (s).
pub const MAX_PHASE_S: f64 = 3600.0;
/// Most control steps one session may take in the worst case ([`ExerciseConfig::worst_case_steps`]).
pub const MAX_SESSION_STEPS: u64 = 100_000_000;
/// Bound on `dt²·k/M + 2·dt·b/M` (4 is the edge of stability; 10 % margin).
pub const STABILITY_LIMIT: f64 = 3.6;
