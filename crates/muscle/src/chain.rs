//! The muscle as a chain of `N` point masses and `N` Hill segments, with its end
//! conditions (spec section 5; Günther et al. 2012), and the massless root model (`N = 0`).
//!
//! Mass `j` (`j = 1..N`) sits at the free end of segment `j`, at rest position `j l0 / N`
//! from the fixed end; `x_0 = 0`. Segment `j` has length `l_j = x_j - x_{j-1}` and
//! lengthening velocity `w_j = v_j - v_{j-1}`, and carries the Hill force
//! `F_j = F(a, l_j, w_j)` of [`crate::segment`] with optimal length `l0 / N`.
//!
//! ```text
//!   m_j x_j'' = F_{j+1} - F_j                                   j = 1..N-1
//!   prescribed end:  x_N = X(t),  F_end = F_N + m_N X''(t)
//!   load end:        (m + m_N) x_N'' = k (x0 - x_N) - b x_N' - F_N,  F_end = F_N + m_N x_N''
//!   tendon:          m_N x_N'' = F_T(X(t) - x_N) - F_N,  F_end = F_T     (X = MTU length)
//! ```
//!
//! **Tendon** (spec section 6): a massless series elastic element between mass `N` and the
//! prescribed MTU end, `F_T(l_t) = F0 T(k_t (l_t / l_ts - 1))` with the curve `T` of
//! [`MuscleCurves::tendon`] (`F_T = 0` for `l_t <= l_ts`) and stored energy
//! `U_T = F0 (l_ts / k_t) [I(k_t e) - I(0)]`, `I = \int T`, so that `dU_T / dl_t = F_T`.
//! With a tendon, mass `N` is free and the prescribed motion is the MTU length. A massless
//! muscle (`n_masses = 0`) with a tendon is rejected at validation: the classic equilibrium
//! formulation needs `F_V` inverted for the fibre velocity, which has no solution at `a = 0`
//! without damping; give the chain at least one point mass instead. A tendon also requires a
//! prescribed end (the oscillator load couples directly to the muscle in Chapters 2-3, 6).
//!
//! The massless root model is one segment without internal mass: with a prescribed end it
//! has no mechanical state (force is algebraic), with the load it is `m l'' = k (x0 - l) -
//! b l' - F(a, l, l')`.
//!
//! **History-dependent element** (spec section 7; massless root model only): a force
//! `F_H = F_FE + F_FD` in parallel with the CE, see [`HistoryState`] for the discrete part.
//!
//! ```text
//!   F_FD = -c_FD a_max W_c / l0            while active and W_c > 0  (c_FD = 0.3387)
//!   F_FE =  f a_max F0 (l - l_e) / l_e E^(l_e / l0)   while enhanced and l > l_e
//!   W_c' = -F v  while active (W_c = 0 when a rises above 0.5 u_max),   else 0
//! ```
//!
//! `a_max` is the maximum activation reached since the threshold up-crossing (exact for
//! piecewise-constant excitation: `a` is monotone between switches), `f = 1` in the active
//! period and `1/2` after the down-crossing (residual enhancement). Reconstruction of the
//! residual rule (documented choice): the halved element keeps following `l - l_e`
//! ("kept until `l < l_e`"), and the enhanced state ends for the cycle the first time
//! `l < l_e`. `E^` is the piecewise-linear reconstruction of Fig. 3.3A through (0.6, 0.2),
//! (1.0, 1.0), (1.4, 2.4), constant outside. The threshold and `l < l_e` crossings are
//! located by [`crate::simulation::Simulation`] (bisection to 1e-9 s); `W_c` is a head state.
//! The history element and a tendon or point masses are not combined (rejected at validation:
//! the thesis uses the element with the root model only).
//!
//! **State** `y = (a [, W_c] | x_1, v_1, x_2, v_2, ...)` over the free masses (head = activation;
//! body banded with `kl = 3`, `ku = 2`), **quadratures** `q = (W_CE, W_end, D)`:
//!
//! ```text
//!   W_CE' = -sum_j F_CE,j w_j      (work done by the contractile elements, history
//!                                   element included: -(F_CE + F_H) w)
//!   W_end' = -F_end v_end          (work delivered to the end; v_end = X' with a tendon)
//!   D'     =  sum_j F_damp,j w_j   (dissipated by damping, >= 0)
//! ```
//!
//! and the energy balance `W_CE = W_end + dK + dU + D` (`K = sum 1/2 m_j v_j^2`,
//! `U = sum_j U_P(l_j) + U_T`) holds identically for the exact solution; a test asserts it for
//! the numerical one.

use crate::activation::Activation;
use crate::banded::Jacobian;
use crate::curves::MuscleCurves;
use crate::integrate::StiffSystem;
use crate::metabolics::{
    self, CostModel, MetabolicOptions, MuscleProps, MuscleState, OnsetClock, Rates,
    B04_STIM_THRESHOLD,
};
use crate::params::{AddedMassPlacement, Derived, Load, MuscleParams};
use crate::segment::{HillSegment, SegmentForce};
use crate::{Error, Result};

/// Prescribed kinematics of the moving end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Motion {
    /// `X(t) = x`.
    Constant(f64),
    /// `X(t) = mean + amplitude cos(2 pi f (t - t_short))`: the muscle is longest, and starts
    /// to shorten, at `t = t_short` (mod 1/f).
    Sinusoid {
        /// Mean length (m).
        mean: f64,
        /// Amplitude (m).
        amplitude: f64,
        /// Frequency (Hz).
        frequency: f64,
        /// A time at which shortening starts (s).
        t_short: f64,
    },
    /// `X(t) = c0 + c1 tau + c2 tau^2 + c3 tau^3`, `tau = t - t0` (the FMU's interpolated input).
    Polynomial {
        /// Expansion point (s).
        t0: f64,
        /// Coefficients.
        c: [f64; 4],
    },
}

impl Motion {
    /// `mean + amplitude cos(2 pi f t)`: a work-loop sinusoid that starts shortening at
    /// `t = 0` (mod `1/f`).
    pub fn sinusoid(mean: f64, amplitude: f64, frequency: f64) -> Self {
        Motion::Sinusoid {
            mean,
            amplitude,
            frequency,
            t_short: 0.0,
        }
    }

