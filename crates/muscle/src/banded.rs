//! Banded LU factorisation with partial pivoting, real or complex, and the
//! "bordered banded" Newton matrix of the stiff integrator.
//!
//! The chain's Jacobian (spec section 5) is block-tridiagonal in the interleaved ordering
//! `(x_1, v_1, x_2, v_2, ...)`: lower bandwidth 3, upper bandwidth 2. A few *head* states
//! (activation, history variables) couple into every row but their own rows depend, in the
//! Newton matrix, only on themselves, so the matrix is
//!
//! ```text
//!   [ sigma - d_h        0       ]   head
//!   [   -C          sigma I - B  ]   body (banded)
//! ```
//!
//! and `M z = r` is solved by `z_h = r_h / (sigma - d_h)`, then
//! `(sigma I - B) z_b = r_b + C z_h` (one banded solve). Cost: O(n (kl + ku) kl).

use num_complex::Complex64;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Scalar field the banded LU works over (`f64` or `Complex64`).
pub trait Scalar:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + From<f64>
{
    /// A cheap magnitude for pivoting (|re| + |im| for complex).
    fn mag(self) -> f64;
}

impl Scalar for f64 {
    #[inline]
    fn mag(self) -> f64 {
        self.abs()
    }
}

impl Scalar for Complex64 {
    #[inline]
    fn mag(self) -> f64 {
        self.re.abs() + self.im.abs()
    }
}

/// A square banded matrix, LAPACK-like band storage with room for pivoting fill-in.
#[derive(Debug, Clone, PartialEq)]
pub struct BandLu<S> {
    n: usize,
    kl: usize,
    ku: usize,
    w: usize,
    ab: Vec<S>,
    piv: Vec<usize>,
}

impl<S: Scalar> BandLu<S> {
    /// A zero `n x n` matrix with `kl` sub- and `ku` super-diagonals.
    pub fn new(n: usize, kl: usize, ku: usize) -> Self {
        let w = 2 * kl + ku + 1;
        BandLu {
            n,
            kl,
            ku,
            w,
            ab: vec![S::from(0.0); n * w],
            piv: vec![0; n],
        }
    }

    /// Dimension.
    pub fn n(&self) -> usize {
        self.n
    }

    #[inline]
    fn idx(&self, i: usize, j: usize) -> usize {
        i * self.w + (j + self.kl - i)
    }

    /// Set every entry to zero.
    pub fn clear(&mut self) {
        self.ab.iter_mut().for_each(|v| *v = S::from(0.0));
    }

    /// Set entry `(i, j)`; `j - i` must lie in `[-kl, ku]`.
    #[inline]
    pub fn set(&mut self, i: usize, j: usize, v: S) {
        debug_assert!(j + self.kl >= i && j <= i + self.ku);
        let k = self.idx(i, j);
        self.ab[k] = v;
    }

    /// Entry `(i, j)` before factorisation (zero outside the band).
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> S {
        if j + self.kl < i || j > i + self.ku + self.kl {
            S::from(0.0)
        } else {
            self.ab[self.idx(i, j)]
        }
    }

    /// In-place LU factorisation with partial (row) pivoting. Returns `false` if a pivot is
    /// exactly zero (singular matrix).
    pub fn factor(&mut self) -> bool {
        let (n, kl, ku) = (self.n, self.kl, self.ku);
        for k in 0..n {
            let last_row = (k + kl).min(n - 1);
            let last_col = (k + ku + kl).min(n - 1);
            let mut p = k;
            let mut best = self.ab[self.idx(k, k)].mag();
            for i in k + 1..=last_row {
                let m = self.ab[self.idx(i, k)].mag();
                if m > best {
                    best = m;
                    p = i;
                }
            }
            self.piv[k] = p;
            if best == 0.0 || !best.is_finite() {
                return false;
            }
            if p != k {
                for j in k..=last_col {
                    let (a, b) = (self.idx(k, j), self.idx(p, j));
                    self.ab.swap(a, b);
                }
            }
            let pivot = self.ab[self.idx(k, k)];
            for i in k + 1..=last_row {
                let ik = self.idx(i, k);
                let l = self.ab[ik] / pivot;
                self.ab[ik] = l;
                for j in k + 1..=last_col {
                    let kj = self.ab[self.idx(k, j)];
                    let ij = self.idx(i, j);
                    self.ab[ij] = self.ab[ij] - l * kj;
                }
            }
        }
        true
    }

