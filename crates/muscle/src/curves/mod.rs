//! Composite cubic Bezier curves held as data (spec section 1).
//!
//! A curve is a chain of cubic Bezier segments with control points
//! `P_0 .. P_{3k}` (segment `i` uses `P_{3i} .. P_{3i+3}`). Each segment is a parametric
//! cubic
//!
//! ```text
//!   B(t) = (1-t)^3 P0 + 3 (1-t)^2 t P1 + 3 (1-t) t^2 P2 + t^3 P3,     t in [0, 1]
//! ```
//!
//! and must be strictly monotone in `x` (`dx/dt > 0` on `[0, 1]`, checked exactly when the
//! curve is built). `y(x)` is evaluated by solving `x(t) = x` on the right segment with a
//! safeguarded Newton iteration (bisection fallback), then `y(t)`; the slope is
//! `dy/dx = y'(t) / x'(t)`. Outside `[x(P_0), x(P_{3k})]` the curve is extended either with
//! the end value ([`Extrapolation::Constant`]) or linearly with the slope of the adjacent leg of
//! the control polygon ([`Extrapolation::Linear`]), as the thesis does for the passive curve.
//!
//! The integral `\int y dx` is exact too (a degree-6 polynomial in `t` per segment): it gives
//! the passive elastic energy of a segment and the tendon's stored energy.

pub mod compiled;

use crate::{Error, Result};
use compiled::{CompiledCurve, PieceSource};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// How a curve continues beyond its first or last control point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Extrapolation {
    /// Hold the end point's `y` (slope 0).
    Constant,
    /// Continue linearly with the slope of the control polygon's end leg
    /// (`P_1 - P_0` below, `P_{3k} - P_{3k-1}` above).
    Linear,
}

/// The serialisable description of a curve: what a TOML file holds.
///
/// ```toml
/// name = "passive_force_length"
/// points = [[0.7, 0.0], [1.40737, 0.0], [1.29739, 0.248418], [1.65, 1.1]]
/// below = "constant"
/// above = "linear"
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurveSpec {
    /// Name used in error messages.
    pub name: String,
    /// Control points `[x, y]`, `3k + 1` of them (k >= 1 segments).
    pub points: Vec<[f64; 2]>,
    /// Extension below the first control point.
    pub below: Extrapolation,
    /// Extension above the last control point.
    pub above: Extrapolation,
}

/// One cubic segment in power basis: `x(t) = ((x3 t + x2) t + x1) t + x0`, same for `y`,
/// plus the antiderivative `A(t) = \int_0^t y(s) x'(s) ds` (degree 6).
#[derive(Debug, Clone, PartialEq)]
struct Segment {
    x: [f64; 4],
    y: [f64; 4],
    /// Coefficients of `A(t)`, index = power of t (0..=6; A(0) = 0).
    area: [f64; 7],
    x_lo: f64,
    x_hi: f64,
    inv_width: f64,
    /// `t` at `GUESS_TABLE` evenly spaced `x` in `[x_lo, x_hi]`.
    guess: [f64; GUESS_TABLE],
    /// `dt/du` at the table nodes (`u` = table index): the cubic Hermite guess's slopes.
    guess_slope: [f64; GUESS_TABLE],
    /// `\int y dx` from the curve's first control point to `x_lo`.
    area_before: f64,
}

/// Power-basis coefficients `[c0, c1, c2, c3]` of a cubic Bezier coordinate.
fn power_basis(p0: f64, p1: f64, p2: f64, p3: f64) -> [f64; 4] {
    [
        p0,
        3.0 * (p1 - p0),
        3.0 * (p0 - 2.0 * p1 + p2),
        p3 - p0 + 3.0 * (p1 - p2),
    ]
}

#[inline]
fn poly3(c: &[f64; 4], t: f64) -> f64 {
    ((c[3] * t + c[2]) * t + c[1]) * t + c[0]
}

#[inline]
fn dpoly3(c: &[f64; 4], t: f64) -> f64 {
    (3.0 * c[3] * t + 2.0 * c[2]) * t + c[1]
}