    /// Position, velocity and acceleration at `t`.
    #[inline]
    pub fn eval(&self, t: f64) -> (f64, f64, f64) {
        match *self {
            Motion::Constant(x) => (x, 0.0, 0.0),
            Motion::Sinusoid {
                mean,
                amplitude,
                frequency,
                t_short,
            } => {
                let w = 2.0 * std::f64::consts::PI * frequency;
                let ph = w * (t - t_short);
                let (s, c) = ph.sin_cos();
                (
                    mean + amplitude * c,
                    -amplitude * w * s,
                    -amplitude * w * w * c,
                )
            }
            Motion::Polynomial { t0, c } => {
                let tau = t - t0;
                (
                    ((c[3] * tau + c[2]) * tau + c[1]) * tau + c[0],
                    (3.0 * c[3] * tau + 2.0 * c[2]) * tau + c[1],
                    6.0 * c[3] * tau + 2.0 * c[2],
                )
            }
        }
    }
}

/// How the moving end is driven.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EndCondition {
    /// Position prescribed (work loops, the FMU's `mtu_length` input).
    Prescribed(Motion),
    /// Coupled to the damped harmonic oscillator (Chapters 2, 3, 6).
    Load(Load),
}

/// Indices of the quadratures.
pub mod quad {
    /// Work done by the contractile elements, `W_CE` (J).
    pub const W_CE: usize = 0;
    /// Work delivered to the moving end, `W_end = \int -F_end dx_N` (J).
    pub const W_END: usize = 1;
    /// Energy dissipated by the parallel dampers (J).
    pub const DISSIPATED: usize = 2;
    /// Work done by the force-enhancement element, `\int -F_FE w` (J; part of `W_CE`).
    pub const FE_WORK: usize = 3;
    /// Work done by the force-depression element, `\int -F_FD w` (J; part of `W_CE`).
    pub const FD_WORK: usize = 4;
    /// Number of mechanical quadratures (always present).
    pub const N: usize = 5;
    /// Number of metabolic quadratures (present after [`super::Chain::enable_metabolics`]):
    /// `E` and `E_abs` of each cost model.
    pub const N_METABOLIC: usize = 12;
    /// Index of the cumulative metabolic energy `E` (J) of cost model number `k`
    /// (`CostModel::ALL[k]`).
    pub const fn metabolic_energy(k: usize) -> usize {
        N + 2 * k
    }
    /// Index of the cumulative metabolic energy `E_abs` (J) of cost model number `k`.
    pub const fn metabolic_energy_abs(k: usize) -> usize {
        N + 2 * k + 1
    }
}

/// Metabolic bookkeeping of a chain (spec section 8): the constants of one segment and the
/// two clocks the cost models need.
///
/// Each Hill segment `j` is a piece of muscle of optimal length `l0 / N` and mass
/// `m_m / N` carrying the full `F0`; its state is `(a, u, l_j, w_j, F_j, F_A, F_V, dF_j/dt)`
/// with `F_j` the **total** segment force (CE + parallel elastic + damper, plus the history
/// element) and `w_j = v_j - v_{j-1}`. The muscle's rates are the sums over segments. With
/// this choice `Wdot = sum_j -F_j w_j` integrates over a periodic cycle to the net work
/// delivered at the muscle's end (the thesis's `W`), and the massless model (one segment)
/// is the thesis's whole-muscle evaluation. `dF_j/dt` is exact: the chain rule through
/// `(a, l_j, w_j)` with the accelerations of the right-hand side.
///
/// Clocks: `t_stim` (B04) counts from the last time the excitation rose above
/// [`B04_STIM_THRESHOLD`]; `t_reset` (LW05) from the last time it rose above 0 (for the
/// square waves of the thesis both are the time since the excitation switched on).
#[derive(Debug, Clone, PartialEq)]
pub struct MetabolicTracking {
    /// Options (OpenSim-style clamps; default off = the thesis).
    pub opts: MetabolicOptions,
    /// Properties of one segment (`l0 / N`, `F0`, `m_m / N`).
    pub segment: MuscleProps,
    /// Clock of B04's `t_stim`.
    pub stim: OnsetClock,
    /// Clock of LW05's `t_reset`.
    pub reset: OnsetClock,
}

/// The series tendon at its scale (spec section 6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tendon {
    /// Maximum isometric force of the muscle `F0` (N).
    pub f0: f64,
    /// Slack length `l_ts` (m), scaled.
    pub slack_length: f64,
    /// Stiffness factor `k_t` on the strain axis.
    pub stiffness_factor: f64,
}

/// Tendon force and stiffness at one length.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TendonForce {
    /// `F_T` (N).
    pub force: f64,
    /// `dF_T / dl_t` (N/m).
    pub stiffness: f64,
}

impl Tendon {
    /// Force and stiffness at tendon length `l_t` (`F_T = 0` while slack).
    #[inline]
    pub fn eval(&self, curves: &MuscleCurves, l_t: f64) -> TendonForce {
        let e = l_t / self.slack_length - 1.0;
        if e <= 0.0 {
            return TendonForce::default();
        }
        let c = curves.tendon.eval(self.stiffness_factor * e);
        TendonForce {
            force: self.f0 * c.y,
            stiffness: self.f0 * c.dydx * self.stiffness_factor / self.slack_length,
        }
    }

    /// Stored elastic energy `U_T(l_t)` (J; 0 while slack), with `dU_T / dl_t = F_T`.
    pub fn elastic_energy(&self, curves: &MuscleCurves, l_t: f64) -> f64 {
        let e = l_t / self.slack_length - 1.0;
        if e <= 0.0 {
            return 0.0;
        }
        let k = self.stiffness_factor;
        self.f0 * self.slack_length / k
            * (curves.tendon.integral(k * e) - curves.tendon.integral(0.0))
    }
}

/// Non-dimensional force-depression coefficient `c_FD` (eq. 3.6).
pub const C_FD: f64 = 0.3387;

/// `E^(l_e / l0)`: piecewise-linear reconstruction of Fig. 3.3A through (0.6, 0.2),
/// (1.0, 1.0), (1.4, 2.4), constant outside (spec section 7).
pub fn enhancement_modulus(le_hat: f64) -> f64 {
    const P: [(f64, f64); 3] = [(0.6, 0.2), (1.0, 1.0), (1.4, 2.4)];
    if le_hat <= P[0].0 {
        return P[0].1;
    }
    for w in P.windows(2) {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        if le_hat <= x1 {
            return y0 + (y1 - y0) * (le_hat - x0) / (x1 - x0);
        }
    }
    P[2].1
}

