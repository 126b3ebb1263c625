//! A quasi-Newton minimiser that behaves like Matlab's `fminunc` (algorithm `quasi-newton`),
//! for reproducing the thesis's robot IK (`ikunc` = `fminunc` on the toolbox pose cost).
//!
//! # Behavior (docs/models.md §5.3)
//! * BFGS on the inverse Hessian, starting from the identity, rescaled to
//!   `(yᵀs / yᵀy)·I` before the first update (a scaled-identity initial Hessian).
//! * First step along `−g₀` with length `min(1, 1/‖g₀‖∞)`, later steps from `α = 1`.
//! * A line search satisfying the strong Wolfe conditions (`c1 = 1e-4`, `c2 = 0.9`) with
//!   cubic interpolation (Nocedal & Wright, Algorithms 3.5–3.6).
//! * `fminunc`'s stopping rules: first-order optimality `‖g‖∞ < OptimalityTolerance`
//!   (1e-6), step `‖s‖∞ < StepTolerance·(1 + ‖x‖∞)` (1e-6), at most 400 iterations and
//!   `100·n` function evaluations.
//!
//! Gradients are exact (supplied by the caller) where `fminunc` would difference forward;
//! the paths agree to the finite-difference error, far below what decides a branch.

/// Settings, defaulting to `fminunc`'s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FminuncOptions {
    /// Iteration cap (`MaxIterations`, 400).
    pub max_iterations: usize,
    /// Evaluation cap per variable (`MaxFunctionEvaluations = 100·n`).
    pub max_evaluations_per_variable: usize,
    /// First-order optimality tolerance on `‖g‖∞` (`OptimalityTolerance`, 1e-6).
    pub optimality_tolerance: f64,
    /// Step tolerance, relative to `1 + ‖x‖∞` (`StepTolerance`, 1e-6).
    pub step_tolerance: f64,
}

impl Default for FminuncOptions {
    fn default() -> Self {
        Self {
            max_iterations: 400,
            max_evaluations_per_variable: 100,
            optimality_tolerance: 1e-6,
            step_tolerance: 1e-6,
        }
    }
}

/// Why the minimiser stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stop {
    /// `‖g‖∞` below the optimality tolerance.
    Optimal,
    /// The step became smaller than the step tolerance.
    SmallStep,
    /// Iteration or evaluation cap reached.
    Limit,
    /// The line search found no acceptable step.
    LineSearch,
}

/// The answer.
#[derive(Debug, Clone, PartialEq)]
pub struct FminuncResult {
    /// Final point.
    pub x: Vec<f64>,
    /// Final value.
    pub f: f64,
    /// Iterations done.
    pub iterations: usize,
    /// Function (and gradient) evaluations.
    pub evaluations: usize,
    /// Stopping reason.
    pub stop: Stop,
}

