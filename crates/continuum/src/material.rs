//! Constitutive laws (spec section 10) in the material description.
//!
//! Every law is written as a (pseudo-)energy `W(F)` of the deformation gradient at a
//! quadrature point; the first Piola stress `P = dW/dF` and the tangent `A = d2W/dF2` follow
//! from the gradients and Hessians of the invariants `J = det F`, `I1 = F:F`,
//! `I4 = |F a0|^2` and their isochoric versions `I1~ = J^(-2/3) I1`, `lambda~ = sqrt(J^(-2/3) I4)`.
//! Tensors are flattened row-major: `F[i][J]` is entry `3 i + J`.
//!
//! - Base (muscle and aponeurosis): Yeoh in the isochoric invariant,
//!   `Psi = sigma0 (c1 (I1~ - 3) + c2 (I1~ - 3)^2 + c3 (I1~ - 3)^3)`.
//! - Fibres: a stress `s(lambda~)` along the fibre, applied as `dW/dlambda~ = s`, so the
//!   fibre's power per reference volume is `s dlambda~/dt` (nominal fibre stress `s`).
//!   Muscle: `s = sigma0 (a F_A(lambda~) F_V(lambda~dot / edot0) + F_P(lambda~))` with the 1D
//!   library's Bezier curves, `lambda~dot = (lambda~ - lambda~_n) / dt` (a backward difference
//!   over the time step, as the lab's code computes it from the current and previous
//!   displacement). Aponeurosis collagen: `s = sigma0 g(lambda~)`.
//! - Volumetric `Psi_vol(J~) = (kappa/4)(J~^2 - 1 - 2 ln J~)` acts on the dilatation field and
//!   enters the point energy as the pressure term `p~ J` (three-field formulation).

use crate::mesh::Region;
use muscle::curves::MuscleCurves;

/// 9-vector (flattened 3x3 tensor).
pub type V9 = [f64; 9];
/// 9x9 matrix.
pub type M9 = [[f64; 9]; 9];

/// Value, gradient and Hessian of a scalar function of `F`.
#[derive(Debug, Clone, Copy)]
pub struct Kit {
    /// Value.
    pub v: f64,
    /// `d/dF`.
    pub g: V9,
    /// `d2/dF2`.
    pub h: M9,
}

const Z9: V9 = [0.0; 9];
const Z99: M9 = [[0.0; 9]; 9];

fn levi(i: usize, j: usize, k: usize) -> f64 {
    match (i, j, k) {
        (0, 1, 2) | (1, 2, 0) | (2, 0, 1) => 1.0,
        (0, 2, 1) | (2, 1, 0) | (1, 0, 2) => -1.0,
        _ => 0.0,
    }
}

/// `J = det F` with gradient (cofactor) and Hessian `e_ikm e_JLN F_mN`.
pub fn det_kit(f: &V9) -> Kit {
    let m = |i: usize, j: usize| f[3 * i + j];
    let cof = [
        m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1),
        m(1, 2) * m(2, 0) - m(1, 0) * m(2, 2),
        m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0),
        m(0, 2) * m(2, 1) - m(0, 1) * m(2, 2),
        m(0, 0) * m(2, 2) - m(0, 2) * m(2, 0),
        m(0, 1) * m(2, 0) - m(0, 0) * m(2, 1),
        m(0, 1) * m(1, 2) - m(0, 2) * m(1, 1),
        m(0, 2) * m(1, 0) - m(0, 0) * m(1, 2),
        m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0),
    ];
    let v = m(0, 0) * cof[0] + m(0, 1) * cof[1] + m(0, 2) * cof[2];
    let mut h = Z99;
    for i in 0..3 {
        for jj in 0..3 {
            for k in 0..3 {
                for l in 0..3 {
                    let mut s = 0.0;
                    for mm in 0..3 {
                        let e1 = levi(i, k, mm);
                        if e1 == 0.0 {
                            continue;
                        }
                        for n in 0..3 {
                            let e2 = levi(jj, l, n);
                            if e2 != 0.0 {
                                s += e1 * e2 * m(mm, n);
                            }
                        }
                    }
                    h[3 * i + jj][3 * k + l] = s;
                }
            }
        }
    }
    Kit { v, g: cof, h }
}

/// `I1 = F:F`.
pub fn i1_kit(f: &V9) -> Kit {
    let mut g = Z9;
    let mut h = Z99;
    let mut v = 0.0;
    for a in 0..9 {
        v += f[a] * f[a];
        g[a] = 2.0 * f[a];
        h[a][a] = 2.0;
    }
    Kit { v, g, h }
}

