//! DoStep throughput of the mtu FMU against calling the library directly with the same
//! stepping (the Chapter 4 condition: rat plantaris, 16 masses, 2 Hz sinusoid +-5 % about
//! L0, excitation duty 0.4 from 25 ms before shortening, 1 ms communication steps).
//!
//! ```sh
//! cargo build --release -p mtu-fmu && cargo bench -p mtu-fmu --bench dostep
//! ```
//!
//! Per step, both sides do the same work: set the excitation, hand over the MTU length with
//! its first and second derivative, build the step's Hermite polynomial, integrate 1 ms, and
//! read force, muscle length, activation and work. The FMU side does it through the C ABI of
//! the built `libmtu_fmu.so` (`MTU_FMU_SO` overrides the path). Each figure is the best of
//! several repetitions of 2 s simulated (4 cycles) from t = 0; the overhead is
//! (FMU - direct) / direct.

use std::path::PathBuf;
use std::time::Instant;

use fmi2_testkit::{Fmu, Slave, OK};
use mtu_fmu::input::{hermite, InputTrack};
use mtu_fmu::{vr, MtuFmu};
use muscle::chain::{Chain, EndCondition, Motion};
use muscle::excitation::SquareWave;
use muscle::integrate::Tolerances;
use muscle::params::MuscleParams;
use muscle::simulation::Simulation;

const H: f64 = 1e-3;
const STEPS: usize = 2000;
const REPS: usize = 7;

fn condition() -> (MuscleParams, Motion, SquareWave) {
    let p = MuscleParams::preset("rat_plantaris").expect("preset");
    let l0 = p.derived().l0;
    (
        p,
        Motion::sinusoid(l0, 0.05 * l0, 2.0),
        SquareWave::chapter4(1.0),
    )
}

/// The library alone, stepped as the FMU steps it. Returns (seconds, work, steps taken).
fn direct(metabolics: bool) -> (f64, f64, u64) {
    let (p, motion, exc) = condition();
    let t = Instant::now();
    let (x0, v0, a0) = motion.eval(0.0);
    let mut track = InputTrack::new(0.0, x0);
    track.pending_v = Some(v0);
    track.pending_a = Some(a0);
    track.commit(0.0);
    let [x, v, a, j] = track.taylor;
    let start = Motion::Polynomial {
        t0: 0.0,
        c: [x, v, 0.5 * a, j / 6.0],
    };
    let mut chain = Chain::new(p, EndCondition::Prescribed(start), None).expect("chain");
    if metabolics {
        chain.enable_metabolics(Default::default());
    }
    chain.set_excitation(exc.value_between(0.0, H)).expect("u");
    let mut sim = Simulation::new(chain, 0.0, 0.0, Tolerances::default());
    let mut acc = 0.0;
    for k in 0..STEPS {
        let t = k as f64 * H;
        let (x, v, a) = motion.eval(t);
        track.pending_x = Some(x);
        track.pending_v = Some(v);
        track.pending_a = Some(a);
        sim.set_excitation(exc.value_between(t, t + H)).expect("u");
        track.commit(t);
        let (xs, vs) = match sim.chain().end() {
            EndCondition::Prescribed(m) => {
                let (x, v, _) = m.eval(t);
                (x, v)
            }
            EndCondition::Load(_) => (0.0, 0.0),
        };
        let (xe, ve) = track.eval(t + H);
        sim.set_motion(
            Motion::Polynomial {
                t0: t,
                c: hermite(xs, vs, xe, ve, H),
            },
            false,
        )
        .expect("motion");
        sim.advance_to(t + H).expect("step");
        let o = sim.observe();
        acc += o.force + o.muscle_length + o.activation;
    }
    let el = t.elapsed().as_secs_f64();
    std::hint::black_box(acc);
    (el, sim.observe().work, sim.stats().accepted)
}

