//! Golden traces of the built mtu FMU: every variable after every step of fixed input
//! sequences, with FMU-state round trips, fingerprinted bit for bit (see
//! `fmi2_testkit::golden`). A change of any output, status or state behaviour fails here;
//! `GOLDEN_RECORD=1 cargo test -p mtu-fmu --test golden` records a deliberate change.

use std::path::PathBuf;
use std::sync::OnceLock;

use fmi2_slave::{Model, VarType};
use fmi2_testkit::calls::{fresh, init, set_int, set_str};
use fmi2_testkit::golden::{self, Readable};
use fmi2_testkit::{errors, Fmu, Slave, OK};
use mtu_fmu::{vr, MtuFmu};

fn fmu() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| {
        Fmu::load(&fmi2_testkit::cdylib_path("MTU_FMU_SO", "libmtu_fmu.so"))
            .expect("load the mtu FMU binary")
    })
}

fn readable() -> Readable {
    let mut r = Readable::default();
    for v in MtuFmu::variables() {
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
    let uri = format!("file://{}/resources", env!("CARGO_MANIFEST_DIR"));
    let s = fresh(fmu(), "mtu", &fmi2_slave::guid::<MtuFmu>(), Some(&uri));
    configure(&s);
    assert_eq!(init(&s), (OK, OK, OK), "{}", errors(&s.take_logs()));
    s
}

/// Length 4 % sinusoid at 2 Hz around the optimal length, excitation on in the first
/// half of each cycle.
fn signal(l0: f64) -> impl Fn(f64) -> Vec<(u32, f64)> {
    move |t: f64| {
        let u = if (2.0 * t).fract() < 0.5 { 1.0 } else { 0.0 };
        let l = l0 * (1.0 + 0.04 * (4.0 * std::f64::consts::PI * t).sin());
        vec![(vr::EXCITATION, u), (vr::MTU_LENGTH, l)]
    }
}

fn l0(s: &Slave) -> f64 {
    fmi2_testkit::calls::get(s, vr::SCALED_OPTIMAL_LENGTH)
}

#[test]
fn chain_with_tendon() {
    let s = slave(&|s| {
        assert_eq!(set_int(s, vr::N_MASSES, 4), OK);
        assert_eq!(s.set_boolean(&[vr::TENDON], &[1]), OK);
        assert_eq!(set_int(s, vr::PROBE_INDEX, 2), OK);
    });
    let l = l0(&s) * 1.3;
    let tr = golden::run(&s, &readable(), 0.0, 2e-3, 80, &signal(l));
    golden::check(&golden_file("chain_with_tendon"), &tr);
}

#[test]
fn massless_history_rodas4_no_metabolics() {
    let s = slave(&|s| {
        assert_eq!(set_int(s, vr::N_MASSES, 0), OK);
        assert_eq!(
            s.set_boolean(&[vr::HISTORY_EFFECTS, vr::METABOLICS], &[1, 0]),
            OK
        );
        assert_eq!(set_str(s, vr::INTEGRATOR, "rodas4"), OK);
        assert_eq!(s.set_real(&[vr::INITIAL_ACTIVATION], &[0.2]), OK);
    });
    let l = l0(&s);
    let tr = golden::run(&s, &readable(), 0.0, 5e-3, 60, &signal(l));
    golden::check(&golden_file("massless_history_rodas4"), &tr);
}

#[test]
fn fast_preset_added_mass_overrides() {
    let s = slave(&|s| {
        assert_eq!(set_str(s, vr::PRESET, "fibre_bundle_fast"), OK);
        assert_eq!(set_int(s, vr::N_MASSES, 3), OK);
        assert_eq!(set_int(s, vr::ADDED_MASS_INDEX, 2), OK);
        assert_eq!(
            s.set_real(&[vr::ADDED_MASS, vr::DAMPING], &[1e-4, 0.05]),
            OK
        );
        assert_eq!(
            s.set_boolean(
                &[vr::METABOLIC_HEAT_FLOOR, vr::METABOLIC_NO_NEGATIVE_POWER],
                &[1, 1]
            ),
            OK
        );
        assert_eq!(set_str(s, vr::FIBRE_TYPE, "slow"), OK);
    });
    let l = l0(&s);
    let tr = golden::run(&s, &readable(), 0.0, 1e-3, 60, &signal(l));
    golden::check(&golden_file("fast_preset_added_mass"), &tr);
}
