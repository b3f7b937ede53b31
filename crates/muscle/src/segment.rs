//! The Hill-type segment (eq. 2.5 plus damping; spec section 3).
//!
//! ```text
//!   F = F0 ( a F_A(l^) F_V(v^) + F_P(l^) + d v^ ),   l^ = l / l0,  v^ = v / (l0 edot0)
//! ```
//!
//! A segment of a chain of `N` has optimal length `l0 / N` and the muscle's full `F0`.
//! The three terms are the contractile element (CE), the parallel elastic element and a
//! linear damper. Besides the force, [`HillSegment::eval`] returns the partial derivatives
//! the implicit integrator needs and the power split the energy bookkeeping needs.

use crate::curves::MuscleCurves;

/// Constants of one Hill segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HillSegment {
    /// Optimal length of this segment (m).
    pub l_opt: f64,
    /// Maximum isometric force `F0` (N).
    pub f0: f64,
    /// Maximum strain rate `edot0` (1/s); `v^ = v / (l_opt edot0)`.
    pub edot0: f64,
    /// Non-dimensional parallel damping `d`.
    pub damping: f64,
}

/// Force of a segment, its parts and partial derivatives at one state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SegmentForce {
    /// Total force `F` (N).
    pub force: f64,
    /// Contractile part `F0 a F_A F_V` (N).
    pub f_ce: f64,
    /// Parallel elastic part `F0 F_P` (N).
    pub f_pe: f64,
    /// Damper part `F0 d v^` (N).
    pub f_damp: f64,
    /// `F_A(l^)`.
    pub fa: f64,
    /// `F_V(v^)`.
    pub fv: f64,
    /// `dF/dl` (N/m).
    pub df_dl: f64,
    /// `dF/dv` (N s/m).
    pub df_dv: f64,
    /// `dF/da` (N).
    pub df_da: f64,
}

impl HillSegment {
    /// Force and derivatives at length `l`, lengthening velocity `v`, activation `a`.
    #[inline(always)]
    pub fn eval(&self, curves: &MuscleCurves, a: f64, l: f64, v: f64) -> SegmentForce {
        self.eval_parts(curves, a, l, v, true)
    }

    /// Force and its parts at `(a, l, v)` without the partial derivatives (`df_dl`, `df_dv`,
    /// `df_da` left 0): what a right-hand side needs. The curves' slopes are not evaluated.
    #[inline(always)]
    pub fn force(&self, curves: &MuscleCurves, a: f64, l: f64, v: f64) -> SegmentForce {
        self.eval_parts(curves, a, l, v, false)
    }

    /// [`HillSegment::eval`] (`slopes`) or [`HillSegment::force`].
    #[inline(always)]
    pub fn eval_parts(
        &self,
        curves: &MuscleCurves,
        a: f64,
        l: f64,
        v: f64,
        slopes: bool,
    ) -> SegmentForce {
        // One division for each scale (the hot path multiplies).
        let inv_l = 1.0 / self.l_opt;
        let inv_vscale = 1.0 / (self.l_opt * self.edot0);
        let lh = l * inv_l;
        let vh = v * inv_vscale;
        let f0 = self.f0;
        if !slopes {
            let fa = curves.active_force_length.value(lh);
            let fv = curves.force_velocity.value(vh);
            let fp = curves.passive_force_length.value(lh);
            let f_ce = f0 * a * fa * fv;
            let f_pe = f0 * fp;
            let f_damp = f0 * self.damping * vh;
            return SegmentForce {
                force: f_ce + f_pe + f_damp,
                f_ce,
                f_pe,
                f_damp,
                fa,
                fv,
                ..SegmentForce::default()
            };
        }
        let fa = curves.active_force_length.eval(lh);
        let fv = curves.force_velocity.eval(vh);
        let fp = curves.passive_force_length.eval(lh);
        let f_ce = f0 * a * fa.y * fv.y;
        let f_pe = f0 * fp.y;
        let f_damp = f0 * self.damping * vh;
        SegmentForce {
            force: f_ce + f_pe + f_damp,
            f_ce,
            f_pe,
            f_damp,
            fa: fa.y,
            fv: fv.y,
            df_dl: f0 * (a * fa.dydx * fv.y + fp.dydx) * inv_l,
            df_dv: f0 * (a * fa.y * fv.dydx + self.damping) * inv_vscale,
            df_da: f0 * fa.y * fv.y,
        }
    }

    /// Passive elastic energy stored at length `l`: `F0 l_opt \int_{0.7}^{l^} F_P`.
    pub fn elastic_energy(&self, curves: &MuscleCurves, l: f64) -> f64 {
        self.f0 * self.l_opt * curves.passive_force_length.integral(l / self.l_opt)
    }
}