/// Discrete state of the history-dependent element, updated at events (threshold
/// crossings of the activation, `l < l_e`) by the simulation driver. Part of the model's
/// state: it is cloned with the [`Chain`] and can be read and restored.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HistoryState {
    /// In the active period: `a` rose above the threshold and has not fallen below it.
    pub active: bool,
    /// `l_e` is set and the enhancement element may act (cleared when `l < l_e`).
    pub enhanced: bool,
    /// After the down-crossing: the enhancement is halved (residual enhancement).
    pub residual: bool,
    /// Muscle length at the threshold up-crossing `l_e` (m).
    pub l_e: f64,
    /// Maximum activation reached in the current cycle up to the last update.
    pub a_hold: f64,
    /// Largest excitation seen so far, `u_max`; the threshold is `0.5 u_max`.
    pub u_max: f64,
}

/// History forces and partial derivatives at one state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct HistoryForce {
    fe: f64,
    fd: f64,
    df_dl: f64,
    df_da: f64,
    df_dwc: f64,
}

/// Kinds of history events (see [`Chain::history_event`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HistoryEvent {
    /// Activation rose above `0.5 u_max`.
    ThresholdUp,
    /// Activation fell below `0.5 u_max`.
    ThresholdDown,
    /// The muscle shortened below `l_e`.
    BelowLe,
}

/// The muscle model: configuration plus the current inputs (excitation, end motion).
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    params: MuscleParams,
    derived: Derived,
    curves: MuscleCurves,
    act: Activation,
    seg: HillSegment,
    /// Number of Hill segments (>= 1; the massless model has one).
    n_seg: usize,
    /// Muscle mass carried by node `j` (index `j - 1`), added mass included (kg).
    node_mass: Vec<f64>,
    end: EndCondition,
    /// Series tendon (only with a prescribed end and `n_masses >= 1`).
    tendon: Option<Tendon>,
    /// History-dependent element enabled (massless model only).
    history: bool,
    /// Its discrete state.
    hist: HistoryState,
    /// Current excitation `u`.
    u: f64,
    /// Metabolic cost models integrated as quadratures (off unless enabled).
    metab: Option<MetabolicTracking>,
}

/// Everything observable at one instant.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Observation {
    /// Time (s).
    pub t: f64,
    /// Activation `a`.
    pub activation: f64,
    /// Excitation `u`.
    pub excitation: f64,
    /// Force at the moving end `F_end` (N).
    pub force: f64,
    /// Force of the last segment `F_N` (N).
    pub segment_force: f64,
    /// Length at the moving end (m): the muscle length (position of the end mass) without a
    /// tendon, the MTU length with one.
    pub length: f64,
    /// Velocity of the moving end (m/s, negative shortening).
    pub velocity: f64,
    /// Acceleration of the moving end (m/s^2).
    pub acceleration: f64,
    /// Muscle length = position of the end mass `x_N` (m; equals `length` without a tendon).
    pub muscle_length: f64,
    /// Muscle velocity `v_N` (m/s).
    pub muscle_velocity: f64,
    /// Tendon length `length - muscle_length` (m; 0 without a tendon).
    pub tendon_length: f64,
    /// Kinetic energy `K` (J).
    pub kinetic: f64,
    /// Elastic energy `U` (J): passive elastic energy of the segments plus `tendon_energy`.
    pub elastic: f64,
    /// Tendon elastic energy `U_T` (J; 0 without a tendon).
    pub tendon_energy: f64,
    /// Work done by the CEs so far (J).
    pub ce_work: f64,
    /// Work delivered to the end so far (J).
    pub work: f64,
    /// Energy dissipated so far (J).
    pub dissipated: f64,
    /// Force-enhancement force `F_FE` (N; 0 without the history element).
    pub force_enhancement: f64,
    /// Force-depression force `F_FD` (N, <= 0).
    pub force_depression: f64,
    /// Work done since the threshold up-crossing `W_c` (J).
    pub active_work: f64,
    /// Work done by the force-enhancement element so far (J; included in `ce_work`).
    pub fe_work: f64,
    /// Work done by the force-depression element so far (J; included in `ce_work`).
    pub fd_work: f64,
    /// Mean `F_A` over segments.
    pub fa: f64,
    /// `F_V` of the last segment.
    pub fv: f64,
}

impl Chain {
    /// Build the model. `curves` defaults to the thesis curves.
    pub fn new(
        params: MuscleParams,
        end: EndCondition,
        curves: Option<MuscleCurves>,
    ) -> Result<Self> {
        params.validate()?;
        if let EndCondition::Load(load) = &end {
            load.validate()?;
        }
        if params.tendon && params.n_masses == 0 {
            return Err(Error::param(
                "tendon",
                true,
                "a tendon needs a muscle with point masses: set n_masses >= 1 \
                 (the massless muscle with a tendon, n_masses = 0, is not supported)",
            ));
        }
        if params.tendon && matches!(end, EndCondition::Load(_)) {
            return Err(Error::param(
                "tendon",
                true,
                "a tendon needs a prescribed MTU end (EndCondition::Prescribed), not the load",
            ));
        }
        if params.history_effects && params.n_masses > 0 {
            return Err(Error::param(
                "history_effects",
                true,
                "the history-dependent element is implemented for the massless root model only: \
                 set n_masses = 0 (and no tendon)",
            ));
        }
        let d = params.derived();
        let n_seg = params.n_masses.max(1);
        let mut node_mass = vec![0.0; n_seg];
        if params.n_masses > 0 {
            let m = d.mass / n_seg as f64;
            node_mass.iter_mut().for_each(|v| *v = m);
            match params.added_mass_placement() {
                AddedMassPlacement::Distributed => {
                    let dm = params.added_mass / n_seg as f64;
                    node_mass.iter_mut().for_each(|v| *v += dm);
                }
                AddedMassPlacement::Lumped { index } => {
                    if params.added_mass > 0.0 {
                        node_mass[index - 1] += params.added_mass;
                    }
                }
            }
        }
        let seg = HillSegment {
            l_opt: d.l0 / n_seg as f64,
            f0: d.f0,
            edot0: params.max_strain_rate,
            damping: params.damping,
        };
        let tendon = params.tendon.then_some(Tendon {
            f0: d.f0,
            slack_length: d.tendon_slack,
            stiffness_factor: params.tendon_stiffness_factor,
        });
        Ok(Chain {
            tendon,
            history: params.history_effects,
            hist: HistoryState::default(),
            act: params.activation(),
            curves: curves.unwrap_or_default(),
            derived: d,
            params,
            seg,
            n_seg,
            node_mass,
            end,
            u: 0.0,
            metab: None,
        })
    }

