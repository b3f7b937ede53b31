//! The `musclesim` binary: exit codes and one-line reasons.

mod common;

use std::process::Command;

fn musclesim(args: &[&str], dir: &std::path::Path) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_musclesim"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run musclesim");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn info_describes_an_fmu() {
    let root = common::root();
    let (code, out, err) = musclesim(&["info", "dist/oscillator.fmu"], &root);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("model:      oscillator"), "{out}");
    assert!(out.contains("position"), "{out}");
    let (code, _, err) = musclesim(&["info", "dist/none.fmu"], &root);
    assert_eq!(code, 1);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("musclesim: error: FMU not found: dist/none.fmu"),
        "{err}"
    );
}

#[test]
fn run_reports_script_errors_in_one_line_with_a_position() {
    let dir = common::scratch("cli");
    std::fs::write(dir.join("bad.rhai"), "let x = 1;\nlet y = x.nope();\n").unwrap();
    let (code, _, err) = musclesim(
        &["run", "bad.rhai", "--out", "o", "--quick", "--jobs", "1"],
        &dir,
    );
    assert_eq!(code, 1);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("musclesim: error: bad.rhai:2:11: "),
        "{err}"
    );

    std::fs::write(
        dir.join("ok.rhai"),
        "//! prints\nif !quick() { throw \"--quick not seen\"; }\nwrite_text(\"a.txt\", `${jobs()}`);\n",
    )
    .unwrap();
    let (code, _, err) = musclesim(
        &["run", "ok.rhai", "--out", "o", "--quick", "--jobs", "1"],
        &dir,
    );
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read_to_string(dir.join("o/a.txt")).unwrap(), "1");

    let (code, _, err) = musclesim(&["run", "missing.rhai"], &dir);
    assert_eq!(code, 1);
    assert!(
        err.starts_with("musclesim: error: no scenario script missing.rhai"),
        "{err}"
    );
}

#[test]
fn list_shows_scenarios_with_their_first_comment() {
    let dir = common::scratch("cli-list");
    std::fs::create_dir_all(dir.join("scenarios")).unwrap();
    std::fs::write(dir.join("scenarios/b.rhai"), "//! Chapter B\nlet x = 1;\n").unwrap();
    std::fs::write(dir.join("scenarios/a.rhai"), "// Chapter A\n").unwrap();
    let (code, out, err) = musclesim(&["list"], &dir);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 2, "{out}");
    assert!(
        lines[0].starts_with("a.rhai") && lines[0].ends_with("Chapter A"),
        "{out}"
    );
    assert!(
        lines[1].starts_with("b.rhai") && lines[1].ends_with("Chapter B"),
        "{out}"
    );
    // No scenarios/all.rhai here: the main job fails with a one-line reason.
    let (code, _, err) = musclesim(&[], &dir);
    assert_eq!(code, 1);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("scenarios/all.rhai does not exist"), "{err}");
}

#[test]
fn set_passes_typed_parameters_and_names_bad_ones() {
    let dir = common::scratch("cli-set");
    std::fs::write(
        dir.join("p.rhai"),
        "let m = param(\"mesh\", \"level1\");\nlet s = param(\"scale\", 1.0);\nlet n = param(\"n\", 3);\n\
         let b = param(\"flag\", false);\nwrite_text(\"p.txt\", `${m} ${s * 2.0} ${n + 1} ${b}`);\n",
    )
    .unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec!["run", "p.rhai", "--out", "o", "--jobs", "1"];
        args.extend_from_slice(extra);
        musclesim(&args, &dir)
    };
    // Defaults, with the type of the default.
    let (code, _, err) = run(&[]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        std::fs::read_to_string(dir.join("o/p.txt")).unwrap(),
        "level1 2.0 4 false"
    );
    // Given values, converted to the default's type.
    let (code, _, err) = run(&[
        "--set",
        "mesh=default",
        "--set",
        "scale=3.5",
        "--set",
        "n=10",
        "--set",
        "flag=true",
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        std::fs::read_to_string(dir.join("o/p.txt")).unwrap(),
        "default 7.0 11 true"
    );
    assert!(!err.contains("warning"), "{err}");
    // A value of the wrong type names the parameter and the line.
    let (code, _, err) = run(&["--set", "scale=big"]);
    assert_eq!(code, 1);
    assert!(
        err.starts_with(
            "musclesim: error: p.rhai:2:9: parameter 'scale': 'big' is not a finite number"
        ),
        "{err}"
    );
    // Not NAME=VALUE: clap rejects it before the run.
    let (code, _, err) = run(&["--set", "mesh"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("'mesh' is not NAME=VALUE"), "{err}");
    // A parameter the script never reads is reported (a typo would otherwise pass silently).
    let (code, _, err) = run(&["--set", "mseh=default"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("warning: --set mseh was never read by p.rhai"),
        "{err}"
    );
}