/// `I4 = |F a0|^2`.
pub fn i4_kit(f: &V9, a0: &[f64; 3]) -> Kit {
    let mut fa = [0.0; 3];
    for i in 0..3 {
        fa[i] = f[3 * i] * a0[0] + f[3 * i + 1] * a0[1] + f[3 * i + 2] * a0[2];
    }
    let v = fa[0] * fa[0] + fa[1] * fa[1] + fa[2] * fa[2];
    let mut g = Z9;
    let mut h = Z99;
    for i in 0..3 {
        for jj in 0..3 {
            g[3 * i + jj] = 2.0 * fa[i] * a0[jj];
            for l in 0..3 {
                h[3 * i + jj][3 * i + l] = 2.0 * a0[jj] * a0[l];
            }
        }
    }
    Kit { v, g, h }
}

/// `J^q I` for an invariant kit `I` and the determinant kit.
pub fn iso_kit(jk: &Kit, ik: &Kit, q: f64) -> Kit {
    let j = jk.v;
    let jq = j.powf(q);
    let jq1 = q * jq / j;
    let jq2 = q * (q - 1.0) * jq / (j * j);
    let v = jq * ik.v;
    let mut g = Z9;
    for a in 0..9 {
        g[a] = jq1 * ik.v * jk.g[a] + jq * ik.g[a];
    }
    let mut h = Z99;
    for a in 0..9 {
        for b in 0..9 {
            h[a][b] = jq2 * ik.v * jk.g[a] * jk.g[b]
                + jq1 * (jk.g[a] * ik.g[b] + ik.g[a] * jk.g[b])
                + jq1 * ik.v * jk.h[a][b]
                + jq * ik.h[a][b];
        }
    }
    Kit { v, g, h }
}

/// `sqrt(k)`.
pub fn sqrt_kit(k: &Kit) -> Kit {
    let v = k.v.sqrt();
    let mut g = Z9;
    let mut h = Z99;
    for a in 0..9 {
        g[a] = k.g[a] / (2.0 * v);
    }
    for a in 0..9 {
        for b in 0..9 {
            h[a][b] = k.h[a][b] / (2.0 * v) - k.g[a] * k.g[b] / (4.0 * v * v * v);
        }
    }
    Kit { v, g, h }
}

/// Yeoh coefficients (dimensionless, multiplied by `sigma0`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Yeoh {
    /// `c1, c2, c3`.
    pub c: [f64; 3],
}

impl Yeoh {
    /// Muscle base material (spec section 10).
    pub const MUSCLE: Yeoh = Yeoh {
        c: [0.1990559575103343, 0.3662334826469149, 0.0],
    };
    /// Aponeurosis base material (spec section 10).
    pub const APONEUROSIS: Yeoh = Yeoh {
        c: [4.6896264975, -3.4551410975, 484.92055395],
    };

    /// `(Psi, dPsi/dI1~, d2Psi/dI1~2) / sigma0`.
    pub fn eval(&self, i1: f64) -> (f64, f64, f64) {
        let x = i1 - 3.0;
        let [c1, c2, c3] = self.c;
        (
            c1 * x + c2 * x * x + c3 * x * x * x,
            c1 + 2.0 * c2 * x + 3.0 * c3 * x * x,
            2.0 * c2 + 6.0 * c3 * x,
        )
    }
}

/// Aponeurosis collagen stress-stretch `g(lambda)` (spec section 10): value, slope and
/// `\int_1^lambda g`.
pub fn collagen(l: f64) -> (f64, f64, f64) {
    // Pieces: (start, a, b, c) with g = a d^2 + b d + c, d = l - start.
    const P: [(f64, f64, f64, f64); 4] = [
        (1.0, 515.8820342030662, 0.01, 0.01),
        (
            1.01,
            600.5902422602494,
            10.327640684061333,
            0.06168820342030671,
        ),
        (
            1.02,
            -9.97532175746044,
            22.33944552926633,
            0.22502363448694518,
        ),
        (1.15, 0.0, 19.745861872326614, 2.9605686155904847),
    ];
    if l < 1.0 {
        return (0.01 * l, 0.01, 0.005 * (l * l - 1.0));
    }
    let ends = [1.01, 1.02, 1.15, f64::INFINITY];
    let mut area = 0.0;
    for (k, &(s, a, b, c)) in P.iter().enumerate() {
        let e = ends[k];
        if l < e {
            let d = l - s;
            let g = a * d * d + b * d + c;
            let dg = 2.0 * a * d + b;
            area += a * d * d * d / 3.0 + b * d * d / 2.0 + c * d;
            return (g, dg, area);
        }
        let d = e - s;
        area += a * d * d * d / 3.0 + b * d * d / 2.0 + c * d;
    }
    (0.0, 0.0, area)
}

