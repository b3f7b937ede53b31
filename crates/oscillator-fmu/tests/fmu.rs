//! FMU-level tests: the built `liboscillator_fmu.so` is loaded with libloading and driven
//! like a master, with a real variadic C logger.

use std::path::PathBuf;
use std::sync::OnceLock;

use fmi2_testkit::calls::get;
use fmi2_testkit::{check_rejected, errors, Fmu, Rejected, Slave, DISCARD, ERROR, FATAL, OK};
use oscillator_fmu::{vr, Oscillator};

fn so_path() -> PathBuf {
    fmi2_testkit::cdylib_path("OSCILLATOR_FMU_SO", "liboscillator_fmu.so")
}

fn fmu() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| Fmu::load(&so_path()).expect("load the oscillator FMU binary"))
}

fn guid() -> String {
    fmi2_slave::guid::<Oscillator>()
}

fn new_slave(name: &str) -> Slave<'static> {
    Slave::instantiate(
        fmu(),
        name,
        &guid(),
        Some("file:///tmp/oscillator/resources"),
        false,
    )
    .expect("instantiate")
}

/// Instantiated, parameters set, initialized.
fn started(params: &[(u32, f64)]) -> Slave<'static> {
    let s = new_slave("osc");
    for &(r, v) in params {
        assert_eq!(s.set_real(&[r], &[v]), OK, "set vr {r}");
    }
    assert_eq!(s.setup(0.0, None), OK);
    assert_eq!(s.enter_init(), OK);
    assert_eq!(s.exit_init(), OK);
    s
}

fn outputs(s: &Slave) -> [u64; 3] {
    let (st, v) = s.get_real(&[vr::POSITION, vr::VELOCITY, vr::ACCELERATION]);
    assert_eq!(st, OK);
    [v[0].to_bits(), v[1].to_bits(), v[2].to_bits()]
}

/// Root-scale defaults (critically damped).
fn defaults() -> (f64, f64, f64, f64) {
    let o = Oscillator::new();
    let [m, k, b, x0] = o.effective();
    (m, k, b, x0)
}

/// Closed-form solution for constant force F, any damping, from (xi, vi).
#[allow(clippy::too_many_arguments)]
fn closed_form(m: f64, k: f64, b: f64, x0: f64, f: f64, xi: f64, vi: f64, t: f64) -> (f64, f64) {
    let xeq = x0 - f / k;
    let a = xi - xeq;
    let sigma = b / (2.0 * m);
    let w0 = (k / m).sqrt();
    let d = sigma * sigma - w0 * w0;
    let rel = d / (w0 * w0);
    if rel.abs() < 1e-12 {
        // critical: (A + B t) e^{-sigma t}
        let bb = vi + sigma * a;
        let e = (-sigma * t).exp();
        (xeq + (a + bb * t) * e, (bb - sigma * (a + bb * t)) * e)
    } else if d < 0.0 {
        let wd = (-d).sqrt();
        let bb = (vi + sigma * a) / wd;
        let e = (-sigma * t).exp();
        let (s, c) = (wd * t).sin_cos();
        let x = xeq + e * (a * c + bb * s);
        let v = e * (-sigma * (a * c + bb * s) + (-a * wd * s + bb * wd * c));
        (x, v)
    } else {
        let q = d.sqrt();
        let (r1, r2) = (-sigma + q, -sigma - q);
        // a = c1 + c2, vi = r1 c1 + r2 c2
        let c1 = (vi - r2 * a) / (r1 - r2);
        let c2 = a - c1;
        (
            xeq + c1 * (r1 * t).exp() + c2 * (r2 * t).exp(),
            r1 * c1 * (r1 * t).exp() + r2 * c2 * (r2 * t).exp(),
        )
    }
}

