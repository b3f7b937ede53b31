//! Script engine: error positions, sandbox limits, determinism, outputs, optimisers.

mod common;

use common::{dahlquist_fmu, dist, options, run, scratch};

fn lit(p: &std::path::Path) -> String {
    p.display().to_string()
}

#[test]
fn syntax_errors_report_file_line_and_column() {
    let out = scratch("syntax");
    let err = run("bad.rhai", "let a = 1;\nlet b = ;\n", &out).unwrap_err();
    assert!(err.starts_with("bad.rhai:2:9: syntax error:"), "{err}");
}

#[test]
fn runtime_errors_report_the_innermost_position_and_the_call_chain() {
    let out = scratch("runtime");
    let src = "fn inner(x) {\n    x + undefined_thing(x)\n}\nlet y = 2;\nlet z = inner(y);\n";
    let err = run("rt.rhai", src, &out).unwrap_err();
    assert!(err.starts_with("rt.rhai:2:9: "), "{err}");
    assert!(err.contains("undefined_thing"), "{err}");
    assert!(err.contains("in 'inner' called at line 5"), "{err}");

    let err = run(
        "throw.rhai",
        "let a = 1;\n  throw \"custom failure\";\n",
        &out,
    )
    .unwrap_err();
    assert_eq!(err, "throw.rhai:2:3: custom failure");

    // A failing native call inside a closure run by par_map.
    let src = "let r = par_map([1, 2], |x| {\n  system().step(-1.0)\n});\n";
    let err = run("par.rhai", src, &out).unwrap_err();
    assert!(err.starts_with("par.rhai:2:"), "{err}");
    assert!(err.contains("step must be > 0, got -1"), "{err}");
}

#[test]
fn the_sandbox_limits_operations_and_output_paths() {
    let out = scratch("sandbox");
    let err = run("loop.rhai", "let i = 0;\nloop { i += 1; }\n", &out).unwrap_err();
    assert!(err.contains("operation limit"), "{err}");
    let err = run("path.rhai", "write_text(\"../escape.txt\", \"x\");\n", &out).unwrap_err();
    assert!(err.contains("must not contain '..'"), "{err}");
    let err = run(
        "abs.rhai",
        "write_text(\"/tmp/escape.txt\", \"x\");\n",
        &out,
    )
    .unwrap_err();
    assert!(err.contains("must be relative"), "{err}");
    let err = run("eval.rhai", "eval(\"1\");\n", &out).unwrap_err();
    assert!(err.starts_with("eval.rhai:1:"), "{err}");
}

