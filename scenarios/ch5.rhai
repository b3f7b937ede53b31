//! Chapter 5: the 3D continuum muscle model (dist/continuum.fmu) in the work-loop protocol.
//
// Writes under out_dir()/ch5/: section.md (the report section), runs.csv (every run's cycle
// results), traces_*.csv (last-cycle time series), key_numbers.csv (what the test asserts)
// and SVG plots in the style of thesis Figures 5.3-5.10. Spec sections 9 (Chapter 5) and 10;
// docs/continuum.md (the model, its decisions and the mismatch diagnosis).
//
// Protocol (spec section 10): the moving face follows l(t) = L (1 + eps sin(4 pi t)) (2 Hz;
// longest at 0.125 s, shortest at 0.375 s), excitation e_max for 30 % of the cycle from 5 %
// of the cycle before shortening (onset t = 0.1 s), backward Euler (the lab's scheme) at
// dt = 0.01 s (communication step = internal step; the master passes the sine's exact
// first and second derivatives), 2 cycles, the second analysed. Sweep: alpha0 in
// {15, 20, 25, 30} deg x s in {1, 2.5, 3.5} at e_max = 1, strain 5 %; at alpha0 = 20 deg
// also e_max = 0.4 and strains 2.5 and 7.5 %.
//
// Mesh: `--set mesh=NAME` (NAME = quick, level1 or default). The main job (scenarios/all.rhai)
// runs the level-1 Q2-P1 mesh (4 x 2 x 1 x 1 elements, 729 unknowns, about 1 min for the
// sweep) to stay inside its 10-minute budget; --quick uses Q1-P0 level 1 (seconds). The
// default Q2-P1 mesh (16 x 4 x 1 x 3 elements, 9009 unknowns, the lab's size) takes about
// 30-40 s per cycle per run on an idle 2-core machine, 15 min for the sweep:
//     cargo run --release -p musclesim -- run ch5 --set mesh=default
// writes out/ch5_default_mesh/ and publishes it to docs/reproduction/ch5_default_mesh/, which
// the main job then embeds in docs/reproduction.md next to the level-1 results.

let Q = quick();
let MESH_NAME = param("mesh", if Q { "quick" } else { "level1" });
let DEFAULT_MESH = MESH_NAME == "default";
let OUT = if DEFAULT_MESH { "ch5_default_mesh" } else { "ch5" };
let FMU = fmu("dist/continuum.fmu");
let ORDER = 2;
let REFINEMENT = 1;
let MESH = "";
switch MESH_NAME {
    "quick" => { ORDER = 1; MESH = "Q1-P0, refinement 1 (150 displacement unknowns)"; }
    "level1" => { MESH = "Q2-P1, refinement 1 (729 displacement unknowns)"; }
    "default" => { REFINEMENT = 0; MESH = "the default Q2-P1 mesh, 16 x 4 x 1 x 3 elements (9009 displacement unknowns)"; }
    _ => throw `parameter 'mesh': '${MESH_NAME}' is not one of quick, level1, default`
}
let PI = 3.141592653589793;

let ALPHAS = [15.0, 20.0, 25.0, 30.0];
let SCALES = [1.0, 2.5, 3.5];

// ---------------------------------------------------------------------------------------
// helpers

fn pct(a, b) { (a / b - 1.0) * 100.0 }

// Spec section 9: a reproduced reduction matches when it has the thesis's sign and lies
// within max(2 percentage points, 30 % of the thesis value).
// (rule "reduction" of data/thesis.toml)
fn verdict(t, ours) {
    if verdict(t, ours, "reduction") { "match" } else { "**mismatch**" }
}
fn yes_no(b) { if b { "match" } else { "**mismatch**" } }

// Second derivative of the 3-harmonic least-squares fit of x(t) (harmonic_fit, the
// musclestats::harmonic fit that the continuum library uses too) on 1000 points of one period
// from ts[0]: [max, min, series].
fn fit_accel(ts, xs, w) {
    let f = harmonic_fit(ts, xs, w);
    let ext = f.acceleration_extrema(ts[0], 1000);
    let ser = [];
    for i in 0..1000 { ser.push(f.acceleration(ts[0] + i.to_float() * (2.0 * 3.141592653589793 / w) / 1000.0)); }
    [ext[0], ext[1], ser]
}