#[test]
fn binary_exports_all_34_functions_and_matches_the_table() {
    assert_eq!(fmi2_testkit::FUNCTION_NAMES.len(), 34);
    let f = fmu();
    let v = unsafe { std::ffi::CStr::from_ptr((f.fmi2GetVersion)()) };
    assert_eq!(v.to_str().unwrap(), "2.0");
    let p = unsafe { std::ffi::CStr::from_ptr((f.fmi2GetTypesPlatform)()) };
    assert_eq!(p.to_str().unwrap(), "default");
    // the helper symbol of the binary gives the same description as the table in this crate
    let lib = f
        .helper_string("fmi2slave_model_description")
        .expect("helper symbol");
    assert_eq!(lib, fmi2_slave::model_description::<Oscillator>().unwrap());
    let html = f
        .helper_string("fmi2slave_documentation_html")
        .expect("helper symbol");
    for v in <Oscillator as fmi2_slave::Model>::variables() {
        assert!(
            html.contains(&format!("<code>{}</code>", v.name)),
            "{} not documented",
            v.name
        );
    }
    assert_eq!(fmi2_testkit::guid_from_xml(&lib).unwrap(), guid());
}

#[test]
fn checked_in_model_description_is_up_to_date() {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../modelDescription/oscillator.xml");
    let on_disk = std::fs::read_to_string(&path).unwrap_or_default();
    let generated = fmi2_slave::model_description::<Oscillator>().unwrap();
    assert!(
        on_disk == generated,
        "modelDescription/oscillator.xml is stale: run `cargo xtask dist` and commit it"
    );
    for name in [
        "force",
        "position",
        "velocity",
        "acceleration",
        "mass",
        "stiffness",
        "damping",
        "rest_length",
        "scale",
        "c1",
        "c2",
        "c3",
        "f_d",
    ] {
        assert!(
            generated.contains(&format!("name=\"{name}\"")),
            "{name} missing"
        );
    }
}

#[test]
fn constant_force_matches_the_closed_form_critical_damping() {
    let (m, k, b, x0) = defaults();
    assert!(
        ((b * b) / (4.0 * m * k) - 1.0).abs() < 1e-12,
        "defaults are critically damped"
    );
    let f = 0.003;
    let s = started(&[]);
    assert_eq!(s.set_real(&[vr::FORCE], &[f]), OK);
    let xi = get(&s, vr::POSITION);
    let h = 1e-3;
    let mut max_err: f64 = 0.0;
    for n in 0..3000 {
        let t = n as f64 * h;
        assert_eq!(s.do_step(t, h), OK);
        let (x, v) = closed_form(m, k, b, x0, f, xi, 0.0, t + h);
        max_err = max_err
            .max((get(&s, vr::POSITION) - x).abs() / x0)
            .max((get(&s, vr::VELOCITY) - v).abs() / 0.01);
        let a = (k * (x0 - get(&s, vr::POSITION)) - b * get(&s, vr::VELOCITY) - f) / m;
        assert!((get(&s, vr::ACCELERATION) - a).abs() <= 1e-12 * a.abs().max(1e-3));
    }
    assert!(max_err < 1e-11, "max relative error {max_err}");
}

#[test]
fn variable_steps_under_and_over_damped_match_the_closed_form() {
    let (m, k, b_crit, x0) = defaults();
    for factor in [0.1, 0.7, 3.0, 20.0] {
        let b = factor * b_crit;
        let f = -0.002;
        let xi = 0.021;
        let vi = 0.05;
        let s = started(&[
            (vr::DAMPING, b),
            (vr::INITIAL_POSITION, xi),
            (vr::INITIAL_VELOCITY, vi),
        ]);
        assert_eq!(s.set_real(&[vr::FORCE], &[f]), OK);
        let mut t = 0.0;
        let mut rng = 12345u64;
        let mut max_err: f64 = 0.0;
        while t < 4.0 {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            let h = 1e-4 + (rng % 1000) as f64 * 1e-4; // 0.1 ms .. 100 ms
            assert_eq!(s.do_step(t, h), OK);
            t += h;
            let (x, v) = closed_form(m, k, b, x0, f, xi, vi, t);
            max_err = max_err
                .max((get(&s, vr::POSITION) - x).abs() / x0)
                .max((get(&s, vr::VELOCITY) - v).abs() / 0.05);
        }
        assert!(
            max_err < 1e-11,
            "damping factor {factor}: max relative error {max_err}"
        );
    }
}