impl Segment {
    fn new(p: &[[f64; 2]]) -> Self {
        let x = power_basis(p[0][0], p[1][0], p[2][0], p[3][0]);
        let y = power_basis(p[0][1], p[1][1], p[2][1], p[3][1]);
        // y(t) x'(t): product of a cubic and a quadratic.
        let dx = [x[1], 2.0 * x[2], 3.0 * x[3]];
        let mut prod = [0.0; 6];
        for (i, yi) in y.iter().enumerate() {
            for (j, dxj) in dx.iter().enumerate() {
                prod[i + j] += yi * dxj;
            }
        }
        let mut area = [0.0; 7];
        for (k, c) in prod.iter().enumerate() {
            area[k + 1] = c / (k as f64 + 1.0);
        }
        let mut seg = Segment {
            x,
            y,
            area,
            x_lo: p[0][0],
            x_hi: p[3][0],
            inv_width: 1.0 / (p[3][0] - p[0][0]),
            guess: [0.0; GUESS_TABLE],
            guess_slope: [0.0; GUESS_TABLE],
            area_before: 0.0,
        };
        // Tabulate t(x) by bisection (robust; done once per curve).
        for (i, g) in seg.guess.iter_mut().enumerate() {
            let xi = seg.x_lo + (seg.x_hi - seg.x_lo) * i as f64 / (GUESS_TABLE - 1) as f64;
            let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if poly3(&seg.x, mid) > xi {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            *g = 0.5 * (lo + hi);
        }
        // Slopes dt/du = (dx/du) / x'(t); where x'(t) vanishes (a vertical tangent of t(x))
        // the Hermite guess falls back to the secant slope.
        let du_dx = (seg.x_hi - seg.x_lo) / (GUESS_TABLE - 1) as f64;
        for i in 0..GUESS_TABLE {
            let d = dpoly3(&seg.x, seg.guess[i]);
            let secant = if i + 1 < GUESS_TABLE {
                seg.guess[i + 1] - seg.guess[i]
            } else {
                seg.guess[i] - seg.guess[i - 1]
            };
            let m = du_dx / d;
            seg.guess_slope[i] = if m.is_finite() && m > 0.0 && m < 4.0 * secant.abs().max(1e-3) {
                m
            } else {
                secant
            };
        }
        seg
    }

    fn area_at(&self, t: f64) -> f64 {
        self.area.iter().rev().fold(0.0, |acc, c| acc * t + c)
    }

    /// Solve `x(t) = x` for `t` in `[0, 1]`: Newton from a tabulated guess, kept inside a
    /// shrinking bracket, bisection whenever Newton would leave it.
    #[inline]
    fn invert(&self, x: f64) -> f64 {
        let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
        let u = (x - self.x_lo) * self.inv_width * (GUESS_TABLE - 1) as f64;
        let t = if u <= 0.0 {
            0.0
        } else if u >= (GUESS_TABLE - 1) as f64 {
            1.0
        } else {
            // Cubic Hermite interpolation of t(u): error ~1e-11, so that one Newton step
            // (below) usually reaches round-off.
            let i = u as usize;
            let f = u - i as f64;
            let g = f - 1.0;
            let (t0, t1) = (self.guess[i], self.guess[i + 1]);
            let (m0, m1) = (self.guess_slope[i], self.guess_slope[i + 1]);
            let t = (1.0 + 2.0 * f) * g * g * t0
                + f * g * g * m0
                + f * f * (3.0 - 2.0 * f) * t1
                + f * f * g * m1;
            t.clamp(0.0, 1.0)
        };
        let xtol = 4.0 * f64::EPSILON * (self.x_hi - self.x_lo).abs().max(x.abs());
        let mut t = t;
        for _ in 0..100 {
            let r = poly3(&self.x, t) - x;
            if r.abs() <= xtol {
                return t;
            }
            if r > 0.0 {
                hi = t;
            } else {
                lo = t;
            }
            let d = dpoly3(&self.x, t);
            let mut next = t - r / d;
            if !(next >= lo && next <= hi) {
                next = 0.5 * (lo + hi);
            }
            // Quadratic convergence: after a step below 1e-8 the error is ~1e-16.
            if (next - t).abs() <= 1e-8 || hi - lo <= 1e-15 {
                return next;
            }
            t = next;
        }
        t
    }
}

impl Segment {
    /// `y(x)` and `dy/dx` on this segment by inversion.
    #[inline]
    fn eval_exact(&self, x: f64) -> CurvePoint {
        let t = self.invert(x);
        CurvePoint {
            y: poly3(&self.y, t),
            dydx: dpoly3(&self.y, t) / dpoly3(&self.x, t),
        }
    }
}

/// Entries of the per-segment table of `t(x)` that seeds the Newton inversion.
const GUESS_TABLE: usize = 257;

/// How [`BezierCurve::eval`] computes `y(x)` and `dy/dx`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CurveEvaluation {
    /// The compiled piecewise polynomials of [`compiled`] (no inversion; agrees with
    /// [`CurveEvaluation::Exact`] to [`compiled::ACCURACY`] in a scaled relative norm). The
    /// default, for every curve whose tables meet that accuracy.
    #[default]
    Compiled,
    /// Solve `x(t) = x` on the Bezier segment (Newton from a table), then `y(t)`.
    Exact,
}

