//! Nelder–Mead with Matlab `fminsearch`'s defaults and stopping rule (thesis §3.7, docs/models.md §7).
//!
//! The same algorithm as `fminsearch` and SciPy's `fmin` (which mirrors it):
//! reflection 1, expansion 2, contraction ½, shrink ½; initial simplex `x0` plus, per
//! coordinate, `x0_k·1.05` (or `0.00025` when `x0_k = 0`); stop when both the simplex's
//! spread `max|x_i − x_0|∞ ≤ TolX` and `max|f_i − f_0| ≤ TolFun`, or at `200·n` iterations or
//! function evaluations. argmin's `NelderMead` cannot express that stopping rule, hence this
//! module (golden-tested against SciPy on Rosenbrock).

/// Settings; defaults are `fminsearch`'s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NelderMeadOptions {
    /// `TolX`: largest allowed coordinate spread of the simplex at convergence.
    pub x_tolerance: f64,
    /// `TolFun`: largest allowed spread of function values at convergence.
    pub f_tolerance: f64,
    /// `MaxIter`; `None` = `200·n`.
    pub max_iterations: Option<usize>,
    /// `MaxFunEvals`; `None` = `200·n`.
    pub max_evaluations: Option<usize>,
    /// Relative step of the initial simplex for non-zero coordinates (0.05).
    pub nonzero_delta: f64,
    /// Absolute step of the initial simplex for zero coordinates (0.00025).
    pub zero_delta: f64,
}

impl Default for NelderMeadOptions {
    fn default() -> Self {
        Self {
            x_tolerance: 1e-4,
            f_tolerance: 1e-4,
            max_iterations: None,
            max_evaluations: None,
            nonzero_delta: 0.05,
            zero_delta: 0.00025,
        }
    }
}

/// The result of a minimisation.
#[derive(Debug, Clone, PartialEq)]
pub struct NelderMeadResult {
    /// Best vertex.
    pub x: Vec<f64>,
    /// Its value.
    pub f: f64,
    /// Iterations, counted as `fminsearch` and SciPy do (starting at 1).
    pub iterations: usize,
    /// Function evaluations (the initial simplex included).
    pub evaluations: usize,
    /// Whether the tolerances were met (rather than a cap reached).
    pub converged: bool,
}

/// Minimises `f` from `x0`.
///
/// # Behavior
/// `f` may return `+∞` (for example outside a feasible region): such vertices are simply
/// never preferred. NaN is treated as `+∞`.
pub fn minimise<F: FnMut(&[f64]) -> f64>(
    mut f: F,
    x0: &[f64],
    options: &NelderMeadOptions,
) -> NelderMeadResult {
    const RHO: f64 = 1.0;
    const CHI: f64 = 2.0;
    const PSI: f64 = 0.5;
    const SIGMA: f64 = 0.5;
    let n = x0.len();
    let max_iter = options.max_iterations.unwrap_or(200 * n);
    let max_fun = options.max_evaluations.unwrap_or(200 * n);
    let mut evals = 0usize;
    let mut eval = |x: &[f64], evals: &mut usize| {
        *evals += 1;
        let v = f(x);
        if v.is_nan() {
            f64::INFINITY
        } else {
            v
        }
    };
    let mut sim: Vec<Vec<f64>> = Vec::with_capacity(n + 1);
    sim.push(x0.to_vec());
    for k in 0..n {
        let mut y = x0.to_vec();
        y[k] = if y[k] != 0.0 {
            (1.0 + options.nonzero_delta) * y[k]
        } else {
            options.zero_delta
        };
        sim.push(y);
    }
    let mut fsim: Vec<f64> = sim.iter().map(|x| eval(x, &mut evals)).collect();
    sort_simplex(&mut sim, &mut fsim);
    let mut iterations = 1;
    let mut converged = false;
    let mut xbar = vec![0.0; n];
    let point = |a: f64, xbar: &[f64], b: f64, worst: &[f64]| -> Vec<f64> {
        xbar.iter().zip(worst).map(|(m, w)| a * m + b * w).collect()
    };
    while evals < max_fun && iterations < max_iter {
        let spread_x = sim[1..]
            .iter()
            .flat_map(|v| v.iter().zip(&sim[0]).map(|(a, b)| (a - b).abs()))
            .fold(0.0f64, f64::max);
        let spread_f = fsim[1..]
            .iter()
            .map(|v| (fsim[0] - v).abs())
            .fold(0.0f64, f64::max);
        if spread_x <= options.x_tolerance && spread_f <= options.f_tolerance {
            converged = true;
            break;
        }
        for (k, m) in xbar.iter_mut().enumerate() {
            *m = sim[..n].iter().map(|v| v[k]).sum::<f64>() / n as f64;
        }
        let worst = sim[n].clone();
        let xr = point(1.0 + RHO, &xbar, -RHO, &worst);
        let fxr = eval(&xr, &mut evals);
        let mut shrink = false;
        if fxr < fsim[0] {
            let xe = point(1.0 + RHO * CHI, &xbar, -RHO * CHI, &worst);
            let fxe = eval(&xe, &mut evals);
            if fxe < fxr {
                sim[n] = xe;
                fsim[n] = fxe;
            } else {
                sim[n] = xr;
                fsim[n] = fxr;
            }
        } else if fxr < fsim[n - 1] {
            sim[n] = xr;
            fsim[n] = fxr;
        } else if fxr < fsim[n] {
            // Outside contraction.
            let xc = point(1.0 + PSI * RHO, &xbar, -PSI * RHO, &worst);
            let fxc = eval(&xc, &mut evals);
            if fxc <= fxr {
                sim[n] = xc;
                fsim[n] = fxc;
            } else {
                shrink = true;
            }
        } else {
            // Inside contraction.
            let xcc = point(1.0 - PSI, &xbar, PSI, &worst);
            let fxcc = eval(&xcc, &mut evals);
            if fxcc < fsim[n] {
                sim[n] = xcc;
                fsim[n] = fxcc;
            } else {
                shrink = true;
            }
        }
        if shrink {
            let best = sim[0].clone();
            for j in 1..=n {
                for k in 0..n {
                    sim[j][k] = best[k] + SIGMA * (sim[j][k] - best[k]);
                }
                fsim[j] = eval(&sim[j], &mut evals);
            }
        }
        iterations += 1;
        sort_simplex(&mut sim, &mut fsim);
    }
    NelderMeadResult {
        x: sim[0].clone(),
        f: fsim[0],
        iterations,
        evaluations: evals,
        converged,
    }
}

