//! Real-time factor of the Chapter 3 control condition, the old path (Radau IIA, exact
//! Bezier inversion) and the new default (`Method::Auto`, compiled curves) side by side in
//! one run.
//!
//! `cargo bench -p muscle --bench realtime` — for each model, runs the oscillator-coupled
//! muscle to steady state (not timed), then times 10 steady cycles (f = 1 Hz, u_max = 1,
//! fast fibres, Table 2.3), single thread, best of several repetitions, and prints
//! simulated seconds per second of the thread's CPU time (`CLOCK_THREAD_CPUTIME_ID`: the
//! machine is shared, and wall time would count the others' load):
//!
//! - at the default tolerances (`rtol = atol = 1e-6`), for each path;
//! - at equal accuracy: each path at the loosest tolerance of 1e-6, 3e-7, 1e-7, ... whose
//!   steady-state W* (mean of the 10 timed cycles) is within 1e-7 relative of the reference
//!   (Radau IIA at rtol = atol = 1e-11), and the speed-up of the new path there.
//!
//! Floors: at equal accuracy the root model >= 3x and the 16-mass chain at s = 1 >= 2.5x
//! faster; at the defaults root >= 30 000x, 16 masses (s = 1) >= 1 000x, (s = 100) >= 400x,
//! 64 masses >= 250x real time. A name filter runs only the matching cases:
//! `cargo bench -p muscle --bench realtime -- root`; `--table` also prints every rung,
//! `--quick` only the default tolerances.
use muscle::analysis::{run_cycles, CycleOptions};
use muscle::chain::{quad, Chain, EndCondition};
use muscle::curves::{CurveEvaluation, MuscleCurves};
use muscle::excitation::SquareWave;
use muscle::integrate::{Method, Tolerances};
use muscle::params::{MuscleParams, OscillatorParams};
use muscle::simulation::Simulation;

/// `struct timespec` of Linux x86_64 / aarch64.
#[repr(C)]
struct Timespec {
    sec: i64,
    nsec: i64,
}

extern "C" {
    fn clock_gettime(clock: i32, tp: *mut Timespec) -> i32;
}

/// CPU time of the calling thread (s).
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

/// W* accuracy at which the paths are compared (relative).
const EQUAL_ACCURACY: f64 = 1e-7;
/// Tolerance ladder for the equal-accuracy comparison.
const LADDER: [f64; 7] = [1e-6, 3e-7, 1e-7, 3e-8, 1e-8, 3e-9, 1e-9];

/// One way of integrating: a method, a curve evaluation and a label.
#[derive(Clone, Copy)]
struct Path {
    label: &'static str,
    method: Method,
    curves: CurveEvaluation,
}

const OLD: Path = Path {
    label: "old: radau5, exact curves",
    method: Method::Radau5,
    curves: CurveEvaluation::Exact,
};
const NEW: Path = Path {
    label: "new: auto, compiled curves",
    method: Method::Auto,
    curves: CurveEvaluation::Compiled,
};
/// Radau IIA with the compiled curves (what the curves alone gain).
const RADAU_COMPILED: Path = Path {
    label: "radau5, compiled curves",
    method: Method::Radau5,
    curves: CurveEvaluation::Compiled,
};
/// RODAS4 with the compiled curves (what `auto` runs on the chain).
const RODAS_COMPILED: Path = Path {
    label: "rodas4, compiled curves",
    method: Method::Rodas4,
    curves: CurveEvaluation::Compiled,
};
/// The reference: Radau IIA at rtol 1e-11 with the exact inversion.
const REFERENCE: Path = OLD;

struct Case {
    name: &'static str,
    n_masses: usize,
    scale: f64,
    /// Real-time floor at the default tolerances (0: none).
    floor: f64,
    /// Speed-up floor at equal accuracy (0: none).
    speedup_floor: f64,
}

/// One timed measurement.
struct Timing {
    /// Mean W* (J/kg) of the timed cycles.
    w_star: f64,
    /// Best wall time of 10 cycles (s).
    wall: f64,
    steps: u64,
    rhs: u64,
    active: Method,
}

fn measure(case: &Case, path: Path, rtol: f64) -> Result<Timing, muscle::Error> {
    let mut p = MuscleParams::preset("fibre_bundle_fast")?;
    p.n_masses = case.n_masses;
    p.scale = case.scale;
    let load = OscillatorParams::default().load(&p);
    let curves = MuscleCurves::default().with_evaluation(path.curves);
    let chain = Chain::new(p, EndCondition::Load(load), Some(curves))?;
    let exc = SquareWave::chapter3_control();
    let tol = Tolerances {
        rtol,
        atol: rtol,
        ..Default::default()
    };
    let mut sim = Simulation::with_method(chain, 0.0, 0.0, tol, path.method);
    let opts = CycleOptions {
        samples: 0,
        ..Default::default()
    };
    run_cycles(&mut sim, &exc, &opts)?;
    let mass = sim.chain().derived().mass;
    // Best of several repetitions of 10 steady cycles from the same steady state.
    let start = sim.clone();
    let reps = if case.n_masses == 0 { 50 } else { 5 };
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..reps {
        let mut s = start.clone();
        let (w0, a0, r0) = (s.q()[quad::W_END], s.stats().accepted, s.stats().rhs_evals);
        let t_end = s.t() + 10.0;
        let t = thread_cpu_time();
        s.advance_with(&exc, t_end)?;
        best = best.min(thread_cpu_time() - t);
        out = Some(Timing {
            w_star: (s.q()[quad::W_END] - w0) / mass / 10.0,
            wall: best,
            steps: s.stats().accepted - a0,
            rhs: s.stats().rhs_evals - r0,
            active: s.active_method(),
        });
    }
    out.ok_or_else(|| muscle::Error::Simulation("no repetition ran".into()))
}

