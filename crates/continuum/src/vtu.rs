//! ASCII XML VTU output for ParaView: node displacement, velocity and kinetic energy density
//! `rho |v|^2 / 2`, and per-cell fibre stretch, activation, elastic energy density and region
//! (Q2 elements are written as 8 linear sub-hexahedra); [`write_pvd`] collects written states
//! into a ParaView time series (`.pvd`).

use crate::fem::{QpOut, StepData};
use crate::mesh::Region;
use crate::sim::Simulation;
use crate::Result;
use std::fmt::Write as _;

/// Write the current state of `sim` to `path`.
pub fn write(sim: &Simulation, path: &std::path::Path) -> Result<()> {
    let model = &sim.model;
    let mesh = &model.mesh;
    let lam = vec![1.0; model.nq * mesh.elements.len()];
    let qps: Vec<QpOut> = model.qp_outputs(
        &sim.u,
        &StepData {
            activation: sim.activation,
            inv_dt: 0.0,
            lambda_prev: &lam,
        },
    )?;
    let p = mesh.order;
    let mut cells: Vec<([usize; 8], usize)> = Vec::new();
    for (e, el) in mesh.elements.iter().enumerate() {
        let id = |a: usize, b: usize, c: usize| el.nodes[a + (p + 1) * (b + (p + 1) * c)];
        for c in 0..p {
            for b in 0..p {
                for a in 0..p {
                    cells.push((
                        [
                            id(a, b, c),
                            id(a + 1, b, c),
                            id(a + 1, b + 1, c),
                            id(a, b + 1, c),
                            id(a, b, c + 1),
                            id(a + 1, b, c + 1),
                            id(a + 1, b + 1, c + 1),
                            id(a, b + 1, c + 1),
                        ],
                        e,
                    ));
                }
            }
        }
    }
    // Element means of the point quantities.
    let nq = model.nq;
    let mut stretch = vec![0.0; mesh.elements.len()];
    let mut psi = vec![0.0; mesh.elements.len()];
    for e in 0..mesh.elements.len() {
        let q = &qps[e * nq..(e + 1) * nq];
        let w: f64 = q.iter().map(|x| x.w).sum();
        stretch[e] = q.iter().map(|x| x.w * x.point.lambda).sum::<f64>() / w;
        psi[e] = q
            .iter()
            .map(|x| x.w * (x.point.psi_base + x.point.psi_fibre_passive + x.psi_vol))
            .sum::<f64>()
            / w;
    }
    let mut s = String::new();
    let _ = writeln!(s, "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n<UnstructuredGrid>");
    let _ = writeln!(
        s,
        "<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">",
        mesh.nodes.len(),
        cells.len()
    );
    let _ = writeln!(
        s,
        "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">"
    );
    for (n, x) in mesh.nodes.iter().enumerate() {
        let _ = writeln!(
            s,
            "{} {} {}",
            x[0] + sim.u[3 * n],
            x[1] + sim.u[3 * n + 1],
            x[2] + sim.u[3 * n + 2]
        );
    }
    let _ = writeln!(
        s,
        "</DataArray></Points>\n<PointData Vectors=\"displacement\">"
    );
    for (name, f) in [("displacement", &sim.u), ("velocity", &sim.v)] {
        let _ = writeln!(s, "<DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"3\" format=\"ascii\">");
        for n in 0..mesh.nodes.len() {
            let _ = writeln!(s, "{} {} {}", f[3 * n], f[3 * n + 1], f[3 * n + 2]);
        }
        let _ = writeln!(s, "</DataArray>");
    }
    let rho = model.mat.density;
    let _ = writeln!(
        s,
        "<DataArray type=\"Float64\" Name=\"kinetic_energy_density\" format=\"ascii\">"
    );
    for n in 0..mesh.nodes.len() {
        let v2: f64 = (0..3).map(|i| sim.v[3 * n + i].powi(2)).sum();
        let _ = writeln!(s, "{}", 0.5 * rho * v2);
    }
    let _ = writeln!(s, "</DataArray>");
    let _ = writeln!(s, "</PointData>\n<CellData>");
    let _ = writeln!(
        s,
        "<DataArray type=\"Float64\" Name=\"activation\" format=\"ascii\">"
    );
    for (_, e) in &cells {
        let a = match mesh.elements[*e].region {
            Region::Muscle => sim.activation,
            Region::Aponeurosis => 0.0,
        };
        let _ = writeln!(s, "{a}");
    }
    let _ = writeln!(s, "</DataArray>");
    let _ = writeln!(
        s,
        "<DataArray type=\"Float64\" Name=\"fibre_stretch\" format=\"ascii\">"
    );
    for (_, e) in &cells {
        let _ = writeln!(s, "{}", stretch[*e]);
    }
    let _ = writeln!(s, "</DataArray>\n<DataArray type=\"Float64\" Name=\"elastic_energy_density\" format=\"ascii\">");
    for (_, e) in &cells {
        let _ = writeln!(s, "{}", psi[*e]);
    }
    let _ = writeln!(
        s,
        "</DataArray>\n<DataArray type=\"Int32\" Name=\"region\" format=\"ascii\">"
    );
    for (_, e) in &cells {
        let r = match mesh.elements[*e].region {
            Region::Muscle => 0,
            Region::Aponeurosis => 1,
        };
        let _ = writeln!(s, "{r}");
    }
    let _ = writeln!(s, "</DataArray>\n</CellData>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">");
    for (c, _) in &cells {
        let _ = writeln!(
            s,
            "{} {} {} {} {} {} {} {}",
            c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]
        );
    }
    let _ = writeln!(
        s,
        "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">"
    );
    for k in 0..cells.len() {
        let _ = writeln!(s, "{}", 8 * (k + 1));
    }
    let _ = writeln!(
        s,
        "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">"
    );
    for _ in 0..cells.len() {
        let _ = writeln!(s, "12");
    }
    let _ = writeln!(
        s,
        "</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>"
    );
    std::fs::write(path, s)?;
    Ok(())
}

/// Write a ParaView collection `path` (`.pvd`) of the VTU files `frames` (time in s, file
/// name relative to the collection's directory).
pub fn write_pvd(path: &std::path::Path, frames: &[(f64, String)]) -> Result<()> {
    let mut s = String::new();
    let _ = writeln!(s, "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n<Collection>");
    for (t, f) in frames {
        let _ = writeln!(
            s,
            "<DataSet timestep=\"{t}\" group=\"\" part=\"0\" file=\"{f}\"/>"
        );
    }
    let _ = writeln!(s, "</Collection>\n</VTKFile>");
    std::fs::write(path, s)?;
    Ok(())
}