fn through_fmi(fmu: &Fmu, metabolics: bool) -> (f64, f64) {
    let (_, motion, exc) = condition();
    let guid = fmi2_slave::guid::<MtuFmu>();
    let t = Instant::now();
    let s = Slave::instantiate(fmu, "bench", &guid, None, false).expect("instantiate");
    let b = [i32::from(metabolics)];
    assert_eq!(s.set_boolean(&[vr::METABOLICS], &b), OK);
    assert_eq!(s.setup(0.0, None), OK);
    assert_eq!(s.enter_init(), OK);
    let (x, v, a) = motion.eval(0.0);
    let io = [vr::EXCITATION, vr::MTU_LENGTH];
    let dv = [vr::MTU_LENGTH, vr::MTU_LENGTH];
    assert_eq!(s.set_real(&io, &[exc.value_between(0.0, H), x]), OK);
    assert_eq!(s.set_input_derivatives(&dv, &[1, 2], &[v, a]), OK);
    assert_eq!(s.exit_init(), OK);
    let outs = [vr::FORCE, vr::MUSCLE_LENGTH, vr::ACTIVATION, vr::WORK];
    let mut out = [0.0; 4];
    let mut acc = 0.0;
    for k in 0..STEPS {
        let t = k as f64 * H;
        let (x, v, a) = motion.eval(t);
        assert_eq!(s.set_real(&io, &[exc.value_between(t, t + H), x]), OK);
        assert_eq!(s.set_input_derivatives(&dv, &[1, 2], &[v, a]), OK);
        assert_eq!(s.do_step(t, H), OK);
        // SAFETY: live component, arrays of the stated length.
        let st = unsafe { (fmu.fmi2GetReal)(s.c, outs.as_ptr(), 4, out.as_mut_ptr()) };
        assert_eq!(st, OK);
        acc += out[0] + out[1] + out[2];
    }
    let el = t.elapsed().as_secs_f64();
    std::hint::black_box(acc);
    (el, out[3])
}

fn main() -> Result<(), String> {
    let so = std::env::var_os("MTU_FMU_SO")
        .map(PathBuf::from)
        .or_else(|| {
            let exe = std::env::current_exe().ok()?;
            Some(exe.parent()?.parent()?.join("libmtu_fmu.so"))
        })
        .ok_or("no path for libmtu_fmu.so")?;
    let fmu = Fmu::load(&so)
        .map_err(|e| format!("{e} (run `cargo build --release -p mtu-fmu` first)"))?;
    println!(
        "mtu FMU DoStep throughput, Chapter 4 condition, 1 ms steps, {} s simulated, best of {REPS}; {} logical cores, single thread",
        STEPS as f64 * H,
        std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
    );
    for metabolics in [true, false] {
        let mut best_d = f64::INFINITY;
        let mut best_f = f64::INFINITY;
        let (mut wd, mut wf, mut steps) = (0.0, 0.0, 0);
        // interleaved repetitions, so that both sides see the same machine load
        for _ in 0..REPS {
            let (d, w, n) = direct(metabolics);
            best_d = best_d.min(d);
            wd = w;
            steps = n;
            let (f, w) = through_fmi(&fmu, metabolics);
            best_f = best_f.min(f);
            wf = w;
        }
        if wd != wf {
            return Err(format!("the two sides disagree: work {wd} vs {wf}"));
        }
        let overhead = (best_f - best_d) / best_d;
        println!(
            "metabolics {:<5}: direct {:8.2} us/step ({:6.0}x real time), FMU {:8.2} us/step ({:6.0}x), overhead {:+.1} % ({} integrator steps, work {wd:.9e} J identical); target <= 10 %: {}",
            metabolics,
            best_d / STEPS as f64 * 1e6,
            STEPS as f64 * H / best_d,
            best_f / STEPS as f64 * 1e6,
            STEPS as f64 * H / best_f,
            overhead * 100.0,
            steps,
            if overhead <= 0.10 { "met" } else { "NOT met" }
        );
    }
    Ok(())
}
