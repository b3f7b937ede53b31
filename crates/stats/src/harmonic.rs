//! Least-squares harmonic fit of a periodic signal: the 3-harmonic Fourier fit of thesis
//! Chapter 5 (mid-point and end accelerations from sampled positions). Used by the continuum
//! model's cycle analysis and by the scenario engine (`harmonic_fit` in Rhai scripts).

// Index loops mirror the normal equations A[r][c] as written.
#![allow(clippy::needless_range_loop)]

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
    /// Fit samples `(t, x)` (needs at least 7 samples spread over a cycle).
    pub fn fit(omega: f64, t: &[f64], x: &[f64]) -> Option<Self> {
        let mut a = [[0.0; 8]; 7];
        for (&ti, &xi) in t.iter().zip(x) {
            let b = basis(omega, ti);
            for r in 0..7 {
                for c in 0..7 {
                    a[r][c] += b[r] * b[c];
                }
                a[r][7] += b[r] * xi;
            }
        }
        // Gaussian elimination with partial pivoting.
        for c in 0..7 {
            let piv = (c..7).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
            if a[piv][c].abs() < 1e-300 {
                return None;
            }
            a.swap(c, piv);
            for r in 0..7 {
                if r != c {
                    let f = a[r][c] / a[c][c];
                    for k in c..8 {
                        a[r][k] -= f * a[c][k];
                    }
                }
            }
        }
        let mut coef = [0.0; 7];
        for r in 0..7 {
            coef[r] = a[r][7] / a[r][r];
        }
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
}