    /// Parameters.
    pub fn params(&self) -> &MuscleParams {
        &self.params
    }
    /// Derived geometry.
    pub fn derived(&self) -> &Derived {
        &self.derived
    }
    /// Curves in use.
    pub fn curves(&self) -> &MuscleCurves {
        &self.curves
    }
    /// The end condition.
    pub fn end(&self) -> &EndCondition {
        &self.end
    }
    /// Number of Hill segments (1 for the massless model).
    pub fn n_segments(&self) -> usize {
        self.n_seg
    }
    /// True for the massless root model.
    pub fn is_massless(&self) -> bool {
        self.params.n_masses == 0
    }
    /// Mass carried by each node (kg).
    pub fn node_masses(&self) -> &[f64] {
        &self.node_mass
    }
    /// The series tendon, if any.
    pub fn tendon(&self) -> Option<&Tendon> {
        self.tendon.as_ref()
    }
    /// Current excitation.
    pub fn excitation(&self) -> f64 {
        self.u
    }
    /// True when the history-dependent element is enabled.
    pub fn has_history(&self) -> bool {
        self.history
    }
    /// The history element's discrete state.
    pub fn history_state(&self) -> &HistoryState {
        &self.hist
    }
    /// Restore the history element's discrete state (restart the integrator afterwards).
    pub fn set_history_state(&mut self, h: HistoryState) {
        self.hist = h;
    }

    /// Index of the first body component (after `a` and, with history, `W_c`).
    #[inline]
    fn h0(&self) -> usize {
        if self.history {
            2
        } else {
            1
        }
    }

    /// Activation threshold `0.5 u_max` of the history element.
    pub fn history_threshold(&self) -> f64 {
        0.5 * self.hist.u_max
    }

    /// Event functions of the history element at `(t, y)`: `(a - threshold, l - l_e)`.
    pub fn history_event_values(&self, t: f64, y: &[f64]) -> (f64, f64) {
        let l = self.node_kinematics(t, y).0[self.n_seg];
        (y[0] - self.history_threshold(), l - self.hist.l_e)
    }

    /// The event (if any) between event values `g0` (interval start) and `g1` (end).
    pub fn history_event(&self, g0: (f64, f64), g1: (f64, f64)) -> Option<HistoryEvent> {
        if !self.history || self.hist.u_max <= 0.0 {
            return None;
        }
        if !self.hist.active && g0.0 < 0.0 && g1.0 >= 0.0 {
            return Some(HistoryEvent::ThresholdUp);
        }
        if self.hist.active && g0.0 >= 0.0 && g1.0 < 0.0 {
            return Some(HistoryEvent::ThresholdDown);
        }
        if self.hist.enhanced && g0.1 >= 0.0 && g1.1 < 0.0 {
            return Some(HistoryEvent::BelowLe);
        }
        None
    }

    /// Apply a history event at `(t, y)`; `y` may be modified (`W_c = 0` at the up-crossing).
    pub fn apply_history_event(&mut self, ev: HistoryEvent, t: f64, y: &mut [f64]) {
        let a = y[0];
        match ev {
            HistoryEvent::ThresholdUp => {
                let l = self.node_kinematics(t, y).0[self.n_seg];
                self.hist.active = true;
                self.hist.enhanced = true;
                self.hist.residual = false;
                self.hist.l_e = l;
                self.hist.a_hold = a;
                y[1] = 0.0;
            }
            HistoryEvent::ThresholdDown => {
                self.hist.a_hold = self.hist.a_hold.max(a);
                self.hist.active = false;
                self.hist.residual = self.hist.enhanced;
            }
            HistoryEvent::BelowLe => {
                self.hist.enhanced = false;
                self.hist.residual = false;
            }
        }
    }

    /// Turns on the six metabolic cost models: their energies `E`, `E_abs` become
    /// quadratures ([`quad::metabolic_energy`]) of the integration, and
    /// [`Chain::metabolic_rates`] reports the rates. Call before building the simulation.
    pub fn enable_metabolics(&mut self, opts: MetabolicOptions) {
        let n = self.n_seg as f64;
        self.metab = Some(MetabolicTracking {
            opts,
            segment: MuscleProps {
                l0: self.derived.l0 / n,
                f0: self.derived.f0,
                mass: self.derived.mass / n,
                edot0: self.params.max_strain_rate,
                fibre: self.params.fibre_type,
            },
            stim: OnsetClock::new(B04_STIM_THRESHOLD),
            reset: OnsetClock::new(0.0),
        });
    }

    /// The metabolic bookkeeping, if enabled.
    pub fn metabolics(&self) -> Option<&MetabolicTracking> {
        self.metab.as_ref()
    }

    /// Tells the onset clocks that the excitation has its current value from time `t` on
    /// (the simulation driver calls it at every excitation change).
    pub fn mark_excitation(&mut self, t: f64) {
        let u = self.u;
        if let Some(m) = self.metab.as_mut() {
            m.stim.observe(t, u);
            m.reset.observe(t, u);
        }
    }

    /// Metabolic rates (W, whole muscle) of the six models at `(t, y)`, in
    /// [`CostModel::ALL`] order; `None` unless enabled.
    pub fn metabolic_rates(&self, t: f64, y: &[f64]) -> Option<[Rates; 6]> {
        self.metab.as_ref()?;
        let mut dy = vec![0.0; y.len()];
        self.rhs(t, y, &mut dy, None);
        Some(self.with_scratch(|x, v, fs| {
            let end = self.forces(t, y, x, v, fs);
            self.metabolic_sum(t, y, &dy, x, v, fs, &end)
        }))
    }

    /// Sum over segments of the six models' rates (needs `dy` for the force rates).
    #[allow(clippy::too_many_arguments)]
    fn metabolic_sum(
        &self,
        t: f64,
        y: &[f64],
        dy: &[f64],
        x: &[f64],
        v: &[f64],
        fs: &[SegmentForce],
        end: &EndState,
    ) -> [Rates; 6] {
        let mut out = [Rates::default(); 6];
        let Some(m) = self.metab.as_ref() else {
            return out;
        };
        let n = self.n_seg;
        let h0 = self.h0();
        let a = y[0];
        let a_dot = dy[0];
        let t_stim = m.stim.elapsed(t);
        let t_reset = m.reset.elapsed(t);
        let mut acc_prev = 0.0;
        for j in 1..=n {
            let acc = if j < n { dy[h0 + 2 * j - 1] } else { end.acc_n };
            let f = &fs[j - 1];
            let w = v[j] - v[j - 1];
            let mut dforce_dt = f.df_da * a_dot + f.df_dl * w + f.df_dv * (acc - acc_prev);
            if self.history && j == n {
                dforce_dt += end.hist.df_dwc * dy[1];
            }
            acc_prev = acc;
            let state = MuscleState {
                a,
                u: self.u,
                l: x[j] - x[j - 1],
                v: w,
                force: f.force,
                f_a: f.fa,
                f_v: f.fv,
                dforce_dt,
                t_stim,
                t_reset,
            };
            for (k, model) in CostModel::ALL.iter().enumerate() {
                let r = metabolics::rates(*model, &m.segment, &state, &m.opts);
                out[k].heat += r.heat;
                out[k].wdot += r.wdot;
                out[k].e += r.e;
                out[k].e_abs += r.e_abs;
            }
        }
        out
    }

