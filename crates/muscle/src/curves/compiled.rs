//! Curves compiled for evaluation: a direct piecewise-polynomial approximation of `y(x)` and
//! of `dy/dx`, built once from the Bezier segments, so that evaluating a curve needs no
//! inversion of `x(t) = x`.
//!
//! **Construction.** Each Bezier segment `[x_a, x_b]` (a *piece*) is split dyadically in `x`
//! into cells `[x_a + k w 2^-d, x_a + (k+1) w 2^-d]`, `w = x_b - x_a`. On a cell with midpoint
//! `m` and half width `r`, with the local coordinate `s = (x - m) / r` in `[-1, 1]`, `y` and
//! `dy/dx` are each interpolated by a polynomial of degree `COEFFS - 1` at the Chebyshev-Lobatto
//! nodes `s_k = cos(pi k / (COEFFS - 1))`:
//!
//! ```text
//!   y(x) ~ sum_i a_i s^i,      dy/dx(x) ~ sum_i b_i s^i
//! ```
//!
//! The node values come from the exact inversion (`y(t)` and `y'(t) / x'(t)` at `x(t) = x`).
//! The coefficients are computed in the Chebyshev basis (a discrete cosine transform of the
//! node values, well conditioned) and converted to the power basis in `s` for Horner
//! evaluation. A cell is halved until, at `3 (COEFFS - 1)` check points between its nodes,
//! both polynomials meet [`BUILD_TOLERANCE`] in the norm of [`CompiledCurve::errors`]:
//!
//! ```text
//!   |y~ - y| / max(|y|, Y),     |y~' - y'| / max(|y'|, S)
//! ```
//!
//! with `Y` the largest `|y|` and `S` the largest `|dy/dx|` on the curve's domain. Lobatto
//! nodes include the cell ends, so the approximation takes the exact values at every cell
//! boundary, at every knot (segment joint) and at the curve's ends; cells never straddle a
//! knot, where the curves are only C1 (or C0). Beyond the ends the curve's extrapolation rule
//! applies unchanged.
//!
//! **Evaluation.** A piece is found by a linear scan over the knots (the thesis curves have
//! one or two pieces); within a piece a table of `2^D + 1` buckets (`D` = the piece's finest
//! level) maps `floor((x - x_a) 2^D / w)` to its cell in O(1); then two Horner sums of
//! `COEFFS` terms. No loop depends on the data.

use super::CurvePoint;

/// Coefficients per polynomial (degree `COEFFS - 1`).
pub const COEFFS: usize = 10;

/// Deepest dyadic level of a cell (`2^MAX_DEPTH` buckets per piece at most).
pub const MAX_DEPTH: u32 = 12;

/// The accuracy the compiled tables promise, in the scaled norm of [`CompiledCurve::errors`].
/// A curve whose tables miss it at a check point ([`CompiledCurve::build_error`]; possible
/// only for a curve with a nearly vertical tangent, whose cells would have to be deeper than
/// [`MAX_DEPTH`]) is evaluated by inversion instead (see [`CompiledCurve::is_accurate`]).
pub const ACCURACY: f64 = 1e-13;

/// Error bound each cell is refined to, in the scaled norm of [`CompiledCurve::errors`].
/// A tenth of [`ACCURACY`], for the points between the checked ones.
pub const BUILD_TOLERANCE: f64 = 1e-14;

/// One cell on `[x_right - 2 r, x_right]`: with `u = (x - x_right) / r` in `[-2, 0]` and
/// `s = u + 1`, `y ~ y_right + u sum_i y[i] s^i` and `dy/dx ~ dy_right + u sum_i dy[i] s^i`
/// (the interpolant deflated at its right node, so that it returns the exact `y_right` and
/// `dy_right` at `x = x_right`, in particular at every knot, which belongs to the piece it
/// ends as in the exact evaluation).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Cell {
    x_right: f64,
    inv_half: f64,
    y_right: f64,
    dy_right: f64,
    y: [f64; COEFFS - 1],
    dy: [f64; COEFFS - 1],
}

/// One Bezier segment's range with its bucket table.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Piece {
    x_lo: f64,
    x_hi: f64,
    /// `2^D / (x_hi - x_lo)`.
    bucket_scale: f64,
    /// First entry of this piece in [`CompiledCurve::buckets`].
    first_bucket: usize,
    /// `2^D`, the index of the piece's extra bucket.
    top_bucket: usize,
}

/// The compiled form of a [`super::BezierCurve`] (see the module documentation).
#[derive(Clone, PartialEq)]
pub struct CompiledCurve {
    pieces: Vec<Piece>,
    buckets: Vec<u16>,
    cells: Vec<Cell>,
    /// (x, y, slope) at the lower end, used for extrapolation.
    lo: (f64, f64, f64),
    /// (x, y, slope) at the upper end.
    hi: (f64, f64, f64),
    /// `Y` and `S` of the error norm.
    scales: (f64, f64),
    /// Largest scaled error seen at the check points while building (value, slope).
    build_error: (f64, f64),
}

