//! The reference integrator: 3-stage Radau IIA (order 5, L-stable, stiffly accurate) with
//! error control, simplified Newton on the transformed stage equations, and a
//! bordered-banded linear algebra ([`crate::banded`]).
//!
//! Why Radau IIA: at s = 1 the segment time constants are ~1e-8 s against a 1 s cycle
//! (spec section 5); the method must be L-stable so the stiff modes are damped in one step,
//! and of high order so the slow dynamics need few steps. This follows Hairer & Wanner,
//! *Solving ODEs II*, section IV.8 (the RADAU5 code), re-derived here:
//!
//! Stage equations for `Z_i = Y_i - y_n` (`i = 1..3`, nodes `c = ((4-sqrt6)/10, (4+sqrt6)/10, 1)`):
//!
//! ```text
//!   Z = h (A (x) I) F(Z),     y_{n+1} = y_n + Z_3
//! ```
//!
//! With `A^{-1} = T Lambda T^{-1}`, `Lambda = diag(gamma, [[alpha, -beta], [beta, alpha]])`,
//! and `W = (T^{-1} (x) I) Z`, simplified Newton decouples into one real system
//! `(gamma/h I - J) dW_1 = r_1` and one complex system `((alpha + i beta)/h I - J) (dW_2 + i dW_3)
//! = r_2 + i r_3`.
//!
//! Error estimate (embedded order-3 formula with `b^_0 = 1/gamma`, filtered for stiffness):
//!
//! ```text
//!   err = (gamma/h I - J)^{-1} ( f(y_n) + (e_1 Z_1 + e_2 Z_2 + e_3 Z_3) / h )
//! ```
//!
//! with `e = gamma (b^ - b)^T A^{-1}` = `(-(13 + 7 sqrt6)/3, (-13 + 7 sqrt6)/3, -1/3)`.
//!
//! **Quadratures** (energies, work) are components `q` with `q' = g(t, y)` that feed back
//! into nothing; they are integrated by the same Radau formula evaluated at the converged
//! stages (`q_{n+1} = q_n + h sum_j a_{3j} g(Y_j)`) and take part in the error control
//! through the same embedded estimate (unfiltered: they are not stiff).
//!
//! The complete integrator state is a plain `Clone` value (the FMU saves and restores it).

use super::{Stats, StiffSystem, Tolerances};
use crate::banded::{Jacobian, NewtonMatrix};
use num_complex::Complex64;
use std::sync::OnceLock;

/// Method constants (computed once).
struct Consts {
    c: [f64; 3],
    a: [[f64; 3]; 3],
    gamma: f64,
    alpha: f64,
    beta: f64,
    t: [[f64; 3]; 3],
    ti: [[f64; 3]; 3],
    e: [f64; 3],
}

fn consts() -> &'static Consts {
    static C: OnceLock<Consts> = OnceLock::new();
    C.get_or_init(|| {
        let s6 = 6f64.sqrt();
        let a = [
            [
                (88.0 - 7.0 * s6) / 360.0,
                (296.0 - 169.0 * s6) / 1800.0,
                (-2.0 + 3.0 * s6) / 225.0,
            ],
            [
                (296.0 + 169.0 * s6) / 1800.0,
                (88.0 + 7.0 * s6) / 360.0,
                (-2.0 - 3.0 * s6) / 225.0,
            ],
            [(16.0 - s6) / 36.0, (16.0 + s6) / 36.0, 1.0 / 9.0],
        ];
        let ainv = inv3(&a);
        // Eigenvalues of A^{-1} in closed form (Hairer & Wanner): real gamma, pair alpha +- i beta.
        let c81 = 81f64.cbrt();
        let c9 = 9f64.cbrt();
        let gamma = 30.0 / (6.0 + c81 - c9);
        let (al, be) = ((12.0 - c81 + c9) / 60.0, (c81 + c9) * 3f64.sqrt() / 60.0);
        let cno = al * al + be * be;
        let (alpha, beta) = (al / cno, be / cno);
        // Real eigenvector w of gamma and complex eigenvector v of alpha + i beta, as cross
        // products of two rows of (A^{-1} - lambda I); T = [w, Re v, -Im v].
        let w = null_vector_real(&ainv, gamma);
        let v = null_vector_complex(&ainv, Complex64::new(alpha, beta));
        let t = [
            [w[0], v[0].re, -v[0].im],
            [w[1], v[1].re, -v[1].im],
            [w[2], v[2].re, -v[2].im],
        ];
        let ti = inv3(&t);
        let e = [
            -(13.0 + 7.0 * s6) / 3.0,
            (-13.0 + 7.0 * s6) / 3.0,
            -1.0 / 3.0,
        ];
        Consts {
            c: [(4.0 - s6) / 10.0, (4.0 + s6) / 10.0, 1.0],
            a,
            gamma,
            alpha,
            beta,
            t,
            ti,
            e,
        }
    })
}