    /// Appends the chain's discrete state (excitation, prescribed motion, history element,
    /// metabolic clocks) to a snapshot ([`crate::snapshot`]).
    pub fn write_state(&self, w: &mut crate::snapshot::Writer<'_>) {
        w.f64(self.u);
        match self.end {
            EndCondition::Load(_) => w.u8(0),
            EndCondition::Prescribed(Motion::Constant(x)) => {
                w.u8(1);
                w.f64(x);
            }
            EndCondition::Prescribed(Motion::Sinusoid {
                mean,
                amplitude,
                frequency,
                t_short,
            }) => {
                w.u8(2);
                for v in [mean, amplitude, frequency, t_short] {
                    w.f64(v);
                }
            }
            EndCondition::Prescribed(Motion::Polynomial { t0, c }) => {
                w.u8(3);
                w.f64(t0);
                for v in c {
                    w.f64(v);
                }
            }
        }
        let h = &self.hist;
        w.bool(h.active);
        w.bool(h.enhanced);
        w.bool(h.residual);
        w.f64(h.l_e);
        w.f64(h.a_hold);
        w.f64(h.u_max);
        w.bool(self.metab.is_some());
        if let Some(m) = &self.metab {
            for c in [&m.stim, &m.reset] {
                w.bool(c.above);
                w.bool(c.onset.is_some());
                w.f64(c.onset.unwrap_or(0.0));
            }
        }
    }

    /// Restores the discrete state written by [`Chain::write_state`] of a chain of the same
    /// configuration (the kind of end and whether metabolics are on must match).
    pub fn read_state(&mut self, r: &mut crate::snapshot::Reader<'_>) -> Result<()> {
        use crate::snapshot::corrupt;
        let u = r.f64("excitation")?;
        if !(0.0..=1.0).contains(&u) {
            return Err(corrupt(format!("excitation {u} outside [0, 1]")));
        }
        let tag = r.u8("end motion")?;
        let motion = match tag {
            0 => None,
            1 => Some(Motion::Constant(r.f64("motion")?)),
            2 => Some(Motion::Sinusoid {
                mean: r.f64("motion")?,
                amplitude: r.f64("motion")?,
                frequency: r.f64("motion")?,
                t_short: r.f64("motion")?,
            }),
            3 => {
                let t0 = r.f64("motion")?;
                let mut c = [0.0; 4];
                for v in c.iter_mut() {
                    *v = r.f64("motion")?;
                }
                Some(Motion::Polynomial { t0, c })
            }
            t => return Err(corrupt(format!("unknown end-motion tag {t}"))),
        };
        match (&mut self.end, motion) {
            (EndCondition::Load(_), None) => {}
            (EndCondition::Prescribed(m), Some(new)) => *m = new,
            _ => {
                return Err(corrupt(
                    "the snapshot's kind of end (load / prescribed) differs from this model's"
                        .into(),
                ))
            }
        }
        self.u = u;
        self.hist = HistoryState {
            active: r.bool("history")?,
            enhanced: r.bool("history")?,
            residual: r.bool("history")?,
            l_e: r.f64("history")?,
            a_hold: r.f64("history")?,
            u_max: r.f64("history")?,
        };
        let has_metab = r.bool("metabolics flag")?;
        if has_metab != self.metab.is_some() {
            return Err(corrupt(
                "the snapshot's metabolic bookkeeping (on / off) differs from this model's".into(),
            ));
        }
        if let Some(m) = self.metab.as_mut() {
            for c in [&mut m.stim, &mut m.reset] {
                c.above = r.bool("onset clock")?;
                let has = r.bool("onset clock")?;
                let t0 = r.f64("onset clock")?;
                c.onset = has.then_some(t0);
            }
        }
        Ok(())
    }

    /// Record the activation at an interval end (keeps `a_max` the running maximum).
    pub fn note_activation(&mut self, a: f64) {
        if self.hist.active {
            self.hist.a_hold = self.hist.a_hold.max(a);
        }
    }

    /// History forces at activation `a`, `W_c`, muscle length `l`.
    #[inline]
    fn history_force(&self, a: f64, wc: f64, l: f64) -> HistoryForce {
        let h = &self.hist;
        let mut r = HistoryForce::default();
        let (amax, damax) = if h.active && a > h.a_hold {
            (a, 1.0)
        } else {
            (h.a_hold, 0.0)
        };
        let l0 = self.derived.l0;
        if h.active && wc > 0.0 {
            r.fd = -C_FD * amax * wc / l0;
            r.df_dwc = -C_FD * amax / l0;
            r.df_da += -C_FD * damax * wc / l0;
        }
        if h.enhanced && (h.active || h.residual) && l > h.l_e {
            let f = if h.active { 1.0 } else { 0.5 };
            let k = f * self.derived.f0 * enhancement_modulus(h.l_e / l0) / h.l_e;
            r.fe = amax * k * (l - h.l_e);
            r.df_dl = amax * k;
            r.df_da += damax * k * (l - h.l_e);
        }
        r
    }

    /// Set the excitation (validated: finite, in [0, 1]).
    pub fn set_excitation(&mut self, u: f64) -> Result<()> {
        if !(0.0..=1.0).contains(&u) {
            return Err(Error::InvalidInput {
                name: "excitation".into(),
                value: u,
                allowed: "must be finite and in [0, 1]".into(),
            });
        }
        self.u = u;
        self.hist.u_max = self.hist.u_max.max(u);
        Ok(())
    }

    /// Replace the prescribed motion (error if the end is load-coupled).
    pub fn set_motion(&mut self, motion: Motion) -> Result<()> {
        match &mut self.end {
            EndCondition::Prescribed(m) => {
                *m = motion;
                Ok(())
            }
            EndCondition::Load(_) => Err(Error::Simulation(
                "the end is coupled to the oscillator load; its motion cannot be prescribed".into(),
            )),
        }
    }

