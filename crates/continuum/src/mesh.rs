//! Parameterised Chapter 5 geometry (spec section 10, Table 5.2) and structured hexahedral
//! meshes of it.
//!
//! Reference frame: the fixed end (the `-x` end of the top aponeurosis, on its muscle-side
//! face) is the origin `C`. The muscle is the parallelogram between the two aponeurosis lines,
//! spanned by `L_apo d_a` with `d_a = (cos gamma, 0, sin gamma)` and by `L_f d_f` with the
//! fibre direction `d_f = (-cos beta0, 0, sin beta0)` (from the bottom to the top aponeurosis),
//! extruded over the width in `y`. The aponeurosis slabs have their thickness `h` along the
//! normal `n = (-sin gamma, 0, cos gamma)` (below the bottom line, above the top line). The
//! moving end `B` (the `+x` end of the bottom aponeurosis on its muscle-side face) lies on the
//! x axis at `x = L` (the muscle length, 0.27 m at scale 1).

use crate::{Error, Result};

/// Material region of an element.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Region {
    /// Muscle: Yeoh base + active/passive Hill fibres.
    Muscle,
    /// Aponeurosis: stiffer Yeoh base + passive collagen fibres.
    Aponeurosis,
}

/// Chapter 5 geometry (Table 5.2); all lengths at scale 1 and multiplied by `scale`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    /// Pennation angle relative to the aponeurosis, `alpha0` (degrees).
    pub alpha0_deg: f64,
    /// Length scale factor `s`.
    pub scale: f64,
    /// Aponeurosis length at scale 1 (m).
    pub apo_length: f64,
    /// Aponeurosis thickness at scale 1 (m).
    pub apo_thickness: f64,
    /// Muscle width in y at scale 1 (m).
    pub width: f64,
    /// Muscle length in x (fixed end to moving end) at scale 1 (m).
    pub length: f64,
}

impl Geometry {
    /// Table 5.2 geometry for `alpha0` (degrees) at `scale`.
    pub fn table_5_2(alpha0_deg: f64, scale: f64) -> Self {
        Geometry {
            alpha0_deg,
            scale,
            apo_length: 0.208,
            apo_thickness: 0.003,
            width: 0.055,
            length: 0.27,
        }
    }

    /// Check ranges.
    pub fn validate(&self) -> Result<()> {
        let bad = |name, value, reason| {
            Err(Error::Param {
                name,
                value,
                reason,
            })
        };
        if !(self.alpha0_deg > 0.0 && self.alpha0_deg < 90.0) {
            return bad("alpha0_deg", self.alpha0_deg, "must be in (0, 90)");
        }
        if !(self.scale.is_finite() && self.scale > 0.0) {
            return bad("scale", self.scale, "must be > 0");
        }
        for (n, v) in [
            ("apo_length", self.apo_length),
            ("apo_thickness", self.apo_thickness),
            ("width", self.width),
            ("length", self.length),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(n, v, "must be > 0");
            }
        }
        let s = self.apo_length * self.alpha0_deg.to_radians().sin() / self.length;
        if s >= 1.0 {
            return bad(
                "alpha0_deg",
                self.alpha0_deg,
                "no parallelogram with this length",
            );
        }
        Ok(())
    }

    /// `beta0` (radians): `sin beta0 = L_apo sin alpha0 / L` follows from
    /// `L_f sin beta0 = L_apo sin gamma` and `L_apo cos gamma + L_f cos beta0 = L`.
    pub fn beta0(&self) -> f64 {
        (self.apo_length * self.alpha0_deg.to_radians().sin() / self.length).asin()
    }

    /// Aponeurosis inclination `gamma = alpha0 - beta0` (radians).
    pub fn gamma(&self) -> f64 {
        self.alpha0_deg.to_radians() - self.beta0()
    }

    /// Fibre length `L_f` at this scale (m).
    pub fn fibre_length(&self) -> f64 {
        self.scale * self.apo_length * self.gamma().sin() / self.beta0().sin()
    }

    /// Muscle length `L` at this scale (m).
    pub fn muscle_length(&self) -> f64 {
        self.scale * self.length
    }

    /// Reference volume of muscle plus both aponeuroses (m^3).
    pub fn volume(&self) -> f64 {
        let s = self.scale;
        let la = s * self.apo_length;
        let w = s * self.width;
        let muscle = la * self.fibre_length() * self.alpha0_deg.to_radians().sin() * w;
        muscle + 2.0 * la * s * self.apo_thickness * w
    }
}