fn inv3(m: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    let mut r = [[0.0; 3]; 3];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            // cofactor of (j, i)
            let (r0, r1) = ((j + 1) % 3, (j + 2) % 3);
            let (c0, c1) = ((i + 1) % 3, (i + 2) % 3);
            *v = (m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0]) / det;
        }
    }
    r
}

fn null_vector_real(m: &[[f64; 3]; 3], lambda: f64) -> [f64; 3] {
    let r0 = [m[0][0] - lambda, m[0][1], m[0][2]];
    let r1 = [m[1][0], m[1][1] - lambda, m[1][2]];
    [
        r0[1] * r1[2] - r0[2] * r1[1],
        r0[2] * r1[0] - r0[0] * r1[2],
        r0[0] * r1[1] - r0[1] * r1[0],
    ]
}

fn null_vector_complex(m: &[[f64; 3]; 3], lambda: Complex64) -> [Complex64; 3] {
    let c = |v: f64| Complex64::new(v, 0.0);
    let r0 = [c(m[0][0]) - lambda, c(m[0][1]), c(m[0][2])];
    let r1 = [c(m[1][0]), c(m[1][1]) - lambda, c(m[1][2])];
    [
        r0[1] * r1[2] - r0[2] * r1[1],
        r0[2] * r1[0] - r0[0] * r1[2],
        r0[0] * r1[1] - r0[1] * r1[0],
    ]
}

/// The Radau IIA integrator and its complete state.
#[derive(Debug, Clone, PartialEq)]
pub struct Radau5 {
    /// Tolerances in force.
    pub tol: Tolerances,
    t: f64,
    y: Vec<f64>,
    q: Vec<f64>,
    h: f64,
    /// `f(t, y)` and `g(t, y)` at the current point (valid unless `fresh`).
    f0: Vec<f64>,
    g0: Vec<f64>,
    fresh: bool,
    /// Stage increments of the last accepted step (for the Newton predictor).
    z_last: [Vec<f64>; 3],
    h_last: f64,
    have_last: bool,
    /// Gustafsson controller memory.
    h_acc: f64,
    err_acc: f64,
    stats: Stats,
    // Work storage (part of the state only for convenience; contents are scratch).
    jac: Jacobian,
    m_real: NewtonMatrix<f64>,
    m_cplx: NewtonMatrix<Complex64>,
    scale: Vec<f64>,
    /// Newton bookkeeping carried between steps (RADAU5's FACCON; `need_jac`: no Jacobian at
    /// the current `(t, y)` yet).
    faccon: f64,
    need_jac: bool,
    work: Work,
}

/// Scratch vectors of one step (no meaning between calls).
#[derive(Debug, Clone, PartialEq, Default)]
struct Work {
    z: [Vec<f64>; 3],
    w: [Vec<f64>; 3],
    f: [Vec<f64>; 3],
    gq: [Vec<f64>; 3],
    ytmp: Vec<f64>,
    r1: Vec<f64>,
    rc: Vec<Complex64>,
    qerr: Vec<f64>,
    qnew: Vec<f64>,
    fe: Vec<f64>,
}

impl Work {
    fn resize(&mut self, n: usize, nq: usize) {
        for v in self
            .z
            .iter_mut()
            .chain(self.w.iter_mut())
            .chain(self.f.iter_mut())
        {
            v.resize(n, 0.0);
        }
        for v in self.gq.iter_mut() {
            v.resize(nq, 0.0);
        }
        self.ytmp.resize(n, 0.0);
        self.r1.resize(n, 0.0);
        self.rc.resize(n, Complex64::new(0.0, 0.0));
        self.fe.resize(n, 0.0);
        self.qerr.resize(nq, 0.0);
        self.qnew.resize(nq, 0.0);
    }
}

