//! The linearly implicit integrator for the stiff mass chain: RODAS4, a 6-stage
//! L-stable, stiffly accurate Rosenbrock method of order 4 with an embedded order-3
//! solution (Hairer & Wanner, *Solving ODEs II*, section IV.7, the RODAS code), re-derived
//! here on the bordered-banded Newton matrix of [`crate::banded`].
//!
//! No Newton iteration: every stage is one linear solve with the same matrix
//! `E = I / (h gamma) - J` (`gamma = 1/4`, `J` the analytic Jacobian at `(t_n, y_n)`),
//! so one step costs one Jacobian, **one LU** and six solves. In the transformed stage
//! variables `u_i` (Hairer's form, `i = 1..6`, `c_5 = c_6 = 1`):
//!
//! ```text
//!   Y_i = y_n + sum_{j<i} a_ij u_j                       (Y_6 = Y_5 + u_5)
//!   E u_i = f(t_n + c_i h, Y_i) + sum_{j<i} (C_ij / h) u_j + h d_i f_t(t_n, y_n)
//!   y^_{n+1} = Y_6 (order 3),   y_{n+1} = Y_6 + u_6 (order 4),   err = u_6
//! ```
//!
//! `f_t` is a forward difference in `t` (one right-hand side) unless the system says it
//! is autonomous ([`StiffSystem::is_autonomous`]). The error norm is that of
//! [`super::Radau5`] with the tolerances divided by [`TOL_CALIBRATION`]; the step size follows `h_new = h / clamp(err^(1/4) / 0.9, 1/6, 5)`
//! with Gustafsson's predictive correction.
//!
//! **Dense output** (order 3): `y(t_n + s h) = (1 - s) y_n + s (y_{n+1} + (1 - s) (H_2 +
//! s H_3))`, `H_k = sum_{j<=5} h_kj u_j`.
//!
//! **Quadratures** `q' = g(t, y)` feed back into nothing, so they are kept out of the
//! linear solves (their rows would need `dg/dy`): after the step they are integrated by
//! Simpson's rule along the dense output,
//!
//! ```text
//!   q_{n+1} = q_n + h/6 (g(t_n, y_n) + 4 g(t_n + h/2, y(t_n + h/2)) + g(t_{n+1}, y_{n+1}))
//! ```
//!
//! whose local error, `O(h^5)`, is of the state's order (the order-3 interpolant's
//! `O(h^4)` error enters multiplied by `h`). The end values are the right-hand sides every
//! step needs anyway, so a step evaluates `g` twice (Radau IIA evaluates it with every
//! Newton iterate, about seven times). The quadratures are not part of the error norm:
//! the state's error controls the step.

use super::{weighted_sq, Samples, Stats, StiffSystem, Tolerances};
use crate::banded::{Jacobian, NewtonMatrix};

/// RODAS4 coefficients (Hairer & Wanner; `gamma = 1/4`).
mod tableau {
    pub const GAMMA: f64 = 0.25;
    pub const C: [f64; 6] = [0.0, 0.386, 0.21, 0.63, 1.0, 1.0];
    pub const D: [f64; 4] = [0.25, -0.1043, 0.1035, -0.0362];
    /// `a_ij` of stages 2..5 (stage 6 is `Y_5 + u_5`).
    pub const A: [[f64; 4]; 5] = [
        [0.0; 4],
        [1.544, 0.0, 0.0, 0.0],
        [0.9466785280815826, 0.2557011698983284, 0.0, 0.0],
        [
            3.314825187068521,
            2.896124015972201,
            0.9986419139977817,
            0.0,
        ],
        [
            1.221224509226641,
            6.019134481288629,
            12.53708332932087,
            -0.687886036105895,
        ],
    ];
    /// `C_ij` of stages 2..6.
    pub const CC: [[f64; 5]; 6] = [
        [0.0; 5],
        [-5.6688, 0.0, 0.0, 0.0, 0.0],
        [-2.430093356833875, -0.2063599157091915, 0.0, 0.0, 0.0],
        [
            -0.1073529058151375,
            -9.594562251023355,
            -20.47028614809616,
            0.0,
            0.0,
        ],
        [
            7.496443313967647,
            -10.24680431464352,
            -33.99990352819905,
            11.7089089320616,
            0.0,
        ],
        [
            8.083246795921522,
            -7.981132988064893,
            -31.52159432874371,
            16.31930543123136,
            -6.058818238834054,
        ],
    ];
    /// Dense output `H_2`, `H_3`.
    pub const H: [[f64; 5]; 2] = [
        [
            10.12623508344586,
            -7.487995877610167,
            -34.80091861555747,
            -7.992771707568823,
            1.025137723295662,
        ],
        [
            -0.6762803392801253,
            6.087714651680015,
            16.43084320892478,
            24.76722511418386,
            -6.594389125716872,
        ],
    ];
}

