//! Cycle analysis: work per cycle, and the 3-harmonic Fourier fit used for accelerations
//! (`musclestats::harmonic::Fourier3`, shared with the scenario engine).

pub use musclestats::harmonic::Fourier3;

/// Net work per cycle done by the muscle on its end, `W = -\oint F dl` (trapezoid rule).
pub fn work(length: &[f64], force: &[f64]) -> f64 {
    let mut w = 0.0;
    for k in 1..length.len().min(force.len()) {
        w -= 0.5 * (force[k] + force[k - 1]) * (length[k] - length[k - 1]);
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn work_of_a_counter_clockwise_loop_is_positive() {
        // Force high while shortening (l decreasing), low while lengthening.
        let n = 400;
        let (mut l, mut f) = (Vec::new(), Vec::new());
        for k in 0..=n {
            let ph = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            l.push(1.0 + 0.1 * ph.cos());
            f.push(1.0 + 0.5 * ph.sin());
        }
        // -\oint F dl = -\int (1 + 0.5 sin)(-0.1 sin) dph = 0.05 pi.
        assert!((work(&l, &f) - 0.05 * std::f64::consts::PI).abs() < 1e-4);
    }
}
