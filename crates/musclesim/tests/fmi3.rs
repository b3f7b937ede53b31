//! FMI 3.0 import: `dist/fmi3/oscillator.fmu` through the master's [`Fmu`] / [`Instance`]
//! (description, call sequence, FMU state, serialization, errors) against the FMI 2.0
//! build of the same model, and a coupled scenario through `--set fmi=3` against the same
//! scenario through FMI 2.0, file for file. Needs `dist/` (`cargo xtask dist`).

mod common;

use std::path::Path;

use musclesim::fmu::{Causality, FmiVersion, Fmu, Instance, Value};
use musclesim::script::{self, ScriptOptions};

fn dist3(name: &str) -> std::path::PathBuf {
    let p = common::root().join("dist/fmi3").join(format!("{name}.fmu"));
    assert!(
        p.is_file(),
        "{} is missing: run `cargo xtask dist` first (tests/run_all.sh does)",
        p.display()
    );
    p
}

#[test]
fn fmi3_oscillator_description_matches_its_fmi2_build() {
    let f2 = Fmu::load(&common::dist("oscillator")).expect("FMI 2.0 oscillator");
    let f3 = Fmu::load(&dist3("oscillator")).expect("FMI 3.0 oscillator");
    assert_eq!(f2.md.fmi_version, FmiVersion::V2);
    assert_eq!(f3.md.fmi_version, FmiVersion::V3);
    assert_eq!(f3.md.model_identifier, "oscillator");
    assert!(f3.md.can_get_and_set_state && f3.md.can_serialize_state);
    assert!(!f3.md.can_interpolate_inputs);
    assert_eq!(
        f3.md.max_output_derivative_order,
        f2.md.max_output_derivative_order
    );
    // Same variables, value references, types and roles in both versions.
    let key = |f: &Fmu| {
        let mut v: Vec<_> =
            f.md.variables
                .iter()
                // FMI 3.0 declares the independent variable (time) explicitly.
                .filter(|v| v.causality != Causality::Independent)
                .map(|v| {
                    (
                        v.name.clone(),
                        v.vr,
                        v.ty,
                        v.causality,
                        v.variability,
                        v.initial,
                        v.start.clone(),
                    )
                })
                .collect();
        v.sort_by(|a, b| a.0.cmp(&b.0));
        v
    };
    let (k3, k2) = (key(&f3), key(&f2));
    assert_eq!(k3.len(), k2.len());
    for (a, b) in k3.iter().zip(&k2) {
        assert_eq!(a, b);
    }
    assert!(f3
        .md
        .variables
        .iter()
        .any(|v| v.name == "time" && v.causality == Causality::Independent));
    let info = f3.summary();
    assert!(info.contains("fmi:        3.0"), "{info}");
    assert!(info.contains("stiffness"), "{info}");
}

/// Runs one oscillator instance through 300 steps of a sinusoidal force with a state saved
/// at step 100 and restored at step 200; returns every output of every step as bits.
fn drive(fmu: &Path, serialize: bool) -> Vec<u64> {
    let f = Fmu::load(fmu).expect("load");
    let mut inst = Instance::new(f.clone(), "osc", false).expect("instantiate");
    let md = &f.md;
    let var = |n: &str| md.variable(n, &f.name).expect(n).clone();
    let (force, pos, vel, acc) = (
        var("force"),
        var("position"),
        var("velocity"),
        var("acceleration"),
    );
    inst.setup_experiment(None, 0.0, None).expect("setup");
    inst.set_value(&var("stiffness"), &Value::Real(40.0))
        .expect("stiffness");
    inst.set_value(&var("mass"), &Value::Real(0.2))
        .expect("mass");
    inst.enter_initialization_mode().expect("enter");
    inst.exit_initialization_mode().expect("exit");
    let outs = [pos.vr, vel.vr, acc.vr];
    let mut bits = Vec::new();
    let h = 1e-3;
    let mut saved = None;
    for k in 0..300 {
        if k == 200 {
            let st = saved.as_ref().expect("saved at 100");
            if serialize {
                let bytes = inst.serialize_state(st).expect("serialize");
                assert!(!bytes.is_empty());
                let back = inst.deserialize_state(&bytes).expect("deserialize");
                inst.restore_state(&back).expect("restore deserialized");
            } else {
                inst.restore_state(st).expect("restore");
            }
        }
        let t = (if k >= 200 { k - 100 } else { k }) as f64 * h;
        if k == 100 {
            saved = Some(inst.save_state().expect("save"));
        }
        inst.set_reals(&[force.vr], &[0.3 * (7.0 * t).sin()])
            .expect("force");
        inst.do_step(t, h, false).expect("step");
        let mut y = [0.0; 3];
        inst.get_reals(&outs, &mut y).expect("outputs");
        let mut d = [0.0];
        inst.get_output_derivatives(&[pos.vr], 1, &mut d)
            .expect("output derivative");
        bits.extend(y.iter().chain(d.iter()).map(|x| x.to_bits()));
    }
    inst.terminate().expect("terminate");
    bits
}

