//! Metabolic cost models (spec section 8; thesis Chapter 6 supplement, eqs. 6.1-6.45,
//! Tables 6.1-6.5).
//!
//! Six published models turn the instantaneous state of a muscle into a heat rate `H` and a
//! metabolic energy rate `E`:
//!
//! | [`CostModel`] | source | function |
//! |---|---|---|
//! | `B04`  | Bhargava et al. 2004        | [`b04`]  |
//! | `H06`  | Houdijk et al. 2006         | [`h06`]  |
//! | `LW05` | Lichtwark & Wilson 2005b    | [`lw05`] |
//! | `MA97` | Minetti & Alexander 1997    | [`ma97`] |
//! | `U03`  | Umberger et al. 2003        | [`u03`]  |
//! | `U10`  | Umberger 2010               | [`u10`]  |
//!
//! Every function is pure (no state, no I/O), never panics, and is defined for `a = 0`,
//! `u = 0`, `v = 0` and `F = 0`. All quantities are SI and whole-muscle (W, N, m, m/s); the
//! mass-specific values of the thesis (`*`, W/kg) divide by the muscle mass `m_m` only
//! ([`Rates::per_kg`], [`rates_per_kg`]).
//!
//! # Common definitions (eqs. 6.3, 6.5, 6.7; spec section 8)
//!
//! ```text
//!   Wdot  = -F v                      mechanical power delivered by the muscle (W)
//!   E     = H + Wdot                  metabolic energy rate (B04, H06, LW05, U03)
//!   E_abs = H + |Wdot|                the "abs" variant (eq. 6.7)
//!   X*    = X / m_m                   mass-specific value (W/kg)
//! ```
//!
//! `v = dl/dt` is negative while shortening, so `Wdot > 0` while shortening under tension
//! and `Wdot < 0` while lengthening. **Spec over thesis:** the converted eq. 6.5 reads
//! `Wdot* = F v / m_m`; with the thesis's own sign convention (shortening negative) that
//! would make positive work negative, so the spec's `Wdot = -F v` is used.
//!
//! MA97 and U10 give `E` directly and their `E_abs = E` (thesis Figs. 6.10-6.12: "for MA97
//! and U10, E_met is equivalent to E_met,abs"). U10 drops `Wdot` from `E` while lengthening
//! (eq. 6.44). The [`Rates::wdot`] field always reports the mechanical power `-F v`, also for
//! U10 while lengthening, so that `W* = \int Wdot* dt` (eq. 6.6) is model independent.
//!
//! MA97 has no heat equation; its [`Rates::heat`] is the *implied* heat `H = E - Wdot`, so
//! that `E = H + Wdot` holds for every model (this is a bookkeeping choice of this crate,
//! not a thesis equation).
//!
//! # Variants (OpenSim clamps, [`MetabolicOptions`])
//!
//! The thesis applies no clamps; the default [`MetabolicOptions`] reproduces it. OpenSim's
//! `Bhargava2004MuscleMetabolicsProbe` and `Umberger2010MuscleMetabolicsProbe` offer two
//! clamps, reproduced here as opt-in options (see [`MetabolicOptions`] for their exact
//! semantics and order). They apply to the heat-based models B04, H06, LW05, U03 and U10;
//! MA97 has no heat term and ignores both.
//!
//! # Inputs the caller must supply
//!
//! The models need quantities that live in other modules (curves, activation, chain), so
//! [`MuscleState`] is plain data: activation `a`, excitation `u`, length `l`, velocity `v`,
//! force `F`, the normalised active force-length value `F_A(l^)`, the normalised
//! force-velocity value `F_V(v^)`, the force rate `dF/dt`, and two clocks, `t_stim` (B04)
//! and `t_reset` (LW05). [`OnsetClock`] is a small helper that produces the clocks from a
//! sampled excitation.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::{Error, Result};

// ---------------------------------------------------------------------------------------
// Inputs
// ---------------------------------------------------------------------------------------

/// Fibre type of a (pure) muscle: selects every fibre-type dependent constant of the six
/// models (the thesis uses entirely fast or entirely slow muscles).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FibreType {
    /// Fast-twitch fibres (thesis: `edot0 = 10 1/s`, `tau_act = 0.025 s`).
    Fast,
    /// Slow-twitch fibres (thesis: `edot0 = 5 1/s`, `tau_act = 0.045 s`).
    Slow,
}

/// Constant properties of the muscle that the cost models need.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MuscleProps {
    /// Optimal length `l0` (m).
    pub l0: f64,
    /// Maximum isometric force `F0` (N).
    pub f0: f64,
    /// Muscle mass `m_m` (kg): the only mass that mass-specific values divide by (never the
    /// oscillator mass or an added mass).
    pub mass: f64,
    /// Maximum strain rate `edot0` (1/s), i.e. the maximum shortening velocity in `l0/s`
    /// (the thesis's `v_0`, Table 6.1). Used by LW05 and MA97; U03/U10 use their own fixed
    /// `v0,slow = 5`, `v0,fast = 10` (eqs. 6.41-6.42).
    pub edot0: f64,
    /// Fibre type.
    pub fibre: FibreType,
}

