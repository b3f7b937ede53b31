//! Finite elements: Lagrange hexahedra (Q1, Q2), Gauss quadrature, the statically condensed
//! three-field (u-p-J) element in the manner of deal.II step-44, global assembly (rayon over
//! elements) and the sparse direct solve (faer).
//!
//! Three-field functional per element: `\int Psi_iso(F) + Psi_vol(J~) + p~ (J - J~) dV` with
//! discontinuous pressure `p~` and dilatation `J~` in P0 (mean dilatation, used with Q1) or
//! P1 = span{1, xi, eta, zeta} (used with Q2). Their stationarity conditions give, element by
//! element, `J~ = Pi(J)` (L2 projection of `det F`) and `p~ = Pi(Psi_vol'(J~))`. The condensed
//! residual is `\int P(F; p~) : Grad dv dV` and the condensed tangent
//! `K = K_mat(p~) + G^T M^-1 K_JJ M^-1 G` with `G = \int N_p dJ/dF : Grad N`,
//! `K_JJ = \int Psi_vol''(J~) N_p N_p^T`, `M = \int N_p N_p^T`.

use crate::material::{self, Materials, PointIn, PointOut, V9};
use crate::mesh::{Mesh, Region};
use crate::{Error, Result};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, LdltRef, SymbolicCholesky};
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, Mat, Par, Side};
use rayon::prelude::*;

const NONE: usize = usize::MAX;

/// Which numeric factorisation of the tangent [`Model::solve_factored`] uses.
#[derive(Clone)]
enum Factor {
    /// None yet (or the last one failed).
    None,
    /// Supernodal LDL^T in `Model::ldlt_values`.
    Ldlt,
    /// Sparse LU (the fallback).
    Lu(Box<Lu<usize, f64>>),
}

fn lagrange(order: usize, x: f64) -> ([f64; 3], [f64; 3]) {
    if order == 1 {
        ([0.5 * (1.0 - x), 0.5 * (1.0 + x), 0.0], [-0.5, 0.5, 0.0])
    } else {
        (
            [0.5 * x * (x - 1.0), 1.0 - x * x, 0.5 * x * (x + 1.0)],
            [x - 0.5, -2.0 * x, x + 0.5],
        )
    }
}

fn gauss(n: usize) -> Vec<(f64, f64)> {
    if n == 2 {
        let a = 1.0 / 3f64.sqrt();
        vec![(-a, 1.0), (a, 1.0)]
    } else {
        let a = 0.6f64.sqrt();
        vec![(-a, 5.0 / 9.0), (0.0, 8.0 / 9.0), (a, 5.0 / 9.0)]
    }
}

