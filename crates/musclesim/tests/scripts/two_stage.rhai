//! Two dependent stages of oscillator runs, for the Slurm integration test (tests/slurm.rs).
//
// Stage 1 runs the free oscillator at four stiffnesses; the stiffness whose end position is
// largest chooses stage 2's grid (so stage 2 can only be planned once stage 1 is stored).
// `--set slow_reps=N` makes the stiffest stage-1 task repeat a 100 s run N times first (about
// 0.1 s each on one core), long enough to be cancelled while it runs; its result does not
// depend on N.

let osc = fmu("dist/oscillator.fmu");
let SLOW_REPS = param("slow_reps", 0);

fn free_run(osc, k, reps) {
    let s = system();
    s.add("osc", osc, #{ mass: 1.0, stiffness: k, damping: 0.5, rest_length: 0.0, initial_position: 0.1 });
    s.constant("f", 0.0);
    s.connect("f", "osc.force");
    s.step(0.001);
    let long = 0.0;
    for i in 0..reps { long = simulate(s, 100.0, ["osc.position"]).last("osc.position"); }
    let r = simulate(s, 1.0, ["osc.position"]);
    #{ k: k, x_end: r.last("osc.position"), samples: r.samples, x_100: long }
}

let ks = [1.0, 2.0, 4.0, 8.0];
let first = par_map(ks, |k| free_run(osc, k, if k == 8.0 { SLOW_REPS } else { 0 }));
let best = first[0];
for r in first { if r.x_end > best.x_end { best = r; } }
let ks2 = linspace(0.5 * best.k, 1.5 * best.k, 5);
let second = par_map(ks2, |k| free_run(osc, k, 0));

let t = table(["stage", "k", "x_end", "samples", "x_100"]);
for r in first { t.add([1, r.k, r.x_end, r.samples, r.x_100]); }
for r in second { t.add([2, r.k, r.x_end, r.samples, r.x_100]); }
write_csv("two_stage/runs.csv", t);
write_text("two_stage/best.txt", `best stage-1 stiffness ${best.k}; stage 2 from ${ks2[0]} to ${ks2[4]}`);