#[test]
fn linear_force_through_input_derivatives_is_integrated_exactly() {
    let (m, k, b, x0) = defaults();
    let (f0, f1) = (0.001, 0.004); // F = f0 + f1 t
                                   // analytic: x_p = a + c t with c = -f1/k, a = x0 - (f0 + b c)/k; critical homogeneous part
    let c = -f1 / k;
    let ap = x0 - (f0 + b * c) / k;
    let sigma = b / (2.0 * m);
    let xi = 0.02;
    let aa = xi - ap;
    let bb = 0.0 - c + sigma * aa;
    let exact = |t: f64| ap + c * t + (aa + bb * t) * (-sigma * t).exp();

    // (a) derivatives supplied once: the force polynomial continues on its own
    let s = started(&[]);
    assert_eq!(s.set_real(&[vr::FORCE], &[f0]), OK);
    assert_eq!(s.set_input_derivatives(&[vr::FORCE], &[1], &[f1]), OK);
    // (b) a master that sets value and derivative at every step
    let s2 = started(&[]);
    let h = 0.01;
    for n in 0..300 {
        let t = n as f64 * h;
        assert_eq!(s2.set_real(&[vr::FORCE], &[f0 + f1 * t]), OK);
        assert_eq!(s2.set_input_derivatives(&[vr::FORCE], &[1], &[f1]), OK);
        assert_eq!(s.do_step(t, h), OK);
        assert_eq!(s2.do_step(t, h), OK);
        let x = exact(t + h);
        assert!((get(&s, vr::POSITION) - x).abs() < 1e-13, "t = {}", t + h);
        assert!((get(&s2, vr::POSITION) - x).abs() < 1e-13, "t = {}", t + h);
        assert!((get(&s, vr::FORCE) - (f0 + f1 * (t + h))).abs() < 1e-15);
    }
    // (c) without derivatives the force is held (zero-order hold): differs from (a)
    let s3 = started(&[]);
    assert_eq!(s3.set_real(&[vr::FORCE], &[f0]), OK);
    assert_eq!(s3.do_step(0.0, 1.0), OK);
    assert_eq!(get(&s3, vr::FORCE), f0);
    // orders above 2 are rejected
    assert_eq!(s3.set_input_derivatives(&[vr::FORCE], &[3], &[1.0]), ERROR);
    assert!(errors(&s3.take_logs()).contains("outside 1..=2"));
}

#[test]
fn output_derivatives_follow_the_ode() {
    let s = started(&[(vr::INITIAL_VELOCITY, 0.01)]);
    assert_eq!(s.set_real(&[vr::FORCE], &[0.002]), OK);
    assert_eq!(s.do_step(0.0, 0.05), OK);
    let (st, d) = s.get_output_derivatives(&[vr::POSITION, vr::POSITION, vr::VELOCITY], &[1, 2, 1]);
    assert_eq!(st, OK);
    assert_eq!(d[0], get(&s, vr::VELOCITY));
    assert_eq!(d[1], get(&s, vr::ACCELERATION));
    assert_eq!(d[2], get(&s, vr::ACCELERATION));
    // jerk by finite differences of the exact trajectory
    let (_, st0) = s.get_state();
    let a0 = get(&s, vr::ACCELERATION);
    let (_, j) = s.get_output_derivatives(&[vr::ACCELERATION], &[1]);
    assert_eq!(s.do_step(0.05, 1e-6), OK);
    let a1 = get(&s, vr::ACCELERATION);
    assert!(((a1 - a0) / 1e-6 - j[0]).abs() < 1e-4 * j[0].abs().max(1.0));
    let mut st0 = st0;
    assert_eq!(s.free_state(&mut st0), OK);
    assert_eq!(s.get_output_derivatives(&[vr::FORCE], &[1]).0, ERROR);
}

#[test]
fn get_set_state_is_bit_identical() {
    let s = started(&[(vr::DAMPING, 0.01)]);
    let h = 1e-3;
    let mut t = 0.0;
    for n in 0..200 {
        assert_eq!(
            s.set_real(&[vr::FORCE], &[0.003 * (n as f64 * 0.05).sin()]),
            OK
        );
        assert_eq!(s.do_step(t, h), OK);
        t += h;
    }
    let (st, mut saved) = s.get_state();
    assert_eq!(st, OK);
    let run = |s: &Slave, t0: f64| -> Vec<[u64; 3]> {
        let mut t = t0;
        let mut out = Vec::new();
        for n in 0..100 {
            assert_eq!(s.set_real(&[vr::FORCE], &[0.001 * n as f64]), OK);
            // variable step sizes too
            let h = 1e-3 * (1 + n % 3) as f64;
            assert_eq!(s.do_step(t, h), OK);
            t += h;
            out.push(outputs(s));
        }
        out
    };
    let first = run(&s, t);
    assert_eq!(s.set_state(saved), OK);
    let second = run(&s, t);
    assert_eq!(first, second);
    // restore also after parameters were tuned
    assert_eq!(s.set_real(&[vr::MASS], &[1.0]), OK);
    assert_eq!(s.set_state(saved), OK);
    assert_eq!(run(&s, t), first);
    assert_eq!(s.free_state(&mut saved), OK);
    assert!(saved.is_null());
}