impl MuscleProps {
    /// Checks that `l0`, `f0`, `mass` and `edot0` are finite and strictly positive.
    ///
    /// The rate functions do not call this (they never fail); with invalid properties they
    /// may return non-finite numbers, but never panic.
    pub fn validate(&self) -> Result<()> {
        for (field, value) in [
            ("optimal_length", self.l0),
            ("max_isometric_force", self.f0),
            ("muscle_mass", self.mass),
            ("max_strain_rate", self.edot0),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::param(field, value, "must be finite and > 0"));
            }
        }
        Ok(())
    }
}

/// Instantaneous state of the muscle, as plain data (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MuscleState {
    /// Activation `a` (the thesis's `a^`), 0..1.
    pub a: f64,
    /// Excitation `u`, 0..1 (already scaled by `u_max`).
    pub u: f64,
    /// Muscle (contractile) length `l` (m); `l^ = l / l0`.
    pub l: f64,
    /// Muscle velocity `v = dl/dt` (m/s), **negative while shortening**.
    pub v: f64,
    /// Muscle force `F` (N), tension positive; `F^ = F / F0`. It is the force whose power
    /// `-F v` is the mechanical power `Wdot`.
    pub force: f64,
    /// Normalised active force-length value `F_A(l^)` (dimensionless, 1 at `l0`).
    pub f_a: f64,
    /// Normalised force-velocity value `F_V(v^)` (dimensionless, 1 when isometric, > 1 while
    /// lengthening). Only LW05 uses it (lengthening branch of eq. 6.24).
    pub f_v: f64,
    /// Force rate `dF/dt` (N/s). Only LW05 uses it (thermoelastic heat, eq. 6.28).
    pub dforce_dt: f64,
    /// `t_stim` (s): time since the excitation `u` rose above 0.1 (B04, eq. 6.12; Table 6.2
    /// "time since u was above 10 %"). Negative values are treated as 0.
    pub t_stim: f64,
    /// `t_reset` (s): time since this cycle's activation onset (LW05, eq. 6.26; Table 6.4
    /// "time relative to the start of activation each cycle"). Negative values are treated
    /// as 0.
    pub t_reset: f64,
}

impl MuscleState {
    /// Mechanical power delivered by the muscle, `Wdot = -F v` (W).
    pub fn mechanical_power(&self) -> f64 {
        -self.force * self.v
    }
}

/// Mechanical power `Wdot = -F v` (W) of a state (positive while shortening under tension).
pub fn mechanical_power(state: &MuscleState) -> f64 {
    state.mechanical_power()
}

// ---------------------------------------------------------------------------------------
// Model selection, options, outputs
// ---------------------------------------------------------------------------------------

/// The six metabolic cost models of Chapter 6.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CostModel {
    /// Bhargava et al. (2004), [`b04`].
    B04,
    /// Houdijk et al. (2006), adapted to activation as in the thesis, [`h06`].
    H06,
    /// Lichtwark & Wilson (2005b), [`lw05`].
    LW05,
    /// Minetti & Alexander (1997), [`ma97`].
    MA97,
    /// Umberger et al. (2003), [`u03`].
    U03,
    /// Umberger (2010), [`u10`].
    U10,
}

impl CostModel {
    /// All six models, in the thesis's order (also the order of the FMU outputs).
    pub const ALL: [CostModel; 6] = [
        CostModel::B04,
        CostModel::H06,
        CostModel::LW05,
        CostModel::MA97,
        CostModel::U03,
        CostModel::U10,
    ];

    /// Lower-case name, as used in FMU variable names (`heat_rate_<m>`, spec section 11)
    /// and in configuration files: `"b04"`, `"h06"`, `"lw05"`, `"ma97"`, `"u03"`, `"u10"`.
    pub fn name(self) -> &'static str {
        match self {
            CostModel::B04 => "b04",
            CostModel::H06 => "h06",
            CostModel::LW05 => "lw05",
            CostModel::MA97 => "ma97",
            CostModel::U03 => "u03",
            CostModel::U10 => "u10",
        }
    }

    /// Literature reference of the model.
    pub fn reference(self) -> &'static str {
        match self {
            CostModel::B04 => "Bhargava et al. (2004)",
            CostModel::H06 => "Houdijk et al. (2006)",
            CostModel::LW05 => "Lichtwark & Wilson (2005b)",
            CostModel::MA97 => "Minetti & Alexander (1997)",
            CostModel::U03 => "Umberger et al. (2003)",
            CostModel::U10 => "Umberger (2010)",
        }
    }

    /// `true` for MA97 and U10, which give `E` directly; for them `E_abs = E`.
    pub fn gives_e_directly(self) -> bool {
        matches!(self, CostModel::MA97 | CostModel::U10)
    }
}

impl fmt::Display for CostModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for CostModel {
    type Err = Error;

    /// Parses a model name, ASCII case-insensitively and ignoring surrounding whitespace
    /// (`"b04"`, `"B04"`, ...). Anything else is an [`Error::InvalidParameter`] on the field
    /// `cost_model`.
    fn from_str(s: &str) -> Result<Self> {
        let t = s.trim();
        CostModel::ALL
            .into_iter()
            .find(|m| m.name().eq_ignore_ascii_case(t))
            .ok_or_else(|| {
                Error::param(
                    "cost_model",
                    format!("{s:?}"),
                    "one of b04, h06, lw05, ma97, u03, u10",
                )
            })
    }
}