/// A small sweep over our oscillator and the C FMU, with a table, a trace, a plot.
fn sweep_script() -> String {
    format!(
        r#"
let osc = fmu("{osc}");
let d = fmu("{d}");
fn make(osc, d, k) {{
    let s = system();
    s.add("d", d, #{{ k: k }});
    s.add("osc", osc, #{{ mass: 1.0, stiffness: 40.0, damping: 2.0, rest_length: 0.0, initial_position: 0.1 }});
    s.square("u", #{{ frequency: 2.0, duty: 0.3, amplitude: 1.0, phase: 0.1 }});
    s.connect("u", "d.excitation");
    s.connect("d.x", "osc.force");
    s.step(0.002);
    s
}}
let ks = linspace(0.5, 4.0, 6);
let runs = par_map(ks, |k| simulate(make(osc, d, k), 1.0, ["osc.position", "d.x", "u"]));
let t = table(["k", "x_end", "samples"]);
for i in 0..ks.len() {{
    t.add([ks[i], runs[i].last("osc.position"), runs[i].samples]);
}}
write_csv("sweep.csv", t);
write_csv("trace.csv", runs[2]);
write_text("table.md", t.markdown());
plot("trace.svg", #{{ title: "position", x_label: "t (s)", y_label: "x (m)",
    series: [#{{ name: "k = 1.9", x: runs[2].time, y: runs[2].get("osc.position") }}] }});
"#,
        osc = lit(&dist("oscillator")),
        d = lit(&dahlquist_fmu())
    )
}

#[test]
fn the_same_script_twice_gives_byte_identical_csv() {
    let a = scratch("det-a");
    let b = scratch("det-b");
    let src = sweep_script();
    run("sweep.rhai", &src, &a).unwrap();
    // The second run with one worker: parallelism must not change a byte.
    let mut o = options(&b);
    o.jobs = 1;
    musclesim::script::run_source("sweep.rhai", &src, &o).unwrap();
    for f in ["sweep.csv", "trace.csv", "table.md", "trace.svg"] {
        let x = std::fs::read(a.join(f)).unwrap();
        let y = std::fs::read(b.join(f)).unwrap();
        assert!(!x.is_empty(), "{f} is empty");
        assert_eq!(x, y, "{f} differs between runs");
    }
    let csv = std::fs::read_to_string(a.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 7, "{csv}");
    assert!(csv.starts_with("k,x_end,samples\n0.5,"), "{csv}");
    // 1 s at 2 ms; the square wave's switches (t = 0.05 + k/2 and 0.2 + k/2) fall on the
    // 2 ms grid, so no extra steps: 500 steps + the start sample.
    assert!(csv.contains(",501\n"), "{csv}");
    let svg = std::fs::read_to_string(a.join("trace.svg")).unwrap();
    assert!(svg.starts_with("<svg"), "{}", &svg[..80.min(svg.len())]);
}

#[test]
fn optimisers_are_reachable_from_scripts() {
    let out = scratch("opt");
    let src = r#"
let m = maximize(|x| -(x - 0.37) * (x - 0.37), 0.0, 1.0, #{ xtol: 1e-7 });
if (m.x - 0.37).abs() > 1e-6 { throw `brent: ${m.x}`; }
let de = optimize_de(|p| (p[0] - 1.0) * (p[0] - 1.0) + (p[1] + 0.5) * (p[1] + 0.5),
    [[-2.0, 2.0], [-2.0, 2.0]], #{ generations: 200, seed: 7 });
if (de.x[0] - 1.0).abs() > 1e-3 || (de.x[1] + 0.5).abs() > 1e-3 { throw `de: ${de.x}`; }
write_text("opt.txt", `${m.x} ${de.x[0]} ${de.x[1]} ${de.evaluations}`);
"#;
    run("opt.rhai", src, &out).unwrap();
    let a = std::fs::read_to_string(out.join("opt.txt")).unwrap();
    run("opt.rhai", src, &out).unwrap();
    let b = std::fs::read_to_string(out.join("opt.txt")).unwrap();
    assert_eq!(a, b, "the optimisers are deterministic");
}

#[test]
fn grid_and_helpers() {
    let out = scratch("grid");
    let src = r#"
let g = grid(#{ a: [1, 2], b: [10, 20, 30] });
if g.len() != 6 { throw "len"; }
if g[1].a != 1 || g[1].b != 20 { throw `order ${g[1]}`; }
if fmt(3.14159, 2) != "3.14" { throw fmt(3.14159, 2); }
if mean([1.0, 2.0, 3.0]) != 2.0 { throw "mean"; }
if argmax([1.0, 5.0, 2.0]) != 1 { throw "argmax"; }
if !quick() { throw "quick"; }
"#;
    run("g.rhai", src, &out).unwrap();
}

/// `input_exists` / `read_input` read files relative to the base directory (the workspace
/// root here), as `scenarios/all.rhai` does for the published default-mesh Chapter 5 section.
#[test]
fn inputs_are_read_relative_to_the_base_directory() {
    let out = scratch("inputs");
    let src = r#"
if !input_exists("scenarios/ch5.rhai") { throw "ch5.rhai not found"; }
if input_exists("scenarios/no-such-file.rhai") { throw "phantom file"; }
let t = read_input("scenarios/ch5.rhai");
if !t.contains("param(\"mesh\"") { throw "ch5.rhai does not read the mesh parameter"; }
if param("mesh", "level1") != "level1" { throw "default not returned"; }
read_input("scenarios/no-such-file.rhai");
"#;
    let err = run("in.rhai", src, &out).unwrap_err();
    assert!(
        err.starts_with("in.rhai:7:1: ") && err.contains("no-such-file.rhai"),
        "{err}"
    );
}

/// `harmonic_fit` (musclestats::harmonic::Fourier3) from a script: the acceleration of a
/// sampled 3-harmonic signal, and a clear error for unusable samples.
#[test]
fn harmonic_fit_recovers_the_acceleration() {
    let out = scratch("harmonic");
    let src = r#"
let w = 4.0 * 3.141592653589793;
let ts = []; let xs = [];
for k in 0..50 { let t = k.to_float() * 0.01; ts.push(t); xs.push(0.3 + 0.01 * (w * t).sin() - 0.002 * (2.0 * w * t).cos()); }
let f = harmonic_fit(ts, xs, w);
let t = 0.123;
let exact = -w * w * 0.01 * (w * t).sin() + 4.0 * w * w * 0.002 * (2.0 * w * t).cos();
if (f.acceleration(t) - exact).abs() > 1e-9 { throw `acceleration ${f.acceleration(t)} vs ${exact}`; }
if (f.value(t) - (0.3 + 0.01 * (w * t).sin() - 0.002 * (2.0 * w * t).cos())).abs() > 1e-12 { throw "value"; }
let e = f.acceleration_extrema(0.0, 1000);
if !(e[0] > 0.0 && e[1] < 0.0 && e[0] >= f.acceleration(t)) { throw `extrema ${e}`; }
harmonic_fit([0.0, 0.1], [1.0], w);
"#;
    let err = run("h.rhai", src, &out).unwrap_err();
    assert!(
        err.starts_with("h.rhai:12:1: ") && err.contains("at least 7"),
        "{err}"
    );
}