/// Tolerance calibration: the requested `rtol` and `atol` are divided by this factor in the
/// error test, so that a tolerance means about the `W*` accuracy it gives Radau IIA
/// (measured at the same requested tolerance: 2-5 times Radau's error without it; see
/// `docs/performance.md`).
pub const TOL_CALIBRATION: f64 = 3.0;

const SAFE: f64 = 0.9;
const FAC_LO: f64 = 1.0 / 6.0;
const FAC_HI: f64 = 5.0;
const UROUND: f64 = 1e-16;

/// The RODAS4 integrator and its complete state.
#[derive(Debug, Clone, PartialEq)]
pub struct Rodas4 {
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
    /// Gustafsson controller memory.
    h_acc: f64,
    err_acc: f64,
    stats: Stats,
    // Work storage (contents are scratch, recomputed from (t, y)).
    jac: Jacobian,
    lu: NewtonMatrix<f64>,
    need_jac: bool,
    scale: Vec<f64>,
    work: Work,
}

#[derive(Debug, Clone, PartialEq, Default)]
struct Work {
    u: [Vec<f64>; 6],
    ys: Vec<f64>,
    fs: Vec<f64>,
    ft: Vec<f64>,
    ynew: Vec<f64>,
    fnew: Vec<f64>,
    gnew: Vec<f64>,
    gmid: Vec<f64>,
    qnew: Vec<f64>,
    yd: Vec<f64>,
    qd: Vec<f64>,
}

impl Work {
    fn resize(&mut self, n: usize, nq: usize) {
        for v in self.u.iter_mut() {
            v.resize(n, 0.0);
        }
        for v in [
            &mut self.ys,
            &mut self.fs,
            &mut self.ft,
            &mut self.ynew,
            &mut self.fnew,
            &mut self.yd,
        ] {
            v.resize(n, 0.0);
        }
        for v in [&mut self.gnew, &mut self.gmid, &mut self.qnew, &mut self.qd] {
            v.resize(nq, 0.0);
        }
    }
}

/// Dense output of one component at `s` from `y_n`, `y_{n+1}`, `H_2`, `H_3`.
#[inline]
fn dense(s: f64, y0: f64, y1: f64, h2: f64, h3: f64) -> f64 {
    let s1 = 1.0 - s;
    y0 * s1 + s * (y1 + s1 * (h2 + s * h3))
}

impl Rodas4 {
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
        let n = y0.len();
        debug_assert_eq!(n, nh + nb);
        let nq = q0.len();
        let jac = Jacobian::new(nh, nb, kl, ku);
        let mut scale = vec![1.0; n + nq];
        sys.scales(&mut scale);
        Rodas4 {
            tol,
            t: t0,
            h: tol.h_init,
            f0: vec![0.0; n],
            g0: vec![0.0; nq],
            fresh: true,
            h_acc: 0.0,
            err_acc: 0.0,
            stats: Stats::default(),
            lu: NewtonMatrix::new(&jac),
            jac,
            need_jac: true,
            scale,
            work: Work::default(),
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

    /// Overwrite the state (e.g. after an event); implies a restart.
    pub fn set_state(&mut self, t: f64, y: &[f64], q: &[f64]) {
        self.t = t;
        self.y.copy_from_slice(y);
        self.q.copy_from_slice(q);
        self.restart();
    }

    /// Forget the step history at a discontinuity; the next step starts at `h_init`.
    pub fn restart(&mut self) {
        self.fresh = true;
        self.h = self.tol.h_init;
        self.h_acc = 0.0;
        self.err_acc = 0.0;
        self.need_jac = true;
    }

    /// Appends the dynamic state to a snapshot. The Jacobian and its factorisation are not
    /// written: they are recomputed from `(t, y)`, so a restored integrator continues
    /// bit-identically.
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
        w.f64(self.h_acc);
        w.f64(self.err_acc);
        super::write_stats(w, &self.stats);
    }

