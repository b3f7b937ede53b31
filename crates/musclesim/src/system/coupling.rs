//! One macro step of each coupling scheme (Jacobi, Gauss-Seidel, iterative) and the inputs
//! it hands the FMUs: held values, interpolating polynomials, input derivatives.

use std::sync::Arc;
use std::time::Instant;

use super::{Algorithm, Simulation, Slot};
use crate::error::{Error, Result};
use crate::signal::Signal;

impl Simulation {
    pub(super) fn macro_step(&mut self, t1: f64) -> Result<()> {
        let t0 = self.t;
        let h = t1 - t0;
        match self.spec.algorithm {
            Algorithm::Jacobi => {
                for i in 0..self.insts.len() {
                    self.set_inputs_explicit(i, t0, t1, None)?;
                }
                for i in 0..self.insts.len() {
                    self.step_one(i, t0, h)?;
                }
                for i in 0..self.insts.len() {
                    self.read(i)?;
                }
            }
            Algorithm::GaussSeidel => {
                let mut start = std::mem::take(&mut self.start_buf);
                start.resize_with(self.values.len(), Vec::new);
                for (s, v) in start.iter_mut().zip(&self.values) {
                    s.clear();
                    s.extend_from_slice(v);
                }
                let r = (|| -> Result<()> {
                    for i in 0..self.insts.len() {
                        self.set_inputs_explicit(i, t0, t1, Some((&start, i)))?;
                        self.step_one(i, t0, h)?;
                        self.read(i)?;
                    }
                    Ok(())
                })();
                self.start_buf = start;
                r?;
            }
            Algorithm::Iterative => self.iterative_step(t0, t1)?,
        }
        self.stats.macro_steps += 1;
        self.t = t1;
        self.push_history();
        Ok(())
    }

    fn step_one(&mut self, i: usize, t0: f64, h: f64) -> Result<()> {
        let clock = Instant::now();
        let r = self.insts[i].do_step(t0, h, self.spec.algorithm != Algorithm::Iterative);
        self.stats.do_step_time += clock.elapsed();
        self.stats.do_steps += 1;
        r?;
        if self.insts[i].terminate_requested() {
            return Err(Error::Status {
                instance: self.insts[i].name().to_owned(),
                call: format!("fmi2DoStep(t = {t0}, h = {h})"),
                status: "a request to terminate".into(),
                messages: self.insts[i].take_messages(),
            });
        }
        Ok(())
    }

    /// Source value and derivatives at t0 for connection `ci`, extrapolating from t0.
    fn extrapolate(&mut self, ci: usize, t0: f64) -> Result<[f64; 3]> {
        let order = self.spec.input_order;
        match self.conn_slot[ci] {
            Slot::Signal(k) => {
                let s = &self.spec.signals[k].1;
                Ok([s.value(t0), s.derivative(t0, 1), s.derivative(t0, 2)])
            }
            Slot::Time => Ok([t0, 1.0, 0.0]),
            Slot::Out { comp, idx } => {
                let y0 = self.values[comp][idx];
                let mut d = [y0, 0.0, 0.0];
                if order == 0 {
                    return Ok(d);
                }
                let md = &self.spec.components[comp].fmu.md;
                if md.max_output_derivative_order >= order {
                    let vr = [self.reads[comp][idx]];
                    for k in 1..=order {
                        let mut out = [0.0];
                        self.insts[comp].get_output_derivatives(&vr, k as i32, &mut out)?;
                        d[k as usize] = out[0];
                    }
                    return Ok(d);
                }
                // Finite differences of the past communication points.
                if self.hist_n >= 2 {
                    let (ta, tb) = (self.hist_t[0], self.hist_t[1]);
                    let ya = self.hist[comp][0][idx];
                    let yb = self.hist[comp][1][idx];
                    if ta > tb {
                        d[1] = (ya - yb) / (ta - tb);
                    }
                }
                Ok(d)
            }
        }
    }

    /// Polynomial from (t0, y0) to (t1, y1) with, for order 2, the slope at t0 taken from
    /// the previous point (quadratic through t_prev, t0, t1).
    fn interpolate(&self, ci: usize, y0: f64, y1: f64, t0: f64, t1: f64) -> [f64; 3] {
        let h = t1 - t0;
        let s1 = (y1 - y0) / h;
        if self.spec.input_order < 2 || self.hist_n < 2 {
            return [y0, s1, 0.0];
        }
        let tp = self.hist_t[1];
        let yp = match self.conn_slot[ci] {
            Slot::Out { comp, idx } => self.hist[comp][1][idx],
            _ => return [y0, s1, 0.0],
        };
        if t0.partial_cmp(&tp) != Some(std::cmp::Ordering::Greater) {
            return [y0, s1, 0.0];
        }
        let s0 = (y0 - yp) / (t0 - tp);
        let c2 = (s1 - s0) / (t1 - tp); // second divided difference
                                        // p(t) = y0 + s1 (t - t0) + c2 (t - t0)(t - t1): p'(t0) = s1 - c2 h, p'' = 2 c2
        [y0, s1 - c2 * h, 2.0 * c2]
    }

