//! The explicit integrator for non-stiff systems: Dormand-Prince 5(4) (Hairer, Norsett &
//! Wanner, *Solving ODEs I*, section II.5, the DOPRI5 code), re-derived here, with its
//! fourth-order dense output and a stiffness check.
//!
//! One step from `(t_n, y_n)` with `k_1 = f(t_n, y_n)` (first same as last: `k_1` is the
//! previous step's `k_7`):
//!
//! ```text
//!   Y_i     = y_n + h sum_{j<i} a_ij k_j,    k_i = f(t_n + c_i h, Y_i)      i = 2..7
//!   y_{n+1} = Y_7 = y_n + h sum_j b_j k_j                                   (order 5)
//!   err     = h sum_j e_j k_j,   e = b - b^                               (b^: order 4)
//! ```
//!
//! **Quadratures** `q' = g(t, y)` take the same stages: `q_{n+1} = q_n + h sum_j b_j g_j`
//! and their embedded error `h sum_j e_j g_j` enters the same norm as the state's:
//! `err^2 = (sum_i (err_i / sc_i)^2) / (n + n_q)`, `sc_i = atol scale_i + rtol max(|y_n,i|,
//! |y_{n+1},i|)`, the norm of [`super::Radau5`], with the tolerances divided by
//! [`TOL_CALIBRATION`].
//!
//! **Step control**: `h_new = h / clamp(err^(1/5 - 0.75 beta) err_old^-beta / 0.9, 1/10, 5)`
//! (Hairer's PI controller, `beta = 0.04`).
//!
//! **Dense output** (Hairer's CONTD5, order 4) for sampling inside a step, `theta in [0, 1]`:
//!
//! ```text
//!   y(t_n + theta h) = r1 + theta (r2 + (1 - theta) (r3 + theta (r4 + (1 - theta) r5)))
//!   r1 = y_n, r2 = y_{n+1} - y_n, r3 = h k_1 - r2, r4 = r2 - h k_7 - r3,
//!   r5 = h sum_j d_j k_j
//! ```
//!
//! and the same for `q` with the `g_j`.
//!
//! **Stiffness check** (Hairer): after every accepted step, `h lambda ~ h |k_7 - k_6| /
//! |Y_7 - Y_6|` estimates the dominant eigenvalue along the step (both stages sit at
//! `c = 1`). Beyond the stability boundary (`h lambda > 3.25`) fifteen times without six
//! calm steps in between, the integrator reports the system stiff (when asked to check):
//! the step size is then bounded by stability, not accuracy, and an implicit method
//! should take over.

use super::{weighted_sq, Progress, Samples, Stats, StiffSystem, Tolerances};