    /// Solve `A x = b` in place after [`BandLu::factor`].
    pub fn solve(&self, b: &mut [S]) {
        let (n, kl, ku) = (self.n, self.kl, self.ku);
        for k in 0..n {
            let p = self.piv[k];
            if p != k {
                b.swap(k, p);
            }
            let bk = b[k];
            for i in k + 1..=(k + kl).min(n.saturating_sub(1)) {
                b[i] = b[i] - self.ab[self.idx(i, k)] * bk;
            }
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for j in i + 1..=(i + ku + kl).min(n - 1) {
                s = s - self.ab[self.idx(i, j)] * b[j];
            }
            b[i] = s / self.ab[self.idx(i, i)];
        }
    }
}

/// The Jacobian `df/dy` of a system with head states and a banded body, as described in the
/// module documentation. In the Newton matrix only the diagonal of the head rows is kept
/// (exact for activation, a simplified-Newton approximation for history states).
#[derive(Debug, Clone, PartialEq)]
pub struct Jacobian {
    /// Number of head states (first components of `y`).
    pub n_head: usize,
    /// Number of body states.
    pub n_body: usize,
    /// `d f_h / d y_h` (diagonal only).
    pub head_diag: Vec<f64>,
    /// `d f_b / d y_h`, column-major: `head_cols[h * n_body + i]`.
    pub head_cols: Vec<f64>,
    /// `d f_b / d y_b`, banded.
    pub body: BandLu<f64>,
}

impl Jacobian {
    /// A zero Jacobian of the given shape.
    pub fn new(n_head: usize, n_body: usize, kl: usize, ku: usize) -> Self {
        Jacobian {
            n_head,
            n_body,
            head_diag: vec![0.0; n_head],
            head_cols: vec![0.0; n_head * n_body],
            body: BandLu::new(n_body, kl, ku),
        }
    }

    /// Zero all entries.
    pub fn clear(&mut self) {
        self.head_diag.iter_mut().for_each(|v| *v = 0.0);
        self.head_cols.iter_mut().for_each(|v| *v = 0.0);
        self.body.clear();
    }

    /// Entry `(i, j)` of the full matrix (for tests against finite differences).
    pub fn entry(&self, i: usize, j: usize) -> f64 {
        let nh = self.n_head;
        match (i < nh, j < nh) {
            (true, true) => {
                if i == j {
                    self.head_diag[i]
                } else {
                    0.0
                }
            }
            (true, false) => 0.0,
            (false, true) => self.head_cols[j * self.n_body + (i - nh)],
            (false, false) => {
                let (bi, bj) = (i - nh, j - nh);
                if bj + self.body.kl < bi || bj > bi + self.body.ku {
                    0.0
                } else {
                    self.body.get(bi, bj)
                }
            }
        }
    }
}

/// The factorised Newton matrix `sigma I - J` for one shift `sigma`.
#[derive(Debug, Clone, PartialEq)]
pub struct NewtonMatrix<S> {
    head_inv: Vec<S>,
    head_cols: Vec<f64>,
    body: BandLu<S>,
}

impl<S: Scalar> NewtonMatrix<S> {
    /// Storage for a Jacobian of the given shape.
    pub fn new(jac: &Jacobian) -> Self {
        NewtonMatrix {
            head_inv: vec![S::from(0.0); jac.n_head],
            head_cols: vec![0.0; jac.head_cols.len()],
            body: BandLu::new(jac.n_body, jac.body.kl, jac.body.ku),
        }
    }

