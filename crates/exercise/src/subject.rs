//! A simulated subject holding the handle.
//!
//! # Model
//! * **Setup** (when the configuration has one): the arm rests on the held handle (force
//!   noise and tremor only), then pushes along `r` as hard as it can — up to `strength_n` in a
//!   second, held: the maximum voluntary force the clinic measures before the exercise.
//! * **Start**: while the robot holds the handle at `P_i`, the subject ramps a push along `r`
//!   (`ramp_n_per_s`) until it crosses the threshold `F_t` and the exercise starts.
//! * **Reach**: the subject intends a minimum-jerk movement from where the handle is to `P_f`
//!   (bell-shaped speed, Flash & Hogan) lasting `reach_duration_s / g^α`: `g = 1 + c·sign(mode)`
//!   is the robot's gain on the push along `r` and α (`assist_exponent`,
//!   `resistance_exponent`) how far the subject lets the robot's help speed it up or its
//!   resistance slow it down. The first repetition of a subject's first session lasts
//!   `first_repetition_duration_factor` times longer and wanders `first_repetition_factor`
//!   times more (patients "did not yet have confidence in the system" and did not know the
//!   direction). The subject tracks that intent with an impedance,
//!   `K (x_d − x) + B (v_d − v) + B_ff·v_d`, the last term being the push that moving against
//!   the device's damping takes, plus the starting push `F_t·r̂` fading out along the reach;
//!   then keeps pulling towards `P_f` until the robot takes over.
//! * **Force noise along `r`**: a first-order (Ornstein–Uhlenbeck) process whose standard
//!   deviation is `force_noise_n + force_noise_gain·|push along r|` — motor noise grows with
//!   the force (Harris & Wolpert 1998). The impedance answers the surges it causes, so the
//!   subject overshoots its intended path and brakes: the longitudinal force goes negative, as
//!   in the published minima, and most in HARD, where the pushes are largest.
//! * **Wander**: a lateral force across `r` from an Ornstein–Uhlenbeck process (standard
//!   deviation `wander_n`, correlation time `wander_tau_s`).
//! * **Tremor** (impaired subjects): a sinusoidal force of `tremor_n` at `tremor_hz` across `r`.
//! * **Fatigue**: each repetition after the first divides the strength by, and multiplies
//!   the force noise by, `1 + fatigue_per_repetition`.
//! * **Strength**: the total is capped at the (fatigued) `strength_n`.
//! * **Return**: the subject relaxes and follows the robot (no force).
//!
//! The typical subjects and their spread between people are `data/exercise/subjects.toml`
//! ([`SubjectGroup`]), fitted to the published tables (the folder's README says how and how
//! well).
//!
//! # What it does not capture
//! Spasticity and its velocity dependence, learning within a session beyond the first
//! repetition, corrections driven by vision of the target, the arm's own dynamics and posture,
//! and any reaction to the robot's force other than through the handle's motion. The speed
//! adaptation to the modes and the first-trial factors are fitted, not derived.
//!
//! Every random draw comes from one ChaCha8 stream seeded by the caller: the same seed gives the
//! same forces, bit for bit.

