//! One-dimensional minimisation and root finding (Brent's methods).

use crate::error::{Result, StatsError};

/// Golden-section ratio `(3 - sqrt 5) / 2`.
const CGOLD: f64 = 0.381_966_011_250_105_1;

/// Minimum found by [`brent_minimize`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Minimum {
    /// Abscissa of the minimum.
    pub x: f64,
    /// Function value there.
    pub fx: f64,
    /// Number of function evaluations used.
    pub evaluations: usize,
}

/// What [`brent_search`] found: the best point, and whether the tolerance was met.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrentSearch {
    /// Best abscissa.
    pub x: f64,
    /// Function value there.
    pub fx: f64,
    /// Function evaluations (one before the first iteration, one per iteration).
    pub evaluations: usize,
    /// Iterations taken.
    pub iterations: usize,
    /// Whether the interval shrank to the tolerance (rather than `max_iter` running out).
    pub converged: bool,
}

/// Brent's method (golden section with parabolic interpolation; Brent 1973, chapter 5) for
/// a minimum of `f` in `[a, b]`, the core shared by [`brent_minimize`] and the scenario
/// engine's bounded optimiser (`musclesim::optimize::brent`).
///
/// Stops when `|x - m| <= 2 tol - (b - a)/2` with `tol = tol_rel |x| + tol_abs` and `m` the
/// interval's midpoint, or after `max_iter` iterations (then `converged` is false and the
/// best point so far is returned). The caller checks the bracket (`a < b`, both finite);
/// `f` may fail, and its first error is returned.
pub fn brent_search<F, E>(
    mut f: F,
    a: f64,
    b: f64,
    tol_rel: f64,
    tol_abs: f64,
    max_iter: usize,
) -> std::result::Result<BrentSearch, E>
where
    F: FnMut(f64) -> std::result::Result<f64, E>,
{
    let (mut lo, mut hi) = (a, b);
    let mut x = lo + CGOLD * (hi - lo);
    let (mut w, mut v) = (x, x);
    let mut fx = f(x)?;
    let (mut fw, mut fv) = (fx, fx);
    let (mut d, mut e) = (0.0_f64, 0.0_f64);
    let done = |x: f64, fx: f64, iterations: usize, converged: bool| BrentSearch {
        x,
        fx,
        evaluations: iterations + 1,
        iterations,
        converged,
    };
    for iteration in 0..max_iter {
        let xm = 0.5 * (lo + hi);
        let tol1 = tol_rel * x.abs() + tol_abs;
        let tol2 = 2.0 * tol1;
        if (x - xm).abs() <= tol2 - 0.5 * (hi - lo) {
            return Ok(done(x, fx, iteration, true));
        }
        let mut golden = true;
        if e.abs() > tol1 {
            // Parabola through (v, fv), (w, fw), (x, fx).
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            let e_old = e;
            if p.abs() < (0.5 * q * e_old).abs() && p > q * (lo - x) && p < q * (hi - x) {
                e = d;
                d = p / q;
                let u = x + d;
                if u - lo < tol2 || hi - u < tol2 {
                    d = if xm >= x { tol1 } else { -tol1 };
                }
                golden = false;
            }
        }
        if golden {
            e = if x >= xm { lo - x } else { hi - x };
            d = CGOLD * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else if d > 0.0 {
            x + tol1
        } else {
            x - tol1
        };
        let fu = f(u)?;
        if fu <= fx {
            if u >= x {
                lo = x;
            } else {
                hi = x;
            }
            v = w;
            fv = fw;
            w = x;
            fw = fx;
            x = u;
            fx = fu;
        } else {
            if u < x {
                lo = u;
            } else {
                hi = u;
            }
            if fu <= fw || w == x {
                v = w;
                fv = fw;
                w = u;
                fw = fu;
            } else if fu <= fv || v == x || v == w {
                v = u;
                fv = fu;
            }
        }
    }
    // The loop's last iteration may have met the tolerance without being checked.
    let xm = 0.5 * (lo + hi);
    let tol1 = tol_rel * x.abs() + tol_abs;
    let converged = (x - xm).abs() <= 2.0 * tol1 - 0.5 * (hi - lo);
    Ok(done(x, fx, max_iter, converged))
}

/// Brent's method (golden section with parabolic interpolation) for a minimum of `f` in `[a, b]`.
///
/// The interval must bracket a minimum (for a unimodal `f` any interval containing it does);
/// the result is within `tol_rel * |x| + tol_abs` of a local minimiser. `f` may fail; the
/// first error is returned. Not converging in `max_iter` iterations is an error.
pub fn brent_minimize<F>(
    f: F,
    a: f64,
    b: f64,
    tol_rel: f64,
    tol_abs: f64,
    max_iter: usize,
) -> Result<Minimum>
where
    F: FnMut(f64) -> Result<f64>,
{
    if !a.is_finite() || !b.is_finite() || a >= b {
        return Err(StatsError::Optimization(format!(
            "invalid bracket [{a}, {b}]"
        )));
    }
    let s = brent_search(f, a, b, tol_rel, tol_abs, max_iter)?;
    if !s.converged {
        return Err(StatsError::Optimization(format!(
            "Brent minimisation did not converge in {max_iter} iterations (x = {})",
            s.x
        )));
    }
    Ok(Minimum {
        x: s.x,
        fx: s.fx,
        evaluations: s.evaluations,
    })
}

/// Brent's root finder (bisection, secant and inverse quadratic interpolation) for `f(x) = 0`
/// in `[a, b]`, where `f(a)` and `f(b)` have opposite signs (or one is zero).
pub fn brent_root<F>(mut f: F, a: f64, b: f64, tol_abs: f64, max_iter: usize) -> Result<f64>
where
    F: FnMut(f64) -> Result<f64>,
{
    let (mut a, mut b) = (a, b);
    let (mut fa, mut fb) = (f(a)?, f(b)?);
    if fa == 0.0 {
        return Ok(a);
    }
    if fb == 0.0 {
        return Ok(b);
    }
    if fa.signum() == fb.signum() {
        return Err(StatsError::Optimization(format!(
            "root not bracketed: f({a}) = {fa}, f({b}) = {fb}"
        )));
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..max_iter {
        if fb.signum() == fc.signum() {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol1 = 2.0 * f64::EPSILON * b.abs() + 0.5 * tol_abs;
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol1 || fb == 0.0 {
            return Ok(b);
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * xm * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * xm * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            }
            p = p.abs();
            let min1 = 3.0 * xm * q - (tol1 * q).abs();
            let min2 = (e * q).abs();
            if 2.0 * p < min1.min(min2) {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol1 { d } else { tol1.copysign(xm) };
        fb = f(b)?;
    }
    Err(StatsError::Optimization(format!(
        "Brent root finding did not converge in {max_iter} iterations"
    )))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn search_reports_the_iteration_limit_and_passes_errors_through() {
        let f = |x: f64| Ok::<f64, String>((x - 0.3).powi(2));
        let s = brent_search(f, 0.0, 1.0, 1e-12, 1e-12, 3).unwrap();
        assert!(!s.converged);
        assert_eq!((s.iterations, s.evaluations), (3, 4));
        assert!(s.x > 0.0 && s.x < 1.0 && s.fx < 0.1);
        let s = brent_search(f, 0.0, 1.0, 1e-12, 1e-12, 100).unwrap();
        assert!(s.converged && (s.x - 0.3).abs() < 1e-9, "{s:?}");
        assert_eq!(s.evaluations, s.iterations + 1);
        let mut calls = 0;
        let e = brent_search(
            |x: f64| {
                calls += 1;
                if calls == 3 {
                    Err(format!("failed at {x}"))
                } else {
                    Ok(x * x)
                }
            },
            -1.0,
            1.0,
            1e-9,
            1e-9,
            50,
        )
        .unwrap_err();
        assert!(e.starts_with("failed at"), "{e}");
        assert_eq!(calls, 3);
        assert!(brent_minimize(|x| Ok(x * x), -1.0, 1.0, 1e-12, 1e-12, 2).is_err());
    }

    #[test]
    fn minimises_a_shifted_quartic() {
        // f(x) = (x - 2.37)^4 + 0.5 (x - 2.37)^2 - 1 has its minimum at 2.37.
        let m = brent_minimize(
            |x| Ok((x - 2.37_f64).powi(4) + 0.5 * (x - 2.37_f64).powi(2) - 1.0),
            -10.0,
            10.0,
            1e-10,
            1e-12,
            200,
        )
        .unwrap();
        assert_relative_eq!(m.x, 2.37, max_relative = 1e-7);
        assert_relative_eq!(m.fx, -1.0, max_relative = 1e-14);
    }

    #[test]
    fn minimises_at_an_interval_end() {
        // Monotone function: the minimiser converges to the right end.
        let m = brent_minimize(|x| Ok(-x), 0.0, 1.0, 1e-10, 1e-12, 200).unwrap();
        assert!((m.x - 1.0).abs() < 1e-8, "x = {}", m.x);
    }

    #[test]
    fn finds_roots() {
        let r = brent_root(|x| Ok(x * x - 2.0), 0.0, 2.0, 1e-15, 100).unwrap();
        assert_relative_eq!(r, std::f64::consts::SQRT_2, max_relative = 1e-14);
        let r = brent_root(|x| Ok(x.cos() - x), 0.0, 1.0, 1e-15, 100).unwrap();
        assert_relative_eq!(r, 0.739_085_133_215_160_6, max_relative = 1e-14);
        assert!(brent_root(|x| Ok(x * x + 1.0), -1.0, 1.0, 1e-12, 100).is_err());
        assert!(brent_minimize(Ok, 1.0, 0.0, 1e-8, 1e-8, 10).is_err());
    }
}