// The six energy-density outputs of the continuum FMU (a function, so that ch5_cycle, which
// par_map runs on worker engines, sees them too).
fn energy_densities() {
    ["energy_density_aponeurosis", "energy_density_muscle_base", "energy_density_muscle_active",
     "energy_density_muscle_passive", "energy_density_muscle_volumetric", "energy_density_kinetic"]
}
const ED = energy_densities();
const ED_SHORT = ["aponeurosis", "muscle base", "muscle active", "muscle passive", "muscle volumetric", "kinetic"];

fn ch5_cycle(fmu, p) {
    let sys = system();
    sys.add("m", fmu, #{
        scale: p.s, alpha0: p.alpha0, refinement: p.refinement, element_order: p.order,
        time_scheme: "backward_euler", internal_step: 0.01
    });
    let l0 = sys.initial("m.rest_length");
    let mass = sys.initial("m.mass");
    let mid0 = sys.initial("m.probe_rest_position");
    sys.sine("length", #{ frequency: 2.0, amplitude: p.e * l0, offset: l0, phase: 0.0 });
    sys.square("u", #{ frequency: 2.0, duty: 0.3, amplitude: p.emax, phase: 0.2 });
    sys.connect("length", "m.mtu_length");
    sys.connect("u", "m.excitation");
    sys.step(0.01);
    let rec = ["m.probe_position", "m.fibre_stretch", "m.pennation_angle", "m.activation"];
    for name in energy_densities() { rec.push("m." + name); }
    rec.push("m.dissipated_energy");
    let c = steady(sys, #{
        period: 0.5, force: "m.force", length: "m.muscle_length",
        mass: mass, min_cycles: 2, max_cycles: 2, keep_going: true, record: rec
    });
    let t = c.time;
    let w = 4.0 * 3.141592653589793;
    let n = t.len();
    // One period of samples (the cycle's end point repeats its start).
    let ts = []; let xm = []; let xe = [];
    let lm = c.get("m.muscle_length");
    let pm = c.get("m.probe_position");
    for i in 0..n {
        if i == n - 1 && n > 1 && (t[i] - t[0] - 0.5).abs() < 1e-9 { break; }
        ts.push(t[i]); xm.push(pm[i] / mid0); xe.push(lm[i] / l0);
    }
    let fm = fit_accel(ts, xm, w);
    let fe = fit_accel(ts, xe, w);
    let r = #{ alpha0: p.alpha0, s: p.s, e: p.e, emax: p.emax, ok: c.ok, error: c.error,
               w_star: c.w_star, work: c.work, mass: mass, history: c.work_history,
               amax_mid: fm[0], amin_mid: fm[1], amax_end: fe[0], amin_end: fe[1],
               t: t, a_mid: fm[2], length_hat: lm.map(|x| x / l0) };
    for name in energy_densities() {
        let v = c.get("m." + name);
        r[name] = v;
        r["mean_" + name] = mean(v);
    }
    r.stretch = c.get("m.fibre_stretch");
    r.pennation = c.get("m.pennation_angle");
    r.activation = c.get("m.activation");
    r
}

// ---------------------------------------------------------------------------------------
// the sweep