/// A composite cubic Bezier curve `y(x)` with its extrapolation rules.
///
/// Cloning is cheap (the tables are shared). Two curves are equal when they were built from
/// the same data and evaluate the same way.
#[derive(Debug, Clone)]
pub struct BezierCurve {
    tables: Arc<Tables>,
    mode: CurveEvaluation,
}

/// Everything built from a [`CurveSpec`].
#[derive(Debug)]
struct Tables {
    spec: CurveSpec,
    segments: Vec<Segment>,
    /// (x, y, slope) at the lower end, used for extrapolation.
    lo: (f64, f64, f64),
    /// (x, y, slope) at the upper end.
    hi: (f64, f64, f64),
    total_area: f64,
    compiled: CompiledCurve,
}

impl PartialEq for BezierCurve {
    fn eq(&self, other: &Self) -> bool {
        self.mode == other.mode && self.tables.spec == other.tables.spec
    }
}

/// Value and slope of a curve at one abscissa.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvePoint {
    /// `y(x)`.
    pub y: f64,
    /// `dy/dx`.
    pub dydx: f64,
}

impl BezierCurve {
    /// Build a curve from control points, checking that it is a valid composite cubic that is
    /// strictly monotone in `x` on every segment.
    pub fn new(spec: CurveSpec) -> Result<Self> {
        let bad = |message: String| Error::InvalidCurve {
            name: spec.name.clone(),
            message,
        };
        let n = spec.points.len();
        if n < 4 || (n - 1) % 3 != 0 {
            return Err(bad(format!(
                "needs 3k+1 control points (k >= 1 cubic segments), got {n}"
            )));
        }
        if spec.points.iter().flatten().any(|v| !v.is_finite()) {
            return Err(bad("control points must be finite".into()));
        }
        let mut segments = Vec::with_capacity((n - 1) / 3);
        let mut acc = 0.0;
        for (i, p) in spec.points.windows(4).step_by(3).enumerate() {
            let mut seg = Segment::new(p);
            if !monotone_in_x(&seg.x) {
                return Err(bad(format!(
                    "segment {} (points {}..{}) is not strictly increasing in x (dx/dt must be > 0 on [0, 1])",
                    i + 1,
                    3 * i + 1,
                    3 * i + 4
                )));
            }
            seg.area_before = acc;
            acc += seg.area_at(1.0);
            segments.push(seg);
        }
        let p = &spec.points;
        let leg_slope = |a: [f64; 2], b: [f64; 2]| (b[1] - a[1]) / (b[0] - a[0]);
        let lo_slope = match spec.below {
            Extrapolation::Constant => 0.0,
            Extrapolation::Linear => leg_slope(p[0], p[1]),
        };
        let hi_slope = match spec.above {
            Extrapolation::Constant => 0.0,
            Extrapolation::Linear => leg_slope(p[n - 2], p[n - 1]),
        };
        if !lo_slope.is_finite() || !hi_slope.is_finite() {
            return Err(bad(
                "linear extrapolation needs an end leg with distinct x values".into(),
            ));
        }
        let lo = (p[0][0], p[0][1], lo_slope);
        let hi = (p[n - 1][0], p[n - 1][1], hi_slope);
        let exact: Vec<_> = segments
            .iter()
            .map(|seg| move |x: f64| seg.eval_exact(x))
            .collect();
        let sources: Vec<_> = segments
            .iter()
            .zip(&exact)
            .map(|(seg, f)| PieceSource {
                range: (seg.x_lo, seg.x_hi),
                exact: f,
            })
            .collect();
        let compiled = CompiledCurve::build(&sources, lo, hi);
        drop(sources);
        drop(exact);
        let mode = if compiled.is_accurate() {
            CurveEvaluation::Compiled
        } else {
            CurveEvaluation::Exact
        };
        Ok(BezierCurve {
            tables: Arc::new(Tables {
                lo,
                hi,
                total_area: acc,
                segments,
                spec,
                compiled,
            }),
            mode,
        })
    }