use crate::law::Line;
use crate::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Parameters of one subject.
///
/// The presets and their between-subject spread live in `data/exercise/subjects.toml` (embedded;
/// [`SubjectGroup`]), with the reason for every value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SubjectParams {
    /// `control` or `patient` (or a custom name).
    pub name: String,
    /// Intended duration of a reach (s), in free drive (MEDIUM).
    pub reach_duration_s: f64,
    /// Relative spread of the reach duration from one repetition to the next.
    pub duration_jitter: f64,
    /// How the subject's speed follows the robot's gain on its push along `r`,
    /// `g = 1 + c·sign(mode)` (1.5 EASY, 1 MEDIUM, 0.5 HARD): the planned duration is
    /// `reach_duration_s / g^α` with α = `assist_exponent` where the robot helps (g > 1) and
    /// `resistance_exponent` where it resists (g < 1). α = 0 plans the same movement in every
    /// mode (the push scales with 1/g); α = 1 keeps the same push (the speed scales with g).
    pub assist_exponent: f64,
    /// α where the robot resists (see `assist_exponent`).
    pub resistance_exponent: f64,
    /// The largest force the subject can exert (N): the setup phase's maximum voluntary push.
    pub strength_n: f64,
    /// Stiffness of the subject's tracking of the intended path (N/m).
    pub stiffness_n_per_m: f64,
    /// Damping of that tracking (N·s/m).
    pub damping_n_s_per_m: f64,
    /// Feed-forward against the device's damping (N·s/m).
    pub feedforward_n_s_per_m: f64,
    /// Standard deviation of the lateral wander force (N).
    pub wander_n: f64,
    /// Correlation time of the wander (s).
    pub wander_tau_s: f64,
    /// Wander multiplier in the first repetition of a subject's first session.
    pub first_repetition_factor: f64,
    /// Reach-duration multiplier in the first repetition of a subject's first session (the
    /// subject does not yet know the direction and trusts the device less).
    pub first_repetition_duration_factor: f64,
    /// Force noise along `r` at rest (N): standard deviation of a first-order (Ornstein–
    /// Uhlenbeck) process of correlation time `force_noise_tau_s`.
    pub force_noise_n: f64,
    /// Signal-dependent part of that noise: its standard deviation grows by this fraction of
    /// the subject's own push along `r` (motor noise proportional to force, Harris & Wolpert
    /// 1998). Pushes beyond the target and brakes are what make the published minima negative.
    pub force_noise_gain: f64,
    /// Correlation time of the force noise along `r` (s).
    pub force_noise_tau_s: f64,
    /// Fatigue: each repetition after the first lowers the strength and raises the force
    /// noise by this fraction (compounded).
    pub fatigue_per_repetition: f64,
    /// Tremor amplitude (N).
    pub tremor_n: f64,
    /// Tremor frequency (Hz).
    pub tremor_hz: f64,
    /// Start threshold `F_t` (N).
    pub threshold_n: f64,
    /// Rate of the starting push (N/s).
    pub ramp_n_per_s: f64,
    /// Sessions the subject did before this one (0: a first session, with its first-repetition
    /// factors; a cohort sets it from the protocol's order of modes).
    #[serde(default)]
    pub prior_sessions: u32,
}

impl SubjectParams {
    /// A typical healthy control subject ([`SubjectGroup::control`]).
    pub fn control() -> Self {
        SubjectGroup::control().typical
    }

    /// A typical chronic-stroke patient ([`SubjectGroup::patient`]).
    pub fn patient() -> Self {
        SubjectGroup::patient().typical
    }

    /// Whether the subject can start the exercise: its strength exceeds the start threshold and
    /// it pushes at all (else the hold phase never ends).
    pub fn can_start(&self) -> bool {
        self.strength_n > self.threshold_n && self.ramp_n_per_s > 0.0
    }

    /// The typical subject of the preset group called `name`.
    pub fn preset(name: &str) -> Option<Self> {
        SubjectGroup::preset(name).map(|g| g.typical)
    }
}

/// How much each parameter varies between the subjects of a group: the standard deviation of
/// its logarithm (a subject's value is the typical one times `exp(σ·N(0, 1))`). Parameters not
/// listed are the same for every subject.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Spread {
    /// σ of ln `reach_duration_s`.
    pub reach_duration_s: f64,
    /// σ of ln `strength_n`.
    pub strength_n: f64,
    /// σ of ln `stiffness_n_per_m`.
    pub stiffness_n_per_m: f64,
    /// σ of ln `damping_n_s_per_m`.
    pub damping_n_s_per_m: f64,
    /// σ of ln `feedforward_n_s_per_m`.
    pub feedforward_n_s_per_m: f64,
    /// σ of ln `wander_n`.
    pub wander_n: f64,
    /// σ of ln `wander_tau_s`.
    pub wander_tau_s: f64,
    /// σ of ln `first_repetition_factor`.
    pub first_repetition_factor: f64,
    /// σ of ln `first_repetition_duration_factor`.
    pub first_repetition_duration_factor: f64,
    /// σ of ln `force_noise_n`.
    pub force_noise_n: f64,
    /// σ of ln `force_noise_gain`.
    pub force_noise_gain: f64,
    /// σ of ln `tremor_n`.
    pub tremor_n: f64,
    /// σ of ln `ramp_n_per_s`.
    pub ramp_n_per_s: f64,
}