impl std::fmt::Debug for CompiledCurve {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CompiledCurve")
            .field("pieces", &self.pieces.len())
            .field("cells", &self.cells.len())
            .field("buckets", &self.buckets.len())
            .field("degree", &(COEFFS - 1))
            .field("build_error", &self.build_error)
            .finish()
    }
}

/// Chebyshev-Lobatto nodes `cos(pi k / (COEFFS - 1))`, `k = 0..COEFFS`.
fn lobatto_nodes() -> [f64; COEFFS] {
    let n = (COEFFS - 1) as f64;
    std::array::from_fn(|k| (std::f64::consts::PI * k as f64 / n).cos())
}

/// Power-basis coefficients in `s` of the polynomial interpolating `f` at the Lobatto nodes.
///
/// `p = sum_j c_j T_j(s)` with `c_j = (2 / n) sum''_k f_k cos(pi j k / n)` (`n = COEFFS - 1`,
/// `''`: first and last terms halved, and `c_0`, `c_n` halved), then `T_j` expanded by
/// `T_{j+1} = 2 s T_j - T_{j-1}`.
fn interpolate(f: &[f64; COEFFS]) -> [f64; COEFFS] {
    let n = COEFFS - 1;
    let mut cheb = [0.0; COEFFS];
    for (j, cj) in cheb.iter_mut().enumerate() {
        let mut sum = 0.0;
        for (k, fk) in f.iter().enumerate() {
            let w = if k == 0 || k == n { 0.5 } else { 1.0 };
            sum += w * fk * (std::f64::consts::PI * (j * k) as f64 / n as f64).cos();
        }
        *cj = sum * 2.0 / n as f64 * if j == 0 || j == n { 0.5 } else { 1.0 };
    }
    // T_0 = 1, T_1 = s.
    let mut t_prev = [0.0; COEFFS];
    t_prev[0] = 1.0;
    let mut t_cur = [0.0; COEFFS];
    t_cur[1] = 1.0;
    let mut power = [0.0; COEFFS];
    for i in 0..COEFFS {
        power[i] = cheb[0] * t_prev[i] + cheb[1] * t_cur[i];
    }
    for cj in &cheb[2..] {
        let mut t_next = [0.0; COEFFS];
        for i in 0..COEFFS {
            let shifted = if i > 0 { 2.0 * t_cur[i - 1] } else { 0.0 };
            t_next[i] = shifted - t_prev[i];
            power[i] += cj * t_next[i];
        }
        t_prev = t_cur;
        t_cur = t_next;
    }
    power
}

#[inline(always)]
fn horner(c: &[f64; COEFFS - 1], s: f64) -> f64 {
    let mut acc = c[COEFFS - 2];
    for i in (0..COEFFS - 2).rev() {
        acc = acc * s + c[i];
    }
    acc
}

/// `q` with `p(s) = p(1) + (s - 1) q(s)`: synthetic division of `p - p(1)` by `s - 1`,
/// `q_{i-1} = p_i + q_i` from the top.
fn deflate(p: &[f64; COEFFS]) -> [f64; COEFFS - 1] {
    let mut q = [0.0; COEFFS - 1];
    let mut carry = 0.0;
    for i in (1..COEFFS).rev() {
        carry += p[i];
        q[i - 1] = carry;
    }
    q
}

impl Cell {
    fn new(x_right: f64, half: f64, fy: &[f64; COEFFS], fd: &[f64; COEFFS]) -> Cell {
        Cell {
            x_right,
            inv_half: 1.0 / half,
            y_right: fy[0],
            dy_right: fd[0],
            y: deflate(&interpolate(fy)),
            dy: deflate(&interpolate(fd)),
        }
    }

    #[inline(always)]
    fn value(&self, x: f64) -> f64 {
        let u = (x - self.x_right) * self.inv_half;
        self.y_right + u * horner(&self.y, u + 1.0)
    }

    #[inline(always)]
    fn eval(&self, x: f64) -> CurvePoint {
        let u = (x - self.x_right) * self.inv_half;
        let s = u + 1.0;
        CurvePoint {
            y: self.y_right + u * horner(&self.y, s),
            dydx: self.dy_right + u * horner(&self.dy, s),
        }
    }
}

/// What the builder needs to know about one Bezier segment.
pub(super) struct PieceSource<'a> {
    /// `[x_lo, x_hi]` of the segment.
    pub range: (f64, f64),
    /// The exact `y(x)` and `dy/dx` on the segment (the inversion).
    pub exact: &'a dyn Fn(f64) -> CurvePoint,
}