    /// Restores a state written by [`Rodas4::write_state`] of an integrator of the same
    /// dimensions. On error `self` may be partly overwritten: restore into a scratch copy.
    pub fn read_state(&mut self, r: &mut crate::snapshot::Reader<'_>) -> crate::Result<()> {
        self.tol = super::read_tolerances(r, self.tol.max_steps)?;
        self.t = r.f64("t")?;
        self.h = r.f64("h")?;
        r.f64s_into(&mut self.y, "state vector")?;
        r.f64s_into(&mut self.q, "quadratures")?;
        r.f64s_into(&mut self.f0, "f(t, y)")?;
        r.f64s_into(&mut self.g0, "g(t, y)")?;
        self.fresh = r.bool("fresh")?;
        self.h_acc = r.f64("h_acc")?;
        self.err_acc = r.f64("err_acc")?;
        self.stats = super::read_stats(r)?;
        self.need_jac = true;
        super::check_restored(
            &[self.t, self.h, self.h_acc, self.err_acc],
            &self.y,
            &self.q,
            &[self.h, self.tol.rtol, self.tol.atol],
        )
    }

    /// Advance to exactly `t_end` (steps are truncated to land on it), calling `out(t, y,
    /// q)` for every time of `samples` (ascending, in `(t, t_end]`) from the dense output.
    /// The system's inputs must be smooth on `(t, t_end)`.
    pub fn advance_to<S: StiffSystem>(
        &mut self,
        sys: &S,
        t_end: f64,
        samples: &[f64],
        out: &mut Samples<'_>,
    ) -> crate::Result<()> {
        let n = self.y.len();
        let nq = self.q.len();
        super::check_forward(self.t, t_end)?;
        if self.fresh {
            sys.rhs(self.t, &self.y, &mut self.f0, Some(&mut self.g0));
            self.stats.rhs_evals += 1;
            self.fresh = false;
        }
        let mut work = std::mem::take(&mut self.work);
        work.resize(n, nq);
        let result = self.steps(sys, t_end, samples, out, &mut work);
        self.work = work;
        result
    }