/// Invert a small symmetric positive definite matrix (n <= 4) by Gauss-Jordan.
fn invert(n: usize, m: &[[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let mut a = *m;
    let mut inv = [[0.0; 4]; 4];
    for (i, row) in inv.iter_mut().enumerate().take(n) {
        row[i] = 1.0;
    }
    for c in 0..n {
        let piv = a[c][c];
        for k in 0..n {
            a[c][k] /= piv;
            inv[c][k] /= piv;
        }
        for r in 0..n {
            if r != c {
                let f = a[r][c];
                for k in 0..n {
                    a[r][k] -= f * a[c][k];
                    inv[r][k] -= f * inv[c][k];
                }
            }
        }
    }
    inv
}

/// Precomputed geometry of one element.
#[derive(Debug, Clone)]
struct ElemGeom {
    /// `dN_a/dX` per quadrature point (`nq * nn`).
    dndx: Vec<[f64; 3]>,
    /// `N_a` per quadrature point.
    n: Vec<f64>,
    /// Quadrature weight times reference Jacobian.
    w: Vec<f64>,
    /// Pressure/dilatation basis per quadrature point.
    np: Vec<[f64; 4]>,
    /// Inverse of the pressure mass matrix.
    minv: [[f64; 4]; 4],
    /// Reference position of each quadrature point.
    xq: Vec<[f64; 3]>,
}

/// Per-quadrature-point output of the element kernel (post-processing).
#[derive(Debug, Clone, Copy)]
pub struct QpOut {
    /// Region.
    pub region: Region,
    /// Reference volume weight (m^3).
    pub w: f64,
    /// Constitutive point output.
    pub point: PointOut,
    /// Volumetric energy density `Psi_vol(J~)` (J/m^3).
    pub psi_vol: f64,
    /// Displacement at the point (m).
    pub u: [f64; 3],
}

/// Time-step data that enters the constitutive update.
#[derive(Debug, Clone, Copy)]
pub struct StepData<'a> {
    /// Activation at the end of the step.
    pub activation: f64,
    /// `1/dt` for the fibre strain rate (0 = zero fibre velocity).
    pub inv_dt: f64,
    /// Fibre stretch at the start of the step, per quadrature point.
    pub lambda_prev: &'a [f64],
}

/// Assembled system: residual on all dofs and (optionally) the tangent on the free dofs.
pub struct Assembled {
    /// Internal force on all dofs (N).
    pub f_int: Vec<f64>,
    /// Tangent values in the free-dof CSC pattern.
    pub k: Vec<f64>,
}

/// The discretised model: mesh, materials, quadrature, dof maps, sparsity, mass matrix.
/// `Clone` shares the (immutable) symbolic factorisation.
#[derive(Clone)]
pub struct Model {
    /// Mesh.
    pub mesh: Mesh,
    /// Materials.
    pub mat: Materials,
    geo: Vec<ElemGeom>,
    /// Quadrature points per element.
    pub nq: usize,
    nn: usize,
    n_p: usize,
    /// Global dof -> free index (NONE if constrained).
    pub free_of: Vec<usize>,
    /// Free index -> global dof.
    pub free: Vec<usize>,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    scatter: Vec<Vec<usize>>,
    sym_chol: Option<std::sync::Arc<SymbolicCholesky<usize>>>,
    ldlt_values: Vec<f64>,
    sym_lu: Option<SymbolicLu<usize>>,
    /// The numeric factorisation that [`Model::factorize`] left for [`Model::solve_factored`]
    /// (a cache: it never enters the simulation state).
    factor: Factor,
    /// Mass matrix on all dofs, CSR (row pointers, columns, values).
    mass: (Vec<usize>, Vec<usize>, Vec<f64>),
    /// Same-pattern mass values on the free-dof CSC.
    mass_free: Vec<f64>,
    /// Reference volume of each region (muscle, aponeurosis) (m^3).
    pub volumes: [f64; 2],
    /// Probe: (element, quadrature point) nearest `mesh.centre`.
    pub probe: (usize, usize),
    /// Solves done by LDL^T and by the LU fallback.
    pub solves: (usize, usize),
}

impl Model {
    /// Build the discretisation of `mesh` with materials `mat`.
    pub fn new(mesh: Mesh, mat: Materials) -> Result<Self> {
        let p = mesh.order;
        let nn = (p + 1).pow(3);
        let gp = gauss(p + 1);
        let n_p = if p == 1 { 1 } else { 4 };
        let mut qref = Vec::new();
        for &(z, wz) in &gp {
            for &(y, wy) in &gp {
                for &(x, wx) in &gp {
                    qref.push(([x, y, z], wx * wy * wz));
                }
            }
        }
        let nq = qref.len();
        let mut geo = Vec::with_capacity(mesh.elements.len());
        let mut volumes = [0.0; 2];
        for (ei, el) in mesh.elements.iter().enumerate() {
            let mut g = ElemGeom {
                dndx: Vec::with_capacity(nq * nn),
                n: Vec::with_capacity(nq * nn),
                w: Vec::with_capacity(nq),
                np: Vec::with_capacity(nq),
                minv: [[0.0; 4]; 4],
                xq: Vec::with_capacity(nq),
            };
            let mut mm = [[0.0; 4]; 4];
            for &(xi, wq) in &qref {
                let (nx, dx) = lagrange(p, xi[0]);
                let (ny, dy) = lagrange(p, xi[1]);
                let (nz, dz) = lagrange(p, xi[2]);
                let mut nval = vec![0.0; nn];
                let mut dref = vec![[0.0; 3]; nn];
                for c in 0..=p {
                    for b in 0..=p {
                        for a in 0..=p {
                            let l = a + (p + 1) * (b + (p + 1) * c);
                            nval[l] = nx[a] * ny[b] * nz[c];
                            dref[l] = [
                                dx[a] * ny[b] * nz[c],
                                nx[a] * dy[b] * nz[c],
                                nx[a] * ny[b] * dz[c],
                            ];
                        }
                    }
                }
                // Reference Jacobian dX/dxi.
                let mut jm = [[0.0; 3]; 3];
                let mut xq = [0.0; 3];
                for l in 0..nn {
                    let xn = mesh.nodes[el.nodes[l]];
                    for r in 0..3 {
                        xq[r] += nval[l] * xn[r];
                        for c in 0..3 {
                            jm[r][c] += xn[r] * dref[l][c];
                        }
                    }
                }
                let jf: V9 = [
                    jm[0][0], jm[0][1], jm[0][2], jm[1][0], jm[1][1], jm[1][2], jm[2][0], jm[2][1],
                    jm[2][2],
                ];
                let kit = material::det_kit(&jf);
                let det = kit.v;
                if det <= 0.0 {
                    return Err(Error::Inverted {
                        element: ei,
                        j: det,
                    });
                }
                // (dX/dxi)^-1 = cof^T / det.
                let mut ji = [[0.0; 3]; 3];
                for (r, row) in ji.iter_mut().enumerate() {
                    for (c, v) in row.iter_mut().enumerate() {
                        *v = kit.g[3 * c + r] / det;
                    }
                }
                for l in 0..nn {
                    let mut d = [0.0; 3];
                    for (c, dc) in d.iter_mut().enumerate() {
                        for r in 0..3 {
                            *dc += dref[l][r] * ji[r][c];
                        }
                    }
                    g.dndx.push(d);
                    g.n.push(nval[l]);
                }
                let w = wq * det;
                g.w.push(w);
                let npv = if n_p == 1 {
                    [1.0, 0.0, 0.0, 0.0]
                } else {
                    [1.0, xi[0], xi[1], xi[2]]
                };
                for r in 0..n_p {
                    for c in 0..n_p {
                        mm[r][c] += w * npv[r] * npv[c];
                    }
                }
                g.np.push(npv);
                g.xq.push(xq);
                volumes[match el.region {
                    Region::Muscle => 0,
                    Region::Aponeurosis => 1,
                }] += w;
            }
            g.minv = invert(n_p, &mm);
            geo.push(g);
        }
        // Dof maps.
        let ndof = mesh.n_dofs();
        let mut constrained = vec![false; ndof];
        for c in &mesh.constraints {
            constrained[c.dof] = true;
        }
        let mut free_of = vec![NONE; ndof];
        let mut free = Vec::new();
        for d in 0..ndof {
            if !constrained[d] {
                free_of[d] = free.len();
                free.push(d);
            }
        }
        // Sparsity (free-free CSC, full) and the all-dof mass CSR.
        let nf = free.len();
        let mut cols: Vec<Vec<usize>> = vec![Vec::new(); nf];
        let mut rows_all: Vec<Vec<usize>> = vec![Vec::new(); ndof];
        for el in &mesh.elements {
            let dofs: Vec<usize> = el
                .nodes
                .iter()
                .flat_map(|&n| [3 * n, 3 * n + 1, 3 * n + 2])
                .collect();
            for &r in &dofs {
                for &c in &dofs {
                    rows_all[r].push(c);
                    if free_of[r] != NONE && free_of[c] != NONE {
                        cols[free_of[c]].push(free_of[r]);
                    }
                }
            }
        }
        let mut col_ptr = vec![0usize; nf + 1];
        let mut row_idx = Vec::new();
        for (c, v) in cols.iter_mut().enumerate() {
            v.sort_unstable();
            v.dedup();
            row_idx.extend_from_slice(v);
            col_ptr[c + 1] = row_idx.len();
        }
        drop(cols);
        let mut mrp = vec![0usize; ndof + 1];
        let mut mci = Vec::new();
        for (r, v) in rows_all.iter_mut().enumerate() {
            v.sort_unstable();
            v.dedup();
            mci.extend_from_slice(v);
            mrp[r + 1] = mci.len();
        }
        drop(rows_all);
        let find = |col: usize, row: usize| -> usize {
            let s = &row_idx[col_ptr[col]..col_ptr[col + 1]];
            match s.binary_search(&row) {
                Ok(k) => col_ptr[col] + k,
                Err(_) => NONE,
            }
        };
        let nde = 3 * nn;
        let mut scatter = Vec::with_capacity(mesh.elements.len());
        for el in &mesh.elements {
            let dofs: Vec<usize> = el
                .nodes
                .iter()
                .flat_map(|&n| [3 * n, 3 * n + 1, 3 * n + 2])
                .collect();
            let mut s = vec![NONE; nde * nde];
            for (i, &r) in dofs.iter().enumerate() {
                for (j, &c) in dofs.iter().enumerate() {
                    let (fr, fc) = (free_of[r], free_of[c]);
                    if fr != NONE && fc != NONE {
                        s[i * nde + j] = find(fc, fr);
                    }
                }
            }
            scatter.push(s);
        }
        // Consistent mass matrix.
        let rho = mat.density;
        let mut mval = vec![0.0; mci.len()];
        let mut mass_free = vec![0.0; row_idx.len()];
        for (ei, el) in mesh.elements.iter().enumerate() {
            let g = &geo[ei];
            for q in 0..nq {
                let w = g.w[q] * rho;
                for a in 0..nn {
                    for b in 0..nn {
                        let v = w * g.n[q * nn + a] * g.n[q * nn + b];
                        for c in 0..3 {
                            let r = 3 * el.nodes[a] + c;
                            let cc = 3 * el.nodes[b] + c;
                            let row = &mci[mrp[r]..mrp[r + 1]];
                            if let Ok(k) = row.binary_search(&cc) {
                                mval[mrp[r] + k] += v;
                            }
                            let pos = scatter[ei][(3 * a + c) * nde + 3 * b + c];
                            if pos != NONE {
                                mass_free[pos] += v;
                            }
                        }
                    }
                }
            }
        }
        // Probe quadrature point.
        let mut probe = (0, 0);
        let mut best = f64::INFINITY;
        for (ei, g) in geo.iter().enumerate() {
            for (q, x) in g.xq.iter().enumerate() {
                let d = (0..3).map(|k| (x[k] - mesh.centre[k]).powi(2)).sum::<f64>();
                if d < best {
                    best = d;
                    probe = (ei, q);
                }
            }
        }
        let mut model = Model {
            mesh,
            mat,
            geo,
            nq,
            nn,
            n_p,
            free_of,
            free,
            col_ptr,
            row_idx,
            scatter,
            sym_chol: None,
            ldlt_values: Vec::new(),
            sym_lu: None,
            factor: Factor::None,
            mass: (mrp, mci, mval),
            mass_free,
            volumes,
            probe,
            solves: (0, 0),
        };
        let sym = model.symbolic();
        model.sym_chol =
            factorize_symbolic_cholesky(sym, Side::Lower, Default::default(), Default::default())
                .ok()
                .map(std::sync::Arc::new);
        Ok(model)
    }

    fn symbolic(&self) -> SymbolicSparseColMatRef<'_, usize> {
        let n = self.free.len();
        SymbolicSparseColMatRef::new_checked(n, n, &self.col_ptr, None, &self.row_idx)
    }

    /// Number of free (unknown) dofs.
    pub fn n_free(&self) -> usize {
        self.free.len()
    }

    /// Total reference volume (m^3).
    pub fn volume(&self) -> f64 {
        self.volumes[0] + self.volumes[1]
    }

    /// Muscle-region quadrature weights (0 in the aponeurosis), flat over (element, point).
    pub fn qp_weights(&self) -> Vec<f64> {
        let mut w = Vec::with_capacity(self.nq * self.geo.len());
        for (g, el) in self.geo.iter().zip(&self.mesh.elements) {
            let m = if el.region == Region::Muscle {
                1.0
            } else {
                0.0
            };
            w.extend(g.w.iter().map(|x| m * x));
        }
        w
    }

    /// Reference position of quadrature point `q` of element `e`.
    pub fn qp_position(&self, e: usize, q: usize) -> [f64; 3] {
        self.geo[e].xq[q]
    }

    /// `y = M x` over all dofs.
    pub fn mass_mul(&self, x: &[f64], y: &mut [f64]) {
        let (rp, ci, v) = &self.mass;
        for r in 0..y.len() {
            let mut s = 0.0;
            for k in rp[r]..rp[r + 1] {
                s += v[k] * x[ci[k]];
            }
            y[r] = s;
        }
    }

    /// Mass matrix values in the free-dof pattern.
    pub fn mass_free(&self) -> &[f64] {
        &self.mass_free
    }

    /// Element kernel: internal force `f_e`, tangent `k_e` (if requested) and the
    /// quadrature-point outputs (if `out` is given).
    pub fn element(
        &self,
        e: usize,
        u: &[f64],
        step: &StepData<'_>,
        tangent: bool,
        mut out: Option<&mut Vec<QpOut>>,
    ) -> Result<(Vec<f64>, Vec<f64>)> {
        let el = &self.mesh.elements[e];
        let g = &self.geo[e];
        let (nn, nq, n_p) = (self.nn, self.nq, self.n_p);
        let nde = 3 * nn;
        let mut ue = vec![[0.0; 3]; nn];
        for (a, &n) in el.nodes.iter().enumerate() {
            ue[a] = [u[3 * n], u[3 * n + 1], u[3 * n + 2]];
        }
        // Deformation gradients.
        let mut fq = vec![[0.0; 9]; nq];
        let mut jq = vec![0.0; nq];
        for q in 0..nq {
            let mut f: V9 = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
            for a in 0..nn {
                let d = g.dndx[q * nn + a];
                for i in 0..3 {
                    for jj in 0..3 {
                        f[3 * i + jj] += ue[a][i] * d[jj];
                    }
                }
            }
            let j = material::det_kit_value(&f);
            if j <= 0.0 {
                return Err(Error::Inverted { element: e, j });
            }
            fq[q] = f;
            jq[q] = j;
        }
        // Condensed dilatation and pressure.
        let mut rhs = [0.0; 4];
        for q in 0..nq {
            for r in 0..n_p {
                rhs[r] += g.w[q] * g.np[q][r] * jq[q];
            }
        }
        let mv = |v: &[f64; 4]| {
            let mut o = [0.0; 4];
            for r in 0..n_p {
                for c in 0..n_p {
                    o[r] += g.minv[r][c] * v[c];
                }
            }
            o
        };
        let jc = mv(&rhs);
        let kappa = self.mat.kappa;
        let mut jt = vec![0.0; nq];
        let mut prhs = [0.0; 4];
        let mut kjj = [[0.0; 4]; 4];
        for q in 0..nq {
            let mut v = 0.0;
            for r in 0..n_p {
                v += jc[r] * g.np[q][r];
            }
            if v <= 0.0 {
                return Err(Error::Inverted { element: e, j: v });
            }
            jt[q] = v;
            let (_, d1, d2) = material::vol(kappa, v);
            for r in 0..n_p {
                prhs[r] += g.w[q] * g.np[q][r] * d1;
                for c in 0..n_p {
                    kjj[r][c] += g.w[q] * d2 * g.np[q][r] * g.np[q][c];
                }
            }
        }
        let pc = mv(&prhs);
        let mut fe = vec![0.0; nde];
        let mut ke = if tangent {
            vec![0.0; nde * nde]
        } else {
            Vec::new()
        };
        let mut gm = if tangent {
            vec![[0.0; 4]; nde]
        } else {
            Vec::new()
        };
        let mut t = vec![[0.0; 9]; nde];
        let lam_prev = &step.lambda_prev[e * nq..(e + 1) * nq];
        for q in 0..nq {
            let mut pq = 0.0;
            for r in 0..n_p {
                pq += pc[r] * g.np[q][r];
            }
            let po = material::point(
                &self.mat,
                &PointIn {
                    f: &fq[q],
                    region: el.region,
                    a0: &el.fibre,
                    pressure: pq,
                    activation: if el.region == Region::Muscle {
                        step.activation
                    } else {
                        0.0
                    },
                    lambda_prev: lam_prev[q],
                    inv_dt: step.inv_dt,
                },
                tangent,
            );
            let w = g.w[q];
            let dn = &g.dndx[q * nn..(q + 1) * nn];
            for a in 0..nn {
                for i in 0..3 {
                    let mut s = 0.0;
                    for jj in 0..3 {
                        s += po.p[3 * i + jj] * dn[a][jj];
                    }
                    fe[3 * a + i] += w * s;
                }
            }
            if tangent {
                for a in 0..nn {
                    for i in 0..3 {
                        let row = &mut t[3 * a + i];
                        for (kl, rv) in row.iter_mut().enumerate() {
                            *rv = dn[a][0] * po.a[3 * i][kl]
                                + dn[a][1] * po.a[3 * i + 1][kl]
                                + dn[a][2] * po.a[3 * i + 2][kl];
                        }
                        let mut gd = 0.0;
                        for jj in 0..3 {
                            gd += po.dj[3 * i + jj] * dn[a][jj];
                        }
                        for r in 0..n_p {
                            gm[3 * a + i][r] += w * g.np[q][r] * gd;
                        }
                    }
                }
                // Node-pair blocks of the upper triangle (A has major symmetry).
                for a in 0..nn {
                    for b in a..nn {
                        let d = dn[b];
                        let mut blk = [[0.0; 3]; 3];
                        for (i, brow) in blk.iter_mut().enumerate() {
                            let tr = &t[3 * a + i];
                            for (k, v) in brow.iter_mut().enumerate() {
                                *v = w
                                    * (tr[3 * k] * d[0]
                                        + tr[3 * k + 1] * d[1]
                                        + tr[3 * k + 2] * d[2]);
                            }
                        }
                        for i in 0..3 {
                            for k in 0..3 {
                                ke[(3 * a + i) * nde + 3 * b + k] += blk[i][k];
                            }
                        }
                    }
                }
            }
            if let Some(o) = out.as_deref_mut() {
                let mut uq = [0.0; 3];
                for a in 0..nn {
                    let na = g.n[q * nn + a];
                    for i in 0..3 {
                        uq[i] += na * ue[a][i];
                    }
                }
                o.push(QpOut {
                    region: el.region,
                    w,
                    point: po,
                    psi_vol: material::vol(kappa, jt[q]).0,
                    u: uq,
                });
            }
        }
        if tangent {
            for a in 0..nn {
                for b in 0..a {
                    for i in 0..3 {
                        for k in 0..3 {
                            ke[(3 * a + i) * nde + 3 * b + k] = ke[(3 * b + k) * nde + 3 * a + i];
                        }
                    }
                }
            }
            // H = M^-1 K_JJ M^-1.
            let mut tmp = [[0.0; 4]; 4];
            let mut h = [[0.0; 4]; 4];
            for r in 0..n_p {
                for c in 0..n_p {
                    for k in 0..n_p {
                        tmp[r][c] += g.minv[r][k] * kjj[k][c];
                    }
                }
            }
            for r in 0..n_p {
                for c in 0..n_p {
                    for k in 0..n_p {
                        h[r][c] += tmp[r][k] * g.minv[k][c];
                    }
                }
            }
            let mut hg = vec![[0.0; 4]; nde];
            for b in 0..nde {
                for r in 0..n_p {
                    for c in 0..n_p {
                        hg[b][r] += h[r][c] * gm[b][c];
                    }
                }
            }
            for a in 0..nde {
                let krow = &mut ke[a * nde..(a + 1) * nde];
                for b in 0..nde {
                    let mut s = 0.0;
                    for r in 0..n_p {
                        s += gm[a][r] * hg[b][r];
                    }
                    krow[b] += s;
                }
            }
        }
        Ok((fe, ke))
    }

    /// Assemble the internal force (all dofs) and, if `tangent`, the tangent on the free dofs.
    pub fn assemble(&self, u: &[f64], step: &StepData<'_>, tangent: bool) -> Result<Assembled> {
        let parts: Vec<(Vec<f64>, Vec<f64>)> = (0..self.mesh.elements.len())
            .into_par_iter()
            .map(|e| self.element(e, u, step, tangent, None))
            .collect::<Result<Vec<_>>>()?;
        let mut f_int = vec![0.0; self.mesh.n_dofs()];
        let mut k = if tangent {
            vec![0.0; self.row_idx.len()]
        } else {
            Vec::new()
        };
        let nde = 3 * self.nn;
        for (e, (fe, ke)) in parts.iter().enumerate() {
            let el = &self.mesh.elements[e];
            for (a, &n) in el.nodes.iter().enumerate() {
                for i in 0..3 {
                    f_int[3 * n + i] += fe[3 * a + i];
                }
            }
            if tangent {
                let sc = &self.scatter[e];
                for idx in 0..nde * nde {
                    let pos = sc[idx];
                    if pos != NONE {
                        k[pos] += ke[idx];
                    }
                }
            }
        }
        Ok(Assembled { f_int, k })
    }

    /// Quadrature-point outputs of every element (post-processing).
    pub fn qp_outputs(&self, u: &[f64], step: &StepData<'_>) -> Result<Vec<QpOut>> {
        let parts: Vec<Vec<QpOut>> = (0..self.mesh.elements.len())
            .into_par_iter()
            .map(|e| {
                let mut o = Vec::with_capacity(self.nq);
                self.element(e, u, step, false, Some(&mut o)).map(|_| o)
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(parts.into_iter().flatten().collect())
    }

    /// Factorise `K` (free CSC pattern) for later [`Model::solve_factored`] calls: sparse
    /// symmetric LDL^T, or sparse LU if `lu` is set or a pivot of LDL^T breaks down. The
    /// factorisation is kept until the next call (modified Newton reuses it).
    pub fn factorize(&mut self, k: &[f64], lu: bool) -> Result<()> {
        let n = self.free.len();
        self.factor = Factor::None;
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &self.col_ptr, None, &self.row_idx);
        let mat = SparseColMatRef::new(sym, k);
        if let (Some(s), false) = (self.sym_chol.clone(), lu) {
            let s = &*s;
            let par = Par::rayon(0);
            self.ldlt_values.resize(s.len_val(), 0.0);
            let req = s.factorize_numeric_ldlt_scratch::<f64>(par, Default::default());
            let mut buf = MemBuffer::try_new(req).map_err(|e| Error::Solver(format!("{e:?}")))?;
            let stack = MemStack::new(&mut buf);
            let ok = s
                .factorize_numeric_ldlt(
                    &mut self.ldlt_values,
                    mat,
                    Side::Lower,
                    LdltRegularization::default(),
                    par,
                    stack,
                    Default::default(),
                )
                .is_ok();
            if ok && self.ldlt_values.iter().all(|v| v.is_finite()) {
                self.factor = Factor::Ldlt;
                return Ok(());
            }
        }
        if self.sym_lu.is_none() {
            self.sym_lu =
                Some(SymbolicLu::try_new(sym).map_err(|e| Error::Solver(format!("{e:?}")))?);
        }
        let s = self
            .sym_lu
            .clone()
            .ok_or_else(|| Error::Solver("no symbolic LU".into()))?;
        let f = Lu::try_new_with_symbolic(s, mat).map_err(|e| Error::Solver(format!("{e:?}")))?;
        self.factor = Factor::Lu(Box::new(f));
        Ok(())
    }

    /// Solve `K x = b` with the factorisation of the last [`Model::factorize`]; an error if
    /// there is none or the solution is not finite (then refactorise, e.g. with LU).
    pub fn solve_factored(&mut self, b: &[f64]) -> Result<Vec<f64>> {
        let n = self.free.len();
        if b.len() != n {
            return Err(Error::Solver(format!(
                "right-hand side has {} entries, the system {n}",
                b.len()
            )));
        }
        let mut rhs = Mat::<f64>::from_fn(n, 1, |i, _| b[i]);
        match &self.factor {
            Factor::None => return Err(Error::Solver("no factorisation to solve with".into())),
            Factor::Ldlt => {
                let s = self
                    .sym_chol
                    .clone()
                    .ok_or_else(|| Error::Solver("no symbolic Cholesky".into()))?;
                let par = Par::rayon(0);
                let req = s.solve_in_place_scratch::<f64>(1, par);
                let mut buf =
                    MemBuffer::try_new(req).map_err(|e| Error::Solver(format!("{e:?}")))?;
                let stack = MemStack::new(&mut buf);
                LdltRef::new(&s, &self.ldlt_values).solve_in_place_with_conj(
                    Conj::No,
                    rhs.as_mut(),
                    par,
                    stack,
                );
                self.solves.0 += 1;
            }
            Factor::Lu(f) => {
                rhs = f.solve(&rhs);
                self.solves.1 += 1;
            }
        }
        let x: Vec<f64> = (0..n).map(|i| rhs[(i, 0)]).collect();
        if x.iter().all(|v| v.is_finite()) {
            Ok(x)
        } else {
            Err(Error::Solver("the factorised solve is not finite".into()))
        }
    }

    /// Solve `K x = b` on the free dofs (`k` in the free CSC pattern): sparse symmetric
    /// LDL^T (supernodal, no pivoting: the tangent is symmetric but may be indefinite, e.g.
    /// under fibre tension), with sparse LU as the fallback when a pivot breaks down.
    pub fn solve(&mut self, k: &[f64], b: &[f64]) -> Result<Vec<f64>> {
        let n = self.free.len();
        let mut rhs = Mat::<f64>::from_fn(n, 1, |i, _| b[i]);
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &self.col_ptr, None, &self.row_idx);
        let mat = SparseColMatRef::new(sym, k);
        if let Some(s) = self.sym_chol.clone() {
            let s = &*s;
            let par = Par::rayon(0);
            self.ldlt_values.resize(s.len_val(), 0.0);
            let req = s
                .factorize_numeric_ldlt_scratch::<f64>(par, Default::default())
                .or(s.solve_in_place_scratch::<f64>(1, par));
            let mut buf = MemBuffer::try_new(req).map_err(|e| Error::Solver(format!("{e:?}")))?;
            let stack = MemStack::new(&mut buf);
            let ok = s
                .factorize_numeric_ldlt(
                    &mut self.ldlt_values,
                    mat,
                    Side::Lower,
                    LdltRegularization::default(),
                    par,
                    stack,
                    Default::default(),
                )
                .is_ok();
            if ok && self.ldlt_values.iter().all(|v| v.is_finite()) {
                let ldlt = LdltRef::new(s, &self.ldlt_values);
                ldlt.solve_in_place_with_conj(Conj::No, rhs.as_mut(), par, stack);
                if (0..n).all(|i| rhs[(i, 0)].is_finite()) {
                    self.solves.0 += 1;
                    return Ok((0..n).map(|i| rhs[(i, 0)]).collect());
                }
                rhs = Mat::<f64>::from_fn(n, 1, |i, _| b[i]);
            }
        }
        if self.sym_lu.is_none() {
            self.sym_lu =
                Some(SymbolicLu::try_new(sym).map_err(|e| Error::Solver(format!("{e:?}")))?);
        }
        let s = self
            .sym_lu
            .clone()
            .ok_or_else(|| Error::Solver("no symbolic LU".into()))?;
        let lu = Lu::try_new_with_symbolic(s, mat).map_err(|e| Error::Solver(format!("{e:?}")))?;
        self.solves.1 += 1;
        let x = lu.solve(&rhs);
        Ok((0..n).map(|i| x[(i, 0)]).collect())
    }
}
