//! The master against an FMU that is not ours (hand-written C) and against our FMUs, and
//! the error paths: FMU failing mid-run, missing FMU, misspelt variables.

mod common;

use common::{dahlquist_fmu, dist, run, scratch};
use musclesim::fmu::Fmu;
use musclesim::system::{simulate, Algorithm, SystemSpec};

fn lit(p: &std::path::Path) -> String {
    p.display().to_string().replace('\\', "/")
}

#[test]
fn foreign_fmu_matches_the_closed_form() {
    let f = Fmu::load(&dahlquist_fmu()).unwrap();
    assert_eq!(f.md.model_identifier, "dahlquist");
    let mut s = SystemSpec::default();
    s.add_component("d", f).unwrap();
    s.set_parameter("d.k", musclesim::fmu::Value::Real(2.0))
        .unwrap();
    s.add_signal("u", musclesim::signal::Signal::Constant(3.0))
        .unwrap();
    s.connect("u", "d.excitation").unwrap();
    s.step = 0.05;
    let r = simulate(&s, 1.0, &["d.x".into()]).unwrap();
    assert!(r.ok, "{:?}", r.error);
    // x' = -2 x + 3, x(0) = 1: x = 1.5 - 0.5 e^{-2t}
    let x = *r.trace.column("d.x").unwrap().last().unwrap();
    assert!((x - (1.5 - 0.5 * (-2.0f64).exp())).abs() < 1e-12, "{x}");
    assert_eq!(r.trace.len(), 21);
    assert_eq!(r.stats.do_steps, 20);
}

#[test]
fn a_sine_source_reaches_an_interpolating_fmu_with_its_derivative() {
    // x' = -k x + A sin(w t): with first-order input derivatives the FMU follows the
    // tangent over each step, so the error is O(h^2) rather than the O(h) of a held input.
    // (x(1) exact below; the FMU takes derivatives of order 1 only.)
    let f = Fmu::load(&dahlquist_fmu()).unwrap();
    let exact = |t: f64| {
        // k = 1, A = 1, w = 2 pi, x(0) = 0
        let w = 2.0 * std::f64::consts::PI;
        let c = 1.0 / (1.0 + w * w);
        c * ((t).sin() * 0.0 + (w * t).sin() - w * (w * t).cos()) + c * w * (-t).exp()
    };
    let mut errs = Vec::new();
    for order in [0u32, 1] {
        let mut s = SystemSpec::default();
        s.add_component("d", f.clone()).unwrap();
        s.set_parameter("d.x0", musclesim::fmu::Value::Real(0.0))
            .unwrap();
        s.add_signal(
            "u",
            musclesim::signal::Signal::Sine {
                frequency: 1.0,
                amplitude: 1.0,
                offset: 0.0,
                phase: 0.0,
            },
        )
        .unwrap();
        s.connect("u", "d.excitation").unwrap();
        s.step = 0.01;
        s.input_order = order;
        let r = simulate(&s, 1.0, &["d.x".into()]).unwrap();
        assert!(r.ok, "{:?}", r.error);
        let x = *r.trace.column("d.x").unwrap().last().unwrap();
        errs.push((x - exact(1.0)).abs());
    }
    // Held input: error ~ w h / 2 relative; tangent: ~ (w h)^2 / 2.
    assert!(errs[0] > 2e-4 && errs[0] < 1e-3, "{errs:?}");
    assert!(errs[1] < 1e-4 && errs[1] < errs[0] / 5.0, "{errs:?}");
}

