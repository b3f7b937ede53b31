//! Golden traces of the built continuum FMU: every variable after every step of fixed input
//! sequences, with FMU-state round trips, fingerprinted bit for bit (see
//! `fmi2_testkit::golden`). A change of any output, status or state behaviour fails here;
//! `GOLDEN_RECORD=1 cargo test -p continuum-fmu --test golden` records a deliberate change.

use std::path::PathBuf;
use std::sync::OnceLock;

use continuum_fmu::{vr, ContinuumFmu};
use fmi2_slave::{Model, VarType};
use fmi2_testkit::calls::{fresh, init, set_int, set_str};
use fmi2_testkit::golden::{self, Readable};
use fmi2_testkit::{errors, Fmu, Slave, OK};

fn fmu() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| {
        Fmu::load(&fmi2_testkit::newest_cdylib_path(
            "CONTINUUM_FMU_SO",
            "libcontinuum_fmu.so",
        ))
        .expect("load the continuum FMU binary")
    })
}

fn readable() -> Readable {
    let mut r = Readable::default();
    for v in ContinuumFmu::variables() {
        match v.var_type {
            VarType::Real => r.reals.push(v.vr),
            VarType::Integer => r.integers.push(v.vr),
            VarType::Boolean => r.booleans.push(v.vr),
            VarType::String => r.strings.push(v.vr),
        }
    }
    r
}

fn golden_file(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(format!("{name}.txt"))
}

fn slave(configure: &dyn Fn(&Slave)) -> Slave<'static> {
    let s = fresh(
        fmu(),
        "continuum",
        &fmi2_slave::guid::<ContinuumFmu>(),
        None,
    );
    assert_eq!(set_int(&s, vr::ELEMENT_ORDER, 1), OK);
    assert_eq!(set_int(&s, vr::REFINEMENT, 1), OK);
    configure(&s);
    assert_eq!(init(&s), (OK, OK, OK), "{}", errors(&s.take_logs()));
    s
}

/// Length 5 % sinusoid at 2 Hz around the rest length, excitation on from 20 ms.
fn signal(l0: f64) -> impl Fn(f64) -> Vec<(u32, f64)> {
    move |t: f64| {
        let u = if t >= 0.02 { 1.0 } else { 0.0 };
        let l = l0 * (1.0 + 0.05 * (4.0 * std::f64::consts::PI * t).sin());
        vec![(vr::EXCITATION, u), (vr::MTU_LENGTH, l)]
    }
}

fn run(name: &str, scheme: &str) {
    let s = slave(&|s| {
        assert_eq!(set_str(s, vr::TIME_SCHEME, scheme), OK);
        assert_eq!(s.set_real(&[vr::SCALE, vr::ALPHA0], &[0.5, 25.0]), OK);
    });
    let l0 = fmi2_testkit::calls::get(&s, vr::REST_LENGTH);
    let tr = golden::run(&s, &readable(), 0.0, 5e-3, 24, &signal(l0));
    golden::check(&golden_file(name), &tr);
}

#[test]
fn backward_euler() {
    run("backward_euler", "backward_euler");
}

#[test]
fn newmark() {
    run("newmark", "newmark");
}

#[test]
fn bdf2() {
    run("bdf2", "bdf2");
}

#[test]
fn quasi_static() {
    run("quasi_static", "quasi_static");
}