/// Material constants of the model.
#[derive(Debug, Clone, PartialEq)]
pub struct Materials {
    /// Maximum isometric stress `sigma0` (Pa).
    pub sigma0: f64,
    /// Bulk modulus `kappa` (Pa).
    pub kappa: f64,
    /// Density (kg/m^3).
    pub density: f64,
    /// Maximum fibre strain rate `edot0` (1/s).
    pub edot0: f64,
    /// Muscle base material.
    pub muscle: Yeoh,
    /// Aponeurosis base material.
    pub aponeurosis: Yeoh,
    /// Hill curves (one source of truth: the 1D library).
    pub curves: MuscleCurves,
}

impl Default for Materials {
    fn default() -> Self {
        Materials {
            sigma0: 200e3,
            kappa: 1e7,
            density: 1060.0,
            edot0: 5.0,
            muscle: Yeoh::MUSCLE,
            aponeurosis: Yeoh::APONEUROSIS,
            curves: MuscleCurves::default(),
        }
    }
}

/// `Psi_vol(J)`, `Psi_vol'`, `Psi_vol''` for `(kappa/4)(J^2 - 1 - 2 ln J)`.
pub fn vol(kappa: f64, j: f64) -> (f64, f64, f64) {
    (
        0.25 * kappa * (j * j - 1.0 - 2.0 * j.ln()),
        0.5 * kappa * (j - 1.0 / j),
        0.5 * kappa * (1.0 + 1.0 / (j * j)),
    )
}

/// Inputs of one quadrature point evaluation.
#[derive(Debug, Clone, Copy)]
pub struct PointIn<'a> {
    /// Deformation gradient.
    pub f: &'a V9,
    /// Region.
    pub region: Region,
    /// Reference fibre direction (unit).
    pub a0: &'a [f64; 3],
    /// Condensed pressure at the point (Pa).
    pub pressure: f64,
    /// Activation.
    pub activation: f64,
    /// Isochoric fibre stretch at the previous step.
    pub lambda_prev: f64,
    /// `1/dt` for the fibre strain rate (0 = quasi-static at zero fibre velocity).
    pub inv_dt: f64,
}

/// Results of one quadrature point evaluation.
#[derive(Debug, Clone, Copy)]
pub struct PointOut {
    /// First Piola stress (Pa).
    pub p: V9,
    /// `dP/dF` (Pa), when requested.
    pub a: M9,
    /// `dJ/dF`.
    pub dj: V9,
    /// `J`.
    pub j: f64,
    /// Isochoric fibre stretch.
    pub lambda: f64,
    /// Isochoric base energy density (J/m^3).
    pub psi_base: f64,
    /// Passive fibre energy density (muscle `sigma0 \int_1 F_P`, aponeurosis `sigma0 \int_1 g`).
    pub psi_fibre_passive: f64,
    /// Active fibre stress `sigma0 a F_A F_V` (Pa), for the active energy path integral.
    pub s_active: f64,
    /// Current fibre direction (unit) in the spatial frame.
    pub dir: [f64; 3],
}

/// Evaluate stresses (and the tangent if `tangent`) at one point.
pub fn point(m: &Materials, inp: &PointIn<'_>, tangent: bool) -> PointOut {
    let jk = det_kit(inp.f);
    let i1 = iso_kit(&jk, &i1_kit(inp.f), -2.0 / 3.0);
    // A zero fibre vector means "no fibres" (used by the base-material verification tests).
    let has_fibre = inp.a0.iter().any(|&x| x != 0.0);
    let lam = if has_fibre {
        sqrt_kit(&iso_kit(&jk, &i4_kit(inp.f, inp.a0), -2.0 / 3.0))
    } else {
        Kit {
            v: 1.0,
            g: Z9,
            h: Z99,
        }
    };
    let yeoh = match inp.region {
        Region::Muscle => m.muscle,
        Region::Aponeurosis => m.aponeurosis,
    };
    let (psi, d1, d2) = yeoh.eval(i1.v);
    let l = lam.v;
    let (s, ds, psi_fp, s_act) = match inp.region {
        _ if !has_fibre => (0.0, 0.0, 0.0, 0.0),
        Region::Muscle => {
            let c = &m.curves;
            let fa = c.active_force_length.eval(l);
            let vhat = (l - inp.lambda_prev) * inp.inv_dt / m.edot0;
            let fv = c.force_velocity.eval(vhat);
            let fp = c.passive_force_length.eval(l);
            let a = inp.activation;
            let s_act = a * fa.y * fv.y;
            let s = s_act + fp.y;
            let ds = a * fa.dydx * fv.y + a * fa.y * fv.dydx * inp.inv_dt / m.edot0 + fp.dydx;
            let area = c.passive_force_length.integral(l) - c.passive_force_length.integral(1.0);
            (s, ds, area, s_act)
        }
        Region::Aponeurosis => {
            let (g, dg, area) = collagen(l);
            (g, dg, area, 0.0)
        }
    };
    let sig = m.sigma0;
    let mut p = Z9;
    for k in 0..9 {
        p[k] = sig * (d1 * i1.g[k] + s * lam.g[k]) + inp.pressure * jk.g[k];
    }
    let mut a = Z99;
    if tangent {
        for r in 0..9 {
            for c in 0..9 {
                a[r][c] = sig
                    * (d2 * i1.g[r] * i1.g[c]
                        + d1 * i1.h[r][c]
                        + ds * lam.g[r] * lam.g[c]
                        + s * lam.h[r][c])
                    + inp.pressure * jk.h[r][c];
            }
        }
    }
    let f = inp.f;
    let mut dir = [0.0; 3];
    for i in 0..3 {
        dir[i] = f[3 * i] * inp.a0[0] + f[3 * i + 1] * inp.a0[1] + f[3 * i + 2] * inp.a0[2];
    }
    let nd = (dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]).sqrt();
    if nd > 0.0 {
        for d in dir.iter_mut() {
            *d /= nd;
        }
    }
    PointOut {
        p,
        a,
        dj: jk.g,
        j: jk.v,
        lambda: l,
        psi_base: sig * psi,
        psi_fibre_passive: sig * psi_fp,
        s_active: sig * s_act,
        dir,
    }
}