/// Minimises `f` from `x0`. `f(x, g)` returns the value and writes the gradient into `g`.
pub fn minimise<F: FnMut(&[f64], &mut [f64]) -> f64>(
    mut f: F,
    x0: &[f64],
    options: &FminuncOptions,
) -> FminuncResult {
    let n = x0.len();
    let max_evals = options.max_evaluations_per_variable * n.max(1);
    let mut x = x0.to_vec();
    let mut g = vec![0.0; n];
    let mut fx = f(&x, &mut g);
    let mut evals = 1;
    let mut h = vec![0.0; n * n];
    for i in 0..n {
        h[i * n + i] = 1.0;
    }
    let mut d = vec![0.0; n];
    let mut x_new = vec![0.0; n];
    let mut g_new = vec![0.0; n];
    let mut s = vec![0.0; n];
    let mut y = vec![0.0; n];
    let mut hy = vec![0.0; n];
    let mut iterations = 0;
    let stop = loop {
        if inf_norm(&g) < options.optimality_tolerance {
            break Stop::Optimal;
        }
        if iterations >= options.max_iterations || evals >= max_evals {
            break Stop::Limit;
        }
        // d = −H g
        for i in 0..n {
            d[i] = -(0..n).map(|j| h[i * n + j] * g[j]).sum::<f64>();
        }
        let mut slope = dot(&g, &d);
        if slope >= 0.0 {
            // Not a descent direction (H lost positive definiteness): restart from −g.
            for i in 0..n {
                d[i] = -g[i];
                for j in 0..n {
                    h[i * n + j] = if i == j { 1.0 } else { 0.0 };
                }
            }
            slope = dot(&g, &d);
        }
        let alpha0 = if iterations == 0 {
            (1.0 / inf_norm(&g)).min(1.0)
        } else {
            1.0
        };
        let ls = line_search(
            &mut f,
            &x,
            fx,
            slope,
            &d,
            alpha0,
            &mut x_new,
            &mut g_new,
            max_evals - evals,
        );
        evals += ls.evaluations;
        let Some((alpha, f_new)) = ls.step else {
            break Stop::LineSearch;
        };
        iterations += 1;
        for i in 0..n {
            s[i] = alpha * d[i];
            y[i] = g_new[i] - g[i];
        }
        let ys = dot(&y, &s);
        if iterations == 1 && ys > 0.0 {
            let scale = ys / dot(&y, &y);
            for i in 0..n {
                for j in 0..n {
                    h[i * n + j] = if i == j { scale } else { 0.0 };
                }
            }
        }
        if ys > 1e-12 * norm(&s) * norm(&y) {
            // H ← (I − ρ s yᵀ) H (I − ρ y sᵀ) + ρ s sᵀ
            let rho = 1.0 / ys;
            for i in 0..n {
                hy[i] = (0..n).map(|j| h[i * n + j] * y[j]).sum();
            }
            let yhy = dot(&y, &hy);
            for i in 0..n {
                for j in 0..n {
                    h[i * n + j] += -rho * (hy[i] * s[j] + s[i] * hy[j])
                        + (rho * rho * yhy + rho) * s[i] * s[j];
                }
            }
        }
        x.copy_from_slice(&x_new);
        g.copy_from_slice(&g_new);
        fx = f_new;
        if inf_norm(&s) < options.step_tolerance * (1.0 + inf_norm(&x)) {
            break Stop::SmallStep;
        }
    };
    FminuncResult {
        x,
        f: fx,
        iterations,
        evaluations: evals,
        stop,
    }
}

struct LineSearch {
    step: Option<(f64, f64)>,
    evaluations: usize,
}

/// Strong-Wolfe line search with cubic-interpolation zoom. On success `x_new`, `g_new` hold
/// the accepted point and its gradient.
#[allow(clippy::too_many_arguments)]
fn line_search<F: FnMut(&[f64], &mut [f64]) -> f64>(
    f: &mut F,
    x: &[f64],
    f0: f64,
    slope0: f64,
    d: &[f64],
    alpha0: f64,
    x_new: &mut [f64],
    g_new: &mut [f64],
    budget: usize,
) -> LineSearch {
    const C1: f64 = 1e-4;
    const C2: f64 = 0.9;
    let mut evals = 0;
    let mut eval =
        |alpha: f64, x_new: &mut [f64], g_new: &mut [f64], evals: &mut usize| -> (f64, f64) {
            for i in 0..x.len() {
                x_new[i] = x[i] + alpha * d[i];
            }
            *evals += 1;
            let fv = f(x_new, g_new);
            (fv, dot(g_new, d))
        };
    let (mut a_prev, mut f_prev, mut s_prev) = (0.0, f0, slope0);
    let mut a = alpha0;
    for i in 0..25 {
        if evals >= budget {
            return LineSearch {
                step: None,
                evaluations: evals,
            };
        }
        let (fa, sa) = eval(a, x_new, g_new, &mut evals);
        if !fa.is_finite() {
            a = 0.5 * (a_prev + a);
            continue;
        }
        // Nocedal & Wright, Algorithm 3.5: a bracket to zoom into (its low end first), an
        // accepted step, or a longer step.
        let (previous, current) = ((a_prev, f_prev, s_prev), (a, fa, sa));
        let bracket = if fa > f0 + C1 * a * slope0 || (i > 0 && fa >= f_prev) {
            Some((previous, current))
        } else if sa.abs() <= -C2 * slope0 {
            return LineSearch {
                step: Some((a, fa)),
                evaluations: evals,
            };
        } else if sa >= 0.0 {
            Some((current, previous))
        } else {
            None
        };
        if let Some((lo, hi)) = bracket {
            return zoom(&mut eval, lo, hi, f0, slope0, x_new, g_new, evals, budget);
        }
        a_prev = a;
        f_prev = fa;
        s_prev = sa;
        a *= 2.0;
    }
    LineSearch {
        step: None,
        evaluations: evals,
    }
}