    fn steps<S: StiffSystem>(
        &mut self,
        sys: &S,
        t_end: f64,
        samples: &[f64],
        out: &mut Samples<'_>,
        work: &mut Work,
    ) -> crate::Result<()> {
        use tableau::{A, C, CC, D, GAMMA, H};
        let tol = Tolerances {
            rtol: self.tol.rtol / TOL_CALIBRATION,
            atol: self.tol.atol / TOL_CALIBRATION,
            ..self.tol
        };
        let n = self.y.len();
        let nq = self.q.len();
        let Work {
            u,
            ys,
            fs,
            ft,
            ynew,
            fnew,
            gnew,
            gmid,
            qnew,
            yd,
            qd,
        } = work;
        let autonomous = sys.is_autonomous();
        let mut next_sample = samples
            .iter()
            .position(|&s| s > self.t)
            .unwrap_or(samples.len());
        let mut attempts = 0u64;
        let mut last_rejected = false;
        let mut reject_streak = 0u32;
        // f_t at (t_n, y_n), valid for every attempt from y_n.
        let mut have_ft = false;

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
            if self.need_jac {
                sys.jacobian(self.t, &self.y, &mut self.jac);
                self.stats.jac_evals += 1;
                self.need_jac = false;
                have_ft = false;
            }
            if !have_ft {
                if autonomous {
                    ft.iter_mut().for_each(|v| *v = 0.0);
                } else {
                    let delt = (UROUND * self.t.abs().max(1e-5)).sqrt();
                    sys.rhs(self.t + delt, &self.y, ft, None);
                    self.stats.rhs_evals += 1;
                    for j in 0..n {
                        ft[j] = (ft[j] - self.f0[j]) / delt;
                    }
                }
                have_ft = true;
            }
            self.stats.factorizations += 1;
            if !self.lu.factor(1.0 / (h * GAMMA), &self.jac) {
                self.stats.newton_failures += 1;
                self.h = 0.5 * h;
                continue;
            }

            // The six stages.
            let mut finite = true;
            for i in 0..6 {
                if i == 0 {
                    fs.copy_from_slice(&self.f0);
                } else {
                    for j in 0..n {
                        ys[j] = if i < 5 {
                            let mut s = self.y[j];
                            for m in 0..i {
                                s += A[i][m] * u[m][j];
                            }
                            s
                        } else {
                            ys[j] + u[4][j]
                        };
                    }
                    sys.rhs(self.t + C[i] * h, ys, fs, None);
                    self.stats.rhs_evals += 1;
                }
                let (done, rest) = u.split_at_mut(i);
                let ui = &mut rest[0];
                let hd = if i < 4 { h * D[i] } else { 0.0 };
                for j in 0..n {
                    let mut r = fs[j] + hd * ft[j];
                    for m in 0..i {
                        r += CC[i][m] / h * done[m][j];
                    }
                    ui[j] = r;
                }
                self.lu.solve(ui);
                if ui.iter().any(|v| !v.is_finite()) {
                    finite = false;
                    break;
                }
            }
            let mut err = f64::INFINITY;
            if finite {
                for j in 0..n {
                    ynew[j] = ys[j] + u[5][j];
                }
                err = (weighted_sq(&tol, &self.scale, &u[5], &self.y, ynew, 0) / n.max(1) as f64)
                    .sqrt()
                    .max(1e-10);
            }
            if !err.is_finite() {
                err = 1e6;
            }
            let mut quot = (err.powf(0.25) / SAFE).clamp(FAC_LO, FAC_HI);
            let mut hnew = h / quot;
            if err <= 1.0 {
                // Accept: the right-hand side at the new point (next step's f_0), then the
                // quadratures by Simpson's rule on the dense output.
                let t_new = if last { t_end } else { self.t + h };
                sys.rhs(t_new, ynew, fnew, Some(gnew));
                self.stats.rhs_evals += 1;
                let dense_h =
                    |k: usize, j: usize| -> f64 { (0..5).map(|m| H[k][m] * u[m][j]).sum() };
                if nq > 0 {
                    for j in 0..n {
                        yd[j] = dense(0.5, self.y[j], ynew[j], dense_h(0, j), dense_h(1, j));
                    }
                    sys.rhs(self.t + 0.5 * h, yd, fs, Some(gmid));
                    self.stats.rhs_evals += 1;
                    for m in 0..nq {
                        qnew[m] = self.q[m] + h / 6.0 * (self.g0[m] + 4.0 * gmid[m] + gnew[m]);
                    }
                }
                // Samples inside the step: y from the dense output, q by Simpson's rule on
                // the sub-interval (two more right-hand sides per sample).
                while next_sample < samples.len() && samples[next_sample] <= t_new {
                    let ts = samples[next_sample];
                    if ts == t_new {
                        out(ts, ynew, qnew);
                    } else {
                        let s = (ts - self.t) / h;
                        for j in 0..n {
                            yd[j] = dense(s, self.y[j], ynew[j], dense_h(0, j), dense_h(1, j));
                        }
                        if nq > 0 {
                            sys.rhs(ts, yd, fs, Some(qd));
                            let gs = qd.clone();
                            for j in 0..n {
                                ys[j] = dense(
                                    0.5 * s,
                                    self.y[j],
                                    ynew[j],
                                    dense_h(0, j),
                                    dense_h(1, j),
                                );
                            }
                            sys.rhs(self.t + 0.5 * s * h, ys, fs, Some(gmid));
                            self.stats.rhs_evals += 2;
                            for m in 0..nq {
                                qd[m] =
                                    self.q[m] + s * h / 6.0 * (self.g0[m] + 4.0 * gmid[m] + gs[m]);
                            }
                        }
                        out(ts, yd, qd);
                    }
                    next_sample += 1;
                }
                if self.stats.accepted > 0 && self.h_acc > 0.0 && !last_rejected {
                    let facgus = ((self.h_acc / h) * (err * err / self.err_acc).powf(0.25) / SAFE)
                        .clamp(FAC_LO, FAC_HI);
                    quot = quot.max(facgus);
                    hnew = h / quot;
                }
                self.h_acc = h;
                self.err_acc = err.max(1e-2);
                self.t = t_new;
                self.y.copy_from_slice(ynew);
                if nq > 0 {
                    self.q.copy_from_slice(qnew);
                }
                self.f0.copy_from_slice(fnew);
                self.g0.copy_from_slice(gnew);
                self.stats.accepted += 1;
                if last_rejected {
                    hnew = hnew.min(h);
                }
                last_rejected = false;
                reject_streak = 0;
                self.need_jac = true;
                self.h = hnew.min(self.tol.h_max);
                if self.y.iter().chain(self.q.iter()).any(|v| !v.is_finite()) {
                    return Err(crate::Error::Integration {
                        t: self.t,
                        message: "state became non-finite".into(),
                    });
                }
            } else {
                self.stats.rejected += 1;
                reject_streak += 1;
                last_rejected = true;
                self.h = if self.stats.accepted == 0 || !finite {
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
        while next_sample < samples.len() && samples[next_sample] <= self.t {
            out(samples[next_sample], &self.y, &self.q);
            next_sample += 1;
        }
        Ok(())
    }
}