let points = [];
for a in ALPHAS { for s in SCALES { points.push(#{ alpha0: a, s: s, e: 0.05, emax: 1.0, order: ORDER, refinement: REFINEMENT }); } }
for s in SCALES {
    points.push(#{ alpha0: 20.0, s: s, e: 0.05, emax: 0.4, order: ORDER, refinement: REFINEMENT });
    points.push(#{ alpha0: 20.0, s: s, e: 0.025, emax: 1.0, order: ORDER, refinement: REFINEMENT });
    points.push(#{ alpha0: 20.0, s: s, e: 0.075, emax: 1.0, order: ORDER, refinement: REFINEMENT });
}
let t0 = now_seconds();
let runs = par_map(points, |p| ch5_cycle(FMU, p));
let t_sweep = now_seconds() - t0;

fn find(runs, a, s, e, emax) {
    for r in runs { if r.alpha0 == a && r.s == s && r.e == e && r.emax == emax { return r; } }
    throw `no run at alpha0 ${a}, s ${s}, strain ${e}, e_max ${emax}`;
}
fn change(runs, a, s, e, emax) { pct(find(runs, a, s, e, emax).w_star, find(runs, a, 1.0, e, emax).w_star) }

let all_ok = true;
let failures = [];
let rt = table(["alpha0_deg", "scale", "strain", "e_max", "w_star_J_per_kg", "w_star_change_vs_s1_pct",
                "w_star_previous_cycle_J_per_kg", "mean_ed_aponeurosis", "mean_ed_muscle_base", "mean_ed_muscle_active",
                "mean_ed_muscle_passive", "mean_ed_muscle_volumetric", "mean_ed_kinetic",
                "a_max_mid", "a_min_mid", "a_max_end", "a_min_end", "ok"]);
for r in runs {
    if !r.ok { all_ok = false; failures.push(`alpha0 ${r.alpha0}, s ${r.s}, strain ${r.e}, e_max ${r.emax}: ${r.error}`); }
    let prev = if r.history.len() > 1 { r.history[r.history.len() - 2] / r.mass } else { 0.0 };
    rt.add([r.alpha0, r.s, r.e, r.emax, r.w_star, change(runs, r.alpha0, r.s, r.e, r.emax), prev,
            r.mean_energy_density_aponeurosis, r.mean_energy_density_muscle_base, r.mean_energy_density_muscle_active,
            r.mean_energy_density_muscle_passive, r.mean_energy_density_muscle_volumetric, r.mean_energy_density_kinetic,
            r.amax_mid, r.amin_mid, r.amax_end, r.amin_end, r.ok]);
}
write_csv(`${OUT}/runs.csv`, rt);
if !all_ok { throw `Chapter 5 runs failed:\n${failures}`; }

// Mean over beta0 of the W* change (e_max 1, 5 %).
fn mean_change(runs, s) {
    let v = [];
    for a in [15.0, 20.0, 25.0, 30.0] { v.push(change(runs, a, s, 0.05, 1.0)); }
    mean(v)
}
let m25 = mean_change(runs, 2.5);
let m35 = mean_change(runs, 3.5);
// beta0 = 22.7 (alpha0 30) vs 11.5 (alpha0 15): how much smaller the reduction is (points).
let db25 = change(runs, 30.0, 2.5, 0.05, 1.0) - change(runs, 15.0, 2.5, 0.05, 1.0);
let db35 = change(runs, 30.0, 3.5, 0.05, 1.0) - change(runs, 15.0, 3.5, 0.05, 1.0);
let e04 = change(runs, 20.0, 3.5, 0.05, 0.4);
let e10 = change(runs, 20.0, 3.5, 0.05, 1.0);
let st25 = change(runs, 20.0, 3.5, 0.025, 1.0);
let st75 = change(runs, 20.0, 3.5, 0.075, 1.0);
let r1 = find(runs, 20.0, 1.0, 0.05, 1.0);
let r25 = find(runs, 20.0, 2.5, 0.05, 1.0);
let r35 = find(runs, 20.0, 3.5, 0.05, 1.0);
let k1 = r1.mean_energy_density_kinetic;
let k25 = r25.mean_energy_density_kinetic;
let k35 = r35.mean_energy_density_kinetic;
let apo1 = r1.mean_energy_density_aponeurosis;
let apo35 = r35.mean_energy_density_aponeurosis;
let base1 = r1.mean_energy_density_muscle_base;
let base35 = r35.mean_energy_density_muscle_base;
// a_max,end - a_max,mid (reduction of the mid maximum) and a_min,mid - a_min,end, relative
// to scale 1 (as Figure 5.9), alpha0 = 20, e_max 1, mean over the three strains.
fn dmax(r) { r.amax_end - r.amax_mid }
fn dmin(r) { r.amin_mid - r.amin_end }
fn acc_scale(runs, s, f) {
    let v = [];
    for e in [0.025, 0.05, 0.075] { v.push(f.call(find(runs, 20.0, s, e, 1.0)) - f.call(find(runs, 20.0, 1.0, e, 1.0))); }
    mean(v)
}
fn acc_strain(runs, e, f) {
    let v = [];
    for s in [1.0, 2.5, 3.5] { v.push(f.call(find(runs, 20.0, s, e, 1.0)) - f.call(find(runs, 20.0, s, 0.05, 1.0))); }
    mean(v)
}
let dmax_s35 = acc_scale(runs, 3.5, Fn("dmax"));
let dmin_s35 = acc_scale(runs, 3.5, Fn("dmin"));
let dmax_e75 = acc_strain(runs, 0.075, Fn("dmax"));
let dmin_e75 = acc_strain(runs, 0.075, Fn("dmin"));
// Cycle-to-cycle change of W* (steady state): largest over the runs.
let ss = 0.0;
for r in runs {
    if r.history.len() > 1 {
        let x = pct(r.history[r.history.len() - 1], r.history[r.history.len() - 2]).abs();
        if x > ss { ss = x; }
    }
}

let k = table(["key", "value"]);
k.add(["w_star_change_s2_5_mean_pct", m25]);
k.add(["w_star_change_s3_5_mean_pct", m35]);
k.add(["beta0_effect_s2_5_points", db25]);
k.add(["beta0_effect_s3_5_points", db35]);
k.add(["emax04_change_s3_5_pct", e04]);
k.add(["emax1_change_s3_5_pct", e10]);
k.add(["strain2_5_change_s3_5_pct", st25]);
k.add(["strain7_5_change_s3_5_pct", st75]);
k.add(["kinetic_density_s1", k1]);
k.add(["kinetic_density_s2_5", k25]);
k.add(["kinetic_density_s3_5", k35]);
k.add(["aponeurosis_density_s1", apo1]);
k.add(["aponeurosis_density_s3_5", apo35]);
k.add(["base_density_s1", base1]);
k.add(["base_density_s3_5", base35]);
k.add(["dmax_scale3_5", dmax_s35]);
k.add(["dmin_scale3_5", dmin_s35]);
k.add(["dmax_strain7_5", dmax_e75]);
k.add(["dmin_strain7_5", dmin_e75]);
k.add(["max_cycle_to_cycle_change_pct", ss]);
k.add(["w_star_s1_alpha20", r1.w_star]);
write_csv(`${OUT}/key_numbers.csv`, k);

// ---------------------------------------------------------------------------------------
// plots (Figures 5.3-5.10 style)

let tt = r1.t.map(|x| x - 0.5);
let ser = [];
for k in 0..6 { ser.push(#{ name: ED_SHORT[k], x: tt, y: r1[ED[k]] }); }
plot(`${OUT}/fig5_3_energy_densities.svg`, #{
    title: "Mean energy densities over the cycle, alpha0 = 20 deg (beta0 15.3), s = 1, 5 %, e_max 1",
    x_label: "time in cycle (s)", y_label: "energy density (J/m^3)", series: ser });
let ser = [];
for k in 0..6 {
    let d = [];
    for i in 0..r1.t.len() { d.push(r35[ED[k]][i] - r1[ED[k]][i]); }
    ser.push(#{ name: ED_SHORT[k], x: tt, y: d });
}
plot(`${OUT}/fig5_4_energy_difference_s3_5.svg`, #{
    title: "Energy density at s = 3.5 minus s = 1, alpha0 = 20 deg, 5 %, e_max 1",
    x_label: "time in cycle (s)", y_label: "difference (J/m^3)", series: ser });
let ser = []; let ser_rel = [];
for a in ALPHAS {
    let w = []; let rel = [];
    for s in SCALES { w.push(find(runs, a, s, 0.05, 1.0).w_star); rel.push(100.0 + change(runs, a, s, 0.05, 1.0)); }
    let b0 = ["11.5", "15.3", "19.0", "22.7"][ALPHAS.index_of(a)];
    ser.push(#{ name: `beta0 ${b0}, e_max 1`, x: SCALES, y: w, points: true });
    ser_rel.push(#{ name: `beta0 ${b0}, e_max 1`, x: SCALES, y: rel, points: true });
}
let w = []; let rel = [];
for s in SCALES { w.push(find(runs, 20.0, s, 0.05, 0.4).w_star); rel.push(100.0 + change(runs, 20.0, s, 0.05, 0.4)); }
ser.push(#{ name: "beta0 15.3, e_max 0.4", x: SCALES, y: w, points: true });
ser_rel.push(#{ name: "beta0 15.3, e_max 0.4", x: SCALES, y: rel, points: true });
ser_rel.push(#{ name: "thesis (mean over beta0, e_max 1)", x: SCALES, y: [100.0, 91.2, 82.9], points: true });
plot(`${OUT}/fig5_5a_w_star_vs_scale.svg`, #{ title: "W* vs scale (5 %)", x_label: "scale", y_label: "W* (J/kg)", series: ser });
plot(`${OUT}/fig5_5b_relative_w_star_vs_scale.svg`, #{ title: "W* relative to scale 1 (5 %)", x_label: "scale", y_label: "W* (% of scale 1)", series: ser_rel });
let ser = [];
for s in SCALES {
    let r = find(runs, 20.0, s, 0.05, 1.0);
    ser.push(#{ name: `pennation, s = ${s}`, x: tt, y: r.pennation });
}
plot(`${OUT}/fig5_6a_pennation.svg`, #{ title: "Mean fibre angle to x, alpha0 = 20 deg", x_label: "time in cycle (s)", y_label: "mean pennation (deg)", series: ser });
let ser = [#{ name: "muscle length / L", x: tt, y: r1.length_hat }];
for s in SCALES { ser.push(#{ name: `fibre stretch, s = ${s}`, x: tt, y: find(runs, 20.0, s, 0.05, 1.0).stretch }); }
plot(`${OUT}/fig5_6b_stretch.svg`, #{ title: "Normalised muscle length and mean fibre stretch, alpha0 = 20 deg", x_label: "time in cycle (s)", y_label: "stretch", series: ser });
let ser = [];
for e in [0.025, 0.05, 0.075] {
    let rel = [];
    for s in SCALES { rel.push(100.0 + change(runs, 20.0, s, e, 1.0)); }
    ser.push(#{ name: `ours, ${e * 100.0} %`, x: SCALES, y: rel, points: true });
}
ser.push(#{ name: "thesis (s = 3.5: 2.5 / 5 / 7.5 %)", x: [3.5, 3.5, 3.5], y: [91.7, 82.5, 65.5], points: true });
plot(`${OUT}/fig5_7_relative_w_star_vs_strain.svg`, #{ title: "W* relative to scale 1 by strain amplitude, beta0 15.3", x_label: "scale", y_label: "W* (% of scale 1)", series: ser });
let ser = [];
for e in [0.025, 0.05, 0.075] {
    let r = find(runs, 20.0, 1.0, e, 1.0);
    let tf = []; for i in 0..1000 { tf.push(i.to_float() * 0.5 / 1000.0); }
    ser.push(#{ name: `a_mid, ${e * 100.0} %`, x: tf, y: r.a_mid });
}
plot(`${OUT}/fig5_8_a_mid.svg`, #{ title: "Normalised mid-point x acceleration (3-harmonic fit), s = 1, beta0 15.3", x_label: "time in cycle (s)", y_label: "a_mid (1/s^2)", series: ser });
let x9 = []; let y9a = []; let y9b = [];
for s in SCALES { x9.push(s); y9a.push(acc_scale(runs, s, Fn("dmax"))); y9b.push(acc_scale(runs, s, Fn("dmin"))); }
plot(`${OUT}/fig5_9_accel_vs_scale.svg`, #{ title: "Mid vs end acceleration extremes relative to scale 1 (mean over strains)", x_label: "scale", y_label: "difference (1/s^2)",
    series: [#{ name: "(a_max,end - a_max,mid) - same at s = 1", x: x9, y: y9a, points: true },
             #{ name: "(a_min,mid - a_min,end) - same at s = 1", x: x9, y: y9b, points: true }] });
let x10 = [2.5, 5.0, 7.5]; let y10a = []; let y10b = [];
for e in [0.025, 0.05, 0.075] { y10a.push(acc_strain(runs, e, Fn("dmax"))); y10b.push(acc_strain(runs, e, Fn("dmin"))); }
plot(`${OUT}/fig5_10_accel_vs_strain.svg`, #{ title: "Mid vs end acceleration extremes relative to 5 % strain (mean over scales)", x_label: "strain amplitude (%)", y_label: "difference (1/s^2)",
    series: [#{ name: "(a_max,end - a_max,mid) - same at 5 %", x: x10, y: y10a, points: true },
             #{ name: "(a_min,mid - a_min,end) - same at 5 %", x: x10, y: y10b, points: true }] });

// Traces of the alpha0 = 20 deg, 5 % runs.
for s in SCALES {
    let r = find(runs, 20.0, s, 0.05, 1.0);
    let t = table(["t", "length_over_L", "activation", "fibre_stretch", "pennation_deg", "ed_aponeurosis", "ed_muscle_base",
                   "ed_muscle_active", "ed_muscle_passive", "ed_muscle_volumetric", "ed_kinetic"]);
    for i in 0..r.t.len() {
        t.add([r.t[i], r.length_hat[i], r.activation[i], r.stretch[i], r.pennation[i], r[ED[0]][i], r[ED[1]][i],
               r[ED[2]][i], r[ED[3]][i], r[ED[4]][i], r[ED[5]][i]]);
    }
    write_csv(`${OUT}/traces_alpha20_s${s}.csv`, t);
}

// ---------------------------------------------------------------------------------------
// section.md

let cmp = table(["quantity", "thesis", "ours", "difference", "verdict"]);
cmp.add(["W* change s = 2.5 vs 1, mean over beta0 (%)", fmt(thesis("ch5.w_change_s2_5"), 1), fmt(m25, 2), fmt(m25 - thesis("ch5.w_change_s2_5"), 2), verdict(thesis("ch5.w_change_s2_5"), m25)]);
cmp.add(["W* change s = 3.5 vs 1, mean over beta0 (%)", fmt(thesis("ch5.w_change_s3_5"), 1), fmt(m35, 2), fmt(m35 - thesis("ch5.w_change_s3_5"), 2), verdict(thesis("ch5.w_change_s3_5"), m35)]);
cmp.add(["reduction smaller at beta0 22.7 than 11.5, s = 2.5 (points)", fmt(thesis("ch5.pennation_gap_s2_5"), 1), fmt(db25, 2), fmt(db25 - thesis("ch5.pennation_gap_s2_5"), 2), verdict(thesis("ch5.pennation_gap_s2_5"), db25)]);
cmp.add(["reduction smaller at beta0 22.7 than 11.5, s = 3.5 (points)", fmt(thesis("ch5.pennation_gap_s3_5"), 1), fmt(db35, 2), fmt(db35 - thesis("ch5.pennation_gap_s3_5"), 2), verdict(thesis("ch5.pennation_gap_s3_5"), db35)]);
let bseq = [];
for a in ALPHAS { bseq.push(change(runs, a, 3.5, 0.05, 1.0)); }
let bmono = bseq[0] < bseq[1] && bseq[1] < bseq[2] && bseq[2] < bseq[3];
cmp.add(["reduction shrinks with every step in beta0 (s = 3.5; beta0 11.5 / 15.3 / 19.0 / 22.7, %)", "smaller at larger beta0",
         `${fmt(bseq[0], 2)} / ${fmt(bseq[1], 2)} / ${fmt(bseq[2], 2)} / ${fmt(bseq[3], 2)}`, "-", yes_no(bmono)]);
cmp.add(["W* change s = 3.5, strain 2.5 % (%)", fmt(thesis("ch5.strain_2_5"), 1), fmt(st25, 2), fmt(st25 - thesis("ch5.strain_2_5"), 2), verdict(thesis("ch5.strain_2_5"), st25)]);
cmp.add(["W* change s = 3.5, strain 5 % (%)", fmt(thesis("ch5.strain_5"), 1), fmt(e10, 2), fmt(e10 - thesis("ch5.strain_5"), 2), verdict(thesis("ch5.strain_5"), e10)]);
cmp.add(["W* change s = 3.5, strain 7.5 % (%)", fmt(thesis("ch5.strain_7_5"), 1), fmt(st75, 2), fmt(st75 - thesis("ch5.strain_7_5"), 2), verdict(thesis("ch5.strain_7_5"), st75)]);
cmp.add(["e_max 0.4 gives a larger relative reduction (s = 3.5, %)", "larger than at e_max 1", `${fmt(e04, 2)} vs ${fmt(e10, 2)}`, "-", yes_no(e04 < e10)]);
cmp.add(["greater strain gives a larger reduction (s = 3.5)", "-8.3 < -17.5 < -34.5 in size", `${fmt(st25, 2)} / ${fmt(e10, 2)} / ${fmt(st75, 2)}`, "-", yes_no(st75 < e10 && e10 < st25)]);
cmp.add(["kinetic energy density grows with scale (J/m^3)", "grows", `${fmt(k1, 2)} / ${fmt(k25, 2)} / ${fmt(k35, 2)}`, "-", yes_no(k35 > k25 && k25 > k1)]);
cmp.add(["aponeurosis energy density larger at s = 3.5 (J/m^3)", "larger", `${fmt(apo1, 1)} -> ${fmt(apo35, 1)}`, fmt(apo35 - apo1, 2), yes_no(apo35 > apo1)]);
cmp.add(["base-material energy density smaller at s = 3.5 (J/m^3)", "smaller", `${fmt(base1, 1)} -> ${fmt(base35, 1)}`, fmt(base35 - base1, 2), yes_no(base35 < base1)]);
cmp.add(["a_max,mid falls relative to a_max,end with scale (s = 3.5 vs 1, 1/s^2)", "> 0", fmt(dmax_s35, 4), "-", yes_no(dmax_s35 > 0.0)]);
cmp.add(["a_min,mid rises relative to a_min,end with scale (s = 3.5 vs 1, 1/s^2)", "> 0", fmt(dmin_s35, 4), "-", yes_no(dmin_s35 > 0.0)]);
cmp.add(["a_max,mid falls relative to a_max,end with strain (7.5 vs 5 %, 1/s^2)", "> 0", fmt(dmax_e75, 4), "-", yes_no(dmax_e75 > 0.0)]);
cmp.add(["a_min,mid rises relative to a_min,end with strain (7.5 vs 5 %, 1/s^2)", "> 0", fmt(dmin_e75, 4), "-", yes_no(dmin_e75 > 0.0)]);
record_verdicts(cmp);

let md = "";
md += "The 3D continuum model (`crates/continuum`, FMU `dist/continuum.fmu`) in the Chapter 5 work-loop protocol; ";
md += `mesh ${MESH}; backward Euler at dt = 0.01 s (the lab's scheme and step); 2 cycles, the second analysed `;
md += "(the start from rest makes cycle 1 differ from cycle 2 by up to " + fmt(ss, 1) + " %; cycles 2 to 6 agree to 1e-4, docs/continuum.md). Spec section 9 tolerance for reductions: ";
md += "the thesis's sign and within max(2 points, 30 %); qualitative rows compare the direction.\n\n";
md += cmp.markdown() + "\n";
md += `W* at scale 1, alpha0 = 20 deg, 5 %, e_max 1: ${fmt(r1.w_star, 3)} J/kg. All runs: [${OUT}/runs.csv](${OUT}/runs.csv); `;
md += "traces: `" + OUT + "/traces_alpha20_s*.csv`.\n\n";
let figs = [["energy densities (Fig. 5.3)", "fig5_3_energy_densities.svg"], ["s = 3.5 minus s = 1 (Fig. 5.4)", "fig5_4_energy_difference_s3_5.svg"],
            ["W* vs scale (Fig. 5.5A)", "fig5_5a_w_star_vs_scale.svg"], ["relative W* (Fig. 5.5B)", "fig5_5b_relative_w_star_vs_scale.svg"],
            ["pennation (Fig. 5.6A)", "fig5_6a_pennation.svg"], ["stretch (Fig. 5.6B)", "fig5_6b_stretch.svg"],
            ["relative W* by strain (Fig. 5.7)", "fig5_7_relative_w_star_vs_strain.svg"], ["a_mid (Fig. 5.8)", "fig5_8_a_mid.svg"],
            ["accelerations vs scale (Fig. 5.9)", "fig5_9_accel_vs_scale.svg"], ["accelerations vs strain (Fig. 5.10)", "fig5_10_accel_vs_strain.svg"]];
let links = "";
for f in figs { links += (if links == "" { "" } else { ", " }) + `[${f[0]}](${OUT}/${f[1]})`; }
md += "Plots: " + links + ".\n\n";
md += "**Assumptions** (docs/continuum.md lists every decision): Table 5.2 geometry with the slab thickness along the ";
md += "aponeurosis normal; spec section 10 materials (Yeoh in the isochoric invariant, kappa = 1e7 Pa, sigma0 = 200 kPa, ";
md += "edot0 = 5 1/s, the 1D library's Bezier curves); activation tau_act = 0.045 s, beta = 0.6 (Chapter 5 gives none); ";
md += "fibre rate as the backward difference over the step; every run starts from the static passive equilibrium at rest; ";
md += "W* = (trapezoidal -integral F_x dl over the second cycle) / (muscle + aponeurosis mass at 1060 kg/m^3); mesh: " + MESH;
if DEFAULT_MESH {
    md += " (the lab's size, about 1e4 unknowns).\n\n";
} else {
    md += ", not the default 9009-unknown mesh (time budget of the main job; the default-mesh run is `musclesim run ch5 --set mesh=default`).\n\n";
}
let factor = if m35 < 0.0 { -17.1 / m35 } else { 0.0 };
md += "**Diagnosis of the mismatches** (measured in docs/continuum.md, section \"Chapter 5 mismatch\"): the W* mass effect ";
md += "has the thesis's sign and its strain and excitation trends";
md += if bmono { " and its beta0 trend" } else { "" };
md += `, but is ${fmt(factor, 0)} times smaller on this mesh (${fmt(m35, 2)} % against -17.1 % at s = 3.5). `;
md += "With the spec's constants this model cannot give -17 %: the inertial stress rho (s L)^2 omega^2 eps / sigma0 is only ";
md += "4 % at s = 3.5; the thesis's own 1D mass-enhanced model (crates/muscle, N = 16) on a muscle of this length, 2 Hz, 5 %, ";
md += "slow fibres gives -0.5 %; on the level-1 mesh W* falls by 17 % only near s = 12 (about 10 times the inertia). ";
md += "The largest numerical factor is the mesh: at alpha0 = 20 deg the s = 3.5 change is -0.75 % on the level-1 mesh, -1.8 % ";
md += "at Q2 level 2 and -2.5 % at the default 9009-unknown mesh (the lab's size), a trend that flattens. On the level-1 mesh ";
md += "most of the effect is backward Euler's numerical damping (it halves with dt; Newmark reverses its sign); on the default ";
md += "mesh it is not: half the step gives -2.39 %, and the second-order, nearly energy-conserving BDF2 scheme -2.33 % and ";
md += "-2.20 % at 50 and 100 steps per cycle. More cycles (cycles 2-6 agree to 1e-4) and tau_act (0.015-0.09 s) change it by at ";
md += "most 1.5 points. The thesis's strain dependence has the shape of ours with a constant factor, which points to a larger ";
md += "inertial number in the lab's code (an ingredient its text does not describe), not another mechanism. ";
if DEFAULT_MESH {
    md += `The energy-distribution rows are effects of ${fmt(pct(apo35, apo1), 2)} % (aponeurosis) and ${fmt(pct(base35, base1), 2)} % (base) `;
    md += "of the densities, opposite to the thesis's. The mid-point ";
    md += "acceleration rows have the opposite sign because the mid point's acceleration amplitude grows with scale here ";
    md += `(a_max,mid ${fmt(r1.amax_mid, 2)} -> ${fmt(r35.amax_mid, 2)} 1/s^2 from s = 1 to 3.5 at alpha0 = 20 deg, against the end's fixed ${fmt(r1.amax_end, 2)}): our interpretation is that the `;
    md += "tissue, driven below its lowest natural frequency, amplifies the end motion more as that frequency falls as 1/s; ";
    md += "the thesis reports attenuation. ";
} else {
    md += "The energy-distribution and acceleration trends with scale are effects of 0.1 % of the signal on this mesh and ";
    md += "follow the same diagnosis (their signs are not robust: compare the default-mesh table). ";
}
md += "The thesis also says its kinetic energy peaked at the shortest and longest lengths; ours peaks at mid-shortening and is ";
md += "8-40 times smaller at the turning points.\n";
write_text(`${OUT}/section.md`, md);
write_text(`${OUT}/timing.txt`, `${points.len()} runs in ${fmt(t_sweep, 1)} s`);
// The default-mesh run is published for the main job to embed (docs/reproduction/ch5_default_mesh/).
if DEFAULT_MESH {
    let files = ["section.md", "runs.csv", "key_numbers.csv", "timing.txt"];
    for f in figs { files.push(f[1]); }
    for s in SCALES { files.push(`traces_alpha20_s${s}.csv`); }
    for f in files { publish(`${OUT}/${f}`, `reproduction/${OUT}/${f}`); }
}
print(`ch5 (${MESH_NAME} mesh): ${points.len()} runs in ${fmt(t_sweep, 1)} s; W* change ${fmt(m25, 2)} % / ${fmt(m35, 2)} % (thesis -8.8 / -17.1)`);