    /// The same curve evaluated the given way. [`CurveEvaluation::Compiled`] falls back to
    /// the inversion for a curve whose compiled tables miss [`compiled::ACCURACY`]
    /// ([`CompiledCurve::is_accurate`]).
    pub fn with_evaluation(mut self, mode: CurveEvaluation) -> Self {
        self.mode = match mode {
            CurveEvaluation::Compiled if !self.tables.compiled.is_accurate() => {
                CurveEvaluation::Exact
            }
            m => m,
        };
        self
    }

    /// How [`BezierCurve::eval`] evaluates this curve.
    pub fn evaluation(&self) -> CurveEvaluation {
        self.mode
    }

    /// The compiled approximation (its size and build error).
    pub fn compiled(&self) -> &CompiledCurve {
        &self.tables.compiled
    }

    /// Parse a curve from TOML text (see [`CurveSpec`] for the format).
    pub fn from_toml(text: &str) -> Result<Self> {
        let spec: CurveSpec = toml::from_str(text).map_err(|e| Error::Parse {
            what: "curve".into(),
            message: e.to_string(),
        })?;
        Self::new(spec)
    }

    /// The data this curve was built from.
    pub fn spec(&self) -> &CurveSpec {
        &self.tables.spec
    }

    /// Domain `[x_first, x_last]` covered by the Bezier segments.
    pub fn domain(&self) -> (f64, f64) {
        (self.tables.lo.0, self.tables.hi.0)
    }

    #[inline]
    fn segment_for(&self, x: f64) -> &Segment {
        // Few segments: a linear scan beats a binary search.
        let segments = &self.tables.segments;
        let last = segments.len() - 1;
        for seg in &segments[..last] {
            if x <= seg.x_hi {
                return seg;
            }
        }
        &segments[last]
    }

    /// `y(x)` and `dy/dx`, the way [`BezierCurve::evaluation`] says.
    #[inline(always)]
    pub fn eval(&self, x: f64) -> CurvePoint {
        match self.mode {
            CurveEvaluation::Compiled => self.tables.compiled.eval(x),
            CurveEvaluation::Exact => self.eval_exact(x),
        }
    }

    /// `y(x)` and `dy/dx` by exact inversion of the Bezier segment, whatever the mode.
    #[inline]
    pub fn eval_exact(&self, x: f64) -> CurvePoint {
        let tb = &*self.tables;
        if x <= tb.lo.0 {
            return CurvePoint {
                y: tb.lo.1 + tb.lo.2 * (x - tb.lo.0),
                dydx: tb.lo.2,
            };
        }
        if x >= tb.hi.0 {
            return CurvePoint {
                y: tb.hi.1 + tb.hi.2 * (x - tb.hi.0),
                dydx: tb.hi.2,
            };
        }
        self.segment_for(x).eval_exact(x)
    }