#[test]
fn serialized_state_round_trips_across_instances() {
    let a = started(&[(vr::STIFFNESS, 0.3)]);
    let mut t = 0.0;
    for n in 0..150 {
        assert_eq!(a.set_real(&[vr::FORCE], &[1e-3 * (n % 7) as f64]), OK);
        assert_eq!(a.do_step(t, 2e-3), OK);
        t += 2e-3;
    }
    let (_, mut st) = a.get_state();
    let (s, bytes) = a.serialize(st);
    assert_eq!(s, OK);
    // B has other parameters and has not run
    let b = started(&[(vr::STIFFNESS, 5.0), (vr::MASS, 0.1)]);
    let (s, mut st_b) = b.deserialize(&bytes);
    assert_eq!(s, OK, "{:?}", b.take_logs());
    assert_eq!(b.set_state(st_b), OK);
    assert_eq!(outputs(&a), outputs(&b));
    assert_eq!(get(&b, vr::STIFFNESS), 0.3);
    for n in 0..100 {
        for s in [&a, &b] {
            assert_eq!(s.set_real(&[vr::FORCE], &[2e-3 * n as f64]), OK);
            assert_eq!(s.do_step(t, 1e-3), OK);
        }
        t += 1e-3;
        assert_eq!(outputs(&a), outputs(&b));
    }
    // re-serializing the deserialized state gives the same bytes
    let (_, again) = b.serialize(st_b);
    assert_eq!(again, bytes);
    // truncated / corrupted / foreign buffers are rejected with a reason
    for n in [0usize, 7, 8, 24, 59, bytes.len() / 2, bytes.len() - 1] {
        let c = started(&[]);
        let (s, p) = c.deserialize(&bytes[..n]);
        assert_eq!(s, ERROR, "truncated to {n}");
        assert!(p.is_null());
        assert!(!errors(&c.take_logs()).is_empty());
    }
    let c = started(&[]);
    let mut long = bytes.clone();
    long.push(0);
    assert_eq!(c.deserialize(&long).0, ERROR);
    assert!(errors(&c.take_logs()).contains("length mismatch"));
    assert_eq!(a.free_state(&mut st), OK);
    assert_eq!(b.free_state(&mut st_b), OK);
}

#[test]
fn instances_with_different_parameters_do_not_interfere() {
    let params_a = [(vr::MASS, 0.01), (vr::DAMPING, 0.02)];
    let params_b = [
        (vr::MASS, 0.05),
        (vr::STIFFNESS, 2.0),
        (vr::INITIAL_POSITION, 0.03),
    ];
    let run_alone = |p: &[(u32, f64)]| {
        let s = started(p);
        let mut out = Vec::new();
        for n in 0..200 {
            assert_eq!(
                s.set_real(&[vr::FORCE], &[1e-3 * (n as f64 * 0.1).cos()]),
                OK
            );
            assert_eq!(s.do_step(n as f64 * 1e-3, 1e-3), OK);
            out.push(outputs(&s));
        }
        out
    };
    let alone_a = run_alone(&params_a);
    let alone_b = run_alone(&params_b);
    let a = started(&params_a);
    let b = started(&params_b);
    let (mut oa, mut ob) = (Vec::new(), Vec::new());
    for n in 0..200 {
        for s in [&a, &b] {
            assert_eq!(
                s.set_real(&[vr::FORCE], &[1e-3 * (n as f64 * 0.1).cos()]),
                OK
            );
            assert_eq!(s.do_step(n as f64 * 1e-3, 1e-3), OK);
        }
        oa.push(outputs(&a));
        ob.push(outputs(&b));
    }
    assert_eq!(oa, alone_a);
    assert_eq!(ob, alone_b);
    assert_ne!(alone_a, alone_b);
}

