//! The robot's force law (Sensors 2023 §2.2, eqs. 2–3; docs/models.md §9).

use crate::{ExerciseConfig, Mode, Vector3};

/// The line `r` from `P_i` to `P_f`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    /// `P_i`.
    pub start: Vector3,
    /// `P_f`.
    pub target: Vector3,
    /// Unit direction `(P_f − P_i)/|P_f − P_i|`.
    pub dir: Vector3,
    /// `|P_f − P_i|`.
    pub length: f64,
}

impl Line {
    /// The line from `start` to `target`.
    ///
    /// # Errors
    /// [`crate::Error::InvalidConfig`] naming `target` when the points coincide or a
    /// coordinate is not finite.
    pub fn new(start: Vector3, target: Vector3) -> crate::Result<Self> {
        let v = target - start;
        let length = v.norm();
        if !(length > 0.0 && length.is_finite()) {
            return Err(crate::Error::InvalidConfig {
                field: "target".into(),
                reason: format!("P_f must differ from P_i, both finite (|P_f − P_i| = {length})"),
            });
        }
        Ok(Self {
            start,
            target,
            dir: v / length,
            length,
        })
    }

    /// `(dist, d, foot)`: the distance of `p` from the line, the distance from `P_f` to `p`'s
    /// projection on the line, and the projection.
    pub fn locate(&self, p: &Vector3) -> (f64, f64, Vector3) {
        let s = (p - self.start).dot(&self.dir);
        let foot = self.start + self.dir * s;
        ((p - foot).norm(), (self.length - s).abs(), foot)
    }
}

/// The law's output for one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawOutput {
    /// Distance of the tip from `r` (m).
    pub dist: f64,
    /// Distance from `P_f` to the tip's projection on `r` (m).
    pub d: f64,
    /// Stiffness `k` (N/m).
    pub k: f64,
    /// Robot force along `r` after saturation (N, signed, + towards `P_f`).
    pub f_parallel: f64,
    /// Magnitude of the robot's pull-back force after saturation (N).
    pub f_perp: f64,
    /// Total robot force after saturation (N).
    pub force: Vector3,
    /// Whether the saturation was active.
    pub saturated: bool,
}

impl LawOutput {
    /// The law's quantities outside the guided phase, where the law does not act: the
    /// geometry of the tip relative to `r` (`dist`, `d`) as in every phase, no stiffness, and
    /// the force the robot applies otherwise (`force`: holding the handle, or zero).
    pub fn inactive(line: &Line, tip: &Vector3, force: Vector3) -> Self {
        let (dist, d, _) = line.locate(tip);
        Self {
            dist,
            d,
            k: 0.0,
            f_parallel: 0.0,
            f_perp: 0.0,
            force,
            saturated: false,
        }
    }
}

/// Stiffness of the cone (eqs. 2–3): `k = k_max·dist²/ρ²·(3 − 2·dist/ρ)` inside the cone
/// (`dist ≤ ρ = σ·d`), `k_max` outside.
///
/// # Behavior
/// Continuous at the cone's surface (`dist = ρ` gives `k_max`), 0 on the line. At the apex
/// (`ρ → 0`, the tip over `P_f`) every `dist > 0` is outside the cone and gets `k_max`; `dist = 0`
/// gives 0. No division by zero happens.
pub fn stiffness(dist: f64, d: f64, sigma: f64, k_max: f64) -> f64 {
    let rho = sigma * d;
    if dist <= 0.0 {
        0.0
    } else if dist >= rho {
        k_max
    } else {
        let u = dist / rho;
        k_max * u * u * (3.0 - 2.0 * u)
    }
}