    fn apply_inputs(&mut self, i: usize, polys: &[[f64; 3]], zoh_values: &[f64]) -> Result<()> {
        let inputs = Arc::clone(&self.inputs);
        let vrs = &inputs[i].0;
        if !self.interp[i] {
            return self.insts[i].set_reals(vrs, zoh_values);
        }
        // Piecewise-constant sources (square waves, constants) are held: steps end at
        // their switches, so they need no derivatives (and an FMU may hold such an input
        // without accepting derivatives for it).
        let mut values = Vec::with_capacity(vrs.len());
        let mut smooth = Vec::with_capacity(vrs.len());
        for (k, &ci) in self.inputs[i].1.iter().enumerate() {
            let held = matches!(self.conn_slot[ci], Slot::Signal(j)
                if matches!(self.spec.signals[j].1, Signal::Square { .. } | Signal::Constant(_)));
            values.push(if held { zoh_values[k] } else { polys[k][0] });
            if !held {
                smooth.push(k);
            }
        }
        self.insts[i].set_reals(vrs, &values)?;
        if smooth.is_empty() {
            return Ok(());
        }
        let svrs: Vec<u32> = smooth.iter().map(|&k| vrs[k]).collect();
        for order in 1..=self.spec.input_order {
            let d: Vec<f64> = smooth.iter().map(|&k| polys[k][order as usize]).collect();
            self.insts[i].set_input_derivatives(&svrs, order as i32, &d)?;
        }
        Ok(())
    }

    /// Explicit schemes. `gs = Some((values at t0, i))` marks Gauss-Seidel: sources with
    /// index < i have already stepped.
    fn set_inputs_explicit(
        &mut self,
        i: usize,
        t0: f64,
        t1: f64,
        gs: Option<(&Vec<Vec<f64>>, usize)>,
    ) -> Result<()> {
        if self.inputs[i].0.is_empty() {
            return Ok(());
        }
        let inputs = Arc::clone(&self.inputs);
        let conns = &inputs[i].1;
        let mut polys = Vec::with_capacity(conns.len());
        let mut zoh = Vec::with_capacity(conns.len());
        for &ci in conns {
            let slot = self.conn_slot[ci];
            let stepped = match (gs, slot) {
                (Some((start, order_i)), Slot::Out { comp, idx }) if comp < order_i => {
                    Some((start[comp][idx], self.values[comp][idx]))
                }
                _ => None,
            };
            match stepped {
                Some((y0, y1)) => {
                    polys.push(self.interpolate(ci, y0, y1, t0, t1));
                    zoh.push(y1);
                }
                None => {
                    let p = self.extrapolate(ci, t0)?;
                    zoh.push(match slot {
                        Slot::Signal(k) => self.spec.signals[k].1.value_over(t0, t1),
                        _ => p[0],
                    });
                    polys.push(p);
                }
            }
        }
        self.apply_inputs(i, &polys, &zoh)
    }

    fn iterative_step(&mut self, t0: f64, t1: f64) -> Result<()> {
        let n = self.insts.len();
        for i in 0..n {
            match &mut self.states[i] {
                Some(st) => self.insts[i].update_saved_state(st)?,
                None => self.states[i] = Some(self.insts[i].save_state()?),
            }
        }
        let start = self.values.clone();
        // Initial estimate of the values at t1: extrapolation.
        let h = t1 - t0;
        let mut est: Vec<f64> = Vec::with_capacity(self.conn_slot.len());
        for ci in 0..self.conn_slot.len() {
            let p = match self.conn_slot[ci] {
                Slot::Out { .. } => {
                    let saved = self.spec.input_order;
                    self.spec.input_order = saved.max(1);
                    let p = self.extrapolate(ci, t0);
                    self.spec.input_order = saved;
                    p?
                }
                _ => [0.0; 3],
            };
            est.push(p[0] + p[1] * h + 0.5 * p[2] * h * h);
        }
        let mut residual = f64::INFINITY;
        let mut iter = 0;
        while iter < self.spec.max_iterations {
            if iter > 0 {
                for i in 0..n {
                    if let Some(st) = &self.states[i] {
                        self.insts[i].restore_state(st)?;
                    }
                }
                self.stats.repetitions += 1;
            }
            let mut change: f64 = 0.0;
            let inputs = Arc::clone(&self.inputs);
            for i in 0..n {
                let conns = &inputs[i].1;
                let mut polys = Vec::with_capacity(conns.len());
                let mut zoh = Vec::with_capacity(conns.len());
                for &ci in conns {
                    match self.conn_slot[ci] {
                        Slot::Out { comp, idx } => {
                            let y0 = start[comp][idx];
                            polys.push(self.interpolate(ci, y0, est[ci], t0, t1));
                            zoh.push(0.5 * (y0 + est[ci]));
                        }
                        s @ (Slot::Signal(_) | Slot::Time) => {
                            let p = self.extrapolate(ci, t0)?;
                            zoh.push(self.slot_value(s, t0, t1));
                            polys.push(p);
                        }
                    }
                }
                if !conns.is_empty() {
                    self.apply_inputs(i, &polys, &zoh)?;
                }
                self.step_one(i, t0, h)?;
                self.read(i)?;
                // Update the estimates of connections fed by i (Gauss-Seidel within the
                // repetition) and measure how much they moved.
                for (ci, e) in est.iter_mut().enumerate() {
                    if let Slot::Out { comp, idx } = self.conn_slot[ci] {
                        if comp == i {
                            let y = self.values[comp][idx];
                            let m = self.magnitude[ci].max(y.abs()).max(1e-300);
                            self.magnitude[ci] = m;
                            change = change.max((y - *e).abs() / m);
                            *e = y;
                        }
                    }
                }
            }
            residual = change;
            iter += 1;
            if residual <= self.spec.tolerance {
                break;
            }
        }
        if residual > self.spec.tolerance {
            self.stats.unconverged_steps += 1;
        }
        if residual.is_finite() {
            self.stats.max_residual = self.stats.max_residual.max(residual);
        }
        Ok(())
    }
}
