//! Exercise configuration (SPEC §9), with the published defaults.

use crate::{Error, Result, Vector3};
use serde::{Deserialize, Serialize};

/// How the robot acts along the line `r` (seed 004 §2.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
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
        match self {
            Mode::Easy => "easy",
            Mode::Medium => "medium",
            Mode::Hard => "hard",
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

    /// Parses `easy|medium|hard`.
    pub fn parse(s: &str) -> Option<Mode> {
        match s {
            "easy" => Some(Mode::Easy),
            "medium" => Some(Mode::Medium),
            "hard" => Some(Mode::Hard),
            _ => None,
        }
    }
}

/// Exercise phase (seed 004 §2.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Phase {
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
        match self {
            Phase::Hold => "hold",
            Phase::Guided => "guided",
            Phase::Return => "return",
            Phase::Done => "done",
        }
    }

    /// Parses the logged name.
    pub fn parse(s: &str) -> Option<Phase> {
        match s {
            "hold" => Some(Phase::Hold),
            "guided" => Some(Phase::Guided),
            "return" => Some(Phase::Return),
            "done" => Some(Phase::Done),
            _ => None,
        }
    }
}

/// Everything the exercise and the plant need. Defaults: the published values (seed 004)
/// where published, documented choices otherwise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExerciseConfig {
    /// EASY, MEDIUM or HARD.
    pub mode: Mode,
    /// Number of repetitions `n`.
    pub repetitions: u32,
    /// Start point `P_i` (m, robot frame).
    pub start: [f64; 3],
    /// Target point `P_f` (m).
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
            damping_n_s_per_m: 60.0,
            rate_hz: 500.0,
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
            reason: e
                .to_string()
                .split('\n')
                .map(str::trim)
                .filter(|l| !l.is_empty())
                .collect::<Vec<_>>()
                .join("; "),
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
        Ok(())
    }
}