/// Opt-in OpenSim-style clamps. The default (both `false`) is the thesis's variant.
///
/// Both follow OpenSim's `Bhargava2004MuscleMetabolicsProbe` and
/// `Umberger2010MuscleMetabolicsProbe` (`computeProbeInputs` in opensim-core; checked in its
/// source, since the property descriptions of the OpenSim API docs only say "Specify whether
/// the total power for each muscle must remain positive" for `forbid_negative_total_power`
/// and that the total heat rate is "clamped to a minimum value of 1.0 W/kg" for
/// `enforce_minimum_heat_rate_per_muscle`). OpenSim applies them in this order, and so does
/// this crate:
///
/// 1. `no_negative_power` (OpenSim `forbid_negative_total_power`): with `Wdot_E` the work
///    rate that enters `E` (`Wdot`, or 0 for U10 while lengthening), if
///    `H + Wdot_E < 0` the heat is raised to `H = -Wdot_E`, so that `E = 0`. OpenSim adds
///    the deficit to the shortening heat; only the total heat is reported here, so that
///    is the same thing. It does **not** remove negative work from `Wdot` (OpenSim's
///    separate `include_negative_mechanical_work = false` does that; U10 does it by
///    definition, eq. 6.44).
/// 2. `heat_floor_1w_per_kg` (OpenSim `enforce_minimum_heat_rate_per_muscle`, after
///    Umberger et al. 2003, p. 104): `H = max(H, 1 W/kg * m_m)`.
///
/// Then `E = H + Wdot_E` and `E_abs = H + |Wdot|` (`E_abs = E` for U10). Both clamps apply
/// to B04, H06, LW05, U03 and U10; MA97 ignores them. Note that OpenSim differs in more
/// than these clamps (its property descriptions give both clamps as on by default; its
/// probes use a whole-body basal rate instead of the seed's `0.0225 m_m` for B04 — both
/// add the basal rate after the clamps; OpenSim 4.6's B04 activation heat uses a decay
/// function of 1 instead of `phi`, and its work rate uses the active fibre force only;
/// its U10 takes the fibre speeds from the muscle's maximum contraction velocity with
/// `v0,slow = Vmax / 2.5` (the thesis's ratio is 2) and caps the slow shortening heat at
/// 100 W/kg): a cross-check against OpenSim must configure both sides to the same variant
/// (spec section 8; `docs/validation.md` lists the exact bridges).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MetabolicOptions {
    /// Clamp the total heat rate to at least 1 W per kg of muscle.
    pub heat_floor_1w_per_kg: bool,
    /// Raise the heat rate where needed so that `E = H + Wdot_E >= 0`.
    pub no_negative_power: bool,
}

/// Output of a cost model at one instant (whole muscle, W).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Rates {
    /// Total heat rate `H` (W). For MA97, the implied heat `E - Wdot`.
    pub heat: f64,
    /// Mechanical power `Wdot = -F v` (W), always the full power (also for U10 while
    /// lengthening, where it does not enter `E`).
    pub wdot: f64,
    /// Metabolic energy rate `E` (W).
    pub e: f64,
    /// Metabolic energy rate with `|Wdot|`, `E_abs` (W); equal to `e` for MA97 and U10.
    pub e_abs: f64,
}

impl Rates {
    /// Mass-specific rates (W/kg): every field divided by the muscle mass `m_m` (eq. 6.4,
    /// 6.5, 6.31).
    pub fn per_kg(&self, muscle_mass: f64) -> Rates {
        Rates {
            heat: self.heat / muscle_mass,
            wdot: self.wdot / muscle_mass,
            e: self.e / muscle_mass,
            e_abs: self.e_abs / muscle_mass,
        }
    }
}

/// Rates (W) of `model` at `state`: dispatches to [`b04`], [`h06`], [`lw05`], [`ma97`],
/// [`u03`] or [`u10`].
pub fn rates(
    model: CostModel,
    props: &MuscleProps,
    state: &MuscleState,
    opts: &MetabolicOptions,
) -> Rates {
    match model {
        CostModel::B04 => b04(props, state, opts),
        CostModel::H06 => h06(props, state, opts),
        CostModel::LW05 => lw05(props, state, opts),
        CostModel::MA97 => ma97(props, state, opts),
        CostModel::U03 => u03(props, state, opts),
        CostModel::U10 => u10(props, state, opts),
    }
}

/// Mass-specific rates (W/kg) of `model` at `state`: [`rates`] divided by `m_m`.
pub fn rates_per_kg(
    model: CostModel,
    props: &MuscleProps,
    state: &MuscleState,
    opts: &MetabolicOptions,
) -> Rates {
    rates(model, props, state, opts).per_kg(props.mass)
}

/// Rates of all six models, in [`CostModel::ALL`] order.
pub fn all_rates(
    props: &MuscleProps,
    state: &MuscleState,
    opts: &MetabolicOptions,
) -> [(CostModel, Rates); 6] {
    CostModel::ALL.map(|m| (m, rates(m, props, state, opts)))
}