/// A cell found by refinement: its level, index at that level and polynomials.
struct Built {
    depth: u32,
    index: usize,
    cell: Cell,
}

impl CompiledCurve {
    /// Compile a curve given its segments (in increasing `x`, sharing end points) and its
    /// extrapolation lines at both ends.
    pub(super) fn build(
        sources: &[PieceSource<'_>],
        lo: (f64, f64, f64),
        hi: (f64, f64, f64),
    ) -> CompiledCurve {
        // Scales of the error norm: largest |y| and |dy/dx| on a dense sample of the domain.
        let (mut y_scale, mut s_scale) = (f64::MIN_POSITIVE, f64::MIN_POSITIVE);
        for src in sources {
            let (a, b) = src.range;
            for k in 0..=512 {
                let p = (src.exact)(a + (b - a) * k as f64 / 512.0);
                y_scale = y_scale.max(p.y.abs());
                s_scale = s_scale.max(p.dydx.abs());
            }
        }
        let mut out = CompiledCurve {
            pieces: Vec::with_capacity(sources.len()),
            buckets: Vec::new(),
            cells: Vec::new(),
            lo,
            hi,
            scales: (y_scale, s_scale),
            build_error: (0.0, 0.0),
        };
        for src in sources {
            let (a, b) = src.range;
            let mut built = Vec::new();
            let mut err = (0.0_f64, 0.0_f64);
            refine(
                src,
                0,
                0,
                f64::INFINITY,
                (y_scale, s_scale),
                &mut built,
                &mut err,
            );
            out.build_error.0 = out.build_error.0.max(err.0);
            out.build_error.1 = out.build_error.1.max(err.1);
            let depth = built.iter().map(|c| c.depth).max().unwrap_or(0);
            let first_bucket = out.buckets.len();
            let first_cell = out.cells.len();
            // 2^D buckets and one more for x = x_hi exactly (the last cell again).
            out.buckets.resize(first_bucket + (1usize << depth) + 1, 0);
            for (i, c) in built.iter().enumerate() {
                let span = 1usize << (depth - c.depth);
                let index = (first_cell + i) as u16;
                let start = first_bucket + c.index * span;
                out.buckets[start..start + span].fill(index);
                out.cells.push(c.cell);
            }
            out.buckets[first_bucket + (1usize << depth)] = (out.cells.len() - 1) as u16;
            out.pieces.push(Piece {
                x_lo: a,
                x_hi: b,
                bucket_scale: (1usize << depth) as f64 / (b - a),
                top_bucket: 1usize << depth,
                first_bucket,
            });
        }
        out
    }

    /// The cell holding `x`, for `x` strictly inside the domain.
    #[inline(always)]
    fn cell(&self, x: f64) -> &Cell {
        let last = self.pieces.len() - 1;
        let mut piece = &self.pieces[last];
        // A knot belongs to the piece it ends (where it is a cell's exact right node).
        for p in &self.pieces[..last] {
            if x <= p.x_hi {
                piece = p;
                break;
            }
        }
        // x_lo < x <= x_hi here, so `u` is in (0, 2^D] (rounding is monotone and
        // 2^D (1 + eps) still floors to 2^D, the extra bucket; the `min` only makes that
        // evident); `as u32` maps a NaN to 0, which then propagates through the polynomial.
        let u = (x - piece.x_lo) * piece.bucket_scale;
        let b = (u as u32 as usize).min(piece.top_bucket);
        &self.cells[self.buckets[piece.first_bucket + b] as usize]
    }

    /// `y(x)` and `dy/dx` from the compiled polynomials.
    #[inline(always)]
    pub fn eval(&self, x: f64) -> CurvePoint {
        if x <= self.lo.0 {
            return CurvePoint {
                y: self.lo.1 + self.lo.2 * (x - self.lo.0),
                dydx: self.lo.2,
            };
        }
        if x >= self.hi.0 {
            return CurvePoint {
                y: self.hi.1 + self.hi.2 * (x - self.hi.0),
                dydx: self.hi.2,
            };
        }
        self.cell(x).eval(x)
    }

    /// `y(x)` only (half the work of [`CompiledCurve::eval`]).
    #[inline(always)]
    pub fn value(&self, x: f64) -> f64 {
        if x <= self.lo.0 {
            return self.lo.1 + self.lo.2 * (x - self.lo.0);
        }
        if x >= self.hi.0 {
            return self.hi.1 + self.hi.2 * (x - self.hi.0);
        }
        self.cell(x).value(x)
    }

    /// Number of polynomial cells over all pieces.
    pub fn n_cells(&self) -> usize {
        self.cells.len()
    }

    /// Bytes of the tables (cells and buckets).
    pub fn table_bytes(&self) -> usize {
        self.cells.len() * std::mem::size_of::<Cell>() + self.buckets.len() * 2
    }

    /// The error norm's scales `(Y, S)`: the largest `|y|` and `|dy/dx|` on the domain. The
    /// scaled errors of a value and a slope are `|y~ - y| / max(|y|, Y)` and
    /// `|y~' - y'| / max(|y'|, S)`.
    pub fn errors(&self) -> (f64, f64) {
        self.scales
    }

    /// Largest scaled errors (value, slope) at the check points during the build.
    pub fn build_error(&self) -> (f64, f64) {
        self.build_error
    }

    /// Whether the tables meet [`ACCURACY`] at every check point.
    pub fn is_accurate(&self) -> bool {
        self.build_error.0 <= ACCURACY && self.build_error.1 <= ACCURACY
    }
}

/// Fit cell `index` of dyadic level `depth` of the piece `[a, b]`, halve it while the check
/// points miss the tolerance (up to [`MAX_DEPTH`]). Cell boundaries are computed the same
/// way from both sides, and the piece's ends are exactly `a` and `b`.
fn refine(
    src: &PieceSource<'_>,
    depth: u32,
    index: usize,
    parent_error: f64,
    scales: (f64, f64),
    out: &mut Vec<Built>,
    err: &mut (f64, f64),
) {
    let (a, b) = src.range;
    let n_level = 1usize << depth;
    let boundary = |k: usize| {
        if k == n_level {
            b
        } else {
            a + (b - a) * (k as f64 / n_level as f64)
        }
    };
    let (x0, x1) = (boundary(index), boundary(index + 1));
    let half = 0.5 * (x1 - x0);
    let mid = x0 + half;
    let nodes = lobatto_nodes();
    let mut fy = [0.0; COEFFS];
    let mut fd = [0.0; COEFFS];
    for k in 0..COEFFS {
        // Exact ends: s = +-1 are the cell's end points without rounding.
        let x = match k {
            0 => x1,
            k if k == COEFFS - 1 => x0,
            _ => mid + half * nodes[k],
        };
        let p = (src.exact)(x);
        fy[k] = p.y;
        fd[k] = p.dydx;
    }
    let cell = Cell::new(x1, half, &fy, &fd);
    // Check between the nodes (in angle: quarter, half and three-quarter points).
    let mut e = (0.0_f64, 0.0_f64);
    let n = (COEFFS - 1) as f64;
    for k in 0..COEFFS - 1 {
        for frac in [0.25, 0.5, 0.75] {
            let s = (std::f64::consts::PI * (k as f64 + frac) / n).cos();
            let x = mid + half * s;
            let exact = (src.exact)(x);
            let approx = cell.eval(x);
            e.0 =
                e.0.max((approx.y - exact.y).abs() / exact.y.abs().max(scales.0));
            e.1 =
                e.1.max((approx.dydx - exact.dydx).abs() / exact.dydx.abs().max(scales.1));
        }
    }
    // Halving a cell divides the interpolation error by about 2^COEFFS once it is resolved;
    // where an error already near the tolerance no longer falls by 4, what is left is the
    // round-off of the exact evaluation itself (near a vertical tangent of the control
    // polygon `x'(t)` is small and `y'(t) / x'(t)` is computed to ~1e-13 only), and refining
    // further gains nothing.
    let worst = e.0.max(e.1);
    let noise = worst < 10.0 * BUILD_TOLERANCE && worst > 0.25 * parent_error;
    if worst > BUILD_TOLERANCE && depth < MAX_DEPTH && !noise {
        refine(src, depth + 1, 2 * index, worst, scales, out, err);
        refine(src, depth + 1, 2 * index + 1, worst, scales, out, err);
        return;
    }
    err.0 = err.0.max(e.0);
    err.1 = err.1.max(e.1);
    out.push(Built { depth, index, cell });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The interpolant of a polynomial of degree < COEFFS is that polynomial.
    #[test]
    fn interpolation_reproduces_polynomials() {
        let nodes = lobatto_nodes();
        let f: [f64; COEFFS] = std::array::from_fn(|k| {
            let s = nodes[k];
            1.0 - 2.0 * s + 0.5 * s.powi(3) + 0.25 * s.powi(COEFFS as i32 - 1)
        });
        let c = interpolate(&f);
        let mut want = [0.0; COEFFS];
        want[0] = 1.0;
        want[1] = -2.0;
        want[3] = 0.5;
        want[COEFFS - 1] = 0.25;
        for i in 0..COEFFS {
            assert!(
                (c[i] - want[i]).abs() < 1e-13,
                "{i}: {} vs {}",
                c[i],
                want[i]
            );
        }
    }
}
