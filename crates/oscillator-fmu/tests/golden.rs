//! Golden traces of the built oscillator FMU: every variable after every step of fixed input
//! sequences, with FMU-state round trips, fingerprinted bit for bit (see
//! `fmi2_testkit::golden`). A change of any output, status or state behaviour fails here;
//! `GOLDEN_RECORD=1 cargo test -p oscillator-fmu --test golden` records a deliberate change.

use std::path::PathBuf;
use std::sync::OnceLock;

use fmi2_slave::{Model, VarType};
use fmi2_testkit::calls::{fresh, init};
use fmi2_testkit::golden::{self, Readable};
use fmi2_testkit::{errors, Fmu, Slave, OK};
use oscillator_fmu::{vr, Oscillator};

fn fmu() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| {
        Fmu::load(&fmi2_testkit::cdylib_path(
            "OSCILLATOR_FMU_SO",
            "liboscillator_fmu.so",
        ))
        .expect("load the oscillator FMU binary")
    })
}

fn readable() -> Readable {
    let mut r = Readable::default();
    for v in Oscillator::variables() {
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
    let s = fresh(fmu(), "osc", &fmi2_slave::guid::<Oscillator>(), None);
    configure(&s);
    assert_eq!(init(&s), (OK, OK, OK), "{}", errors(&s.take_logs()));
    s
}

/// A force pulse train: 3 N for 20 ms every 0.1 s.
fn force(t: f64) -> Vec<(u32, f64)> {
    let f = if (10.0 * t).fract() < 0.2 { 3.0 } else { 0.0 };
    vec![(vr::FORCE, f)]
}

#[test]
fn explicit_parameters() {
    let s = slave(&|s| {
        assert_eq!(
            s.set_real(
                &[vr::MASS, vr::STIFFNESS, vr::DAMPING, vr::INITIAL_VELOCITY],
                &[0.05, 120.0, 0.3, -0.01]
            ),
            OK
        );
    });
    let tr = golden::run(&s, &readable(), 0.0, 1e-3, 200, &force);
    golden::check(&golden_file("explicit_parameters"), &tr);
}

#[test]
fn scaled_parameters() {
    let s = slave(&|s| {
        assert_eq!(s.set_boolean(&[vr::USE_SCALING], &[1]), OK);
        assert_eq!(
            s.set_real(&[vr::SCALE, vr::INITIAL_POSITION], &[2.0, 0.05]),
            OK
        );
    });
    let tr = golden::run(&s, &readable(), 0.0, 2e-3, 150, &force);
    golden::check(&golden_file("scaled_parameters"), &tr);
}