/// Assembles [`Rates`] for a heat-based model from its raw heat rate `heat`, applying the
/// options in OpenSim's order (see [`MetabolicOptions`]).
///
/// `work_in_e` says whether `Wdot` enters `E` (false only for U10 while lengthening);
/// `abs_equals_e` selects `E_abs = E` (U10) instead of `E_abs = H + |Wdot|`.
fn assemble(
    heat: f64,
    wdot: f64,
    work_in_e: bool,
    abs_equals_e: bool,
    muscle_mass: f64,
    opts: &MetabolicOptions,
) -> Rates {
    let wdot_e = if work_in_e { wdot } else { 0.0 };
    let mut h = heat;
    if opts.no_negative_power && h + wdot_e < 0.0 {
        h = -wdot_e;
    }
    if opts.heat_floor_1w_per_kg {
        h = h.max(HEAT_FLOOR_W_PER_KG * muscle_mass);
    }
    let e = h + wdot_e;
    let e_abs = if abs_equals_e { e } else { h + wdot.abs() };
    Rates {
        heat: h,
        wdot,
        e,
        e_abs,
    }
}

/// The OpenSim heat-rate floor, 1 W per kg of muscle.
pub const HEAT_FLOOR_W_PER_KG: f64 = 1.0;

/// Excitation threshold of B04's `t_stim` (Table 6.2: "time since u was above 10 %").
pub const B04_STIM_THRESHOLD: f64 = 0.1;

// ---------------------------------------------------------------------------------------
// B04
// ---------------------------------------------------------------------------------------

/// Fibre-type constants of B04 (thesis text after Table 6.2, human values of Bhargava et
/// al. 2004).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct B04Params {
    /// Activation heat rate constant `A_fast` / `A_slow` (W/kg): 133 fast, 40 slow.
    pub activation_constant: f64,
    /// Maintenance heat rate constant `M_fast` / `M_slow` (W/kg): 111 fast, 74 slow.
    pub maintenance_constant: f64,
    /// Decay time constant `tau_phi` (s): 0.025 fast, 0.045 slow.
    pub tau_phi: f64,
}

impl B04Params {
    /// Constants of a pure fast or pure slow muscle.
    pub fn new(fibre: FibreType) -> Self {
        match fibre {
            FibreType::Fast => B04Params {
                activation_constant: 133.0,
                maintenance_constant: 111.0,
                tau_phi: 0.025,
            },
            FibreType::Slow => B04Params {
                activation_constant: 40.0,
                maintenance_constant: 74.0,
                tau_phi: 0.045,
            },
        }
    }
}

/// B04 length dependence of the maintenance heat, eq. 6.14:
///
/// ```text
///   L(l^) = 0.5            l^ < 0.5
///           l^             0.5 <= l^ < 1
///           -2 l^ + 3      1 <= l^ < 1.5
///           0              l^ >= 1.5
/// ```
///
/// (A NaN `l^` gives 0.)
pub fn b04_length_dependence(l_norm: f64) -> f64 {
    if l_norm < 0.5 {
        0.5
    } else if l_norm < 1.0 {
        l_norm
    } else if l_norm < 1.5 {
        -2.0 * l_norm + 3.0
    } else {
        0.0
    }
}

/// Bhargava et al. (2004), eqs. 6.10-6.17 with the spec's corrections.
///
/// ```text
///   H       = H_act + H_maint + H_short + H_basal                         (6.10)
///   H_act   = phi m_m (f_fast A_fast u_fast + f_slow A_slow u_slow)       (6.11)
///   phi     = 0.06 + exp(-t_stim u / tau_phi)                             (6.12)
///   H_maint = L(l^) m_m (f_fast M_fast u_fast + f_slow M_slow u_slow)     (6.13, 6.14)
///   H_short = -alpha v                                                    (6.15)
///   alpha   = 0.16 F0 a F_A + 0.18 F     v <= 0                           (6.16)
///             0.157 F                    v >  0
///   H_basal = 0.0225 m_m                                                  (6.17)
///   E = H + Wdot,  E_abs = H + |Wdot|,  Wdot = -F v
/// ```
///
/// Pure fibre types: fast `f_fast = 1, u_fast = u`, slow `f_slow = 1, u_slow = u`
/// (constants in [`B04Params`]). `t_stim` is [`MuscleState::t_stim`] (clamped at 0).
///
/// **Spec over thesis:** the converted eq. 6.16 reads `0.16 (F_A a) + 0.18 F`, mixing a
/// dimensionless and a force term; the spec (and OpenSim, which uses
/// `F_iso = a F_A F0`) multiplies the first term by `F0`. The basal rate is the seed's
/// `0.0225 m_m`, not OpenSim's whole-body basal rate; it is added after the optional
/// clamps of [`MetabolicOptions`] (which act on `H_act + H_maint + H_short`), as OpenSim
/// adds its basal rate outside its per-muscle clamps. While lengthening `H_short < 0`
/// (Bhargava's original sign), so the total heat can be negative there.
pub fn b04(props: &MuscleProps, state: &MuscleState, opts: &MetabolicOptions) -> Rates {
    let p = B04Params::new(props.fibre);
    let m_m = props.mass;
    let u = state.u;
    let t_stim = state.t_stim.max(0.0);
    let phi = 0.06 + (-t_stim * u / p.tau_phi).exp();
    let h_act = phi * m_m * p.activation_constant * u;
    let l_norm = state.l / props.l0;
    let h_maint = b04_length_dependence(l_norm) * m_m * p.maintenance_constant * u;
    let alpha = if state.v <= 0.0 {
        0.16 * props.f0 * state.a * state.f_a + 0.18 * state.force
    } else {
        0.157 * state.force
    };
    let h_short = -alpha * state.v;
    let h_basal = 0.0225 * m_m;
    // The clamps act on the muscle's own heat; the basal rate is added after them (as
    // OpenSim adds its basal rate outside the per-muscle clamps).
    let mut r = assemble(
        h_act + h_maint + h_short,
        state.mechanical_power(),
        true,
        false,
        m_m,
        opts,
    );
    r.heat += h_basal;
    r.e += h_basal;
    r.e_abs += h_basal;
    r
}