/// A group of subjects and its protocol (Sensors 2023 §3): how many, how many repetitions,
/// the setup phase, the typical subject and the spread between subjects.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SubjectGroup {
    /// Group size of the published study (subjects analysed).
    pub subjects: usize,
    /// Repetitions per mode in the published protocol.
    pub repetitions: u32,
    /// Setup phase: seconds with the arm relaxed on the handle, then seconds of the maximum
    /// push ([`crate::ExerciseConfig::setup_relaxed_s`], [`crate::ExerciseConfig::setup_push_s`]).
    pub setup_relaxed_s: f64,
    /// Seconds of the setup phase's maximum push.
    pub setup_push_s: f64,
    /// The typical subject.
    pub typical: SubjectParams,
    /// Between-subject spread.
    pub spread: Spread,
}

/// The groups' file, embedded: `data/exercise/subjects.toml`.
pub const SUBJECTS_TOML: &str = include_str!("../data/exercise/subjects.toml");

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GroupsFile {
    control: SubjectGroup,
    patient: SubjectGroup,
}

fn groups() -> &'static GroupsFile {
    static GROUPS: std::sync::OnceLock<GroupsFile> = std::sync::OnceLock::new();
    GROUPS.get_or_init(|| {
        // A constant of the crate, parsed by a test (`embedded_groups_parse`).
        toml::from_str(SUBJECTS_TOML).expect("the embedded subjects.toml is valid")
    })
}

impl SubjectGroup {
    /// Healthy controls (9 subjects, 5 repetitions).
    pub fn control() -> Self {
        groups().control.clone()
    }

    /// Chronic-stroke patients (9 analysed, 3 repetitions).
    pub fn patient() -> Self {
        groups().patient.clone()
    }

    /// The group called `name` (`control`, `patient`).
    pub fn preset(name: &str) -> Option<Self> {
        match name {
            "control" => Some(Self::control()),
            "patient" => Some(Self::patient()),
            _ => None,
        }
    }

    /// `base` with the group's published protocol: its repetitions and setup phase.
    pub fn protocol(&self, base: &crate::ExerciseConfig) -> crate::ExerciseConfig {
        crate::ExerciseConfig {
            repetitions: self.repetitions,
            setup_relaxed_s: self.setup_relaxed_s,
            setup_push_s: self.setup_push_s,
            ..base.clone()
        }
    }

    /// One member of the group: each spread parameter drawn log-normally around the typical
    /// value, so that subjects differ as people do.
    pub fn individual(&self, rng: &mut ChaCha8Rng) -> SubjectParams {
        let p = &self.typical;
        let s = &self.spread;
        let mut vary = |v: f64, sigma: f64| v * (sigma * normal(rng)).exp();
        SubjectParams {
            name: p.name.clone(),
            reach_duration_s: vary(p.reach_duration_s, s.reach_duration_s),
            strength_n: vary(p.strength_n, s.strength_n),
            stiffness_n_per_m: vary(p.stiffness_n_per_m, s.stiffness_n_per_m),
            damping_n_s_per_m: vary(p.damping_n_s_per_m, s.damping_n_s_per_m),
            feedforward_n_s_per_m: vary(p.feedforward_n_s_per_m, s.feedforward_n_s_per_m),
            wander_n: vary(p.wander_n, s.wander_n),
            wander_tau_s: vary(p.wander_tau_s, s.wander_tau_s),
            first_repetition_factor: vary(p.first_repetition_factor, s.first_repetition_factor),
            first_repetition_duration_factor: vary(
                p.first_repetition_duration_factor,
                s.first_repetition_duration_factor,
            ),
            force_noise_n: vary(p.force_noise_n, s.force_noise_n),
            force_noise_gain: vary(p.force_noise_gain, s.force_noise_gain),
            tremor_n: vary(p.tremor_n, s.tremor_n),
            ramp_n_per_s: vary(p.ramp_n_per_s, s.ramp_n_per_s),
            ..p.clone()
        }
    }
}