impl Radau5 {
    /// An integrator for `sys` starting at `(t0, y0)` with quadratures `q0`.
    pub fn new<S: StiffSystem>(
        sys: &S,
        t0: f64,
        y0: Vec<f64>,
        q0: Vec<f64>,
        tol: Tolerances,
    ) -> Self {
        let (nh, nb) = (sys.n_head(), sys.n_body());
        let (kl, ku) = sys.bandwidths();
        let n = nh + nb;
        debug_assert_eq!(y0.len(), n);
        debug_assert_eq!(q0.len(), sys.n_quad());
        let jac = Jacobian::new(nh, nb, kl, ku);
        let nq = q0.len();
        let mut scale = vec![1.0; n + nq];
        sys.scales(&mut scale);
        Radau5 {
            tol,
            t: t0,
            h: tol.h_init,
            f0: vec![0.0; n],
            g0: vec![0.0; nq],
            fresh: true,
            z_last: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            h_last: 0.0,
            have_last: false,
            h_acc: 0.0,
            err_acc: 0.0,
            stats: Stats::default(),
            m_real: NewtonMatrix::new(&jac),
            m_cplx: NewtonMatrix::new(&jac),
            jac,
            scale,
            work: Work::default(),
            faccon: 1.0,
            need_jac: true,
            y: y0,
            q: q0,
        }
    }

    /// Current time.
    pub fn t(&self) -> f64 {
        self.t
    }
    /// Current state.
    pub fn y(&self) -> &[f64] {
        &self.y
    }
    /// Current quadratures.
    pub fn q(&self) -> &[f64] {
        &self.q
    }
    /// Counters.
    pub fn stats(&self) -> Stats {
        self.stats
    }
    /// Step size the controller proposes next.
    pub fn h(&self) -> f64 {
        self.h
    }

    /// Propose the next step size (e.g. the last one of the integrator handing over).
    pub fn set_step(&mut self, h: f64) {
        if h.is_finite() && h > 0.0 {
            self.h = h.min(self.tol.h_max);
        }
    }
    /// Carry over the counters of the integrator handing over.
    pub fn set_stats(&mut self, stats: Stats) {
        self.stats = stats;
    }

    /// Appends the dynamic state (time, state, quadratures, step-size controller, Newton
    /// predictor, counters) to a snapshot. The Jacobian and the factorisations are not
    /// written: they are recomputed from `(t, y)` (a deterministic function of it), so a
    /// restored integrator continues bit-identically.
    pub fn write_state(&self, w: &mut crate::snapshot::Writer<'_>) {
        for v in [
            self.tol.rtol,
            self.tol.atol,
            self.tol.h_max,
            self.tol.h_init,
        ] {
            w.f64(v);
        }
        w.f64(self.t);
        w.f64(self.h);
        w.f64s(&self.y);
        w.f64s(&self.q);
        w.f64s(&self.f0);
        w.f64s(&self.g0);
        w.bool(self.fresh);
        for z in &self.z_last {
            w.f64s(z);
        }
        w.f64(self.h_last);
        w.bool(self.have_last);
        w.f64(self.h_acc);
        w.f64(self.err_acc);
        w.f64(self.faccon);
        let s = &self.stats;
        for c in [
            s.accepted,
            s.rejected,
            s.rhs_evals,
            s.jac_evals,
            s.newton_failures,
            s.factorizations,
            s.newton_iters,
        ] {
            w.u64(c);
        }
    }