    /// Form and factor `sigma I - J`. Returns `false` if it is singular.
    pub fn factor(&mut self, sigma: S, jac: &Jacobian) -> bool {
        for (hi, d) in self.head_inv.iter_mut().zip(&jac.head_diag) {
            let m = sigma - S::from(*d);
            if m.mag() == 0.0 {
                return false;
            }
            *hi = S::from(1.0) / m;
        }
        self.head_cols.copy_from_slice(&jac.head_cols);
        let n = jac.n_body;
        let (kl, ku) = (jac.body.kl, jac.body.ku);
        self.body.clear();
        for i in 0..n {
            for j in i.saturating_sub(kl)..=(i + ku).min(n.saturating_sub(1)) {
                let mut v = -S::from(jac.body.get(i, j));
                if i == j {
                    v = v + sigma;
                }
                self.body.set(i, j, v);
            }
        }
        n == 0 || self.body.factor()
    }

    /// Solve `(sigma I - J) z = r` in place.
    pub fn solve(&self, r: &mut [S]) {
        let nh = self.head_inv.len();
        let (head, body) = r.split_at_mut(nh);
        let nb = body.len();
        for (h, (zh, inv)) in head.iter_mut().zip(&self.head_inv).enumerate() {
            *zh = *zh * *inv;
            let col = &self.head_cols[h * nb..(h + 1) * nb];
            for (b, c) in body.iter_mut().zip(col) {
                *b = *b + S::from(*c) * *zh;
            }
        }
        if nb > 0 {
            self.body.solve(body);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dense_mul(n: usize, a: &dyn Fn(usize, usize) -> f64, x: &[f64]) -> Vec<f64> {
        (0..n)
            .map(|i| (0..n).map(|j| a(i, j) * x[j]).sum())
            .collect()
    }

    #[test]
    fn banded_lu_solves_with_pivoting() {
        let (n, kl, ku) = (12, 3, 2);
        // Entries chosen so that the diagonal is small: pivoting is required.
        let a = |i: usize, j: usize| -> f64 {
            let d = j as i64 - i as i64;
            if d < -(kl as i64) || d > ku as i64 {
                0.0
            } else if d == 0 {
                1e-3 * (i as f64 + 1.0)
            } else {
                ((i * 7 + j * 3) % 11) as f64 - 5.0 + 0.5
            }
        };
        let mut m = BandLu::<f64>::new(n, kl, ku);
        for i in 0..n {
            for j in 0..n {
                let v = a(i, j);
                if v != 0.0 {
                    m.set(i, j, v);
                }
            }
        }
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin() + 0.1).collect();
        let mut b = dense_mul(n, &a, &x);
        assert!(m.factor());
        m.solve(&mut b);
        for (bi, xi) in b.iter().zip(&x) {
            assert!((bi - xi).abs() < 1e-10, "{bi} vs {xi}");
        }
    }

    #[test]
    fn complex_bordered_solve() {
        let (nh, nb, kl, ku) = (1, 6, 3, 2);
        let mut jac = Jacobian::new(nh, nb, kl, ku);
        jac.head_diag[0] = -2.0;
        for i in 0..nb {
            jac.head_cols[i] = 0.3 * i as f64;
            for j in i.saturating_sub(kl)..=(i + ku).min(nb - 1) {
                jac.body.set(
                    i,
                    j,
                    (i as f64 - j as f64) * 0.7 + if i == j { -4.0 } else { 0.1 },
                );
            }
        }
        let sigma = Complex64::new(2.5, 3.0);
        let mut nm = NewtonMatrix::<Complex64>::new(&jac);
        assert!(nm.factor(sigma, &jac));
        let n = nh + nb;
        let z: Vec<Complex64> = (0..n)
            .map(|i| Complex64::new(i as f64, 1.0 - i as f64))
            .collect();
        // r = (sigma I - J) z
        let mut r: Vec<Complex64> = (0..n)
            .map(|i| {
                let mut s = sigma * z[i];
                for (j, zj) in z.iter().enumerate() {
                    s -= Complex64::from(jac.entry(i, j)) * zj;
                }
                s
            })
            .collect();
        nm.solve(&mut r);
        for (ri, zi) in r.iter().zip(&z) {
            assert!((ri - zi).norm() < 1e-12);
        }
    }
}