    /// Number of free point masses (mechanical degrees of freedom).
    pub fn n_free(&self) -> usize {
        match self.end {
            EndCondition::Prescribed(_) if self.tendon.is_none() => {
                self.params.n_masses.saturating_sub(1)
            }
            _ => self.n_seg,
        }
    }

    /// Number of state components.
    pub fn n_state(&self) -> usize {
        self.h0() + 2 * self.n_free()
    }

    /// A consistent initial state at time `t0`: activation `a0`; for a prescribed end the
    /// masses evenly spaced up to `X(t0)` with velocities varying linearly to `X'(t0)`; for the
    /// load, at rest at the passive equilibrium `k (x0 - l) = F0 F_P(l / l0)`; with a tendon,
    /// the end mass at the passive equilibrium `F_T(X - l) = F0 F_P(l / l0)`.
    pub fn initial_state(&self, t0: f64, a0: f64) -> Vec<f64> {
        let mut y = vec![0.0; self.n_state()];
        y[0] = a0;
        let n = self.n_seg;
        let h0 = self.h0();
        let (xn, vn) = match self.end {
            EndCondition::Prescribed(m) => {
                let (x, v, _) = m.eval(t0);
                match &self.tendon {
                    Some(td) => (self.tendon_equilibrium(td, x), v),
                    None => (x, v),
                }
            }
            EndCondition::Load(load) => (self.passive_equilibrium(&load), 0.0),
        };
        for j in 1..=self.n_free() {
            let f = j as f64 / n as f64;
            y[h0 + 2 * j - 2] = f * xn;
            y[h0 + 2 * j - 1] = f * vn;
        }
        y
    }

    /// Muscle length at which the unloaded passive muscle balances the spring.
    pub fn passive_equilibrium(&self, load: &Load) -> f64 {
        let l0 = self.derived.l0;
        let f0 = self.derived.f0;
        let r = |l: f64| {
            load.stiffness * (load.rest_length - l)
                - f0 * self.curves.passive_force_length.value(l / l0)
        };
        // r decreases in l; bracket between 0 and x0 (r(x0) <= 0, r(0) = k x0 > 0).
        bisect_decreasing(r, 0.0, load.rest_length)
    }

    /// Muscle length at which the passive muscle balances the tendon at MTU length `l_mtu`.
    fn tendon_equilibrium(&self, td: &Tendon, l_mtu: f64) -> f64 {
        let l0 = self.derived.l0;
        let f0 = self.derived.f0;
        let r = |l: f64| {
            td.eval(&self.curves, l_mtu - l).force
                - f0 * self.curves.passive_force_length.value(l / l0)
        };
        // r decreases in l: r(0) = F_T(l_mtu) >= 0, r(l_mtu) = -F0 F_P <= 0.
        bisect_decreasing(r, 0.0, l_mtu.max(0.0))
    }

    /// Scale of each state component for the steady-state periodicity test
    /// ([`crate::analysis::CycleOptions::periodic_tol`]): activation 1, `W_c` `F0 l0`,
    /// positions `l0 / N` and velocities `l0 edot0 / N` (one segment's length and speed).
    pub fn periodicity_scales(&self) -> Vec<f64> {
        let n = self.n_state();
        let mut s = vec![0.0; n + self.n_quad()];
        self.scales(&mut s);
        s.truncate(n);
        let per_segment = self.n_seg as f64;
        for v in s[self.h0()..].iter_mut() {
            *v /= per_segment;
        }
        s
    }

    /// Positions and velocities of nodes `0..=N` (node 0 fixed) and the prescribed end's
    /// `(X, X', X'')` if prescribed (the MTU end with a tendon, node N without).
    #[inline(always)]
    fn nodes(&self, t: f64, y: &[f64], x: &mut [f64], v: &mut [f64]) -> Option<(f64, f64, f64)> {
        x[0] = 0.0;
        v[0] = 0.0;
        let h0 = self.h0();
        for j in 1..=self.n_free() {
            x[j] = y[h0 + 2 * j - 2];
            v[j] = y[h0 + 2 * j - 1];
        }
        match self.end {
            EndCondition::Prescribed(m) => {
                let (xe, ve, ae) = m.eval(t);
                if self.tendon.is_none() {
                    x[self.n_seg] = xe;
                    v[self.n_seg] = ve;
                }
                Some((xe, ve, ae))
            }
            EndCondition::Load(_) => None,
        }
    }

    /// Evaluate every segment (and the tendon); returns what [`EndState`] describes.
    #[inline]
    fn forces(
        &self,
        t: f64,
        y: &[f64],
        x: &mut [f64],
        v: &mut [f64],
        fs: &mut [SegmentForce],
    ) -> EndState {
        self.forces_parts(t, y, x, v, fs, true)
    }

    /// [`Chain::forces`], with the segments' partial derivatives only if `slopes` (a
    /// right-hand side without metabolics needs none, and skips the curves' slopes).
    #[inline(always)]
    fn forces_parts(
        &self,
        t: f64,
        y: &[f64],
        x: &mut [f64],
        v: &mut [f64],
        fs: &mut [SegmentForce],
        slopes: bool,
    ) -> EndState {
        let a = y[0];
        let prescribed = self.nodes(t, y, x, v);
        for j in 1..=self.n_seg {
            fs[j - 1] =
                self.seg
                    .eval_parts(&self.curves, a, x[j] - x[j - 1], v[j] - v[j - 1], slopes);
        }
        let n = self.n_seg;
        let mut hist = HistoryForce::default();
        if self.history {
            // Massless model: one segment, its length is the muscle length.
            hist = self.history_force(a, y[1], x[n]);
            let f = &mut fs[n - 1];
            f.force += hist.fe + hist.fd;
            f.df_dl += hist.df_dl;
            f.df_da += hist.df_da;
        }
        let f_n = fs[n - 1].force;
        let m_n = self.node_mass[n - 1];
        match self.end {
            EndCondition::Load(load) => {
                let m = load.mass + m_n;
                let acc =
                    (load.stiffness * (load.rest_length - x[n]) - load.damping * v[n] - f_n) / m;
                EndState {
                    acc_n: acc,
                    pos: x[n],
                    vel: v[n],
                    acc,
                    force: f_n + m_n * acc,
                    tendon: TendonForce::default(),
                    hist,
                }
            }
            // `nodes` evaluated the prescribed motion (always `Some` for this end).
            EndCondition::Prescribed(_) => {
                let (xe, ve, ae) = prescribed.unwrap_or_default();
                match &self.tendon {
                    Some(td) => {
                        let tf = td.eval(&self.curves, xe - x[n]);
                        EndState {
                            acc_n: (tf.force - f_n) / m_n,
                            pos: xe,
                            vel: ve,
                            acc: ae,
                            force: tf.force,
                            tendon: tf,
                            hist,
                        }
                    }
                    None => EndState {
                        acc_n: ae,
                        pos: xe,
                        vel: ve,
                        acc: ae,
                        force: f_n + m_n * ae,
                        tendon: TendonForce::default(),
                        hist,
                    },
                }
            }
        }
    }