#[test]
fn fmi3_oscillator_import_steps_bit_identically_to_fmi2() {
    let b2 = drive(&common::dist("oscillator"), false);
    let b3 = drive(&dist3("oscillator"), false);
    assert_eq!(b2.len(), 300 * 4);
    assert_eq!(b3, b2, "FMI 3.0 outputs differ from FMI 2.0");
    // The restored run repeats steps 100..200 exactly.
    assert_eq!(b3[100 * 4..200 * 4], b3[200 * 4..300 * 4]);
    // A serialized and deserialized state resumes exactly as the saved one.
    let b3s = drive(&dist3("oscillator"), true);
    assert_eq!(b3s, b3);
    // And the trajectory is not trivially constant.
    assert_ne!(b3[0], b3[99 * 4]);
}

#[test]
fn fmi3_import_reports_refused_values_with_fmi3_call_names() {
    let f = Fmu::load(&dist3("oscillator")).expect("load");
    let mut inst = Instance::new(f.clone(), "osc", false).expect("instantiate");
    let mass = f.md.variable("mass", &f.name).expect("mass").clone();
    let e = inst
        .set_value(&mass, &Value::Real(-1.0))
        .expect_err("a negative mass is refused");
    let msg = e.to_string();
    assert!(msg.contains("fmi3Set (mass)"), "{msg}");
    assert!(msg.contains("fmi3Error"), "{msg}");
    // After fmi3Error the instance is only freed; a fresh one reports a type mismatch.
    drop(inst);
    let mut inst = Instance::new(f.clone(), "osc", false).expect("instantiate");
    let e = inst
        .set_value(&mass, &Value::Boolean(true))
        .expect_err("type mismatch");
    assert!(e.to_string().contains("mass"), "{e}");
}

fn run_scenario(src: &str, out: &Path, fmi: Option<&str>) {
    let mut params = std::collections::BTreeMap::new();
    if let Some(v) = fmi {
        params.insert("fmi".to_owned(), v.to_owned());
    }
    let opts = ScriptOptions {
        params,
        ..common::options(out)
    };
    let o = script::run_source("coupled.rhai", src, &opts).expect("scenario runs");
    assert!(o.params_read.contains("fmi"));
}

/// Every file under `dir`, relative path -> bytes.
fn files(dir: &Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    fn walk(base: &Path, d: &Path, m: &mut std::collections::BTreeMap<String, Vec<u8>>) {
        for e in std::fs::read_dir(d).expect("dir") {
            let p = e.expect("entry").path();
            if p.is_dir() {
                walk(base, &p, m);
            } else {
                let rel = p.strip_prefix(base).expect("rel").display().to_string();
                m.insert(rel, std::fs::read(&p).expect("read"));
            }
        }
    }
    let mut m = std::collections::BTreeMap::new();
    walk(dir, dir, &mut m);
    m
}

