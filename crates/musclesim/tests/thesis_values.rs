//! The thesis's values and verdict rules in scripts (`thesis`, `verdict`), and verdicts
//! recorded by one scenario and returned to the one that runs it (`run_scenario`).

mod common;

use common::{run, scratch};

#[test]
fn thesis_values_and_rules_come_from_the_data_file() {
    let out = scratch("thesis-values");
    let src = r#"
let d = thesis("table_2_3.duty");
let s = thesis_source("table_2_3.duty");
// spec section 9: same sign, within max(2 points, 30 %)
let a = verdict(-12.0, -8.5, "reduction");
let b = verdict(-12.0, -8.3, "reduction");
let c = verdict(-4.0, 1.0, "reduction");
let e = verdict(0.52, 0.56, #{ abs_tolerance: 0.05 });
let f = verdict(0.52, 0.58, #{ abs_tolerance: 0.05 });
write_text("v.txt", `${d} ${s} ${a} ${b} ${c} ${e} ${f}`);
"#;
    run("t.rhai", src, &out).unwrap();
    let t = std::fs::read_to_string(out.join("v.txt")).unwrap();
    assert_eq!(t, "0.528821 Table 2.3 true false false true false");
    assert_eq!(common::thesis("table_2_3.duty"), 0.528821);

    let e = run("t.rhai", "thesis(\"table_2_3.dutty\");", &out).unwrap_err();
    assert!(e.contains("did you mean 'table_2_3.duty'"), "{e}");
    let e = run("t.rhai", "verdict(1.0, 1.0, \"nope\");", &out).unwrap_err();
    assert!(e.contains("no verdict rule 'nope'"), "{e}");
    let e = run("t.rhai", "verdict(1.0, 1.0, #{ abs: 1.0 });", &out).unwrap_err();
    assert!(e.contains("unknown option 'abs'"), "{e}");
}

#[test]
fn run_scenario_returns_the_verdicts_a_scenario_recorded() {
    let out = scratch("thesis-verdicts");
    let child = out.join("child.rhai");
    std::fs::write(
        &child,
        r#"
let t = table(["quantity", "thesis", "ours", "difference", "verdict"]);
t.add(["a", "1", "1.1", "0.1", "matches"]);
t.add(["b | c", "2", "3", "1", "MISMATCH"]);
record_verdicts(t);
record_verdict(#{ quantity: "d", thesis: -12.0, ours: "-8.5", verdict: "match", ok: true });
"#,
    )
    .unwrap();
    let src = format!(
        r#"
let r = run_scenario("{}");
let s = "";
for v in r.verdicts {{ s += `${{v.quantity}};${{v.thesis}};${{v.ours}};${{v.verdict}};${{v.ok}}
`; }}
write_text("s.txt", s);
"#,
        child.display()
    );
    run("parent.rhai", &src, &out).unwrap();
    let s = std::fs::read_to_string(out.join("s.txt")).unwrap();
    assert_eq!(
        s,
        "a;1;1.1;matches;true\nb | c;2;3;MISMATCH;false\nd;-12;-8.5;match;true\n"
    );
    let e = run(
        "t.rhai",
        "let t = table([\"quantity\", \"ours\"]); record_verdicts(t);",
        &out,
    )
    .unwrap_err();
    assert!(e.contains("no 'thesis' column"), "{e}");
    let e = run(
        "t.rhai",
        "record_verdict(#{ quantity: \"q\", thesis: 1, ours: 2, verdict: \"x\" });",
        &out,
    )
    .unwrap_err();
    assert!(e.contains("'ok' must be true or false"), "{e}");
}