    /// Restores a state written by [`Radau5::write_state`] of an integrator of the same
    /// dimensions. On error `self` may be partly overwritten: restore into a scratch copy.
    pub fn read_state(&mut self, r: &mut crate::snapshot::Reader<'_>) -> crate::Result<()> {
        self.tol = Tolerances {
            rtol: r.f64("rtol")?,
            atol: r.f64("atol")?,
            h_max: r.f64("h_max")?,
            h_init: r.f64("h_init")?,
            max_steps: self.tol.max_steps,
        };
        self.t = r.f64("t")?;
        self.h = r.f64("h")?;
        r.f64s_into(&mut self.y, "state vector")?;
        r.f64s_into(&mut self.q, "quadratures")?;
        r.f64s_into(&mut self.f0, "f(t, y)")?;
        r.f64s_into(&mut self.g0, "g(t, y)")?;
        self.fresh = r.bool("fresh")?;
        for z in self.z_last.iter_mut() {
            r.f64s_into(z, "stage increments")?;
        }
        self.h_last = r.f64("h_last")?;
        self.have_last = r.bool("have_last")?;
        self.h_acc = r.f64("h_acc")?;
        self.err_acc = r.f64("err_acc")?;
        self.faccon = r.f64("faccon")?;
        self.stats = Stats {
            accepted: r.u64("stats")?,
            rejected: r.u64("stats")?,
            rhs_evals: r.u64("stats")?,
            jac_evals: r.u64("stats")?,
            newton_failures: r.u64("stats")?,
            factorizations: r.u64("stats")?,
            newton_iters: r.u64("stats")?,
        };
        self.need_jac = true;
        let finite = [
            self.t,
            self.h,
            self.h_last,
            self.h_acc,
            self.err_acc,
            self.faccon,
        ]
        .iter()
        .chain(self.y.iter())
        .chain(self.q.iter())
        .all(|v| v.is_finite());
        let positive = [self.h, self.tol.rtol, self.tol.atol]
            .iter()
            .all(|&v| v > 0.0);
        if !finite || !positive {
            return Err(crate::snapshot::corrupt(
                "non-finite or non-positive integrator values".into(),
            ));
        }
        Ok(())
    }

    /// Overwrite the state (e.g. after an event); implies a restart.
    pub fn set_state(&mut self, t: f64, y: &[f64], q: &[f64]) {
        self.t = t;
        self.y.copy_from_slice(y);
        self.q.copy_from_slice(q);
        self.restart();
    }

    /// Forget the step history: call at a discontinuity of the right-hand side (an
    /// excitation switch, a jump of an input). The next step starts at `h_init`.
    pub fn restart(&mut self) {
        self.fresh = true;
        self.have_last = false;
        self.h = self.tol.h_init;
        self.h_acc = 0.0;
        self.err_acc = 0.0;
        self.need_jac = true;
        self.faccon = 1.0;
    }

    fn norm(&self, v: &[f64], ya: &[f64], yb: &[f64], offset: usize) -> f64 {
        super::weighted_sq(&self.tol, &self.scale, v, ya, yb, offset)
    }

    /// Advance to exactly `t_end` (steps are truncated to land on it). The system's inputs
    /// must be smooth on `(t, t_end)`; put discontinuities at interval ends and call
    /// [`Radau5::restart`] there.
    pub fn advance_to<S: StiffSystem>(&mut self, sys: &S, t_end: f64) -> crate::Result<()> {
        let n = self.y.len();
        let nq = self.q.len();
        super::check_forward(self.t, t_end)?;
        if self.fresh {
            sys.rhs(self.t, &self.y, &mut self.f0, Some(&mut self.g0));
            self.stats.rhs_evals += 1;
            self.fresh = false;
        }
        let fnewt = (10.0 * UROUND / self.tol.rtol).max(self.tol.rtol.sqrt().min(0.03));
        let mut work = std::mem::take(&mut self.work);
        work.resize(n, nq);
        let result = self.steps(sys, t_end, fnewt, &mut work);
        self.work = work;
        result
    }