/// The minimum-jerk profile (Flash & Hogan) at normalised time `tau` ∈ [0, 1] of a movement
/// lasting `duration` s: the fraction of the path covered, `s = τ³(10 − 15τ + 6τ²)`, and its
/// time derivative `ds/dt = 30τ²(1 − τ)²/duration`.
pub fn min_jerk(tau: f64, duration: f64) -> (f64, f64) {
    let s = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
    let ds = 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau) / duration;
    (s, ds)
}

/// A standard normal draw (Box–Muller).
pub(crate) fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// The subject's state during a session.
#[derive(Debug, Clone)]
pub struct Subject {
    params: SubjectParams,
    rng: ChaCha8Rng,
    line: Line,
    /// The robot's gain on the subject's push along `r`: `1 + c·sign(mode)`.
    assist: f64,
    across: [Vector3; 2],
    wander: [f64; 2],
    /// The force noise along `r`, in units of its standard deviation.
    noise: f64,
    tremor_dir: Vector3,
    hold_start: f64,
    setup_relaxed_s: f64,
    reach: Option<Reach>,
    repetition: u32,
    /// `(1 + fatigue_per_repetition)^(repetition − 1)`, set with the repetition.
    fatigue: f64,
    /// The Ornstein–Uhlenbeck updates' coefficients for the last step length:
    /// `(dt, a_wander, √(1 − a_wander²), a_noise, √(1 − a_noise²))`, `a = exp(−dt/τ)`.
    ou: (f64, f64, f64, f64, f64),
}

#[derive(Debug, Clone, Copy)]
struct Reach {
    t0: f64,
    from: Vector3,
    duration: f64,
    /// The starting push (at the threshold crossing), faded out along the reach.
    push: Vector3,
}

impl Subject {
    /// A subject with its own random stream, on the exercise line `line`, where the robot
    /// multiplies the subject's push along `r` by `assist` (`1 + c·sign(mode)`: 1.5 in EASY,
    /// 1 in MEDIUM, 0.5 in HARD with the published c = 0.5).
    pub fn new(params: SubjectParams, seed: u64, line: Line, assist: f64) -> Self {
        let helper = if line.dir.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let u = line.dir.cross(&helper).normalize();
        let w = line.dir.cross(&u);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let a: f64 = rng.random::<f64>() * std::f64::consts::TAU;
        Self {
            params,
            rng,
            line,
            assist,
            across: [u, w],
            wander: [0.0, 0.0],
            noise: 0.0,
            tremor_dir: u * a.cos() + w * a.sin(),
            hold_start: 0.0,
            setup_relaxed_s: 0.0,
            reach: None,
            repetition: 1,
            fatigue: 1.0,
            ou: (f64::NAN, 0.0, 0.0, 0.0, 0.0),
        }
    }

    /// The parameters.
    pub fn params(&self) -> &SubjectParams {
        &self.params
    }

    /// Whether this is the first repetition of the subject's first session.
    fn first_trial(&self) -> bool {
        self.params.prior_sessions == 0 && self.repetition == 1
    }

    /// The setup phase starts at `t`: the arm rests on the handle for `relaxed_s`, then pushes
    /// as hard as it can along `r`.
    pub fn begin_setup(&mut self, t: f64, relaxed_s: f64) {
        self.hold_start = t;
        self.setup_relaxed_s = relaxed_s;
        self.reach = None;
    }

    /// The robot starts holding the handle at `t` (repetition `repetition`).
    pub fn begin_hold(&mut self, t: f64, repetition: u32) {
        self.hold_start = t;
        self.reach = None;
        self.repetition = repetition;
        self.fatigue = (1.0 + self.params.fatigue_per_repetition)
            .powf(f64::from(repetition.saturating_sub(1)));
    }