/// The Dormand-Prince coefficients.
mod tableau {
    pub const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
    pub const A: [[f64; 6]; 7] = [
        [0.0; 6],
        [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
        [
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
            0.0,
            0.0,
        ],
        [
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
            0.0,
        ],
        [
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ];
    /// `b` (order 5) = the last row of `A`, with `b_7 = 0`.
    pub const B: [f64; 7] = [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
        0.0,
    ];
    /// `e = b - b^` (b^ of order 4).
    pub const E: [f64; 7] = [
        71.0 / 57600.0,
        0.0,
        -71.0 / 16695.0,
        71.0 / 1920.0,
        -17253.0 / 339200.0,
        22.0 / 525.0,
        -1.0 / 40.0,
    ];
    /// Dense-output weights `d_j`.
    pub const D: [f64; 7] = [
        -12715105075.0 / 11282082432.0,
        0.0,
        87487479700.0 / 32700410799.0,
        -10690763975.0 / 1880347072.0,
        701980252875.0 / 199316789632.0,
        -1453857185.0 / 822651844.0,
        69997945.0 / 29380423.0,
    ];
}

/// Tolerance calibration: the requested `rtol` and `atol` are divided by this factor in the
/// error test. DOPRI5's fourth-order estimate is far less conservative than Radau IIA's
/// third-order one: at the same requested tolerance its steady-state `W*` error was 30-70
/// times Radau's (root model 1.25e-5 vs 1.7e-7 at 1e-6; see `docs/performance.md`). With
/// the factor a tolerance means about the same `W*` accuracy for every method.
pub const TOL_CALIBRATION: f64 = 30.0;

/// PI controller exponent `beta`, safety factor, bounds of `h_old / h_new`.
const BETA: f64 = 0.04;
const SAFE: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;
/// Stiffness check: the stability boundary of DOPRI5 on the negative real axis is ~3.3.
const STIFF_HLAMBDA: f64 = 3.25;
const STIFF_COUNT: u32 = 15;
const CALM_COUNT: u32 = 6;

/// The Dormand-Prince 5(4) integrator and its complete state.
#[derive(Debug, Clone, PartialEq)]
pub struct Dopri5 {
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
    /// Error of the last accepted step (controller memory), 0 after a restart.
    err_old: f64,
    /// Stiffness check counters (Hairer's IASTI, NONSTI).
    stiff_hits: u32,
    calm_steps: u32,
    /// Whether the stiffness check may end an `advance_to` call early.
    check_stiffness: bool,
    stats: Stats,
    scale: Vec<f64>,
    work: Work,
}

/// Scratch vectors of one step (no meaning between calls).
#[derive(Debug, Clone, PartialEq, Default)]
struct Work {
    k: [Vec<f64>; 7],
    gk: [Vec<f64>; 7],
    ys: Vec<f64>,
    y6: Vec<f64>,
    ynew: Vec<f64>,
    qnew: Vec<f64>,
    err: Vec<f64>,
    qerr: Vec<f64>,
    yd: Vec<f64>,
    qd: Vec<f64>,
}

impl Work {
    fn resize(&mut self, n: usize, nq: usize) {
        for v in self.k.iter_mut() {
            v.resize(n, 0.0);
        }
        for v in self.gk.iter_mut() {
            v.resize(nq, 0.0);
        }
        for v in [
            &mut self.ys,
            &mut self.y6,
            &mut self.ynew,
            &mut self.err,
            &mut self.yd,
        ] {
            v.resize(n, 0.0);
        }
        for v in [&mut self.qnew, &mut self.qerr, &mut self.qd] {
            v.resize(nq, 0.0);
        }
    }
}

/// Dense output of one step: `r1 + theta (r2 + (1 - theta) (r3 + theta (r4 + (1 - theta) r5)))`
/// for one component, from the start value `a`, the end value `b`, `h f` at both ends and
/// `h sum d_j k_j`.
#[inline]
fn contd5(theta: f64, a: f64, b: f64, hf0: f64, hf1: f64, r5: f64) -> f64 {
    let r2 = b - a;
    let r3 = hf0 - r2;
    let r4 = r2 - hf1 - r3;
    let t1 = 1.0 - theta;
    a + theta * (r2 + t1 * (r3 + theta * (r4 + t1 * r5)))
}

impl Dopri5 {
    /// An integrator for `sys` starting at `(t0, y0)` with quadratures `q0`;
    /// `check_stiffness`: end `advance_to` early with [`Progress::Stiff`] when the stiffness
    /// check fires.
    pub fn new<S: StiffSystem>(
        sys: &S,
        t0: f64,
        y0: Vec<f64>,
        q0: Vec<f64>,
        tol: Tolerances,
        check_stiffness: bool,
    ) -> Self {
        let n = y0.len();
        let nq = q0.len();
        let mut scale = vec![1.0; n + nq];
        sys.scales(&mut scale);
        Dopri5 {
            tol,
            t: t0,
            y: y0,
            q: q0,
            h: tol.h_init,
            f0: vec![0.0; n],
            g0: vec![0.0; nq],
            fresh: true,
            err_old: 0.0,
            stiff_hits: 0,
            calm_steps: 0,
            check_stiffness,
            stats: Stats::default(),
            scale,
            work: Work::default(),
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
    /// Whether the stiffness check may end a call early.
    pub fn checks_stiffness(&self) -> bool {
        self.check_stiffness
    }

    /// Overwrite the state (e.g. after an event); implies a restart.
    pub fn set_state(&mut self, t: f64, y: &[f64], q: &[f64]) {
        self.t = t;
        self.y.copy_from_slice(y);
        self.q.copy_from_slice(q);
        self.restart();
    }

    /// Forget the step history at a discontinuity of the right-hand side; the next step
    /// starts at `h_init`. The stiffness counters are kept (stiffness is a property of the
    /// system, not of the interval).
    pub fn restart(&mut self) {
        self.fresh = true;
        self.h = self.tol.h_init;
        self.err_old = 0.0;
    }

    /// Appends the dynamic state to a snapshot (everything but the scratch vectors).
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
        w.f64(self.err_old);
        w.u64(u64::from(self.stiff_hits));
        w.u64(u64::from(self.calm_steps));
        w.bool(self.check_stiffness);
        super::write_stats(w, &self.stats);
    }

    /// Restores a state written by [`Dopri5::write_state`] of an integrator of the same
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
        self.err_old = r.f64("err_old")?;
        let count = |r: &mut crate::snapshot::Reader<'_>| -> crate::Result<u32> {
            u32::try_from(r.u64("stiffness counter")?)
                .map_err(|_| crate::snapshot::corrupt("stiffness counter out of range".into()))
        };
        self.stiff_hits = count(r)?;
        self.calm_steps = count(r)?;
        self.check_stiffness = r.bool("check_stiffness")?;
        self.stats = super::read_stats(r)?;
        super::check_restored(
            &[self.t, self.h, self.err_old],
            &self.y,
            &self.q,
            &[self.h, self.tol.rtol, self.tol.atol],
        )
    }

    /// Advance to exactly `t_end` (the last step is truncated to land on it), calling
    /// `out(t, y, q)` for every time of `samples` (ascending, in `(t, t_end]`) from the
    /// dense output. Returns [`Progress::Stiff`] at the last accepted step if the stiffness
    /// check fired (only when it was asked for). The system's inputs must be smooth on
    /// `(t, t_end)`.
    pub fn advance_to<S: StiffSystem>(
        &mut self,
        sys: &S,
        t_end: f64,
        samples: &[f64],
        out: &mut Samples<'_>,
    ) -> crate::Result<Progress> {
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
    ) -> crate::Result<Progress> {
        use tableau::{A, B, C, D, E};
        let tol = Tolerances {
            rtol: self.tol.rtol / TOL_CALIBRATION,
            atol: self.tol.atol / TOL_CALIBRATION,
            ..self.tol
        };
        let n = self.y.len();
        let nq = self.q.len();
        let Work {
            k,
            gk,
            ys,
            y6,
            ynew,
            qnew,
            err,
            qerr,
            yd,
            qd,
        } = work;
        let mut next_sample = samples
            .iter()
            .position(|&s| s > self.t)
            .unwrap_or(samples.len());
        let mut attempts = 0u64;
        let mut last_rejected = false;
        let mut reject_streak = 0u32;
        let expo = 0.2 - BETA * 0.75;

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

            // Stages 2..7 (stage 7 is the new point).
            k[0].copy_from_slice(&self.f0);
            gk[0].copy_from_slice(&self.g0);
            for i in 1..7 {
                for j in 0..n {
                    let mut s = 0.0;
                    for (m, a) in A[i][..i].iter().enumerate() {
                        s += a * k[m][j];
                    }
                    ys[j] = self.y[j] + h * s;
                }
                let (_, rest) = k.split_at_mut(i);
                let (_, grest) = gk.split_at_mut(i);
                sys.rhs(self.t + C[i] * h, ys, &mut rest[0], Some(&mut grest[0]));
                if i == 5 {
                    y6.copy_from_slice(ys);
                }
            }
            self.stats.rhs_evals += 6;
            ynew.copy_from_slice(ys);
            for m in 0..nq {
                let mut s = 0.0;
                let mut e = 0.0;
                for i in 0..7 {
                    s += B[i] * gk[i][m];
                    e += E[i] * gk[i][m];
                }
                qnew[m] = self.q[m] + h * s;
                qerr[m] = h * e;
            }
            for j in 0..n {
                let mut e = 0.0;
                for i in 0..7 {
                    e += E[i] * k[i][j];
                }
                err[j] = h * e;
            }
            let err_sq = weighted_sq(&tol, &self.scale, err, &self.y, ynew, 0)
                + weighted_sq(&tol, &self.scale, qerr, &self.q, qnew, n);
            let mut e = (err_sq / (n + nq).max(1) as f64).sqrt();
            if !e.is_finite() {
                e = 1e6;
            }

            if e <= 1.0 {
                // Accept.
                let fac11 = e.max(1e-16).powf(expo);
                let fac = if self.err_old > 0.0 {
                    fac11 / self.err_old.powf(BETA)
                } else {
                    fac11
                };
                let fac = (fac / SAFE).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
                let mut hnew = h / fac;
                self.err_old = e.max(1e-4);
                if last_rejected {
                    hnew = hnew.min(h);
                }
                // Stiffness check.
                let (mut num, mut den) = (0.0, 0.0);
                for j in 0..n {
                    num += (k[6][j] - k[5][j]).powi(2);
                    den += (ynew[j] - y6[j]).powi(2);
                }
                let mut stiff = false;
                if den > 0.0 && h * (num / den).sqrt() > STIFF_HLAMBDA {
                    self.calm_steps = 0;
                    self.stiff_hits += 1;
                    stiff = self.stiff_hits >= STIFF_COUNT;
                } else {
                    self.calm_steps += 1;
                    if self.calm_steps >= CALM_COUNT {
                        self.stiff_hits = 0;
                    }
                }
                // Samples inside (t, t + h] from the dense output.
                let t_new = if last { t_end } else { self.t + h };
                while next_sample < samples.len() && samples[next_sample] <= t_new {
                    let ts = samples[next_sample];
                    if ts == t_new {
                        out(ts, ynew, qnew);
                    } else {
                        let theta = (ts - self.t) / h;
                        for j in 0..n {
                            let r5 = h * (0..7).map(|i| D[i] * k[i][j]).sum::<f64>();
                            yd[j] = contd5(theta, self.y[j], ynew[j], h * k[0][j], h * k[6][j], r5);
                        }
                        for m in 0..nq {
                            let r5 = h * (0..7).map(|i| D[i] * gk[i][m]).sum::<f64>();
                            qd[m] =
                                contd5(theta, self.q[m], qnew[m], h * gk[0][m], h * gk[6][m], r5);
                        }
                        out(ts, yd, qd);
                    }
                    next_sample += 1;
                }
                self.t = t_new;
                self.y.copy_from_slice(ynew);
                self.q.copy_from_slice(qnew);
                self.f0.copy_from_slice(&k[6]);
                self.g0.copy_from_slice(&gk[6]);
                self.stats.accepted += 1;
                self.h = hnew.min(self.tol.h_max);
                last_rejected = false;
                reject_streak = 0;
                if self.y.iter().any(|v| !v.is_finite()) {
                    return Err(crate::Error::Integration {
                        t: self.t,
                        message: "state became non-finite".into(),
                    });
                }
                if stiff && self.check_stiffness && self.t < t_end {
                    self.stiff_hits = 0;
                    return Ok(Progress::Stiff);
                }
            } else {
                let fac11 = e.powf(expo);
                self.h = h / (fac11 / SAFE).min(1.0 / FAC_MIN);
                self.stats.rejected += 1;
                last_rejected = true;
                reject_streak += 1;
                if reject_streak > 60 {
                    return Err(crate::Error::Integration {
                        t: self.t,
                        message: format!("error test failed repeatedly (err = {e:e}, h = {h:e})"),
                    });
                }
            }
        }
        // Samples at the end time (e.g. when the call landed without a step).
        while next_sample < samples.len() && samples[next_sample] <= self.t {
            out(samples[next_sample], &self.y, &self.q);
            next_sample += 1;
        }
        Ok(Progress::Reached)
    }
}