    /// `y(x)` and `dy/dx` from the compiled polynomials, whatever the mode.
    #[inline(always)]
    pub fn eval_compiled(&self, x: f64) -> CurvePoint {
        self.tables.compiled.eval(x)
    }

    /// `y(x)` only (the compiled evaluation then skips the slope).
    #[inline(always)]
    pub fn value(&self, x: f64) -> f64 {
        match self.mode {
            CurveEvaluation::Compiled => self.tables.compiled.value(x),
            CurveEvaluation::Exact => self.eval_exact(x).y,
        }
    }

    /// `\int_{x_first}^{x} y dx` (negative below `x_first`), exact.
    pub fn integral(&self, x: f64) -> f64 {
        let tb = &*self.tables;
        if x <= tb.lo.0 {
            let dx = x - tb.lo.0;
            return tb.lo.1 * dx + 0.5 * tb.lo.2 * dx * dx;
        }
        if x >= tb.hi.0 {
            let dx = x - tb.hi.0;
            return tb.total_area + tb.hi.1 * dx + 0.5 * tb.hi.2 * dx * dx;
        }
        let seg = self.segment_for(x);
        seg.area_before + seg.area_at(seg.invert(x))
    }

    /// Parametric point of segment `i` at `t` (for plotting and tests).
    pub fn segment_point(&self, i: usize, t: f64) -> Option<(f64, f64)> {
        self.tables
            .segments
            .get(i)
            .map(|s| (poly3(&s.x, t), poly3(&s.y, t)))
    }

    /// `dx/dt` of segment `i` at `t` (tests assert it stays positive).
    pub fn segment_dxdt(&self, i: usize, t: f64) -> Option<f64> {
        self.tables.segments.get(i).map(|s| dpoly3(&s.x, t))
    }

    /// Number of cubic segments.
    pub fn n_segments(&self) -> usize {
        self.tables.segments.len()
    }
}

/// Exact check that `x'(t) = c1 + 2 c2 t + 3 c3 t^2 > 0` on `[0, 1]`.
fn monotone_in_x(c: &[f64; 4]) -> bool {
    let d = |t: f64| dpoly3(c, t);
    if d(0.0) <= 0.0 || d(1.0) <= 0.0 {
        return false;
    }
    if c[3] != 0.0 {
        let tv = -c[2] / (3.0 * c[3]);
        if tv > 0.0 && tv < 1.0 && d(tv) <= 0.0 {
            return false;
        }
    }
    true
}

/// The three intrinsic curves of the thesis (Tables 2.4-2.6) and the reconstructed tendon
/// curve (spec section 6), as TOML data shipped with the crate.
pub mod thesis {
    use super::BezierCurve;
    use std::sync::OnceLock;

    /// TOML source of the force-velocity curve `F_V(v^)` (Table 2.4).
    pub const FORCE_VELOCITY_TOML: &str = include_str!("../../curves/force_velocity.toml");
    /// TOML source of the active force-length curve `F_A(l^)` (Table 2.5).
    pub const ACTIVE_FORCE_LENGTH_TOML: &str =
        include_str!("../../curves/active_force_length.toml");
    /// TOML source of the passive force-length curve `F_P(l^)` (Table 2.6).
    pub const PASSIVE_FORCE_LENGTH_TOML: &str =
        include_str!("../../curves/passive_force_length.toml");
    /// TOML source of the tendon curve `F_T(e)` (spec section 6 reconstruction).
    pub const TENDON_TOML: &str = include_str!("../../curves/tendon.toml");

    /// Build a shipped table once per process (compiling costs about a millisecond; every
    /// chain uses these curves), then hand out cheap clones.
    fn cached(cell: &'static OnceLock<BezierCurve>, text: &str) -> BezierCurve {
        cell.get_or_init(|| {
            // The shipped tables are validated by the crate's tests; failing here is a build bug.
            match BezierCurve::from_toml(text) {
                Ok(c) => c,
                Err(e) => unreachable!("shipped curve table is invalid: {e}"),
            }
        })
        .clone()
    }