    /// The right-hand side of the massless root model on the load without history element
    /// or metabolics (`y = (a, l, l')`): what [`StiffSystem::rhs`] computes for that case,
    /// without the scratch arrays and loops of the general chain (a third of the cost of
    /// one right-hand side). `tests/curves.rs` checks it against the general path.
    #[inline]
    fn rhs_root_load(&self, load: &Load, y: &[f64], dy: &mut [f64], g: Option<&mut [f64]>) {
        let (a, l, v) = (y[0], y[1], y[2]);
        let f = self.seg.force(&self.curves, a, l, v);
        let m_n = self.node_mass[0];
        let acc = (load.stiffness * (load.rest_length - l) - load.damping * v - f.force)
            / (load.mass + m_n);
        dy[0] = self.act.rate(self.u, a);
        dy[1] = v;
        dy[2] = acc;
        if let Some(g) = g {
            g[quad::FE_WORK] = 0.0;
            g[quad::FD_WORK] = 0.0;
            g[quad::W_CE] = -f.f_ce * v;
            g[quad::W_END] = -(f.force + m_n * acc) * v;
            g[quad::DISSIPATED] = f.f_damp * v;
        }
    }

    /// Runs `f` with scratch arrays for node positions, velocities (`N + 1`) and segment
    /// forces (`N`): on the stack in size tiers (zeroing a 65-entry array of segment forces
    /// at every right-hand side cost the 16-mass chain a fifth of its instructions), on the
    /// heap beyond 64 segments.
    #[inline]
    fn with_scratch<R>(
        &self,
        f: impl FnOnce(&mut [f64], &mut [f64], &mut [SegmentForce]) -> R,
    ) -> R {
        /// One stack tier: arrays of `K` entries.
        #[inline(always)]
        fn tier<const K: usize, R>(
            n: usize,
            f: impl FnOnce(&mut [f64], &mut [f64], &mut [SegmentForce]) -> R,
        ) -> R {
            let mut x = [0.0; K];
            let mut v = [0.0; K];
            let mut fs = [SegmentForce::default(); K];
            f(&mut x[..=n], &mut v[..=n], &mut fs[..n])
        }
        let n = self.n_seg;
        match n {
            // The root model: one segment.
            0..=1 => tier::<2, R>(n, f),
            2..=4 => tier::<5, R>(n, f),
            5..=16 => tier::<17, R>(n, f),
            17..=32 => tier::<33, R>(n, f),
            33..=64 => tier::<65, R>(n, f),
            _ => {
                let mut x = vec![0.0; n + 1];
                let mut v = vec![0.0; n + 1];
                let mut fs = vec![SegmentForce::default(); n];
                f(&mut x, &mut v, &mut fs)
            }
        }
    }

    /// Observe the state `y` (with quadratures `q`) at time `t`.
    pub fn observe(&self, t: f64, y: &[f64], q: &[f64]) -> Observation {
        self.with_scratch(|x, v, fs| {
            let end = self.forces(t, y, x, v, fs);
            let n = self.n_seg;
            let mut kinetic = 0.0;
            let mut elastic = 0.0;
            let mut fa = 0.0;
            for j in 1..=n {
                kinetic += 0.5 * self.node_mass[j - 1] * v[j] * v[j];
                elastic += self.seg.elastic_energy(&self.curves, x[j] - x[j - 1]);
                fa += fs[j - 1].fa;
            }
            let (tendon_length, tendon_energy) = match &self.tendon {
                Some(td) => {
                    let lt = end.pos - x[n];
                    (lt, td.elastic_energy(&self.curves, lt))
                }
                None => (0.0, 0.0),
            };
            let f_n = fs[n - 1].force;
            Observation {
                t,
                activation: y[0],
                excitation: self.u,
                force: end.force,
                segment_force: f_n,
                length: end.pos,
                velocity: end.vel,
                acceleration: end.acc,
                muscle_length: x[n],
                muscle_velocity: v[n],
                tendon_length,
                kinetic,
                elastic: elastic + tendon_energy,
                tendon_energy,
                ce_work: q[quad::W_CE],
                work: q[quad::W_END],
                dissipated: q[quad::DISSIPATED],
                force_enhancement: end.hist.fe,
                force_depression: end.hist.fd,
                active_work: if self.history { y[1] } else { 0.0 },
                fe_work: q[quad::FE_WORK],
                fd_work: q[quad::FD_WORK],
                fa: fa / n as f64,
                fv: fs[n - 1].fv,
            }
        })
    }

    /// Node positions `x_0..x_N` and velocities (for probes and plots).
    pub fn node_kinematics(&self, t: f64, y: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let n = self.n_seg;
        let mut x = vec![0.0; n + 1];
        let mut v = vec![0.0; n + 1];
        self.nodes(t, y, &mut x, &mut v);
        (x, v)
    }

    /// Accelerations of nodes `1..=N` (index `j - 1`) at `(t, y)`.
    pub fn node_accelerations(&self, t: f64, y: &[f64]) -> Vec<f64> {
        let mut dy = vec![0.0; y.len()];
        self.rhs(t, y, &mut dy, None);
        let n = self.n_seg;
        let mut acc = vec![0.0; n];
        for j in 1..=self.n_free() {
            acc[j - 1] = dy[self.h0() + 2 * j - 1];
        }
        if let (EndCondition::Prescribed(m), None) = (self.end, &self.tendon) {
            acc[n - 1] = m.eval(t).2;
        }
        acc
    }
}

/// The moving end at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
struct EndState {
    /// Acceleration of node N (the right-hand side of its equation when free).
    acc_n: f64,
    /// Position, velocity and acceleration of the moving end (MTU end with a tendon).
    pos: f64,
    vel: f64,
    acc: f64,
    /// Force on the moving end `F_end` (N).
    force: f64,
    /// Tendon force and stiffness (zero without a tendon).
    tendon: TendonForce,
    /// History-element forces (zero without it).
    hist: HistoryForce,
}