/// The robot's force for tip position `p` and patient force `f_patient`.
///
/// # Behavior
/// `F_∥ = s·c·(F_p·r̂)·r̂` with `s` = +1 (EASY), 0 (MEDIUM), −1 (HARD); `F_⊥ = −k·(P − P′)`,
/// `P′` the foot of `P` on `r` (a pull-back of magnitude `k·dist` towards the line); the total
/// is scaled down to the saturation if larger (both components by the same factor).
pub fn robot_force(
    p: &Vector3,
    f_patient: &Vector3,
    line: &Line,
    mode: Mode,
    cfg: &ExerciseConfig,
) -> LawOutput {
    let (dist, d, foot) = line.locate(p);
    let k = stiffness(dist, d, cfg.sigma, cfg.k_max_n_per_m);
    let fp_par = f_patient.dot(&line.dir);
    let f_par = mode.sign() * cfg.gain * fp_par;
    let f_perp_vec = -(p - foot) * k;
    let total = line.dir * f_par + f_perp_vec;
    let n = total.norm();
    let (scale, saturated) = if n > cfg.saturation_n {
        (cfg.saturation_n / n, true)
    } else {
        (1.0, false)
    };
    LawOutput {
        dist,
        d,
        k,
        f_parallel: f_par * scale,
        f_perp: f_perp_vec.norm() * scale,
        force: total * scale,
        saturated,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line() -> Line {
        Line::new(Vector3::zeros(), Vector3::new(0.3, 0.0, 0.0)).unwrap()
    }

    #[test]
    fn stiffness_at_zero_half_rho_rho_and_beyond() {
        let (d, s, k) = (0.3, 1.0 / 3.0, 20_000.0);
        let rho = s * d;
        assert_eq!(stiffness(0.0, d, s, k), 0.0);
        assert!((stiffness(rho / 2.0, d, s, k) - k * 0.25 * 2.0).abs() < 1e-9); // ¼·(3 − 1) = ½
        assert!((stiffness(rho, d, s, k) - k).abs() < 1e-9);
        assert_eq!(stiffness(2.0 * rho, d, s, k), k);
    }

    #[test]
    fn pull_back_is_continuous_at_the_cone_surface() {
        let (d, s, k) = (0.2, 1.0 / 3.0, 20_000.0);
        let rho = s * d;
        let f = |dist: f64| stiffness(dist, d, s, k) * dist;
        let eps = 1e-9;
        assert!((f(rho - eps) - f(rho + eps)).abs() < 1e-3);
    }

    #[test]
    fn the_three_modes_have_the_published_signs() {
        let cfg = ExerciseConfig::default();
        let p = Vector3::new(0.1, 0.0, 0.0); // on the line: no pull-back
        let fp = Vector3::new(10.0, 0.0, 0.0);
        let e = robot_force(&p, &fp, &line(), Mode::Easy, &cfg);
        let m = robot_force(&p, &fp, &line(), Mode::Medium, &cfg);
        let h = robot_force(&p, &fp, &line(), Mode::Hard, &cfg);
        assert!((e.f_parallel - 5.0).abs() < 1e-12 && e.force.x > 0.0);
        assert_eq!(m.f_parallel, 0.0);
        assert!((h.f_parallel + 5.0).abs() < 1e-12 && h.force.x < 0.0);
        assert_eq!((e.k, e.f_perp), (0.0, 0.0));
    }

    #[test]
    fn pull_back_points_to_the_line() {
        let cfg = ExerciseConfig::default();
        let p = Vector3::new(0.1, 0.001, 0.0);
        let o = robot_force(&p, &Vector3::zeros(), &line(), Mode::Medium, &cfg);
        assert!(o.force.y < 0.0 && o.force.x.abs() < 1e-12);
        assert!((o.f_perp - o.k * 0.001).abs() < 1e-9);
    }

    #[test]
    fn total_force_saturates_at_50_n() {
        let cfg = ExerciseConfig::default();
        let p = Vector3::new(0.1, 0.05, 0.0); // outside the cone: 20 N/mm · 50 mm = 1000 N
        let o = robot_force(&p, &Vector3::new(30.0, 0.0, 0.0), &line(), Mode::Easy, &cfg);
        assert!(o.saturated);
        assert!((o.force.norm() - 50.0).abs() < 1e-9);
        assert!(((o.f_parallel.powi(2) + o.f_perp.powi(2)).sqrt() - 50.0).abs() < 1e-9);
    }

    #[test]
    fn at_the_target_nothing_divides_by_zero() {
        let cfg = ExerciseConfig::default();
        let l = line();
        for p in [
            l.target,
            l.target + Vector3::new(0.0, 1e-6, 0.0),
            l.target + Vector3::new(0.01, 0.0, 0.0),
        ] {
            let o = robot_force(&p, &Vector3::new(5.0, 1.0, 0.0), &l, Mode::Hard, &cfg);
            assert!(
                o.force.iter().all(|v| v.is_finite()) && o.k.is_finite(),
                "{o:?}"
            );
        }
        let o = robot_force(
            &(l.target + Vector3::new(0.0, 1e-6, 0.0)),
            &Vector3::zeros(),
            &l,
            Mode::Medium,
            &cfg,
        );
        assert_eq!(o.k, cfg.k_max_n_per_m);
    }
}
