//! The `integrator` parameter of the mtu FMU: every method runs the Chapter 4 work loop
//! (massless and with 4 masses; `dopri5` massless only),
//! agrees with the reference method, and its FMU state (get/set and serialize/deserialize
//! into another instance) round-trips bit-identically; an unknown name is rejected.

use std::ffi::{CStr, CString};
use std::path::PathBuf;
use std::sync::OnceLock;

use fmi2_testkit::{Fmu, Slave, Vr, ERROR, OK};
use mtu_fmu::{vr, MtuFmu};
use muscle::chain::Motion;
use muscle::excitation::SquareWave;
use muscle::integrate::Method;
use muscle::params::MuscleParams;

const H: f64 = 1e-3;

fn fmu() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| {
        let so = std::env::var_os("MTU_FMU_SO").map_or_else(
            || {
                fmi2_testkit::target_profile_dir()
                    .expect("target dir")
                    .join("libmtu_fmu.so")
            },
            PathBuf::from,
        );
        Fmu::load(&so).expect("load the mtu FMU binary (cargo build -p mtu-fmu)")
    })
}

fn set_string(s: &Slave, r: Vr, v: &str) -> i32 {
    let c = CString::new(v).unwrap();
    let p = c.as_ptr();
    // SAFETY: live component, one value reference, one NUL-terminated string.
    unsafe { (s.fmu.fmi2SetString)(s.c, &r, 1, &p) }
}

fn get_string(s: &Slave, r: Vr) -> String {
    let mut p: *const std::ffi::c_char = std::ptr::null();
    // SAFETY: live component, one value reference, one out pointer.
    let st = unsafe { (s.fmu.fmi2GetString)(s.c, &r, 1, &mut p) };
    assert_eq!(st, OK);
    // SAFETY: the FMU returned a NUL-terminated string it keeps alive.
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

fn set_integer(s: &Slave, r: Vr, v: i32) -> i32 {
    // SAFETY: live component, one value reference and value.
    unsafe { (s.fmu.fmi2SetInteger)(s.c, &r, 1, &v) }
}

fn condition() -> (Motion, SquareWave) {
    let l0 = MuscleParams::preset("rat_plantaris").unwrap().derived().l0;
    (
        Motion::sinusoid(l0, 0.05 * l0, 2.0),
        SquareWave::chapter4(1.0),
    )
}

/// Instantiated with `integrator` and `n_masses`, initialized at t = 0.
fn started(method: &str, n_masses: i32) -> Slave<'static> {
    let guid = fmi2_slave::guid::<MtuFmu>();
    let s = Slave::instantiate(fmu(), "mtu", &guid, None, false).expect("instantiate");
    assert_eq!(set_string(&s, vr::PRESET, "rat_plantaris"), OK);
    assert_eq!(set_string(&s, vr::INTEGRATOR, method), OK);
    assert_eq!(set_integer(&s, vr::N_MASSES, n_masses), OK);
    assert_eq!(s.setup(0.0, None), OK);
    assert_eq!(s.enter_init(), OK);
    let (motion, exc) = condition();
    let (x, _, _) = motion.eval(0.0);
    assert_eq!(
        s.set_real(&[vr::EXCITATION, vr::MTU_LENGTH], &[exc.value(0.0), x]),
        OK
    );
    assert_eq!(s.exit_init(), OK, "{:?}", s.take_logs());
    s
}

/// Steps `k0 .. k0 + n` of 1 ms with the exact input derivatives.
fn drive(s: &Slave, k0: usize, n: usize) {
    let (motion, exc) = condition();
    for k in k0..k0 + n {
        let t = k as f64 * H;
        let (x, v, a) = motion.eval(t);
        let io = [vr::EXCITATION, vr::MTU_LENGTH];
        assert_eq!(s.set_real(&io, &[exc.value_between(t, t + H), x]), OK);
        let dv = [vr::MTU_LENGTH, vr::MTU_LENGTH];
        assert_eq!(s.set_input_derivatives(&dv, &[1, 2], &[v, a]), OK);
        assert_eq!(s.do_step(t, H), OK, "{:?}", s.take_logs());
    }
}

fn outputs(s: &Slave) -> Vec<u64> {
    let vrs = [
        vr::FORCE,
        vr::MUSCLE_LENGTH,
        vr::ACTIVATION,
        vr::WORK,
        vr::KINETIC_ENERGY,
    ];
    let (st, v) = s.get_real(&vrs);
    assert_eq!(st, OK);
    v.iter().map(|x| x.to_bits()).collect()
}

fn work(s: &Slave) -> f64 {
    s.get_real(&[vr::WORK]).1[0]
}

#[test]
fn every_method_runs_and_round_trips_its_state() {
    for n_masses in [0, 4] {
        let reference = {
            let s = started("radau5", n_masses);
            drive(&s, 0, 500);
            work(&s)
        };
        for m in Method::ALL {
            // The explicit method chosen by name is for the massless model: on the stiff
            // chain it crawls (steps of ~1e-8 s) until its step budget stops it.
            if m == Method::Dopri5 && n_masses > 0 {
                continue;
            }
            let a = started(m.name(), n_masses);
            assert_eq!(get_string(&a, vr::INTEGRATOR), m.name());
            drive(&a, 0, 150);
            // get/set on the same instance
            let (st, saved) = a.get_state();
            assert_eq!(st, OK);
            drive(&a, 150, 50);
            let after = outputs(&a);
            assert_eq!(a.set_state(saved), OK);
            drive(&a, 150, 50);
            assert_eq!(outputs(&a), after, "{m}, N = {n_masses}: get/set state");
            // serialized into an instance built with another method
            let (st, saved) = a.get_state();
            assert_eq!(st, OK);
            let (st, bytes) = a.serialize(saved);
            assert_eq!(st, OK);
            let b = started("radau5", 3);
            let (st, restored) = b.deserialize(&bytes);
            assert_eq!(st, OK, "{:?}", b.take_logs());
            assert_eq!(b.set_state(restored), OK);
            assert_eq!(get_string(&b, vr::INTEGRATOR), m.name());
            drive(&a, 200, 300);
            drive(&b, 200, 300);
            assert_eq!(
                outputs(&a),
                outputs(&b),
                "{m}, N = {n_masses}: serialized state"
            );
            let (_, again) = b.serialize(restored);
            assert_eq!(again, bytes, "{m}: re-serialized bytes");
            // and the method agrees with the reference on the work of the first 0.5 s
            let rel = (work(&a) - reference).abs() / reference.abs();
            eprintln!(
                "N = {n_masses} {m}: work {:.9e} J, rel. to radau5 {rel:.1e}",
                work(&a)
            );
            assert!(
                rel < 2e-5,
                "{m}, N = {n_masses}: work {} vs {reference}",
                work(&a)
            );
        }
    }
}

#[test]
fn an_unknown_integrator_is_rejected_with_the_choices() {
    let guid = fmi2_slave::guid::<MtuFmu>();
    let s = Slave::instantiate(fmu(), "mtu", &guid, None, false).expect("instantiate");
    assert_eq!(set_string(&s, vr::INTEGRATOR, "euler"), ERROR);
    let logs = format!("{:?}", s.take_logs());
    assert!(
        logs.contains("integrator") && logs.contains("radau5"),
        "{logs}"
    );
}