/// The Chapter 3 system (Table 2.3 oscillator load, mass-enhanced mtu at s = 10, square-wave
/// excitation) held at zero-order inputs: FMI 3.0 Co-Simulation has no input derivatives,
/// so only with `input_order(0)` are the two versions driven through the same calls. Gauss-
/// Seidel to a steady cycle, and the iterative scheme (FMU state save and restore).
const COUPLED: &str = r#"
let t = #{ duty: 0.528821, f_d: 0.859938, c1: 1.0941, c2: 0.789365, c3: 1.30615 };
fn sys_for(t, algorithm) {
    let sys = system();
    sys.add("osc", fmu("dist/oscillator.fmu"), #{
        use_scaling: true, scale: 10.0, c1: t.c1, c2: t.c2, c3: t.c3, f_d: t.f_d,
        initial_position: 0.02 * 10.0 * 1.16
    });
    sys.add("mtu", fmu("dist/mtu.fmu"), #{
        preset: "fibre_bundle_fast", n_masses: 4, scale: 10.0, metabolics: false
    });
    sys.square("u", #{ frequency: 1.0, duty: t.duty, amplitude: 1.0 });
    sys.connect("u", "mtu.excitation");
    sys.connect("osc.position", "mtu.mtu_length");
    sys.connect("mtu.force", "osc.force");
    sys.algorithm(algorithm);
    sys.input_order(0);
    sys.step(0.0025);
    sys
}
let c = steady(sys_for(t, "gauss_seidel"), #{
    force: "mtu.force", length: "osc.position", mass: "mtu.muscle_mass",
    record: ["mtu.activation", "mtu.muscle_velocity"], max_cycles: 6, keep_going: true
});
write_csv("coupled/cycle.csv", c);
let r = simulate(sys_for(t, "iterative"), 0.3, ["mtu.force", "osc.position", "osc.velocity"]);
write_csv("coupled/iterative.csv", r);
let tab = table(["quantity", "value"]);
tab.add(["w_star", c.w_star]);
tab.add(["p_star", c.p_star]);
tab.add(["cycles", c.cycles]);
write_csv("coupled/summary.csv", tab);
"#;

#[test]
fn coupled_scenario_through_fmi3_writes_the_same_csvs_as_fmi2() {
    dist3("mtu");
    dist3("oscillator");
    let a = common::scratch("fmi3-coupled-2");
    let b = common::scratch("fmi3-coupled-3");
    run_scenario(COUPLED, &a, None);
    run_scenario(COUPLED, &b, Some("3"));
    let (fa, fb) = (files(&a), files(&b));
    assert_eq!(fa.keys().collect::<Vec<_>>(), fb.keys().collect::<Vec<_>>());
    assert!(fa.contains_key("coupled/cycle.csv"), "{:?}", fa.keys());
    for (k, v) in &fa {
        assert!(v.len() > 40, "{k} is nearly empty");
        assert!(fb[k] == *v, "{k} differs between FMI 2.0 and FMI 3.0");
    }
    // The run is not degenerate: a positive work loop.
    let rows = common::csv_rows(&a.join("coupled/summary.csv"));
    let w = rows
        .iter()
        .find(|r| r["quantity"] == "w_star")
        .map(|r| common::num(r, "value"))
        .expect("w_star");
    assert!(w.is_finite() && w > 0.0, "W* = {w}");
}

#[test]
fn fmi_version_parameter_is_checked() {
    let out = common::scratch("fmi3-bad-version");
    let mut params = std::collections::BTreeMap::new();
    params.insert("fmi".to_owned(), "4".to_owned());
    let opts = ScriptOptions {
        params,
        ..common::options(&out)
    };
    let e = script::run_source("v.rhai", r#"let f = fmu("dist/oscillator.fmu");"#, &opts)
        .expect_err("fmi = 4 is refused");
    assert!(e.to_string().contains("must be 2 or 3"), "{e}");
}
