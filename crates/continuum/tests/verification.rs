//! Verification tests of the continuum model (issue 8 "must show").

use continuum::fem::{Model, StepData};
use continuum::material::{Materials, Yeoh};
use continuum::mesh::{Constraint, Geometry, Mesh, Region, Resolution};
use continuum::sim::{Protocol, Scheme, Simulation};

fn quick_model(alpha0: f64, scale: f64, order: usize, level: usize) -> Model {
    let g = Geometry::table_5_2(alpha0, scale);
    let mesh = Mesh::muscle(&g, Resolution::level(level), order).unwrap();
    Model::new(mesh, Materials::default()).unwrap()
}

/// The condensed element tangent (Q1-P0 and Q2-P1, with the fibre-velocity term) equals
/// the finite-difference derivative of the element force.
#[test]
fn element_tangent_matches_finite_differences() {
    for order in [1, 2] {
        let model = quick_model(20.0, 1.0, order, 1);
        let n = model.mesh.n_dofs();
        // A smooth, non-trivial displacement field.
        let mut u = vec![0.0; n];
        for (k, x) in model.mesh.nodes.iter().enumerate() {
            u[3 * k] = 0.01 * x[0] + 0.004 * (30.0 * x[2]).sin();
            u[3 * k + 1] = -0.006 * x[1] + 0.002 * (20.0 * x[0]).cos();
            u[3 * k + 2] = 0.003 * x[0] - 0.01 * x[2];
        }
        let lam = vec![0.995; model.nq * model.mesh.elements.len()];
        let step = StepData {
            activation: 0.8,
            inv_dt: 100.0,
            lambda_prev: &lam,
        };
        // One muscle element and one aponeurosis element.
        for e in [0usize, model.mesh.elements.len() / 2] {
            let (_, k) = model.element(e, &u, &step, true, None).unwrap();
            let el = &model.mesh.elements[e];
            let dofs: Vec<usize> = el
                .nodes
                .iter()
                .flat_map(|&n| [3 * n, 3 * n + 1, 3 * n + 2])
                .collect();
            let nde = dofs.len();
            let kmax = k.iter().fold(0.0f64, |a, b| a.max(b.abs()));
            let h = 1e-8;
            let mut worst = 0.0f64;
            for (j, &d) in dofs.iter().enumerate() {
                let mut up = u.clone();
                up[d] += h;
                let mut um = u.clone();
                um[d] -= h;
                let (fp, _) = model.element(e, &up, &step, false, None).unwrap();
                let (fm, _) = model.element(e, &um, &step, false, None).unwrap();
                for i in 0..nde {
                    let fd = (fp[i] - fm[i]) / (2.0 * h);
                    worst = worst.max((fd - k[i * nde + j]).abs() / kmax);
                }
            }
            assert!(
                worst < 1e-6,
                "order {order} element {e} ({:?}): tangent error {worst:.2e}",
                el.region
            );
        }
    }
}