    /// The exercise starts at `t` with the handle at `x`: plan the reach (minimum jerk to
    /// `P_f` in the subject's duration, slowed against resistance by `mode_adaptation`, and
    /// in the first trial by `first_repetition_duration_factor`).
    pub fn begin_reach(&mut self, t: f64, x: Vector3) {
        let p = &self.params;
        let jitter = (p.duration_jitter * normal(&mut self.rng)).exp();
        let first = if self.first_trial() {
            p.first_repetition_duration_factor
        } else {
            1.0
        };
        let g = self.assist.max(1e-3);
        let adapt = g.powf(-if g > 1.0 {
            p.assist_exponent
        } else {
            p.resistance_exponent
        });
        self.reach = Some(Reach {
            t0: t,
            from: x,
            duration: (p.reach_duration_s * jitter * first * adapt).max(0.5),
            push: self.line.dir * p.threshold_n,
        });
    }

    /// The subject's force on the handle at time `t` (one control step `dt`).
    pub fn force(
        &mut self,
        t: f64,
        dt: f64,
        x: &Vector3,
        v: &Vector3,
        phase: crate::Phase,
    ) -> Vector3 {
        use crate::Phase;
        let first_trial = self.first_trial();
        let fatigue = self.fatigue;
        if self.ou.0 != dt {
            let a_w = (-dt / self.params.wander_tau_s).exp();
            let a_n = (-dt / self.params.force_noise_tau_s).exp();
            self.ou = (
                dt,
                a_w,
                (1.0 - a_w * a_w).sqrt(),
                a_n,
                (1.0 - a_n * a_n).sqrt(),
            );
        }
        let (_, a_w, b_w, a_n, b_n) = self.ou;
        let p = &self.params;
        // Wander: Ornstein–Uhlenbeck across r, stationary deviation wander_n (× the
        // first-trial factor).
        let sd = p.wander_n
            * if first_trial {
                p.first_repetition_factor
            } else {
                1.0
            };
        let b = sd * b_w;
        for w in self.wander.iter_mut() {
            *w = a_w * *w + b * normal(&mut self.rng);
        }
        // Force noise along r: a unit Ornstein–Uhlenbeck process, scaled below.
        self.noise = a_n * self.noise + b_n * normal(&mut self.rng);
        let lateral = self.across[0] * self.wander[0] + self.across[1] * self.wander[1];
        let tremor =
            self.tremor_dir * (p.tremor_n * (std::f64::consts::TAU * p.tremor_hz * t).sin());
        let dir = self.line.dir;
        let noise_along = |push: f64| {
            dir * (self.noise * fatigue * (p.force_noise_n + p.force_noise_gain * push.abs()))
        };
        let strength = p.strength_n / fatigue;
        let f = match phase {
            Phase::Setup => {
                // Relaxed, then the maximum voluntary push: up in a second, then held.
                let since = t - self.hold_start - self.setup_relaxed_s;
                dir * (strength * since.clamp(0.0, 1.0)) + noise_along(0.0) + tremor
            }
            Phase::Hold => {
                let push = p.ramp_n_per_s * (t - self.hold_start);
                dir * push + tremor
            }
            Phase::Guided => {
                let r = self.reach.unwrap_or(Reach {
                    t0: t,
                    from: *x,
                    duration: p.reach_duration_s,
                    push: Vector3::zeros(),
                });
                let tau = ((t - r.t0) / r.duration).clamp(0.0, 1.0);
                let (s, ds) = min_jerk(tau, r.duration);
                let span = self.line.target - r.from;
                let xd = r.from + span * s;
                let vd = span * ds;
                let track = (xd - x) * p.stiffness_n_per_m
                    + (vd - v) * p.damping_n_s_per_m
                    + vd * p.feedforward_n_s_per_m
                    + r.push * (1.0 - s);
                let along = track.dot(&dir);
                track + noise_along(along) + lateral + tremor
            }
            Phase::Return | Phase::Done => Vector3::zeros(),
        };
        let n = f.norm();
        if n > strength {
            f * (strength / n)
        } else {
            f
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_groups_parse() {
        let p = SubjectGroup::patient();
        let c = SubjectGroup::control();
        assert_eq!((p.subjects, p.repetitions), (9, 3));
        assert_eq!((c.subjects, c.repetitions), (9, 5));
        assert_eq!(p.typical.name, "patient");
        assert_eq!(c.typical.name, "control");
    }
}