#[test]
fn fmu_error_mid_run_stops_with_its_message_and_keeps_partial_results() {
    let out = scratch("fmu-error");
    let src = format!(
        r#"
let d = fmu("{}");
let s = system();
s.add("d", d, #{{ fail_at: 0.5 }});
s.constant("u", 1.0);
s.connect("u", "d.excitation");
s.step(0.1);
let r = simulate(s, 1.0, ["d.x"]);
print("not reached");
"#,
        lit(&dahlquist_fmu())
    );
    let err = run("fail.rhai", &src, &out).unwrap_err();
    assert!(
        err.starts_with("fail.rhai:8:9: simulation failed at t = 0.5"),
        "{err}"
    );
    assert!(
        err.contains("d: fmi2DoStep(t = 0.5, h = 0.1") && err.contains(") returned fmi2Error"),
        "{err}"
    );
    // The FMU's own message, formatted by the C logger (%g, %d and %%).
    assert!(
        err.contains(
            "dahlquist: told to fail at t = 0.5 (step from t = 0.5, 5 steps done, 100% sure)"
        ),
        "{err}"
    );
    assert!(
        err.contains("partial results (6 samples, t = 0 .. 0.5"),
        "{err}"
    );
    let partial = std::fs::read_to_string(out.join("partial-1.csv")).unwrap();
    let mut lines = partial.lines();
    assert!(lines
        .next()
        .unwrap()
        .starts_with("# PARTIAL RESULT: the run stopped early: at t = 0.5"));
    assert_eq!(lines.next(), Some("time,d.x"));
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 6);
    assert!(rows[5].starts_with("0.5,"), "{rows:?}");

    // keep_going: the script continues with a marked result.
    let src = format!(
        r#"
let s = system();
s.add("d", fmu("{}"), #{{ fail_at: 0.25 }});
s.constant("u", 1.0);
s.connect("u", "d.excitation");
s.step(0.1);
let r = simulate(s, 1.0, ["d.x"], #{{ keep_going: true }});
if r.ok {{ throw "should have failed"; }}
if !r.error.contains("told to fail at t = 0.25") {{ throw r.error; }}
if r.samples != 3 {{ throw `samples ${{r.samples}}`; }}
write_csv("kept.csv", r);
"#,
        lit(&dahlquist_fmu())
    );
    run("keep.rhai", &src, &out).unwrap();
    let kept = std::fs::read_to_string(out.join("kept.csv")).unwrap();
    assert!(kept.starts_with("# PARTIAL RESULT:"), "{kept}");
}

#[test]
fn missing_fmu_is_reported_at_the_call() {
    let out = scratch("missing");
    let err = run(
        "m.rhai",
        "let a = 1;\nlet f = fmu(\"dist/nope.fmu\");\n",
        &out,
    )
    .unwrap_err();
    assert!(err.starts_with("m.rhai:2:9: FMU not found: "), "{err}");
    assert!(err.contains("dist/nope.fmu"), "{err}");
    let err = Fmu::load(std::path::Path::new("/nonexistent/x.fmu")).unwrap_err();
    assert!(err
        .to_string()
        .starts_with("FMU not found: /nonexistent/x.fmu"));
}

#[test]
fn not_an_fmu_is_reported() {
    let d = scratch("notfmu");
    let p = d.join("bad.fmu");
    std::fs::write(&p, b"this is not a zip archive").unwrap();
    let err = Fmu::load(&p).unwrap_err().to_string();
    assert!(err.contains("bad.fmu: not a valid FMU archive"), "{err}");
}

#[test]
fn misspelt_variables_get_suggestions() {
    let out = scratch("names");
    let d = lit(&dahlquist_fmu());
    let cases = [
        (
            "s.connect(\"u\", \"d.exitation\");",
            "no input named 'exitation' in dahlquist.fmu; did you mean 'excitation'?",
        ),
        (
            "s.connect(\"d.xx\", \"d.excitation\");",
            "no output named 'xx' in dahlquist.fmu; did you mean 'x'?",
        ),
        (
            "s.set(\"d.fail_after\", 1.0);",
            "no parameter named 'fail_after' in dahlquist.fmu; did you mean 'fail_at'?",
        ),
        (
            "s.connect(\"uu\", \"d.excitation\");",
            "the system has no component or signal named 'uu'; did you mean 'u'?",
        ),
        (
            "s.connect(\"u\", \"d.x\");",
            "'x' of dahlquist.fmu is a output (continuous), not an input",
        ),
        (
            "s.set(\"d.x\", 1.0);",
            "'x' of dahlquist.fmu is a output (continuous), not a parameter",
        ),
        (
            "s.square(\"w\", #{ frequency: 1.0, dutty: 0.5 });",
            "square: unknown option 'dutty'; did you mean 'duty'?",
        ),
    ];
    for (line, want) in cases {
        let src = format!(
            "let s = system();\ns.add(\"d\", fmu(\"{d}\"));\ns.constant(\"u\", 1.0);\n{line}\n"
        );
        let err = run("names.rhai", &src, &out).unwrap_err();
        assert!(err.starts_with("names.rhai:4:"), "{err}");
        assert!(err.contains(want), "want '{want}', got '{err}'");
    }
    // Our muscle FMU, the message from the issue.
    let src = format!(
        "let s = system();\ns.add(\"mtu\", fmu(\"{}\"));\ns.constant(\"u\", 1.0);\ns.connect(\"u\", \"mtu.exitation\");\n",
        lit(&dist("mtu"))
    );
    let err = run("mtu.rhai", &src, &out).unwrap_err();
    assert_eq!(
        err,
        "mtu.rhai:4:3: no input named 'exitation' in mtu.fmu; did you mean 'excitation'?"
    );
}

#[test]
fn wrong_parameter_types_are_rejected_before_running() {
    let out = scratch("types");
    let src = format!(
        "let s = system();\ns.add(\"o\", fmu(\"{}\"), #{{ use_scaling: \"yes\" }});\n",
        lit(&dist("oscillator"))
    );
    let err = run("t.rhai", &src, &out).unwrap_err();
    assert!(
        err.contains("'use_scaling' of oscillator.fmu is Boolean, cannot set it to String"),
        "{err}"
    );
}

#[test]
fn the_three_schemes_converge_on_a_coupled_loop() {
    // Two Dahlquist FMUs in a loop, each input the other's output:
    // x1' = -x1 + x2, x2' = -x2 + x1, x1(0) = 1, x2(0) = 0 (eigenvalues 0 and -2):
    // x1 = (1 + e^{-2t}) / 2, x2 = (1 - e^{-2t}) / 2.
    let f = Fmu::load(&dahlquist_fmu()).unwrap();
    let mut errs = Vec::new();
    for alg in [
        Algorithm::Jacobi,
        Algorithm::GaussSeidel,
        Algorithm::Iterative,
    ] {
        let mut s = SystemSpec::default();
        s.add_component("a", f.clone()).unwrap();
        s.add_component("b", f.clone()).unwrap();
        s.set_parameter("b.x0", musclesim::fmu::Value::Real(0.0))
            .unwrap();
        s.connect("b.x", "a.excitation").unwrap();
        s.connect("a.x", "b.excitation").unwrap();
        s.algorithm = alg;
        s.step = 0.05;
        s.input_order = 1;
        s.tolerance = 1e-12;
        let r = simulate(&s, 2.0, &["a.x".into(), "b.x".into()]).unwrap();
        assert!(r.ok, "{:?}", r.error);
        let t = 2.0f64;
        let a = *r.trace.column("a.x").unwrap().last().unwrap();
        let b = *r.trace.column("b.x").unwrap().last().unwrap();
        let e = ((a - 0.5 * (1.0 + (-2.0 * t).exp())).abs())
            .max((b - 0.5 * (1.0 - (-2.0 * t).exp())).abs());
        errs.push((alg, e, r.stats.repetitions));
    }
    let (j, g, it) = (errs[0].1, errs[1].1, errs[2].1);
    assert!(it < g && g < j, "{errs:?}");
    assert!(it < 2e-4, "{errs:?}");
    assert!(
        errs[2].2 > 0,
        "the iterative scheme must repeat steps: {errs:?}"
    );
    assert_eq!(errs[0].2, 0);
}

#[test]
fn concurrent_first_loads_of_one_fmu_share_the_cache_safely() {
    // A fresh cache directory: eight threads unpack the same archive at the same time.
    let cache = scratch("cache-race");
    let fmu = dahlquist_fmu();
    let handles: Vec<_> = (0..8)
        .map(|_| {
            let (p, c) = (fmu.clone(), cache.clone());
            std::thread::spawn(move || musclesim::fmu::archive::unpack_in(&p, &c))
        })
        .collect();
    let dirs: Vec<_> = handles
        .into_iter()
        .map(|h| h.join().unwrap().unwrap())
        .collect();
    assert!(dirs.iter().all(|d| d == &dirs[0]), "{dirs:?}");
    assert!(dirs[0].starts_with(&cache));
    assert!(dirs[0].join("binaries/linux64/dahlquist.so").is_file());
    let leftovers: Vec<_> = std::fs::read_dir(&cache)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary directories left behind");
}