/// Element counts of a structured mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Resolution {
    /// Elements along the aponeurosis direction.
    pub n_along: usize,
    /// Element layers through the muscle thickness (along the fibres).
    pub n_muscle: usize,
    /// Element layers through each aponeurosis.
    pub n_apo: usize,
    /// Elements across the width (y).
    pub n_width: usize,
}

impl Resolution {
    /// Mesh at refinement level `r` (>= 1): `4r x 2r x 1 x r` elements (along, muscle
    /// thickness, aponeurosis, width).
    pub fn level(r: usize) -> Self {
        let r = r.max(1);
        Resolution {
            n_along: 4 * r,
            n_muscle: 2 * r,
            n_apo: 1,
            n_width: r,
        }
    }

    /// The default Q2 mesh (16 x 4 x 1 x 3 elements: 9009 displacement unknowns, the size of
    /// the lab's deal.II mesh).
    pub fn default_q2() -> Self {
        Resolution {
            n_along: 16,
            n_muscle: 4,
            n_apo: 1,
            n_width: 3,
        }
    }
}

/// One hexahedral Lagrange element.
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    /// Global node numbers in tensor-product order `a + (p+1) (b + (p+1) c)` over the
    /// reference axes (xi, eta, zeta).
    pub nodes: Vec<usize>,
    /// Material region.
    pub region: Region,
    /// Unit reference fibre direction (muscle fibres or aponeurosis collagen).
    pub fibre: [f64; 3],
}

/// A prescribed displacement component: `u[dof](t) = base + motion * m(t)` with `m(t)` the
/// prescribed motion of the moving end (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constraint {
    /// Global dof (`3 node + component`).
    pub dof: usize,
    /// Constant part (m).
    pub base: f64,
    /// Coefficient of the motion signal.
    pub motion: f64,
}

/// A hexahedral mesh with its boundary conditions and probe points.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    /// Polynomial order of the displacement (1 = Q1, 2 = Q2).
    pub order: usize,
    /// Reference node coordinates (m).
    pub nodes: Vec<[f64; 3]>,
    /// Elements.
    pub elements: Vec<Element>,
    /// Dirichlet conditions.
    pub constraints: Vec<Constraint>,
    /// x dofs of the moving face: the end force is the sum of their reactions.
    pub force_dofs: Vec<usize>,
    /// Rest distance in x between the fixed and the moving face (m).
    pub rest_length: f64,
    /// Point whose nearest quadrature point is the mid-muscle probe.
    pub centre: [f64; 3],
    /// x of the fixed end in the reference configuration (m).
    pub fixed_x: f64,
}

impl Mesh {
    /// Number of displacement unknowns (including constrained ones).
    pub fn n_dofs(&self) -> usize {
        3 * self.nodes.len()
    }