    fn steps<S: StiffSystem>(
        &mut self,
        sys: &S,
        t_end: f64,
        fnewt: f64,
        work: &mut Work,
    ) -> crate::Result<()> {
        let n = self.y.len();
        let nq = self.q.len();
        let k = consts();
        let Work {
            z,
            w,
            f,
            gq,
            ytmp,
            r1,
            rc,
            qerr,
            qnew,
            fe,
        } = work;
        let mut reject_streak = 0u32;
        let mut last_rejected = false;
        let mut attempts = 0u64;

        while self.t < t_end {
            let remaining = t_end - self.t;
            if remaining <= 1e-14 * t_end.abs().max(1.0) {
                self.t = t_end;
                break;
            }
            let mut h = self.h.min(self.tol.h_max);
            let last = h >= remaining * (1.0 - 1e-12);
            if last {
                h = remaining;
            } else if h > 0.5 * remaining {
                // Avoid a tiny final step: split what is left in two.
                h = 0.5 * remaining;
            }
            if h < 1e-14 * self.t.abs().max(1.0) {
                return Err(crate::Error::Integration {
                    t: self.t,
                    message: format!("step size underflow (h = {h:e})"),
                });
            }
            attempts += 1;
            if attempts > self.tol.max_steps {
                return Err(crate::Error::StepBudget {
                    t: self.t,
                    t_end,
                    steps: self.tol.max_steps,
                });
            }

            // The Jacobian at (t_n, y_n), computed once per accepted step (a rejected or
            // halved attempt from the same y_n reuses it), and both factorisations, which
            // depend on h and so are redone for every attempt.
            if self.need_jac {
                sys.jacobian(self.t, &self.y, &mut self.jac);
                self.stats.jac_evals += 1;
                self.need_jac = false;
            }
            let fac1 = k.gamma / h;
            let fac2 = Complex64::new(k.alpha / h, k.beta / h);
            self.stats.factorizations += 1;
            if !self.m_real.factor(fac1, &self.jac) || !self.m_cplx.factor(fac2, &self.jac) {
                self.stats.newton_failures += 1;
                self.h = 0.5 * h;
                continue;
            }

            // Starting values: extrapolate the last collocation polynomial, or zero.
            if self.have_last && !last_rejected {
                let ratio = h / self.h_last;
                for i in 0..3 {
                    let tau = 1.0 + k.c[i] * ratio;
                    let l = lagrange4(k.c, tau);
                    for j in 0..n {
                        z[i][j] = l[1] * self.z_last[0][j]
                            + l[2] * self.z_last[1][j]
                            + l[3] * self.z_last[2][j]
                            - self.z_last[2][j];
                    }
                }
            } else {
                for zi in z.iter_mut() {
                    zi.iter_mut().for_each(|v| *v = 0.0);
                }
            }
            for i in 0..3 {
                for j in 0..n {
                    w[i][j] = k.ti[i][0] * z[0][j] + k.ti[i][1] * z[1][j] + k.ti[i][2] * z[2][j];
                }
            }

            // Simplified Newton.
            let mut converged = false;
            let mut dyno_old = 0.0;
            let mut dyno_last = 0.0;
            let mut faccon = self.faccon.max(UROUND).powf(0.8);
            for it in 0..7 {
                for i in 0..3 {
                    for j in 0..n {
                        ytmp[j] = self.y[j] + z[i][j];
                    }
                    sys.rhs(self.t + k.c[i] * h, ytmp, &mut f[i], Some(&mut gq[i]));
                }
                self.stats.rhs_evals += 3;
                self.stats.newton_iters += 1;
                if f.iter().flatten().any(|v| !v.is_finite()) {
                    break;
                }
                for j in 0..n {
                    let tf = |r: usize| {
                        k.ti[r][0] * f[0][j] + k.ti[r][1] * f[1][j] + k.ti[r][2] * f[2][j]
                    };
                    r1[j] = tf(0) - fac1 * w[0][j];
                    let re = tf(1) - (fac2.re * w[1][j] - fac2.im * w[2][j]);
                    let im = tf(2) - (fac2.im * w[1][j] + fac2.re * w[2][j]);
                    rc[j] = Complex64::new(re, im);
                }
                self.m_real.solve(r1);
                self.m_cplx.solve(rc);
                let mut dyno = 0.0;
                for j in 0..n {
                    let sc = self.tol.atol * self.scale[j] + self.tol.rtol * self.y[j].abs();
                    dyno +=
                        (r1[j] / sc).powi(2) + (rc[j].re / sc).powi(2) + (rc[j].im / sc).powi(2);
                }
                let dyno = (dyno / (3 * n).max(1) as f64).sqrt();
                dyno_last = dyno;
                if it > 0 {
                    let theta = dyno / dyno_old;
                    if theta >= 0.99 {
                        break;
                    }
                    faccon = theta / (1.0 - theta);
                }
                dyno_old = dyno.max(UROUND);
                for j in 0..n {
                    w[0][j] += r1[j];
                    w[1][j] += rc[j].re;
                    w[2][j] += rc[j].im;
                }
                for i in 0..3 {
                    for j in 0..n {
                        z[i][j] = k.t[i][0] * w[0][j] + k.t[i][1] * w[1][j] + k.t[i][2] * w[2][j];
                    }
                }
                if faccon * dyno <= fnewt || dyno == 0.0 || (n == 0) {
                    converged = true;
                    break;
                }
            }
            self.faccon = faccon;
            if !converged {
                self.stats.newton_failures += 1;
                self.faccon = 1.0;
                self.have_last = false;
                last_rejected = true;
                self.h = 0.5 * h;
                reject_streak += 1;
                if reject_streak > 60 {
                    return Err(crate::Error::Integration {
                        t: self.t,
                        message: "Newton iteration does not converge".into(),
                    });
                }
                continue;
            }

            // The quadrature integrands were evaluated at the iterate before the last Newton
            // update; if that update was not negligible, re-evaluate them at the converged
            // stages (their error would otherwise be ~ the update, not ~ the Newton error).
            if dyno_last > 0.1 && nq > 0 {
                for i in 0..3 {
                    for j in 0..n {
                        ytmp[j] = self.y[j] + z[i][j];
                    }
                    sys.rhs(self.t + k.c[i] * h, ytmp, &mut f[i], Some(&mut gq[i]));
                }
                self.stats.rhs_evals += 3;
            }

            // Error estimate (state: filtered; quadratures: plain embedded difference).
            for j in 0..n {
                r1[j] = self.f0[j] + (k.e[0] * z[0][j] + k.e[1] * z[1][j] + k.e[2] * z[2][j]) / h;
            }
            self.m_real.solve(r1);
            for j in 0..n {
                ytmp[j] = self.y[j] + z[2][j];
            }
            let mut err_sq = self.norm(r1, &self.y, ytmp, 0);
            // Quadrature stage increments Zq = h A G and their embedded error.
            for m in 0..nq {
                let zq: [f64; 3] = std::array::from_fn(|i| {
                    h * (k.a[i][0] * gq[0][m] + k.a[i][1] * gq[1][m] + k.a[i][2] * gq[2][m])
                });
                qerr[m] =
                    (self.g0[m] * h + k.e[0] * zq[0] + k.e[1] * zq[1] + k.e[2] * zq[2]) / k.gamma;
                qnew[m] = self.q[m] + zq[2];
            }
            err_sq += self.norm(qerr, &self.q, qnew, n);
            let mut err = (err_sq / (n + nq).max(1) as f64).sqrt().max(1e-10);
            if err >= 1.0 && (self.stats.accepted == 0 || last_rejected || !self.have_last) {
                // Second filtering for the first / post-rejection step (Hairer & Wanner).
                for j in 0..n {
                    ytmp[j] = self.y[j] + r1[j];
                }
                sys.rhs(self.t, ytmp, fe, None);
                self.stats.rhs_evals += 1;
                for j in 0..n {
                    r1[j] = fe[j] + (k.e[0] * z[0][j] + k.e[1] * z[1][j] + k.e[2] * z[2][j]) / h;
                }
                self.m_real.solve(r1);
                for j in 0..n {
                    ytmp[j] = self.y[j] + z[2][j];
                }
                let e2 = self.norm(r1, &self.y, ytmp, 0) + self.norm(qerr, &self.q, qnew, n);
                err = (e2 / (n + nq).max(1) as f64).sqrt().max(1e-10);
            }
            if !err.is_finite() {
                err = 1e6;
            }

            // Step size proposal: h_new = h / quot, quot = err^(1/4) / safety, bounded to a
            // change by 1/5 .. 8 per step; Gustafsson's predictive controller after an accept.
            let safe = 0.9;
            let mut quot = (err.powf(0.25) / safe).clamp(1.0 / 8.0, 5.0);
            let mut hnew = h / quot;
            if err < 1.0 {
                // Accept.
                if self.stats.accepted > 0 && self.h_acc > 0.0 && !last_rejected {
                    let facgus = (self.h_acc / h) * (err * err / self.err_acc).powf(0.25) / safe;
                    let facgus = facgus.clamp(1.0 / 8.0, 5.0);
                    quot = quot.max(facgus);
                    hnew = h / quot;
                }
                self.h_acc = h;
                self.err_acc = err.max(1e-2);
                self.t += h;
                if last {
                    self.t = t_end;
                }
                self.y.copy_from_slice(ytmp);
                self.q.copy_from_slice(qnew);
                self.f0.copy_from_slice(&f[2]);
                self.g0.copy_from_slice(&gq[2]);
                for i in 0..3 {
                    self.z_last[i].copy_from_slice(&z[i]);
                }
                self.h_last = h;
                self.have_last = true;
                self.stats.accepted += 1;
                reject_streak = 0;
                if last_rejected {
                    hnew = hnew.min(h);
                }
                last_rejected = false;
                // A fresh Jacobian every step: measured cheaper here than RADAU5's reuse
                // heuristic, which costs more Newton iterations than it saves.
                self.need_jac = true;
                self.h = hnew.min(self.tol.h_max);
                if self.y.iter().any(|v| !v.is_finite()) {
                    return Err(crate::Error::Integration {
                        t: self.t,
                        message: "state became non-finite".into(),
                    });
                }
            } else {
                self.stats.rejected += 1;
                reject_streak += 1;
                last_rejected = true;
                self.h = if self.stats.accepted == 0 {
                    0.1 * h
                } else {
                    hnew
                };
                if reject_streak > 60 {
                    return Err(crate::Error::Integration {
                        t: self.t,
                        message: format!("error test failed repeatedly (err = {err:e}, h = {h:e})"),
                    });
                }
            }
        }
        Ok(())
    }
}