#[test]
fn use_scaling_derives_the_parameters() {
    let s = new_slave("scaled");
    assert_eq!(s.set_boolean(&[vr::USE_SCALING], &[1]), OK);
    assert_eq!(s.set_real(&[vr::SCALE], &[10.0]), OK);
    assert_eq!(s.setup(0.0, None), OK);
    assert_eq!(s.enter_init(), OK);
    assert_eq!(s.exit_init(), OK);
    let (m, k, b, x0) = defaults();
    let rel = |a: f64, b: f64| ((a - b) / b).abs();
    assert!(rel(get(&s, vr::EFFECTIVE_MASS), 10.0 * m) < 1e-14);
    assert!(rel(get(&s, vr::EFFECTIVE_STIFFNESS), 10.0 * k) < 1e-14);
    assert!(rel(get(&s, vr::EFFECTIVE_DAMPING), 10.0 * b) < 1e-14);
    assert!(rel(get(&s, vr::EFFECTIVE_REST_LENGTH), 10.0 * x0) < 1e-14);
    let (m2, k2, b2) = (
        get(&s, vr::EFFECTIVE_MASS),
        get(&s, vr::EFFECTIVE_STIFFNESS),
        get(&s, vr::EFFECTIVE_DAMPING),
    );
    assert!(rel(b2, 2.0 * (m2 * k2).sqrt()) < 1e-12, "critical damping");
    // the direct parameters are ignored but still readable
    assert_eq!(get(&s, vr::MASS), m);
    // rest length: x0 = c3 l0 = 1.30615 * 0.02 at s = 1
    assert!(rel(x0, 1.30615 * 0.02) < 1e-15);
}

#[test]
fn bad_input_gets_the_right_status_and_a_logged_reason() {
    // wrong GUID: no instance, a reason
    let e = Slave::instantiate(
        fmu(),
        "x",
        "{00000000-0000-0000-0000-000000000000}",
        None,
        false,
    )
    .err()
    .expect("rejected");
    assert!(errors(&e).contains("GUID mismatch"));

    let cases: &[Rejected] = &[
        (
            "NaN force",
            |s| s.set_real(&[vr::FORCE], &[f64::NAN]),
            "not finite",
        ),
        (
            "inf force",
            |s| s.set_real(&[vr::FORCE], &[f64::INFINITY]),
            "not finite",
        ),
        (
            "negative step",
            |s| s.do_step(0.0, -1e-3),
            "communicationStepSize must be finite and > 0",
        ),
        (
            "NaN step",
            |s| s.do_step(0.0, f64::NAN),
            "communicationStepSize",
        ),
        (
            "wrong time",
            |s| s.do_step(1.0, 1e-3),
            "does not match the FMU time",
        ),
        (
            "unknown vr get",
            |s| s.get_real(&[4242]).0,
            "unknown value reference 4242",
        ),
        (
            "unknown vr set",
            |s| s.set_real(&[4242], &[1.0]),
            "unknown value reference 4242",
        ),
        (
            "output set",
            |s| s.set_real(&[vr::POSITION], &[1.0]),
            "cannot be set in this state",
        ),
        (
            "fixed after init",
            |s| s.set_real(&[vr::INITIAL_POSITION], &[0.1]),
            "is a fixed parameter",
        ),
        (
            "fixed boolean after init",
            |s| s.set_boolean(&[vr::USE_SCALING], &[1]),
            "is a fixed parameter",
        ),
        (
            "calculated parameter",
            |s| s.set_real(&[vr::EFFECTIVE_MASS], &[1.0]),
            "calculatedParameter",
        ),
        (
            "negative mass",
            |s| s.set_real(&[vr::MASS], &[-1.0]),
            "outside [1e-9, 1e6]",
        ),
        (
            "zero mass",
            |s| s.set_real(&[vr::MASS], &[0.0]),
            "outside [1e-9, 1e6]",
        ),
        (
            "wrong type",
            |s| s.get_boolean(&[vr::MASS]).0,
            "is of type Real, not Boolean",
        ),
        (
            "input derivative of an output",
            |s| s.set_input_derivatives(&[vr::POSITION], &[1], &[1.0]),
            "is not an input",
        ),
    ];
    check_rejected(cases, || started(&[]), vr::POSITION, 1e-3);
    // DoStep before initialization: illegal call sequence, state unchanged
    let s = new_slave("early");
    assert_eq!(s.do_step(0.0, 1e-3), ERROR);
    assert!(errors(&s.take_logs()).contains("illegal call sequence"));
    assert_eq!(s.setup(0.0, None), OK);
    assert_eq!(s.enter_init(), OK);
    assert_eq!(s.exit_init(), OK);
    // mass = 0 before initialization is refused when set (declared min 1e-9 kg)
    let s = new_slave("zero");
    assert_eq!(s.set_real(&[vr::MASS], &[0.0]), ERROR);
    assert!(errors(&s.take_logs()).contains("'mass' (vr 10) is outside [1e-9, 1e6]"));
    // stop time
    let s = new_slave("stop");
    assert_eq!(s.setup(0.0, Some(0.01)), OK);
    assert_eq!(s.enter_init(), OK);
    assert_eq!(s.exit_init(), OK);
    assert_eq!(s.do_step(0.0, 0.02), ERROR);
    assert!(errors(&s.take_logs()).contains("stop time"));
}