/// Orders the vertices by value (stable, so ties keep their order).
fn sort_simplex(sim: &mut Vec<Vec<f64>>, fsim: &mut Vec<f64>) {
    let mut idx: Vec<usize> = (0..fsim.len()).collect();
    idx.sort_by(|&a, &b| fsim[a].total_cmp(&fsim[b]));
    *sim = idx.iter().map(|&i| sim[i].clone()).collect();
    *fsim = idx.iter().map(|&i| fsim[i]).collect();
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rosenbrock(x: &[f64]) -> f64 {
        (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2)
    }

    /// Golden values from SciPy's `optimize.fmin(rosen, [-1.2, 1])` (fminsearch's algorithm):
    /// x = (1.0000220217835696, 1.0000422197517715), f = 8.177661197416674e-10,
    /// 85 iterations, 159 evaluations. Same arithmetic in the same order, so 1e-12.
    #[test]
    fn rosenbrock_matches_scipy_fmin() {
        let r = minimise(rosenbrock, &[-1.2, 1.0], &NelderMeadOptions::default());
        assert_eq!((r.iterations, r.evaluations), (85, 159), "{r:?}");
        assert!((r.x[0] - 1.0000220217835696).abs() < 1e-12, "{r:?}");
        assert!((r.x[1] - 1.0000422197517715).abs() < 1e-12, "{r:?}");
        assert!((r.f - 8.177661197416674e-10).abs() < 1e-20, "{r:?}");
        assert!(r.converged);
    }

    #[test]
    fn evaluation_cap_is_respected() {
        let r = minimise(
            rosenbrock,
            &[-1.2, 1.0],
            &NelderMeadOptions {
                max_evaluations: Some(30),
                ..Default::default()
            },
        );
        assert!(!r.converged);
        assert!(r.evaluations <= 32, "{}", r.evaluations); // a step may evaluate twice past the check
    }

    #[test]
    fn infinite_region_is_avoided() {
        // Minimum of (x−2)² at 2, but x > 1.5 is forbidden: the answer stays feasible.
        let f = |x: &[f64]| {
            if x[0] > 1.5 {
                f64::INFINITY
            } else {
                (x[0] - 2.0).powi(2)
            }
        };
        let r = minimise(f, &[0.0], &NelderMeadOptions::default());
        assert!(r.x[0] <= 1.5 && r.x[0] > 1.4, "{r:?}");
    }
}