#[allow(clippy::too_many_arguments)]
fn zoom<E: FnMut(f64, &mut [f64], &mut [f64], &mut usize) -> (f64, f64)>(
    eval: &mut E,
    mut lo: (f64, f64, f64),
    mut hi: (f64, f64, f64),
    f0: f64,
    slope0: f64,
    x_new: &mut [f64],
    g_new: &mut [f64],
    mut evals: usize,
    budget: usize,
) -> LineSearch {
    const C1: f64 = 1e-4;
    const C2: f64 = 0.9;
    for _ in 0..30 {
        if evals >= budget {
            break;
        }
        let a = cubic_min(lo, hi);
        let (fa, sa) = eval(a, x_new, g_new, &mut evals);
        if fa > f0 + C1 * a * slope0 || fa >= lo.1 {
            hi = (a, fa, sa);
        } else {
            if sa.abs() <= -C2 * slope0 {
                return LineSearch {
                    step: Some((a, fa)),
                    evaluations: evals,
                };
            }
            if sa * (hi.0 - lo.0) >= 0.0 {
                hi = lo;
            }
            lo = (a, fa, sa);
        }
        if (hi.0 - lo.0).abs() < 1e-16 * (1.0 + lo.0.abs()) {
            break;
        }
    }
    // Accept the best point found if it lowers f at all (sufficient decrease at least).
    if lo.0 > 0.0 && lo.1 < f0 {
        let (fa, _) = eval(lo.0, x_new, g_new, &mut evals);
        return LineSearch {
            step: Some((lo.0, fa)),
            evaluations: evals,
        };
    }
    LineSearch {
        step: None,
        evaluations: evals,
    }
}

/// Minimiser of the cubic through `(a, f, f')` at both ends, kept inside the interval
/// (bisection when the cubic has no interior minimum).
fn cubic_min(p: (f64, f64, f64), q: (f64, f64, f64)) -> f64 {
    let (a, fa, da) = p;
    let (b, fb, db) = q;
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    let d1 = da + db - 3.0 * (fa - fb) / (a - b);
    let disc = d1 * d1 - da * db;
    if disc >= 0.0 {
        let d2 = (b - a).signum() * disc.sqrt();
        let t = b - (b - a) * (db + d2 - d1) / (db - da + 2.0 * d2);
        let margin = 0.1 * (hi - lo);
        if t.is_finite() && t > lo + margin && t < hi - margin {
            return t;
        }
    }
    0.5 * (lo + hi)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

fn inf_norm(a: &[f64]) -> f64 {
    a.iter().fold(0.0, |m, v| m.max(v.abs()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rosenbrock(x: &[f64], g: &mut [f64]) -> f64 {
        let (a, b) = (x[0], x[1]);
        g[0] = -2.0 * (1.0 - a) - 400.0 * a * (b - a * a);
        g[1] = 200.0 * (b - a * a);
        (1.0 - a).powi(2) + 100.0 * (b - a * a).powi(2)
    }

    #[test]
    fn minimises_rosenbrock_from_the_classic_start() {
        let r = minimise(rosenbrock, &[-1.2, 1.0], &FminuncOptions::default());
        assert!(
            (r.x[0] - 1.0).abs() < 1e-4 && (r.x[1] - 1.0).abs() < 1e-4,
            "{r:?}"
        );
        assert!(r.f < 1e-8);
        assert!(r.iterations < 60, "{r:?}");
    }

    #[test]
    fn a_quadratic_ends_optimal() {
        let f = |x: &[f64], g: &mut [f64]| {
            g[0] = 2.0 * (x[0] - 3.0);
            g[1] = 8.0 * (x[1] + 1.0);
            (x[0] - 3.0).powi(2) + 4.0 * (x[1] + 1.0).powi(2)
        };
        let r = minimise(f, &[0.0, 0.0], &FminuncOptions::default());
        assert!(
            (r.x[0] - 3.0).abs() < 1e-6 && (r.x[1] + 1.0).abs() < 1e-6,
            "{r:?}"
        );
        assert!(matches!(r.stop, Stop::Optimal | Stop::SmallStep));
    }
}