/// xorshift64*
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    fn f64(&mut self) -> f64 {
        match self.below(12) {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => 0.0,
            4 => -1.0,
            5 => 1e300,
            _ => (self.next() >> 11) as f64 / (1u64 << 53) as f64 * 0.1 - 0.02,
        }
    }
    fn vr(&mut self) -> u32 {
        const KNOWN: [u32; 22] = [
            0, 1, 2, 3, 10, 11, 12, 13, 14, 15, 20, 21, 22, 23, 24, 25, 26, 27, 30, 31, 32, 33,
        ];
        if self.below(5) == 0 {
            self.next() as u32
        } else {
            KNOWN[self.below(KNOWN.len() as u64) as usize]
        }
    }
}

#[test]
fn random_call_sequences_never_crash() {
    let f = fmu();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut slaves: Vec<Slave> = Vec::new();
    let mut states: Vec<(usize, fmi2_testkit::FmuState)> = Vec::new();
    let mut buffers: Vec<Vec<u8>> = Vec::new();
    let mut counts = [0usize; 5];
    let calls = 20_000;
    for _ in 0..calls {
        if slaves.is_empty() || (slaves.len() < 3 && rng.below(50) == 0) {
            slaves.push(new_slave("random"));
            continue;
        }
        let i = rng.below(slaves.len() as u64) as usize;
        let s = &slaves[i];
        s.take_logs();
        let status = match rng.below(30) {
            0 => s.setup(
                rng.f64(),
                if rng.below(2) == 0 {
                    Some(rng.f64())
                } else {
                    None
                },
            ),
            1 | 2 => s.enter_init(),
            3 | 4 => s.exit_init(),
            5..=9 => {
                let (_, t) = s.last_successful_time();
                let t = if rng.below(4) == 0 { rng.f64() } else { t };
                let h = if rng.below(4) == 0 {
                    rng.f64()
                } else {
                    1e-3 * (1 + rng.below(50)) as f64
                };
                s.do_step(t, h)
            }
            10 | 11 => {
                let n = rng.below(4) as usize;
                let vrs: Vec<u32> = (0..n).map(|_| rng.vr()).collect();
                s.get_real(&vrs).0
            }
            12..=14 => {
                let n = rng.below(4) as usize;
                let vrs: Vec<u32> = (0..n).map(|_| rng.vr()).collect();
                let vals: Vec<f64> = (0..n).map(|_| rng.f64()).collect();
                s.set_real(&vrs, &vals)
            }
            15 => s.set_boolean(&[rng.vr()], &[rng.below(3) as i32 - 1]),
            16 => s.get_boolean(&[rng.vr()]).0,
            17 => s.reset(),
            18 => s.terminate(),
            19 => {
                let (st, p) = s.get_state();
                if !p.is_null() {
                    states.push((i, p));
                }
                st
            }
            20 if !states.is_empty() => {
                let k = rng.below(states.len() as u64) as usize;
                s.set_state(states[k].1)
            }
            21 if !states.is_empty() => {
                let k = rng.below(states.len() as u64) as usize;
                let (owner, mut p) = states.swap_remove(k);
                // free through the owning instance or another one: both are valid
                let _ = owner;
                s.free_state(&mut p)
            }
            22 if !states.is_empty() => {
                let k = rng.below(states.len() as u64) as usize;
                let (st, bytes) = s.serialize(states[k].1);
                if st == OK {
                    buffers.push(bytes);
                }
                st
            }
            23 if !buffers.is_empty() => {
                let k = rng.below(buffers.len() as u64) as usize;
                let mut b = buffers[k].clone();
                match rng.below(4) {
                    0 => b.truncate(rng.below(b.len() as u64 + 1) as usize),
                    1 => {
                        let j = rng.below(b.len() as u64) as usize;
                        b[j] ^= 1 << rng.below(8);
                    }
                    _ => {}
                }
                let (st, p) = s.deserialize(&b);
                if !p.is_null() {
                    states.push((i, p));
                }
                st
            }
            24 => s.set_input_derivatives(&[rng.vr()], &[rng.below(5) as i32 - 1], &[rng.f64()]),
            25 => {
                s.get_output_derivatives(&[rng.vr()], &[rng.below(5) as i32 - 1])
                    .0
            }
            26 => s.set_debug_logging(
                rng.below(2) == 0,
                &["logEvents", "logStatusError", "bogus"][..rng.below(4) as usize],
            ),
            27 => {
                let mut v = 0;
                unsafe { (f.fmi2GetStatus)(s.c, rng.below(6) as i32 - 1, &mut v) }
            }
            28 => unsafe { (f.fmi2CancelStep)(s.c) },
            29 if slaves.len() > 1 && rng.below(20) == 0 => {
                // free an instance (its states stay valid: they are independent allocations)
                let mut gone = slaves.swap_remove(i);
                gone.free();
                continue;
            }
            _ => continue,
        };
        assert!((OK..=FATAL).contains(&status), "status {status}");
        assert_ne!(status, FATAL, "a fatal status means a panic or corruption");
        counts[status as usize] += 1;
        if status == ERROR {
            if let Some(s) = slaves.get(i) {
                let logs = s.take_logs();
                assert!(
                    logs.iter()
                        .any(|r| r.status >= ERROR && !r.message.is_empty()),
                    "an error without a logged reason"
                );
            }
        }
    }
    for (_, mut p) in states {
        assert_eq!(slaves[0].free_state(&mut p), OK);
    }
    eprintln!("status counts [OK, Warning, Discard, Error, Fatal]: {counts:?}");
    assert!(
        counts[OK as usize] > 1000 && counts[ERROR as usize] > 100,
        "{counts:?}"
    );
    let _ = DISCARD;
}