    /// `F_V(v^)`, two segments, C1 at `v^ = 0`, 0 below -1 and 1.6 above 1.
    pub fn force_velocity() -> BezierCurve {
        static CELL: OnceLock<BezierCurve> = OnceLock::new();
        cached(&CELL, FORCE_VELOCITY_TOML)
    }
    /// `F_A(l^)`, two segments, 0 outside `[0.4, 1.7]`.
    pub fn active_force_length() -> BezierCurve {
        static CELL: OnceLock<BezierCurve> = OnceLock::new();
        cached(&CELL, ACTIVE_FORCE_LENGTH_TOML)
    }
    /// `F_P(l^)`, one segment, 0 below 0.7, linear above 1.65.
    pub fn passive_force_length() -> BezierCurve {
        static CELL: OnceLock<BezierCurve> = OnceLock::new();
        cached(&CELL, PASSIVE_FORCE_LENGTH_TOML)
    }
    /// Tendon force `F_T(e)` / F0 against strain for `k_t = 1`.
    pub fn tendon() -> BezierCurve {
        static CELL: OnceLock<BezierCurve> = OnceLock::new();
        cached(&CELL, TENDON_TOML)
    }
}

/// The set of curves a Hill segment uses.
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleCurves {
    /// Force-velocity `F_V(v^)`.
    pub force_velocity: BezierCurve,
    /// Active force-length `F_A(l^)`.
    pub active_force_length: BezierCurve,
    /// Passive force-length `F_P(l^)`.
    pub passive_force_length: BezierCurve,
    /// Tendon force-strain `F_T(e)` at `k_t = 1`.
    pub tendon: BezierCurve,
}

impl Default for MuscleCurves {
    fn default() -> Self {
        MuscleCurves {
            force_velocity: thesis::force_velocity(),
            active_force_length: thesis::active_force_length(),
            passive_force_length: thesis::passive_force_length(),
            tendon: thesis::tendon(),
        }
    }
}

/// TOML layout of a user curve set: any of the four tables may be given, the rest default.
///
/// ```toml
/// [force_velocity]
/// name = "my_fv"
/// points = [...]
/// below = "constant"
/// above = "constant"
/// ```
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct CurveSetToml {
    force_velocity: Option<CurveSpec>,
    active_force_length: Option<CurveSpec>,
    passive_force_length: Option<CurveSpec>,
    tendon: Option<CurveSpec>,
}

impl MuscleCurves {
    /// The same curves, all evaluated the given way (e.g. [`CurveEvaluation::Exact`] to
    /// run the inversion the compiled curves replace).
    pub fn with_evaluation(self, mode: CurveEvaluation) -> Self {
        MuscleCurves {
            force_velocity: self.force_velocity.with_evaluation(mode),
            active_force_length: self.active_force_length.with_evaluation(mode),
            passive_force_length: self.passive_force_length.with_evaluation(mode),
            tendon: self.tendon.with_evaluation(mode),
        }
    }

    /// Load a curve set from TOML; missing tables keep the thesis curves.
    pub fn from_toml(text: &str) -> Result<Self> {
        let set: CurveSetToml = toml::from_str(text).map_err(|e| Error::Parse {
            what: "curve set".into(),
            message: e.to_string(),
        })?;
        let mut c = MuscleCurves::default();
        if let Some(s) = set.force_velocity {
            c.force_velocity = BezierCurve::new(s)?;
        }
        if let Some(s) = set.active_force_length {
            c.active_force_length = BezierCurve::new(s)?;
        }
        if let Some(s) = set.passive_force_length {
            c.passive_force_length = BezierCurve::new(s)?;
        }
        if let Some(s) = set.tendon {
            c.tendon = BezierCurve::new(s)?;
        }
        Ok(c)
    }
}
