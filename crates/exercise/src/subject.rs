//! A simulated subject holding the handle.
//!
//! # Model
//! * **Start**: while the robot holds the handle at `P_i`, the subject ramps a push along `r`
//!   (`ramp_n_per_s`) until it crosses the threshold `F_t` and the exercise starts.
//! * **Reach**: the subject intends a minimum-jerk movement from where the handle is to `P_f`
//!   in `reach_duration_s` (bell-shaped speed, Flash & Hogan), and produces the force of an
//!   impedance tracking that intent, `K (x_d − x) + B (v_d − v) + B_ff·v_d`, the last term
//!   being the push that moving against the device's damping takes, plus the starting push
//!   `F_t·r̂` fading out along the reach; then keeps pulling towards `P_f` until the robot
//!   takes over.
//! * **Wander**: a lateral force across `r` from an Ornstein–Uhlenbeck process (standard
//!   deviation `wander_n`, correlation time `wander_tau_s`), larger in the first repetition
//!   (`first_repetition_factor`: patients "did not yet have confidence in the system").
//! * **Tremor** (impaired subjects): a sinusoidal force of `tremor_n` at `tremor_hz` across `r`.
//! * **Strength**: the total is capped at `strength_n`.
//! * **Return**: the subject relaxes and follows the robot (no force).
//!
//! # What it does not capture
//! Spasticity and its velocity dependence, fatigue over a session, learning beyond the first
//! repetition, corrections driven by vision of the target, the arm's own dynamics and posture,
//! and any reaction to the robot's force other than through the handle's motion.
//!
//! Every random draw comes from one ChaCha8 stream seeded by the caller: the same seed gives the
//! same forces, bit for bit.

use crate::law::Line;
use crate::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Parameters of a subject.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SubjectParams {
    /// `control` or `patient` (or a custom name).
    pub name: String,
    /// Intended duration of a reach (s).
    pub reach_duration_s: f64,
    /// Relative spread of the reach duration from one repetition to the next.
    pub duration_jitter: f64,
    /// Largest force the subject can exert (N).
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
    /// Wander multiplier in the first repetition.
    pub first_repetition_factor: f64,
    /// Tremor amplitude (N).
    pub tremor_n: f64,
    /// Tremor frequency (Hz).
    pub tremor_hz: f64,
    /// Start threshold `F_t` (N).
    pub threshold_n: f64,
    /// Rate of the starting push (N/s).
    pub ramp_n_per_s: f64,
}

impl SubjectParams {
    /// A healthy control subject.
    pub fn control() -> Self {
        Self {
            name: "control".into(),
            reach_duration_s: 3.0,
            duration_jitter: 0.15,
            strength_n: 60.0,
            stiffness_n_per_m: 250.0,
            damping_n_s_per_m: 20.0,
            feedforward_n_s_per_m: 60.0,
            wander_n: 9.0,
            wander_tau_s: 0.6,
            first_repetition_factor: 1.5,
            tremor_n: 0.0,
            tremor_hz: 0.0,
            threshold_n: 5.0,
            ramp_n_per_s: 20.0,
        }
    }

    /// A chronic-stroke patient: slower, weaker, with more wander and a tremor.
    pub fn patient() -> Self {
        Self {
            name: "patient".into(),
            reach_duration_s: 4.5,
            duration_jitter: 0.35,
            strength_n: 35.0,
            stiffness_n_per_m: 100.0,
            damping_n_s_per_m: 15.0,
            feedforward_n_s_per_m: 60.0,
            wander_n: 30.0,
            wander_tau_s: 1.2,
            first_repetition_factor: 3.0,
            tremor_n: 3.0,
            tremor_hz: 5.0,
            threshold_n: 5.0,
            ramp_n_per_s: 8.0,
        }
    }

    /// The preset called `name`.
    pub fn preset(name: &str) -> Option<Self> {
        match name {
            "control" => Some(Self::control()),
            "patient" => Some(Self::patient()),
            _ => None,
        }
    }

    /// One member of a cohort: every parameter drawn around this preset (log-normal, 20 %),
    /// so that subjects differ as people do.
    pub fn individual(&self, rng: &mut ChaCha8Rng) -> Self {
        let mut vary = |v: f64| v * (0.2 * normal(rng)).exp();
        Self {
            name: self.name.clone(),
            reach_duration_s: vary(self.reach_duration_s),
            duration_jitter: self.duration_jitter,
            strength_n: vary(self.strength_n),
            stiffness_n_per_m: vary(self.stiffness_n_per_m),
            damping_n_s_per_m: vary(self.damping_n_s_per_m),
            feedforward_n_s_per_m: self.feedforward_n_s_per_m,
            wander_n: vary(self.wander_n),
            wander_tau_s: vary(self.wander_tau_s),
            first_repetition_factor: self.first_repetition_factor,
            tremor_n: vary(self.tremor_n),
            tremor_hz: self.tremor_hz,
            threshold_n: self.threshold_n,
            ramp_n_per_s: vary(self.ramp_n_per_s),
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
    across: [Vector3; 2],
    wander: [f64; 2],
    tremor_dir: Vector3,
    hold_start: f64,
    reach: Option<Reach>,
    repetition: u32,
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
    /// A subject with its own random stream.
    pub fn new(params: SubjectParams, seed: u64, line: Line) -> Self {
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
            across: [u, w],
            wander: [0.0, 0.0],
            tremor_dir: u * a.cos() + w * a.sin(),
            hold_start: 0.0,
            reach: None,
            repetition: 1,
        }
    }

    /// The parameters.
    pub fn params(&self) -> &SubjectParams {
        &self.params
    }

    /// The robot starts holding the handle at `t` (repetition `repetition`).
    pub fn begin_hold(&mut self, t: f64, repetition: u32) {
        self.hold_start = t;
        self.reach = None;
        self.repetition = repetition;
    }

    /// The exercise starts at `t` with the handle at `x`: plan the reach.
    pub fn begin_reach(&mut self, t: f64, x: Vector3) {
        let jitter = (self.params.duration_jitter * normal(&mut self.rng)).exp();
        self.reach = Some(Reach {
            t0: t,
            from: x,
            duration: (self.params.reach_duration_s * jitter).max(0.5),
            push: self.line.dir * self.params.threshold_n,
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
        let p = &self.params;
        // Wander: Ornstein–Uhlenbeck across r, stationary deviation wander_n (× the first-rep factor).
        let sd = p.wander_n
            * if self.repetition == 1 {
                p.first_repetition_factor
            } else {
                1.0
            };
        let a = (-dt / p.wander_tau_s).exp();
        let b = sd * (1.0 - a * a).sqrt();
        for w in self.wander.iter_mut() {
            *w = a * *w + b * normal(&mut self.rng);
        }
        let lateral = self.across[0] * self.wander[0] + self.across[1] * self.wander[1];
        let tremor =
            self.tremor_dir * (p.tremor_n * (std::f64::consts::TAU * p.tremor_hz * t).sin());
        let f = match phase {
            Phase::Hold => self.line.dir * (p.ramp_n_per_s * (t - self.hold_start)) + tremor,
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
                (xd - x) * p.stiffness_n_per_m
                    + (vd - v) * p.damping_n_s_per_m
                    + vd * p.feedforward_n_s_per_m
                    + r.push * (1.0 - s)
                    + lateral
                    + tremor
            }
            Phase::Return | Phase::Done => Vector3::zeros(),
        };
        let n = f.norm();
        if n > p.strength_n {
            f * (p.strength_n / n)
        } else {
            f
        }
    }
}