// ---------------------------------------------------------------------------------------
// H06
// ---------------------------------------------------------------------------------------

/// Fibre-type constants of H06 (thesis text after eq. 6.22: mouse EDL for fast, soleus for
/// slow; `c` from the thesis's cubic fit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct H06Params {
    /// `gbar + hbar` (W/kg): 150 fast, 24.4 slow.
    pub g_plus_h: f64,
    /// `phi`, the fraction of maintenance heat in the total isometric heat at `l0`:
    /// 0.45 fast, 0.35 slow.
    pub phi: f64,
    /// `abar / F0`, the shortening heat coefficient in units of `F0`: 0.28 fast, 0.16 slow.
    pub abar_per_f0: f64,
    /// `(c1, c2, c3)` of the activation polynomial: fast `(-1.0662, 2.1257, -0.0586)`,
    /// slow `(-0.4920, 1.5307, -0.0191)`.
    pub c: [f64; 3],
}

impl H06Params {
    /// Constants of a pure fast or pure slow muscle.
    pub fn new(fibre: FibreType) -> Self {
        match fibre {
            FibreType::Fast => H06Params {
                g_plus_h: 150.0,
                phi: 0.45,
                abar_per_f0: 0.28,
                c: [-1.0662, 2.1257, -0.0586],
            },
            FibreType::Slow => H06Params {
                g_plus_h: 24.4,
                phi: 0.35,
                abar_per_f0: 0.16,
                c: [-0.4920, 1.5307, -0.0191],
            },
        }
    }

    /// `gbar = phi (gbar + hbar)` (W/kg), eq. 6.20.
    pub fn gbar(&self) -> f64 {
        self.phi * self.g_plus_h
    }
}

/// Houdijk et al. (2006) as adapted by the thesis, eqs. 6.18-6.23.
///
/// ```text
///   H       = H_act + H_maint + H_short                                   (6.18)
///   H_act   = m_m gbar (c1 a^3 + c2 a^2 + c3 a)     a > 0;  0 for a <= 0  (6.19, 6.23)
///   gbar    = phi (gbar + hbar)                                           (6.20)
///   H_maint = m_m a (gbar + hbar) (F_A - phi)                             (6.21)
///   H_short = abar a F_A (-v)     -v > 0 (shortening);  0 otherwise       (6.22)
///   E = H + Wdot,  E_abs = H + |Wdot|
/// ```
///
/// with `abar = 0.28 F0` (fast) or `0.16 F0` (slow), constants in [`H06Params`]. All three
/// terms vanish at `a = 0`.
///
/// **Spec over thesis:** the converted eq. 6.23 is labelled `H_shortening`; it is the
/// activation polynomial of eq. 6.19 (spec: "a typo for activation"). Eq. 6.22 is printed
/// as `-abar a F_A v` for `-v > 0`, which is the same as `abar a F_A (-v)`. Note that the
/// polynomial's `c3 < 0` makes `H_act` slightly negative for very small `a`, and `H_maint`
/// is negative where `F_A < phi`; both are kept as published.
pub fn h06(props: &MuscleProps, state: &MuscleState, opts: &MetabolicOptions) -> Rates {
    let p = H06Params::new(props.fibre);
    let m_m = props.mass;
    let a = state.a;
    let [c1, c2, c3] = p.c;
    let h_act = if a > 0.0 {
        m_m * p.gbar() * (((c1 * a + c2) * a + c3) * a)
    } else {
        0.0
    };
    let h_maint = m_m * a * p.g_plus_h * (state.f_a - p.phi);
    let h_short = if -state.v > 0.0 {
        p.abar_per_f0 * props.f0 * a * state.f_a * (-state.v)
    } else {
        0.0
    };
    let heat = h_act + h_maint + h_short;
    assemble(heat, state.mechanical_power(), true, false, m_m, opts)
}

// ---------------------------------------------------------------------------------------
// LW05
// ---------------------------------------------------------------------------------------

/// LW05's `G`, the curvature `F0 / a_Hill` of Hill's equation (the seed's eq. 6.29 prints
/// the garbled "g = 0"; the spec sets `G = 4`).
pub const LW05_G: f64 = 4.0;