impl StiffSystem for Chain {
    fn n_head(&self) -> usize {
        self.h0()
    }
    fn n_body(&self) -> usize {
        2 * self.n_free()
    }
    fn bandwidths(&self) -> (usize, usize) {
        (3, 2)
    }
    fn n_quad(&self) -> usize {
        quad::N
            + if self.metab.is_some() {
                quad::N_METABOLIC
            } else {
                0
            }
    }

    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64], g: Option<&mut [f64]>) {
        if let EndCondition::Load(load) = &self.end {
            if self.n_seg == 1 && !self.history && self.metab.is_none() {
                return self.rhs_root_load(load, y, dy, g);
            }
        }
        self.with_scratch(|x, v, fs| {
            let end = self.forces_parts(t, y, x, v, fs, self.metab.is_some());
            dy[0] = self.act.rate(self.u, y[0]);
            let n = self.n_seg;
            let nf = self.n_free();
            let h0 = self.h0();
            if self.history {
                dy[1] = if self.hist.active {
                    -fs[n - 1].force * v[n]
                } else {
                    0.0
                };
            }
            for j in 1..=nf {
                dy[h0 + 2 * j - 2] = v[j];
                dy[h0 + 2 * j - 1] = if j < n {
                    (fs[j].force - fs[j - 1].force) / self.node_mass[j - 1]
                } else {
                    end.acc_n
                };
            }
            if let Some(g) = g {
                let mut p_ce = 0.0;
                let mut p_d = 0.0;
                for j in 1..=n {
                    let w = v[j] - v[j - 1];
                    p_ce -= fs[j - 1].f_ce * w;
                    p_d += fs[j - 1].f_damp * w;
                }
                let w_n = v[n] - v[n - 1];
                let (p_fe, p_fd) = (-end.hist.fe * w_n, -end.hist.fd * w_n);
                p_ce += p_fe + p_fd;
                g[quad::FE_WORK] = p_fe;
                g[quad::FD_WORK] = p_fd;
                g[quad::W_CE] = p_ce;
                g[quad::W_END] = -end.force * end.vel;
                g[quad::DISSIPATED] = p_d;
                if self.metab.is_some() {
                    let r = self.metabolic_sum(t, y, dy, x, v, fs, &end);
                    for (k, rk) in r.iter().enumerate() {
                        g[quad::metabolic_energy(k)] = rk.e;
                        g[quad::metabolic_energy_abs(k)] = rk.e_abs;
                    }
                }
            }
        })
    }

    fn jacobian(&self, t: f64, y: &[f64], jac: &mut Jacobian) {
        jac.clear();
        jac.head_diag[0] = self.act.rate_da(self.u);
        let nf = self.n_free();
        if self.history && self.hist.active {
            // W_c' = -F v: keep only the diagonal d/dW_c (head rows, see banded.rs).
            let (x, v) = self.node_kinematics(t, y);
            let n = self.n_seg;
            let hf = self.history_force(y[0], y[1], x[n]);
            jac.head_diag[1] = -hf.df_dwc * v[n];
        }
        if nf == 0 {
            return;
        }
        let nb = 2 * nf;
        self.with_scratch(|x, v, fs| {
            let end = self.forces(t, y, x, v, fs);
            let n = self.n_seg;
            let ix = |j: usize| 2 * (j - 1); // body index of x_j
            for j in 1..=nf {
                let (rx, rv) = (ix(j), ix(j) + 1);
                jac.body.set(rx, rv, 1.0);
                let fj = &fs[j - 1];
                let (m, next, da) = if j < n {
                    let nx = &fs[j];
                    (self.node_mass[j - 1], Some(nx), nx.df_da - fj.df_da)
                } else {
                    let m = match self.end {
                        EndCondition::Load(load) => load.mass + self.node_mass[j - 1],
                        EndCondition::Prescribed(_) => self.node_mass[j - 1], // tendon
                    };
                    (m, None, -fj.df_da)
                };
                // Segment j couples x_{j-1}, v_{j-1} and x_j, v_j.
                if j > 1 {
                    jac.body.set(rv, ix(j - 1), fj.df_dl / m);
                    jac.body.set(rv, ix(j - 1) + 1, fj.df_dv / m);
                }
                let (mut dxx, mut dvv) = (-fj.df_dl, -fj.df_dv);
                if let Some(nx) = next {
                    dxx -= nx.df_dl;
                    dvv -= nx.df_dv;
                    if j < nf {
                        jac.body.set(rv, ix(j + 1), nx.df_dl / m);
                        jac.body.set(rv, ix(j + 1) + 1, nx.df_dv / m);
                    }
                } else if let EndCondition::Load(load) = self.end {
                    dxx -= load.stiffness;
                    dvv -= load.damping;
                } else {
                    // Tendon: F_T(X - x_N), dF_T / dx_N = -k_T.
                    dxx -= end.tendon.stiffness;
                }
                jac.body.set(rv, rx, dxx / m);
                jac.body.set(rv, rv, dvv / m);
                jac.head_cols[rv] = da / m;
                if self.history && j == n {
                    jac.head_cols[nb + rv] = -end.hist.df_dwc / m;
                }
            }
            debug_assert_eq!(jac.head_cols.len(), self.h0() * nb);
        })
    }

    /// Autonomous between input changes unless the end follows a prescribed motion.
    fn is_autonomous(&self) -> bool {
        matches!(self.end, EndCondition::Load(_))
    }

    /// The chain of point masses is stiff (segment time constants down to ~1e-8 s at
    /// s = 1, spec section 5); the massless model is not (25 ms to 1 s), unless a series
    /// tendon adds a fast mode (the stiffness check of [`crate::integrate::Dopri5`] would
    /// catch it, but it is known in advance).
    fn is_stiff(&self) -> bool {
        !self.is_massless() || self.tendon.is_some()
    }

    fn scales(&self, s: &mut [f64]) {
        let l0 = self.derived.l0;
        let vs = l0 * self.params.max_strain_rate;
        s[0] = 1.0;
        let n = self.n_state();
        let h0 = self.h0();
        if self.history {
            s[1] = self.derived.f0 * l0;
        }
        for j in 1..=self.n_free() {
            s[h0 + 2 * j - 2] = l0;
            s[h0 + 2 * j - 1] = vs;
        }
        for v in s[n..].iter_mut() {
            *v = self.derived.f0 * l0;
        }
    }
}

/// Root of a decreasing function `r` on `[lo, hi]` by bisection (to the last bit: 200 halvings).
fn bisect_decreasing(r: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if r(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}