#[cfg(test)]
mod tests {
    use super::tableau::*;

    /// The tableau satisfies the row-sum conditions and the order conditions of order 5
    /// (`b`) and 4 (`b^ = b - e`) on the bushy and tall trees up to order 4/5.
    #[test]
    fn order_conditions() {
        for i in 0..7 {
            let s: f64 = A[i].iter().sum();
            assert!((s - C[i]).abs() < 1e-14, "row {i}");
        }
        let bh: Vec<f64> = (0..7).map(|i| B[i] - E[i]).collect();
        for q in 1..=5 {
            let s: f64 = (0..7).map(|i| B[i] * C[i].powi(q - 1)).sum();
            assert!((s - 1.0 / q as f64).abs() < 1e-14, "b c^{}", q - 1);
        }
        for q in 1..=4 {
            let s: f64 = (0..7).map(|i| bh[i] * C[i].powi(q - 1)).sum();
            assert!((s - 1.0 / q as f64).abs() < 1e-14, "b^ c^{}", q - 1);
        }
        // sum b_i a_ij c_j = 1/6, sum b_i a_ij c_j^2 = 1/12, sum b_i c_i a_ij c_j = 1/8.
        let bac = |b: &[f64], p: i32, r: i32| -> f64 {
            (0..7)
                .map(|i| {
                    b[i] * C[i].powi(r) * (0..6.min(i)).map(|j| A[i][j] * C[j].powi(p)).sum::<f64>()
                })
                .sum()
        };
        assert!((bac(&B, 1, 0) - 1.0 / 6.0).abs() < 1e-14);
        assert!((bac(&B, 2, 0) - 1.0 / 12.0).abs() < 1e-14);
        assert!((bac(&B, 1, 1) - 1.0 / 8.0).abs() < 1e-14);
        assert!((bac(&bh, 1, 0) - 1.0 / 6.0).abs() < 1e-14);
        // The dense output weights interpolate: d sums to 0 against the constant.
        assert!(D.iter().sum::<f64>().abs() < 1e-12);
    }
}