/// Lichtwark & Wilson (2005b), eqs. 6.24-6.29 with the spec's corrections.
///
/// Rates in brackets are in units of `F0 l0` per second; `w = -v` is the shortening speed
/// (positive while shortening), `v0 = edot0` (1/s), `F^ = F / F0`, `G = 4`:
///
/// ```text
///   H_stable = a F_A v0 / G^2                                             (6.25)
///   H_labile = H_stable (0.8 exp(-0.72 t_reset) + 0.175 exp(-0.022 t_reset))  (6.26)
///   H_short  = a F_A (w / l0) / G                                         (6.27)
///   H_thermo = -0.014 (dF/dt) / F0                                        (6.28)
///
///   w >= 0:  H = F0 l0 [H_stable + H_labile + H_short + H_thermo]         (6.24)
///   w <  0:  H = F0 l0 [0.3 H_stable + 0.7 H_stable exp(-8 (F_V F_A - 1)) + F^ (-w / l0)]
///   E = H + Wdot,  E_abs = H + |Wdot|
/// ```
///
/// `t_reset` is [`MuscleState::t_reset`] in seconds (Table 6.4; clamped at 0), `F_V` is
/// [`MuscleState::f_v`].
///
/// **Spec over thesis:** (1) the seed's "g = 0" (eq. 6.29) is `G = 4`; (2) the seed's
/// lengthening branch, `0.3 H_stable + (H_stable e^{-8 F_v F_A}) - 1 + F^ (-v/l0)`, is
/// garbled; the spec's form `0.3 H_stable + 0.7 H_stable exp(-8 (F_V F_A - 1))` is used;
/// (3) its last term is `F^ (-w/l0) = F^ v / l0 >= 0` while lengthening (spec), i.e. the
/// heat includes the work absorbed, `F0 l0 F^ v / l0 = F v = -Wdot`, so that
/// `E = H + Wdot` is the stable-heat part alone; the seed's printed `F^ (-v/l0)` would have
/// the opposite sign. (4) LW's normalised force `P` is replaced by `F^` (the seed says so).
pub fn lw05(props: &MuscleProps, state: &MuscleState, opts: &MetabolicOptions) -> Rates {
    let l0 = props.l0;
    let f0 = props.f0;
    let w = -state.v;
    let t_reset = state.t_reset.max(0.0);
    let h_stable = state.a * state.f_a * props.edot0 / (LW05_G * LW05_G);
    let bracket = if w >= 0.0 {
        let h_labile =
            h_stable * (0.8 * (-0.72 * t_reset).exp() + 0.175 * (-0.022 * t_reset).exp());
        let h_short = state.a * state.f_a * (w / l0) / LW05_G;
        let h_thermo = -0.014 * state.dforce_dt / f0;
        h_stable + h_labile + h_short + h_thermo
    } else {
        let f_norm = state.force / f0;
        0.3 * h_stable
            + 0.7 * h_stable * (-8.0 * (state.f_v * state.f_a - 1.0)).exp()
            + f_norm * (-w / l0)
    };
    let heat = f0 * l0 * bracket;
    assemble(
        heat,
        state.mechanical_power(),
        true,
        false,
        props.mass,
        opts,
    )
}

// ---------------------------------------------------------------------------------------
// MA97
// ---------------------------------------------------------------------------------------

/// Upper limit of MA97's normalised shortening speed `x`: a numerical guard only.
///
/// The denominator `1 - 1.13 x + 12.8 x^2 - 1.64 x^3` has its only real root at
/// `x ≈ 7.726`; the rational function is smooth and positive for every `x <= 5` (any
/// lengthening speed, and shortening up to five times the maximum speed, far beyond what a
/// Hill muscle reaches) and increasing on `0 <= x <= 5`, so capping `x` there changes
/// nothing physical and keeps `E` finite and non-negative (for `a >= 0`) for any input.
pub const MA97_X_MAX: f64 = 5.0;

/// Minetti & Alexander (1997), eqs. 6.30-6.31.
///
/// ```text
///   x = -v / (edot0 l0)          (normalised shortening speed, capped at MA97_X_MAX)
///   E = a F0 edot0 l0 (0.054 + 0.506 x + 2.46 x^2) / (1 - 1.13 x + 12.8 x^2 - 1.64 x^3)
///   E_abs = E,   H = E - Wdot (implied heat, bookkeeping only)
/// ```
///
/// `E` is given directly; the options are ignored (no heat term to clamp). For `a >= 0`,
/// `E >= 0` for every velocity (the numerator has no real root).
pub fn ma97(props: &MuscleProps, state: &MuscleState, _opts: &MetabolicOptions) -> Rates {
    let x = (-state.v / (props.edot0 * props.l0)).min(MA97_X_MAX);
    let num = 0.054 + x * (0.506 + 2.46 * x);
    let den = 1.0 + x * (-1.13 + x * (12.8 - 1.64 * x));
    let e = state.a * props.f0 * props.edot0 * props.l0 * num / den;
    let wdot = state.mechanical_power();
    Rates {
        heat: e - wdot,
        wdot,
        e,
        e_abs: e,
    }
}

// ---------------------------------------------------------------------------------------
// U03 / U10
// ---------------------------------------------------------------------------------------