/// Unit roundoff used in the Newton tolerances.
const UROUND: f64 = 1e-16;

/// Lagrange basis values at `tau` for the nodes `(0, c1, c2, c3)`.
fn lagrange4(c: [f64; 3], tau: f64) -> [f64; 4] {
    let nodes = [0.0, c[0], c[1], c[2]];
    std::array::from_fn(|i| {
        let mut l = 1.0;
        for (j, nj) in nodes.iter().enumerate() {
            if j != i {
                l *= (tau - nj) / (nodes[i] - nj);
            }
        }
        l
    })
}

#[cfg(test)]
mod tests {
    use super::super::test_systems::Pr;
    use super::*;

    #[test]
    fn radau_constants_satisfy_order_and_eigen_conditions() {
        let k = consts();
        for i in 0..3 {
            for q in 1..=3 {
                let lhs: f64 = (0..3).map(|j| k.a[i][j] * k.c[j].powi(q - 1)).sum();
                assert!(
                    (lhs - k.c[i].powi(q) / q as f64).abs() < 1e-14,
                    "C({q}) row {i}"
                );
            }
        }
        // T^{-1} A^{-1} T = diag(gamma, [[alpha, -beta], [beta, alpha]])
        let ainv = inv3(&k.a);
        let mut lam = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                for p in 0..3 {
                    for r in 0..3 {
                        lam[i][j] += k.ti[i][p] * ainv[p][r] * k.t[r][j];
                    }
                }
            }
        }
        let want = [
            [k.gamma, 0.0, 0.0],
            [0.0, k.alpha, -k.beta],
            [0.0, k.beta, k.alpha],
        ];
        for i in 0..3 {
            for j in 0..3 {
                assert!((lam[i][j] - want[i][j]).abs() < 1e-12, "{lam:?}");
            }
        }
        assert!((k.gamma - 3.637834252744496).abs() < 1e-12);
        assert!((k.alpha - 2.681082873627752).abs() < 1e-12);
        assert!((k.beta - 3.05043019924741).abs() < 1e-12);
    }

    #[test]
    fn prothero_robinson_stiff_and_nonstiff() {
        for &lambda in &[1.0, 1e4, 1e9] {
            let sys = Pr { lambda };
            let tol = Tolerances {
                rtol: 1e-9,
                atol: 1e-9,
                h_max: 1.0,
                h_init: 1e-4,
                ..Default::default()
            };
            let mut r = Radau5::new(&sys, 0.0, vec![0.0, 0.0], vec![0.0], tol);
            for k in 1..=10 {
                r.advance_to(&sys, k as f64).unwrap();
            }
            let t: f64 = 10.0;
            assert!(
                (r.y()[0] - t.sin()).abs() < 1e-7,
                "lambda {lambda}: {}",
                r.y()[0]
            );
            assert!((r.y()[1] - (1.0 - t.cos())).abs() < 1e-7);
            assert!((r.q()[0] - (1.0 - t.cos())).abs() < 1e-7);
            assert!(r.stats().accepted < 2000, "{:?}", r.stats());
        }
    }

    /// A call that needs more steps than `max_steps` fails with `StepBudget` at its last
    /// accepted step; a fresh budget then lets the next call finish the interval.
    #[test]
    fn step_budget_bounds_one_call() {
        let sys = Pr { lambda: 1.0 };
        let tol = Tolerances {
            rtol: 1e-9,
            atol: 1e-9,
            h_max: 1e-3,
            max_steps: 50,
            ..Default::default()
        };
        let mut r = Radau5::new(&sys, 0.0, vec![0.0, 0.0], vec![0.0], tol);
        match r.advance_to(&sys, 1.0) {
            Err(crate::Error::StepBudget { t, t_end, steps }) => {
                assert_eq!(steps, 50);
                assert_eq!(t_end, 1.0);
                assert!(t > 0.0 && t < 0.06, "stopped at t = {t}");
                assert_eq!(r.t(), t);
            }
            other => panic!("expected a step-budget error, got {other:?}"),
        }
        assert!(r.stats().accepted + r.stats().rejected <= 50);
        let t_stop = r.t();
        r.advance_to(&sys, t_stop + 0.02)
            .unwrap_or_else(|e| panic!("{e}"));
    }

    /// Van der Pol in Hairer's stiff scaling (eps = 1e-6) on [0, 2]: compare against a tight-tolerance run.
    struct Vdp;
    impl StiffSystem for Vdp {
        fn n_head(&self) -> usize {
            0
        }
        fn n_body(&self) -> usize {
            2
        }
        fn bandwidths(&self) -> (usize, usize) {
            (1, 1)
        }
        fn n_quad(&self) -> usize {
            0
        }
        fn rhs(&self, _t: f64, y: &[f64], dy: &mut [f64], _g: Option<&mut [f64]>) {
            let eps = 1e-6;
            dy[0] = y[1];
            dy[1] = ((1.0 - y[0] * y[0]) * y[1] - y[0]) / eps;
        }
        fn jacobian(&self, _t: f64, y: &[f64], jac: &mut Jacobian) {
            let eps = 1e-6;
            jac.clear();
            jac.body.set(0, 1, 1.0);
            jac.body.set(1, 0, (-2.0 * y[0] * y[1] - 1.0) / eps);
            jac.body.set(1, 1, (1.0 - y[0] * y[0]) / eps);
        }
        fn scales(&self, s: &mut [f64]) {
            s.iter_mut().for_each(|v| *v = 1.0);
        }
    }

    #[test]
    fn van_der_pol_converges_with_tolerance() {
        let run = |rtol: f64| {
            let tol = Tolerances {
                rtol,
                atol: rtol,
                h_max: 1.0,
                h_init: 1e-6,
                ..Default::default()
            };
            let mut r = Radau5::new(&Vdp, 0.0, vec![2.0, -0.66], vec![], tol);
            r.advance_to(&Vdp, 2.0).unwrap();
            (r.y()[0], r.stats())
        };
        let (reference, _) = run(1e-11);
        let (coarse, s6) = run(1e-6);
        let (fine, _) = run(1e-8);
        assert!((coarse - reference).abs() < 1e-3, "{coarse} vs {reference}");
        assert!((fine - reference).abs() < (coarse - reference).abs().max(1e-7));
        eprintln!("vdp rtol 1e-6: {s6:?}");
        assert!(s6.accepted < 1000, "{s6:?}");
    }
}
