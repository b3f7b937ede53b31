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
//! several repetitions of 2 s simulated (4 cycles) from t = 0, timing the stepping loop only
//! in thread CPU time (the machine is shared; wall time would count the others' load)
//! (instantiation and initialization excluded on both sides); the overhead is
//! the median over interleaved pairs of (FMU - direct) / direct.
//!
//! Both sides run the default integrator (`Method::Auto`) and the compiled curves. Beside
//! them, in the same run, the old path: the library with Radau IIA and the exact Bezier
//! inversion, and the FMU with `integrator = "radau5"` (its curves are always compiled).

use std::path::PathBuf;

use fmi2_testkit::{Fmu, Slave, OK};
use mtu_fmu::input::{hermite, InputTrack};
use mtu_fmu::{vr, MtuFmu};
use muscle::chain::{Chain, EndCondition, Motion};
use muscle::curves::{CurveEvaluation, MuscleCurves};
use muscle::excitation::SquareWave;
use muscle::integrate::{Method, Tolerances};
use muscle::params::MuscleParams;
use muscle::simulation::Simulation;

const H: f64 = 1e-3;

/// `struct timespec` of Linux x86_64 / aarch64.
#[repr(C)]
struct Timespec {
    sec: i64,
    nsec: i64,
}

extern "C" {
    fn clock_gettime(clock: i32, tp: *mut Timespec) -> i32;
}

/// CPU time of the calling thread (s): `CLOCK_THREAD_CPUTIME_ID`, so that the other
/// processes on the shared machine do not count (wall time would).
fn thread_cpu_time() -> f64 {
    const CLOCK_THREAD_CPUTIME_ID: i32 = 3;
    let mut ts = Timespec { sec: 0, nsec: 0 };
    // SAFETY: clock_gettime from the C library std links; ts is a valid out pointer.
    let r = unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    if r != 0 {
        return f64::NAN;
    }
    ts.sec as f64 + ts.nsec as f64 * 1e-9
}

/// A stopwatch of thread CPU time.
struct Cpu(f64);
impl Cpu {
    fn now() -> Self {
        Cpu(thread_cpu_time())
    }
    fn elapsed(&self) -> f64 {
        thread_cpu_time() - self.0
    }
}
const STEPS: usize = 2000;
const REPS: usize = 15;
/// Repetitions of the old path (slower, so fewer).
const OLD_REPS: usize = 5;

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
fn direct(metabolics: bool, method: Method, curves: CurveEvaluation) -> (f64, f64, u64) {
    let (p, motion, exc) = condition();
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
    let curves = MuscleCurves::default().with_evaluation(curves);
    let mut chain = Chain::new(p, EndCondition::Prescribed(start), Some(curves)).expect("chain");
    if metabolics {
        chain.enable_metabolics(Default::default());
    }
    chain.set_excitation(exc.value_between(0.0, H)).expect("u");
    let mut sim = Simulation::with_method(chain, 0.0, 0.0, Tolerances::default(), method);
    let t = Cpu::now();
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
    let el = t.elapsed();
    std::hint::black_box(acc);
    (el, sim.observe().work, sim.stats().accepted)
}

fn through_fmi(fmu: &Fmu, metabolics: bool, method: Method) -> (f64, f64) {
    let (_, motion, exc) = condition();
    let guid = fmi2_slave::guid::<MtuFmu>();
    let s = Slave::instantiate(fmu, "bench", &guid, None, false).expect("instantiate");
    let b = [i32::from(metabolics)];
    assert_eq!(s.set_boolean(&[vr::METABOLICS], &b), OK);
    let name = std::ffi::CString::new(method.name()).expect("method name");
    let names = [name.as_ptr()];
    // SAFETY: live component, one value reference and one NUL-terminated string.
    let st = unsafe { (fmu.fmi2SetString)(s.c, [vr::INTEGRATOR].as_ptr(), 1, names.as_ptr()) };
    assert_eq!(st, OK);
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
    let t = Cpu::now();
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
    let el = t.elapsed();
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
        let (mut wd, mut steps) = (0.0, 0);
        let mut ratios = Vec::with_capacity(REPS);
        let (mut best_old, mut best_fmu_old) = (f64::INFINITY, f64::INFINITY);
        // interleaved pairs (the order alternates), so that both sides see the same machine
        // load; the overhead is the median of the paired ratios
        for rep in 0..REPS {
            let new = || direct(metabolics, Method::Auto, CurveEvaluation::Compiled);
            let ((d, w, n), (f, wf)) = if rep % 2 == 0 {
                let a = new();
                (a, through_fmi(&fmu, metabolics, Method::Auto))
            } else {
                let b = through_fmi(&fmu, metabolics, Method::Auto);
                (new(), b)
            };
            if rep < OLD_REPS {
                let (o, _, _) = direct(metabolics, Method::Radau5, CurveEvaluation::Exact);
                best_old = best_old.min(o);
                let (fo, _) = through_fmi(&fmu, metabolics, Method::Radau5);
                best_fmu_old = best_fmu_old.min(fo);
            }
            (wd, steps) = (w, n);
            best_d = best_d.min(d);
            best_f = best_f.min(f);
            ratios.push(f / d);
            if wd != wf {
                return Err(format!("the two sides disagree: work {wd} vs {wf}"));
            }
        }
        ratios.sort_by(f64::total_cmp);
        let overhead = ratios[REPS / 2] - 1.0;
        println!(
            "metabolics {:<5}: best direct {:8.2} us/step ({:6.0}x real time in CPU time), best FMU {:8.2} us/step ({:6.0}x); median paired overhead {:+.1} % (quartiles {:+.1} .. {:+.1} %) ({} integrator steps, work {wd:.9e} J identical); target <= 10 %: {}",
            metabolics,
            best_d / STEPS as f64 * 1e6,
            STEPS as f64 * H / best_d,
            best_f / STEPS as f64 * 1e6,
            STEPS as f64 * H / best_f,
            overhead * 100.0,
            (ratios[REPS / 4] - 1.0) * 100.0,
            (ratios[3 * REPS / 4] - 1.0) * 100.0,
            steps,
            if overhead <= 0.10 { "met" } else { "NOT met" }
        );
        println!(
            "                  old path: direct (radau5, exact curves) {:8.2} us/step, FMU (integrator = radau5) {:8.2} us/step; new FMU default {:.2}x faster than the old direct path, {:.2}x than the FMU with radau5",
            best_old / STEPS as f64 * 1e6,
            best_fmu_old / STEPS as f64 * 1e6,
            best_old / best_f,
            best_fmu_old / best_f
        );
    }
    Ok(())
}