/// Constants of U03/U10 (eqs. 6.33-6.43, 6.45 and the text after them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UmbergerParams {
    /// `%FT`, percentage of fast fibres: 100 fast, 0 slow.
    pub percent_ft: f64,
    /// `S`, aerobic dependence scaling factor: 1.0 fast, 1.5 slow.
    pub s: f64,
    /// `alpha_S,ST = 100 / v0,slow` (J/kg), `v0,slow = 5 l0/s` (eqs. 6.39, 6.41): 20.
    pub alpha_s_st: f64,
    /// `alpha_S,FT = 153 / v0,fast` (J/kg), `v0,fast = 10 l0/s` (eqs. 6.40, 6.42): 15.3.
    pub alpha_s_ft: f64,
    /// `alpha_L` (J/kg): `4 alpha_S,ST = 80` (U03, eq. 6.43) or `0.3 alpha_S,ST = 6` (U10,
    /// eq. 6.45).
    pub alpha_l: f64,
}

/// `v0,slow` of U03/U10 in `l0/s` (eq. 6.41).
pub const UMBERGER_V0_SLOW: f64 = 5.0;
/// `v0,fast` of U03/U10 in `l0/s` (eq. 6.42).
pub const UMBERGER_V0_FAST: f64 = 10.0;

impl UmbergerParams {
    /// Constants for `fibre`; `u10` selects `alpha_L = 0.3 alpha_S,ST` instead of
    /// `4 alpha_S,ST`.
    pub fn new(fibre: FibreType, u10: bool) -> Self {
        let (percent_ft, s) = match fibre {
            FibreType::Fast => (100.0, 1.0),
            FibreType::Slow => (0.0, 1.5),
        };
        let alpha_s_st = 100.0 / UMBERGER_V0_SLOW;
        let alpha_s_ft = 153.0 / UMBERGER_V0_FAST;
        let alpha_l = if u10 { 0.3 } else { 4.0 } * alpha_s_st;
        UmbergerParams {
            percent_ft,
            s,
            alpha_s_st,
            alpha_s_ft,
            alpha_l,
        }
    }

    /// `H*_act,maint = 1.28 %FT + 25` (W/kg), eq. 6.33: 153 fast, 25 slow.
    pub fn h_act_maint(&self) -> f64 {
        1.28 * self.percent_ft + 25.0
    }
}

/// Mass-specific total heat rate `H*` (W/kg) of U03 or U10, eqs. 6.32-6.43 (6.45 for U10).
///
/// ```text
///   A      = u             u > a                                          (6.36)
///            (u + a) / 2   u <= a
///   A_AM   = A^0.6,  A_S = A^2                                            (6.37, 6.38)
///   H*_AM  = 1.28 %FT + 25                                                (6.33)
///   H*_S   = -alpha_S,ST (v/l0) (1 - %FT/100) - alpha_S,FT (v/l0) (%FT/100)   (6.34)
///   H*_L   = alpha_L (v/l0)                                               (6.35)
///
///   l <= l0, v <= 0:  H* = (H*_AM A_AM + H*_S A_S) S                     (6.32)
///   l <= l0, v >  0:  H* = (H*_AM A_AM + H*_L A) S
///   l >  l0, v <= 0:  H* = ((0.4 + 0.6 F_A) H*_AM A_AM + H*_S F_A A_S) S
///   l >  l0, v >  0:  H* = ((0.4 + 0.6 F_A) H*_AM A_AM + H*_L F_A A) S
/// ```
///
/// **Spec over thesis:** the seed prints eq. 6.36 as `H_total = {u, (u + a)/2}`; it
/// defines `A` (spec). Velocities are in `l0/s` (`v / l0`, spec).
///
/// **Correction beyond the spec's list (flagged):** the seed's eq. 6.34 prints the slow
/// term as `+alpha_S,ST (v/l0) (1 - %FT/100)`, which is negative while shortening (`v < 0`)
/// and would make a slow muscle's shortening heat negative, while its fast term has the
/// opposite sign. Umberger et al. (2003) and OpenSim's implementation have
/// `-alpha v` for both fibre types (both positive while shortening); that form is used.
/// OpenSim's additional 100 W/kg cap on the slow shortening heat is not in the seed and is
/// not applied. `A` is clamped at 0 before the fractional power (a negative `u` would
/// otherwise give NaN).
pub fn umberger_heat_per_kg(props: &MuscleProps, state: &MuscleState, u10: bool) -> f64 {
    let p = UmbergerParams::new(props.fibre, u10);
    let (u, a) = (state.u, state.a);
    let big_a = if u > a { u } else { 0.5 * (u + a) }.max(0.0);
    let a_am = big_a.powf(0.6);
    let a_s = big_a * big_a;
    let h_am = p.h_act_maint();
    let v_rel = state.v / props.l0;
    let ft = p.percent_ft / 100.0;
    let h_s = -p.alpha_s_st * v_rel * (1.0 - ft) - p.alpha_s_ft * v_rel * ft;
    let h_l = p.alpha_l * v_rel;
    let l_norm = state.l / props.l0;
    let f_a = state.f_a;
    let shortening = state.v <= 0.0;
    let h = if l_norm <= 1.0 {
        if shortening {
            h_am * a_am + h_s * a_s
        } else {
            h_am * a_am + h_l * big_a
        }
    } else if shortening {
        (0.4 + 0.6 * f_a) * h_am * a_am + h_s * f_a * a_s
    } else {
        (0.4 + 0.6 * f_a) * h_am * a_am + h_l * f_a * big_a
    };
    h * p.s
}