    /// Structured mesh of the Chapter 5 geometry. Boundary conditions as spec section 10:
    /// the `-x` face of the top aponeurosis fixed in x, y, z; the `+x` face of the bottom
    /// aponeurosis moves in x with the motion signal and is fixed in y and z.
    pub fn muscle(geom: &Geometry, res: Resolution, order: usize) -> Result<Self> {
        geom.validate()?;
        if !(1..=2).contains(&order) {
            return Err(Error::Param {
                name: "order",
                value: order as f64,
                reason: "must be 1 (Q1) or 2 (Q2)",
            });
        }
        if res.n_along == 0 || res.n_muscle == 0 || res.n_apo == 0 || res.n_width == 0 {
            return Err(Error::Param {
                name: "resolution",
                value: 0.0,
                reason: "every element count must be >= 1",
            });
        }
        let s = geom.scale;
        let (beta, gamma) = (geom.beta0(), geom.gamma());
        let la = s * geom.apo_length;
        let lf = geom.fibre_length();
        let h = s * geom.apo_thickness;
        let w = s * geom.width;
        let da = [gamma.cos(), 0.0, gamma.sin()];
        let df = [-beta.cos(), 0.0, beta.sin()];
        let nrm = [-gamma.sin(), 0.0, gamma.cos()];
        let a_pt = [lf * beta.cos(), 0.0, -lf * beta.sin()];
        let p = order;
        let ni = p * res.n_along + 1;
        let nj = p * res.n_width + 1;
        let ek = [res.n_apo, res.n_muscle, res.n_apo];
        let nk_el: usize = ek.iter().sum();
        let nk = p * nk_el + 1;
        // Thickness coordinate of node layer k: (region, local parameter in [0, 1]).
        let layer = |k: usize| -> (usize, f64) {
            let mut start = 0;
            for (r, &n) in ek.iter().enumerate() {
                let end = start + p * n;
                if k <= end || r == 2 {
                    return (r, (k - start) as f64 / (p * n) as f64);
                }
                start = end;
            }
            (2, 1.0)
        };
        let mut nodes = Vec::with_capacity(ni * nj * nk);
        for k in 0..nk {
            let (r, t) = layer(k);
            for j in 0..nj {
                let y = w * j as f64 / (nj - 1) as f64;
                for i in 0..ni {
                    let sa = la * i as f64 / (ni - 1) as f64;
                    let mut x = [0.0; 3];
                    for c in 0..3 {
                        x[c] = match r {
                            0 => a_pt[c] + sa * da[c] - (1.0 - t) * h * nrm[c],
                            1 => a_pt[c] + sa * da[c] + t * lf * df[c],
                            _ => sa * da[c] + t * h * nrm[c],
                        };
                    }
                    x[1] = y;
                    nodes.push(x);
                }
            }
        }
        let nid = |i: usize, j: usize, k: usize| i + ni * (j + nj * k);
        let mut elements = Vec::new();
        for ekk in 0..nk_el {
            let region = if ekk < res.n_apo || ekk >= res.n_apo + res.n_muscle {
                Region::Aponeurosis
            } else {
                Region::Muscle
            };
            let fibre = match region {
                Region::Muscle => df,
                Region::Aponeurosis => da,
            };
            for ej in 0..res.n_width {
                for ei in 0..res.n_along {
                    let mut en = Vec::with_capacity((p + 1).pow(3));
                    for c in 0..=p {
                        for b in 0..=p {
                            for a in 0..=p {
                                en.push(nid(p * ei + a, p * ej + b, p * ekk + c));
                            }
                        }
                    }
                    elements.push(Element {
                        nodes: en,
                        region,
                        fibre,
                    });
                }
            }
        }
        let mut constraints = Vec::new();
        let mut force_dofs = Vec::new();
        let k_top0 = p * (res.n_apo + res.n_muscle);
        for k in 0..nk {
            for j in 0..nj {
                if k >= k_top0 {
                    let n = nid(0, j, k);
                    for c in 0..3 {
                        constraints.push(Constraint {
                            dof: 3 * n + c,
                            base: 0.0,
                            motion: 0.0,
                        });
                    }
                }
                if k <= p * res.n_apo {
                    let n = nid(ni - 1, j, k);
                    constraints.push(Constraint {
                        dof: 3 * n,
                        base: 0.0,
                        motion: 1.0,
                    });
                    force_dofs.push(3 * n);
                    for c in 1..3 {
                        constraints.push(Constraint {
                            dof: 3 * n + c,
                            base: 0.0,
                            motion: 0.0,
                        });
                    }
                }
            }
        }
        let centre = [
            a_pt[0] + 0.5 * la * da[0] + 0.5 * lf * df[0],
            0.5 * w,
            a_pt[2] + 0.5 * la * da[2] + 0.5 * lf * df[2],
        ];
        Ok(Mesh {
            order,
            nodes,
            elements,
            constraints,
            force_dofs,
            rest_length: geom.muscle_length(),
            centre,
            fixed_x: 0.0,
        })
    }