/// DoStep throughput through the C ABI against calling the model directly (1 ms steps, one
/// SetReal + DoStep + GetReal of three outputs per step). Figures in docs/fmi.md.
#[test]
#[ignore = "benchmark: cargo test --release -p oscillator-fmu --test fmu -- --ignored --nocapture"]
fn throughput_ffi_vs_direct() {
    use std::time::Instant;
    let n = 2_000_000;
    let h = 1e-3;
    let mut o = Oscillator::new();
    o.initialized = true;
    let t0 = Instant::now();
    let mut acc = 0.0;
    for i in 0..n {
        o.force = [1e-3 * (i % 10) as f64, 0.0, 0.0];
        o.advance(h).expect("finite step");
        acc += o.x + o.v;
    }
    let direct = t0.elapsed().as_secs_f64() / n as f64;
    let s = started(&[]);
    let vrs = [vr::POSITION, vr::VELOCITY, vr::ACCELERATION];
    let mut out = [0.0; 3];
    let t0 = Instant::now();
    for i in 0..n {
        let f = 1e-3 * (i % 10) as f64;
        assert_eq!(s.set_real(&[vr::FORCE], &[f]), OK);
        assert_eq!(s.do_step(i as f64 * h, h), OK);
        let st = unsafe { (fmu().fmi2GetReal)(s.c, vrs.as_ptr(), 3, out.as_mut_ptr()) };
        assert_eq!(st, OK);
        acc += out[0];
    }
    let ffi = t0.elapsed().as_secs_f64() / n as f64;
    eprintln!(
        "oscillator: direct {:.1} ns/step, through FMI {:.1} ns/step (set+step+get), overhead {:.1} ns ({acc:.3})",
        direct * 1e9,
        ffi * 1e9,
        (ffi - direct) * 1e9
    );
}