/// Umberger et al. (2003): `H = m_m H*` with `H*` from [`umberger_heat_per_kg`]
/// (`alpha_L = 4 alpha_S,ST`, eq. 6.43), `E = H + Wdot`, `E_abs = H + |Wdot|`.
pub fn u03(props: &MuscleProps, state: &MuscleState, opts: &MetabolicOptions) -> Rates {
    let heat = props.mass * umberger_heat_per_kg(props, state, false);
    assemble(
        heat,
        state.mechanical_power(),
        true,
        false,
        props.mass,
        opts,
    )
}

/// Umberger (2010), eqs. 6.44-6.45: U03 with `alpha_L = 0.3 alpha_S,ST` and
///
/// ```text
///   E = H + Wdot    v <= 0                                                (6.44)
///       H           v >  0   (no negative work while lengthening)
///   E_abs = E
/// ```
///
/// [`Rates::wdot`] still reports the full `-F v`.
pub fn u10(props: &MuscleProps, state: &MuscleState, opts: &MetabolicOptions) -> Rates {
    let heat = props.mass * umberger_heat_per_kg(props, state, true);
    let work_in_e = state.v <= 0.0;
    assemble(
        heat,
        state.mechanical_power(),
        work_in_e,
        true,
        props.mass,
        opts,
    )
}

// ---------------------------------------------------------------------------------------
// Clocks
// ---------------------------------------------------------------------------------------

/// Time since the last upward crossing of an excitation threshold, for
/// [`MuscleState::t_stim`] (threshold [`B04_STIM_THRESHOLD`] = 0.1) and
/// [`MuscleState::t_reset`] (e.g. threshold 0: the onset of each cycle's excitation).
///
/// Feed it every accepted sample with [`OnsetClock::observe`]. An onset is the first
/// sample with `u > threshold` after a sample with `u <= threshold` (or the very first
/// sample, if it is already above). The clock keeps counting after `u` falls again (B04's
/// "time since u was above 10 %"); before the first onset it reads 0. The onset is the
/// sample time, not an interpolated crossing: for the thesis's square waves the caller
/// knows the switching instants and may compute the clocks analytically instead.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OnsetClock {
    /// Excitation threshold.
    pub threshold: f64,
    /// Time of the last onset, if any.
    pub onset: Option<f64>,
    /// Whether the last observed sample was above the threshold.
    pub above: bool,
}

impl OnsetClock {
    /// A clock with no onset yet.
    pub fn new(threshold: f64) -> Self {
        OnsetClock {
            threshold,
            onset: None,
            above: false,
        }
    }

    /// Records the sample `(t, u)` and returns the elapsed time since the last onset.
    pub fn observe(&mut self, t: f64, u: f64) -> f64 {
        let above = u > self.threshold;
        if above && !self.above {
            self.onset = Some(t);
        }
        self.above = above;
        self.elapsed(t)
    }

    /// Time since the last onset at time `t` (0 before the first onset, never negative).
    pub fn elapsed(&self, t: f64) -> f64 {
        match self.onset {
            Some(t0) => (t - t0).max(0.0),
            None => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_is_rejected() {
        for m in CostModel::ALL {
            assert_eq!(m.name().parse::<CostModel>().unwrap(), m);
            assert_eq!(m.to_string(), m.name());
        }
        assert_eq!("  LW05 ".parse::<CostModel>().unwrap(), CostModel::LW05);
        let err = "u12".parse::<CostModel>().unwrap_err();
        match &err {
            Error::InvalidParameter {
                field,
                value,
                allowed,
            } => {
                assert_eq!(field, "cost_model");
                assert!(value.contains("u12"));
                assert!(allowed.contains("b04") && allowed.contains("u10"));
            }
            other => panic!("unexpected error {other:?}"),
        }
        assert!("".parse::<CostModel>().is_err());
    }

    #[test]
    fn onset_clock_counts_from_upward_crossings() {
        let mut c = OnsetClock::new(0.1);
        assert_eq!(c.observe(0.0, 0.0), 0.0);
        assert_eq!(c.observe(0.1, 0.05), 0.0);
        assert_eq!(c.observe(0.2, 1.0), 0.0);
        assert!((c.observe(0.5, 1.0) - 0.3).abs() < 1e-15);
        assert!((c.observe(0.7, 0.0) - 0.5).abs() < 1e-15);
        assert_eq!(c.observe(1.2, 0.5), 0.0);
        assert!((c.elapsed(1.3) - 0.1).abs() < 1e-15);
    }

    #[test]
    fn b04_length_dependence_branches() {
        assert_eq!(b04_length_dependence(0.2), 0.5);
        assert_eq!(b04_length_dependence(0.5), 0.5);
        assert_eq!(b04_length_dependence(0.9), 0.9);
        assert_eq!(b04_length_dependence(1.0), 1.0);
        assert!((b04_length_dependence(1.2) - 0.6).abs() < 1e-15);
        assert_eq!(b04_length_dependence(1.5), 0.0);
        assert_eq!(b04_length_dependence(2.0), 0.0);
    }
}