/// `det F` only.
#[inline]
pub fn det_kit_value(f: &V9) -> f64 {
    f[0] * (f[4] * f[8] - f[5] * f[7]) - f[1] * (f[3] * f[8] - f[5] * f[6])
        + f[2] * (f[3] * f[7] - f[4] * f[6])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fd_check(f0: &V9, region: Region, act: f64) {
        let m = Materials::default();
        let a0 = [0.8, 0.0, 0.6];
        fn mk<'a>(f: &'a V9, region: Region, a0: &'a [f64; 3], act: f64) -> PointIn<'a> {
            PointIn {
                f,
                region,
                a0,
                pressure: 1234.0,
                activation: act,
                lambda_prev: 0.99,
                inv_dt: 100.0,
            }
        }
        let base = point(&m, &mk(f0, region, &a0, act), true);
        let h = 1e-6;
        for c in 0..9 {
            let mut fp = *f0;
            fp[c] += h;
            let mut fm = *f0;
            fm[c] -= h;
            let pp = point(&m, &mk(&fp, region, &a0, act), false).p;
            let pm = point(&m, &mk(&fm, region, &a0, act), false).p;
            for r in 0..9 {
                let fd = (pp[r] - pm[r]) / (2.0 * h);
                let scale = base.a[r][c].abs().max(1e3);
                assert!(
                    (fd - base.a[r][c]).abs() < 1e-5 * scale.max(1e5),
                    "{region:?} A[{r}][{c}] = {} vs FD {fd}",
                    base.a[r][c]
                );
            }
        }
    }

    #[test]
    fn tangent_matches_finite_differences() {
        let f = [1.03, 0.02, -0.01, 0.015, 0.97, 0.03, -0.02, 0.01, 1.01];
        fd_check(&f, Region::Muscle, 0.7);
        fd_check(&f, Region::Aponeurosis, 0.0);
    }

    #[test]
    fn collagen_is_continuous_and_integrates() {
        for &x in &[1.0, 1.01, 1.02, 1.15] {
            let a = collagen(x - 1e-12).0;
            let b = collagen(x + 1e-12).0;
            assert!((a - b).abs() < 1e-8, "jump at {x}: {a} vs {b}");
        }
        // Integral by the midpoint rule.
        let n = 20000;
        let (a, b) = (0.95, 1.2);
        let mut s = 0.0;
        for k in 0..n {
            let x = a + (b - a) * (k as f64 + 0.5) / n as f64;
            s += collagen(x).0 * (b - a) / n as f64;
        }
        let exact = collagen(b).2 - collagen(a).2;
        assert!((s - exact).abs() < 1e-7, "{s} vs {exact}");
    }

    #[test]
    fn undeformed_state_has_only_fibre_prestress() {
        let m = Materials::default();
        let id = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        let a0 = [1.0, 0.0, 0.0];
        let o = point(
            &m,
            &PointIn {
                f: &id,
                region: Region::Muscle,
                a0: &a0,
                pressure: 0.0,
                activation: 0.0,
                lambda_prev: 1.0,
                inv_dt: 0.0,
            },
            false,
        );
        // Base Yeoh is stress free at F = I; the passive F_P(1) gives a small fibre stress
        // whose deviatoric part is (2/3, -1/3, -1/3) s.
        let s = m.sigma0 * m.curves.passive_force_length.value(1.0);
        assert!((o.p[0] - 2.0 / 3.0 * s).abs() < 1e-9 * m.sigma0);
        assert!((o.p[4] + 1.0 / 3.0 * s).abs() < 1e-9 * m.sigma0);
        assert_eq!(o.lambda, 1.0);
    }
}
