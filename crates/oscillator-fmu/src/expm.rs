//! Matrix exponential of small dense matrices (scaling and squaring with a Taylor series).

/// Dimension of the augmented oscillator system.
pub const N: usize = 5;
/// A dense N x N matrix, row-major.
pub type Mat = [[f64; N]; N];

fn mul(a: &Mat, b: &Mat) -> Mat {
    let mut c = [[0.0; N]; N];
    for i in 0..N {
        for k in 0..N {
            let aik = a[i][k];
            if aik == 0.0 {
                continue;
            }
            for j in 0..N {
                c[i][j] += aik * b[k][j];
            }
        }
    }
    c
}

fn norm1(a: &Mat) -> f64 {
    (0..N)
        .map(|j| (0..N).map(|i| a[i][j].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Most squarings [`expm`] performs: `2^1100` exceeds the 1-norm of any matrix with finite
/// entries divided by 1/4, so the bound only stops non-finite input.
pub const MAX_SQUARINGS: i32 = 1100;

/// `exp(A)`: A is scaled by 2^-s so that its 1-norm is at most 1/4, the exponential of the
/// scaled matrix is summed with a degree-18 Taylor polynomial (truncation error below
/// 1e-25 relative, far under rounding), and the result is squared s times.
///
/// `None` when A has a non-finite entry (its norm is then infinite or NaN and no number of
/// squarings would do): the work is bounded by [`MAX_SQUARINGS`] products whatever A is.
pub fn expm(a: &Mat) -> Option<Mat> {
    // (f64::max in norm1 would hide a NaN entry: check the entries themselves)
    if !a.iter().flatten().all(|x| x.is_finite()) {
        return None;
    }
    let norm = norm1(a);
    let mut s = 0i32;
    if norm > 0.25 {
        s = ((norm / 0.25).log2().ceil() as i32).min(MAX_SQUARINGS);
    }
    let scale = 0.5f64.powi(s);
    let mut b = *a;
    for row in b.iter_mut() {
        for x in row.iter_mut() {
            *x *= scale;
        }
    }
    // Horner: I + B (I + B/2 (I + B/3 (...)))
    let mut e: Mat = identity();
    for k in (1..=18).rev() {
        let mut t = mul(&b, &e);
        let inv = 1.0 / f64::from(k);
        for (i, row) in t.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = *x * inv + if i == j { 1.0 } else { 0.0 };
            }
        }
        e = t;
    }
    for _ in 0..s {
        e = mul(&e, &e);
    }
    Some(e)
}

/// The identity matrix.
pub fn identity() -> Mat {
    let mut e = [[0.0; N]; N];
    for (i, row) in e.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_of_rotation_and_decay() {
        // [[0, w], [-w, 0]] -> rotation by w; plus a decaying entry
        let w = 3.7;
        let mut a = [[0.0; N]; N];
        a[0][1] = w;
        a[1][0] = -w;
        a[2][2] = -50.0;
        a[3][4] = 2.0; // nilpotent part: exp = I + A
        let e = expm(&a).expect("finite");
        assert!((e[0][0] - w.cos()).abs() < 1e-14);
        assert!((e[0][1] - w.sin()).abs() < 1e-14);
        assert!((e[1][0] + w.sin()).abs() < 1e-14);
        assert!(((e[2][2] - (-50.0f64).exp()) / (-50.0f64).exp()).abs() < 1e-12);
        assert!((e[3][4] - 2.0).abs() < 1e-14);
        assert_eq!(expm(&[[0.0; N]; N]), Some(identity()));
    }

    /// A non-finite entry (h / m with a subnormal m overflows) is refused at once instead
    /// of squaring 2^31 times; a huge finite norm squares at most MAX_SQUARINGS times.
    #[test]
    fn non_finite_input_is_refused_and_huge_input_is_bounded() {
        let mut a = [[0.0; N]; N];
        a[1][2] = 1e-3_f64 / 4e-312; // h / m overflows to infinity
        assert!(a[1][2].is_infinite());
        assert_eq!(expm(&a), None);
        a[1][2] = 0.0;
        a[1][0] = f64::NAN;
        assert_eq!(expm(&a), None);
        let mut b = [[0.0; N]; N];
        b[0][1] = 1e300;
        // ceil(log2(4e300)) = 1000 squarings: returns (overflowed), never loops long
        assert!(expm(&b).is_some());
    }
}