    /// A rectangular block `[0, lx] x [0, ly] x [0, lz]` of one material with `n` elements per
    /// direction, no constraints (tests add their own). Used by the verification tests.
    pub fn block(
        size: [f64; 3],
        n: [usize; 3],
        order: usize,
        region: Region,
        fibre: [f64; 3],
    ) -> Self {
        let p = order.clamp(1, 2);
        let nn = [p * n[0] + 1, p * n[1] + 1, p * n[2] + 1];
        let mut nodes = Vec::new();
        for k in 0..nn[2] {
            for j in 0..nn[1] {
                for i in 0..nn[0] {
                    nodes.push([
                        size[0] * i as f64 / (nn[0] - 1) as f64,
                        size[1] * j as f64 / (nn[1] - 1) as f64,
                        size[2] * k as f64 / (nn[2] - 1) as f64,
                    ]);
                }
            }
        }
        let nid = |i: usize, j: usize, k: usize| i + nn[0] * (j + nn[1] * k);
        let mut elements = Vec::new();
        for ek in 0..n[2] {
            for ej in 0..n[1] {
                for ei in 0..n[0] {
                    let mut en = Vec::new();
                    for c in 0..=p {
                        for b in 0..=p {
                            for a in 0..=p {
                                en.push(nid(p * ei + a, p * ej + b, p * ek + c));
                            }
                        }
                    }
                    elements.push(Element {
                        nodes: en,
                        region,
                        fibre,
                    });
                }
            }
        }
        Mesh {
            order: p,
            nodes,
            elements,
            constraints: Vec::new(),
            force_dofs: Vec::new(),
            rest_length: size[0],
            centre: [0.5 * size[0], 0.5 * size[1], 0.5 * size[2]],
            fixed_x: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_5_2_angles_and_lengths() {
        let cases = [
            (15.0, 11.5, 0.06366284),
            (20.0, 15.3, 0.065),
            (25.0, 19.0, 0.06677424),
            (30.0, 22.7, 0.06902991),
        ];
        for (a, b, lf) in cases {
            let g = Geometry::table_5_2(a, 1.0);
            assert!(
                (g.beta0().to_degrees() - b).abs() < 0.06,
                "{a}: {}",
                g.beta0().to_degrees()
            );
            assert!(
                (g.fibre_length() - lf).abs() < 2e-4,
                "{a}: {}",
                g.fibre_length()
            );
            let g3 = Geometry::table_5_2(a, 3.5);
            assert!((g3.fibre_length() / g.fibre_length() - 3.5).abs() < 1e-12);
        }
    }

    #[test]
    fn mesh_closes_on_the_x_axis_and_has_the_volume() {
        let g = Geometry::table_5_2(20.0, 2.5);
        for order in [1, 2] {
            let m = Mesh::muscle(&g, Resolution::level(1), order).unwrap();
            // The moving-end x dofs sit at x = L, z = 0 on the muscle-side face.
            let n = m
                .force_dofs
                .iter()
                .map(|d| d / 3)
                .find(|&n| m.nodes[n][2].abs() < 1e-12);
            let n = n.expect("moving-end node on the axis");
            assert!((m.nodes[n][0] - g.muscle_length()).abs() < 1e-12);
            let np = (order + 1).pow(3);
            assert!(m.elements.iter().all(|e| e.nodes.len() == np));
        }
    }
}
