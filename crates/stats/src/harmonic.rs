//! Least-squares harmonic fit of a periodic signal: the 3-harmonic Fourier fit of thesis
//! Chapter 5 (mid-point and end accelerations from sampled positions). Used by the continuum
//! model's cycle analysis and by the scenario engine (`harmonic_fit` in Rhai scripts).

use nalgebra::{DMatrix, DVector};

/// Least-squares fit of `x(t) = c0 + sum_{k=1..3} (a_k cos k w t + b_k sin k w t)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fourier3 {
    /// Angular frequency `w` (rad/s).
    pub omega: f64,
    /// `[c0, a1, b1, a2, b2, a3, b3]`.
    pub coef: [f64; 7],
}

fn basis(omega: f64, t: f64) -> [f64; 7] {
    let mut b = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    for k in 1..=3 {
        let (s, c) = (k as f64 * omega * t).sin_cos();
        b[2 * k - 1] = c;
        b[2 * k] = s;
    }
    b
}

impl Fourier3 {
    /// Fit samples `(t, x)` (needs at least 7 samples spread over a cycle): least squares
    /// `min |B c - x|` over the `n x 7` design matrix `B` (one [`basis`] row per sample),
    /// solved by Householder QR, `R c = Q^T x`, without forming the normal equations
    /// `B^T B c = B^T x` (whose condition number is the square of `B`'s). `None` if `B` is
    /// rank deficient: fewer than 7 samples, or a diagonal entry of `R` below
    /// `n eps max|R_ii|`.
    pub fn fit(omega: f64, t: &[f64], x: &[f64]) -> Option<Self> {
        let n = t.len().min(x.len());
        if n < 7 {
            return None;
        }
        let b = DMatrix::from_fn(n, 7, |i, j| basis(omega, t[i])[j]);
        let rhs = DVector::from_column_slice(&x[..n]);
        let qr = b.qr();
        let r = qr.r();
        let scale = r.diagonal().amax();
        let tiny = n as f64 * f64::EPSILON * scale;
        if scale.is_nan() || scale <= 0.0 || r.diagonal().iter().any(|d| d.abs() <= tiny) {
            return None;
        }
        let qtx = qr.q().transpose() * rhs;
        let c = r.solve_upper_triangular(&qtx)?;
        let mut coef = [0.0; 7];
        coef.copy_from_slice(c.as_slice());
        Some(Fourier3 { omega, coef })
    }

    /// Fitted position.
    pub fn value(&self, t: f64) -> f64 {
        basis(self.omega, t)
            .iter()
            .zip(&self.coef)
            .map(|(b, c)| b * c)
            .sum()
    }

    /// Second time derivative of the fit.
    pub fn acceleration(&self, t: f64) -> f64 {
        let b = basis(self.omega, t);
        let mut s = 0.0;
        for k in 1..=3 {
            let w2 = (k as f64 * self.omega).powi(2);
            s -= w2 * (self.coef[2 * k - 1] * b[2 * k - 1] + self.coef[2 * k] * b[2 * k]);
        }
        s
    }

    /// (max, min) of the acceleration over one period starting at `t0`, sampled at `n` points.
    pub fn acceleration_extrema(&self, t0: f64, n: usize) -> (f64, f64) {
        let period = 2.0 * std::f64::consts::PI / self.omega;
        let mut mx = f64::NEG_INFINITY;
        let mut mn = f64::INFINITY;
        for k in 0..n {
            let a = self.acceleration(t0 + period * k as f64 / n as f64);
            mx = mx.max(a);
            mn = mn.min(a);
        }
        (mx, mn)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fourier_recovers_three_harmonics() {
        let w = 4.0 * std::f64::consts::PI;
        let f = |t: f64| {
            0.3 + 0.01 * (w * t).sin() - 0.002 * (2.0 * w * t).cos() + 0.001 * (3.0 * w * t).sin()
        };
        let ts: Vec<f64> = (0..50).map(|k| k as f64 * 0.01).collect();
        let xs: Vec<f64> = ts.iter().map(|&t| f(t)).collect();
        let fit = Fourier3::fit(w, &ts, &xs).unwrap();
        let t = 0.123;
        let exact = -w * w * 0.01 * (w * t).sin() + 4.0 * w * w * 0.002 * (2.0 * w * t).cos()
            - 9.0 * w * w * 0.001 * (3.0 * w * t).sin();
        assert!((fit.acceleration(t) - exact).abs() < 1e-9 * exact.abs().max(1.0));
        assert!((fit.value(t) - f(t)).abs() < 1e-12);
    }

    /// The normal equations `B^T B c = B^T x` by Gaussian elimination with partial pivoting
    /// (how the fit was solved before QR): the reference the QR solution must agree with.
    fn normal_equations(omega: f64, t: &[f64], x: &[f64]) -> [f64; 7] {
        let mut a = [[0.0; 8]; 7];
        for (&ti, &xi) in t.iter().zip(x) {
            let b = basis(omega, ti);
            for (r, row) in a.iter_mut().enumerate() {
                for (c, v) in row.iter_mut().take(7).enumerate() {
                    *v += b[r] * b[c];
                }
                row[7] += b[r] * xi;
            }
        }
        for c in 0..7 {
            let piv = (c..7)
                .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
                .unwrap();
            a.swap(c, piv);
            let pivot_row = a[c];
            for (r, row) in a.iter_mut().enumerate() {
                if r != c {
                    let f = row[c] / pivot_row[c];
                    for k in c..8 {
                        row[k] -= f * pivot_row[k];
                    }
                }
            }
        }
        std::array::from_fn(|r| a[r][7] / a[r][r])
    }

    #[test]
    fn qr_agrees_with_the_normal_equations_on_a_noisy_cycle() {
        // A mid-point trajectory like Chapter 5's (0.5 s period, 200 samples over one and a
        // half cycles) with higher harmonics and deterministic pseudo-noise the fit cannot
        // represent, so the residual is not zero.
        let w = 4.0 * std::f64::consts::PI;
        let ts: Vec<f64> = (0..300).map(|k| 0.1 + k as f64 * 0.0025).collect();
        let xs: Vec<f64> = ts
            .iter()
            .enumerate()
            .map(|(k, &t)| {
                0.3 + 0.012 * (w * t).sin() - 0.004 * (w * t).cos() - 0.002 * (2.0 * w * t).cos()
                    + 0.001 * (3.0 * w * t).sin()
                    + 3e-4 * (5.0 * w * t).cos()
                    + 1e-5 * ((k * 7919 % 101) as f64 / 101.0 - 0.5)
            })
            .collect();
        let fit = Fourier3::fit(w, &ts, &xs).unwrap();
        let reference = normal_equations(w, &ts, &xs);
        for (q, n) in fit.coef.iter().zip(&reference) {
            approx::assert_relative_eq!(*q, *n, epsilon = 1e-15, max_relative = 1e-12);
        }
    }

    #[test]
    fn rank_deficient_samples_give_none() {
        let w = 4.0 * std::f64::consts::PI;
        assert!(Fourier3::fit(w, &[0.0, 0.1, 0.2], &[1.0, 2.0, 3.0]).is_none());
        // Samples at the same phase of every cycle: the basis columns are constant.
        let ts: Vec<f64> = (0..20).map(|k| k as f64 * 0.5).collect();
        let xs = vec![1.0; 20];
        assert!(Fourier3::fit(w, &ts, &xs).is_none());
    }
}