fn describe(t: &Timing, reference: f64) -> String {
    format!(
        "{:>8.0}x real time  (10 cycles {:>8.3} ms CPU; {:>5} steps, {:>6} rhs; {}; W* error {:.1e})",
        10.0 / t.wall,
        t.wall * 1e3,
        t.steps,
        t.rhs,
        t.active,
        (t.w_star - reference).abs() / reference.abs()
    )
}

/// The loosest rung of the ladder at which `path` is within [`EQUAL_ACCURACY`].
fn at_equal_accuracy(
    case: &Case,
    path: Path,
    reference: f64,
    table: bool,
) -> Result<Option<(f64, Timing)>, muscle::Error> {
    for rtol in LADDER {
        let t = measure(case, path, rtol)?;
        if table {
            println!(
                "      {:<27} rtol {rtol:.0e}: {}",
                path.label,
                describe(&t, reference)
            );
        }
        if (t.w_star - reference).abs() <= EQUAL_ACCURACY * reference.abs() {
            return Ok(Some((rtol, t)));
        }
    }
    Ok(None)
}

fn verdict(value: f64, floor: f64) -> &'static str {
    if floor <= 0.0 {
        "no floor"
    } else if value >= floor {
        "met"
    } else {
        "NOT met"
    }
}

fn run_case(case: &Case, table: bool, quick: bool) -> Result<(), Box<dyn std::error::Error>> {
    println!("{}", case.name);
    let reference = measure(case, REFERENCE, 1e-11)?.w_star;
    let default_tol = Tolerances::default().rtol;
    let old = measure(case, OLD, default_tol)?;
    let new = measure(case, NEW, default_tol)?;
    println!("  default tolerances (rtol = atol = {default_tol:e}):");
    println!("    {:<27} {}", OLD.label, describe(&old, reference));
    for p in [RADAU_COMPILED, RODAS_COMPILED] {
        if case.n_masses > 0 || p.method == Method::Radau5 {
            let t = measure(case, p, default_tol)?;
            println!("    {:<27} {}", p.label, describe(&t, reference));
        }
    }
    println!("    {:<27} {}", NEW.label, describe(&new, reference));
    println!(
        "    new default: {:.0}x real time, floor {:.0}x: {}; {:.2}x the old path",
        10.0 / new.wall,
        case.floor,
        verdict(10.0 / new.wall, case.floor),
        old.wall / new.wall
    );
    if quick {
        return Ok(());
    }
    println!("  equal accuracy (W* within {EQUAL_ACCURACY:e} of Radau IIA at 1e-11):");
    let old_eq = at_equal_accuracy(case, OLD, reference, table)?;
    let new_eq = at_equal_accuracy(case, NEW, reference, table)?;
    for (path, r) in [(OLD, &old_eq), (NEW, &new_eq)] {
        match r {
            Some((rtol, t)) => {
                println!(
                    "    {:<27} rtol {rtol:.0e}: {}",
                    path.label,
                    describe(t, reference)
                )
            }
            None => println!(
                "    {:<27} not within {EQUAL_ACCURACY:e} down to rtol 1e-9",
                path.label
            ),
        }
    }
    if let (Some((_, o)), Some((_, n))) = (&old_eq, &new_eq) {
        let s = o.wall / n.wall;
        println!(
            "    speed-up at equal accuracy: {s:.2}x, floor {:.1}x: {}",
            case.speedup_floor,
            verdict(s, case.speedup_floor)
        );
    }
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!(
        "machine: {} logical cores; single-threaded run",
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    );
    let args: Vec<String> = std::env::args().skip(1).collect();
    let table = args.iter().any(|a| a == "--table");
    let quick = args.iter().any(|a| a == "--quick");
    let filter: Vec<&String> = args.iter().filter(|a| !a.starts_with('-')).collect();
    let cases = [
        Case {
            name: "root model (massless) + oscillator",
            n_masses: 0,
            scale: 1.0,
            floor: 30000.0,
            speedup_floor: 3.0,
        },
        Case {
            name: "16-mass chain, s = 1 + oscillator",
            n_masses: 16,
            scale: 1.0,
            floor: 1000.0,
            speedup_floor: 2.5,
        },
        Case {
            name: "16-mass chain, s = 100 + oscillator",
            n_masses: 16,
            scale: 100.0,
            floor: 400.0,
            speedup_floor: 0.0,
        },
        Case {
            name: "64-mass chain, s = 1 + oscillator",
            n_masses: 64,
            scale: 1.0,
            floor: 250.0,
            speedup_floor: 0.0,
        },
    ];
    for case in &cases {
        if filter.is_empty() || filter.iter().any(|f| case.name.contains(f.as_str())) {
            run_case(case, table, quick)?;
        }
    }
    Ok(())
}
