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
// first and second derivatives), 2 cycles from the undeformed state at rest; cycle 1 (0-0.5 s)
// is the primary comparison, cycle 2 the secondary one (spec section 10, "Which cycle the
// thesis reports"). Sweep: alpha0 in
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
//
// Inertia sensitivity: `--set density_factor=F` multiplies the tissue density (1060 kg/m^3)
// by F and runs only the rows the Chapter 5 comparison needs (alpha0 15-30 deg at s = 1 and 3.5,
// 5 %; alpha0 = 20 deg at 2.5 and 7.5 %; cycle 1 only; 12 runs), writing
// out_dir()/<OUT>_density_F/ (published below docs/reproduction/ch5_default_mesh/ for the
// default mesh); the full run embeds every published sensitivity in its section.

let Q = quick();
let MESH_NAME = param("mesh", if Q { "quick" } else { "level1" });
let DEFAULT_MESH = MESH_NAME == "default";
let RHO_FACTOR = param("density_factor", 1.0);
if !(RHO_FACTOR > 0.0) { throw `parameter 'density_factor': ${RHO_FACTOR} must be > 0`; }
let SENSITIVITY = RHO_FACTOR != 1.0;
let BASE_OUT = if DEFAULT_MESH { "ch5_default_mesh" } else { "ch5" };
let OUT = if SENSITIVITY { `${BASE_OUT}_density_${RHO_FACTOR}` } else { BASE_OUT };
// Spec section 10: tissue density (kg/m^3).
const RHO = 1060.0;
// Cycles simulated from rest (1 for the sensitivity: it compares cycle 1 only).
let N_CYCLES = if SENSITIVITY { 1 } else { 2 };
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

// One run from rest over p.cycles cycles; returns the per-cycle results (cycle_stats).
fn ch5_cycle(fmu, p) {
    let sys = system();
    let pars = #{
        scale: p.s, alpha0: p.alpha0, refinement: p.refinement, element_order: p.order,
        time_scheme: "backward_euler", internal_step: 0.01
    };
    pars.density = p.density;
    sys.add("m", fmu, pars);
    let l0 = sys.initial("m.rest_length");
    let mass = sys.initial("m.mass");
    let mid0 = sys.initial("m.probe_rest_position");
    sys.sine("length", #{ frequency: 2.0, amplitude: p.e * l0, offset: l0, phase: 0.0 });
    sys.square("u", #{ frequency: 2.0, duty: 0.3, amplitude: p.emax, phase: 0.2 });
    sys.connect("length", "m.mtu_length");
    sys.connect("u", "m.excitation");
    sys.step(0.01);
    let rec = ["m.force", "m.muscle_length", "m.probe_position", "m.fibre_stretch", "m.pennation_angle", "m.activation"];
    for name in energy_densities() { rec.push("m." + name); }
    rec.push("m.dissipated_energy");
    let res = simulate(sys, 0.5 * p.cycles.to_float(), rec, #{ keep_going: true });
    let tr = #{ t: res.time };
    for name in rec { tr[name] = res.get(name); }
    let cycles = [];
    if res.ok {
        for c in 0..p.cycles { cycles.push(cycle_stats(tr, c, l0, mid0, mass)); }
    }
    #{ alpha0: p.alpha0, s: p.s, e: p.e, emax: p.emax, ok: res.ok, error: res.error, mass: mass,
       cycles: cycles, t: tr.t, length_hat: tr["m.muscle_length"].map(|x| x / l0) }
}

// The results of cycle c (0-based; 0.5 s each, sampled every 0.01 s) of a run's trace tr:
// W = -oint F dl (trapezoid over the cycle's samples, both ends included), W* = W / mass,
// the cycle-mean energy densities, the accelerations of the 3-harmonic fits, the timing of
// the kinetic energy, and the cycle's samples (time from the cycle start) for the plots.
fn cycle_stats(tr, c, l0, mid0, mass) {
    let t = tr.t;
    let t0 = 0.5 * c.to_float();
    let i0 = -1; let i1 = -1;
    for i in 0..t.len() {
        if i0 < 0 && (t[i] - t0).abs() < 1e-9 { i0 = i; }
        if (t[i] - t0 - 0.5).abs() < 1e-9 { i1 = i; }
    }
    if i0 < 0 || i1 <= i0 { throw `cycle ${c + 1}: no samples at t = ${t0} and ${t0 + 0.5} s`; }
    let f = tr["m.force"]; let l = tr["m.muscle_length"]; let pm = tr["m.probe_position"];
    let w = 0.0;
    for i in i0..i1 { w += -0.5 * (f[i] + f[i + 1]) * (l[i + 1] - l[i]); }
    // One period of samples (the cycle's end point repeats its start) for the fits.
    let ts = []; let xm = []; let xe = [];
    for i in i0..i1 { ts.push(t[i]); xm.push(pm[i] / mid0); xe.push(l[i] / l0); }
    let wfit = 4.0 * 3.141592653589793;
    let fm = fit_accel(ts, xm, wfit);
    let fe = fit_accel(ts, xe, wfit);
    let r = #{ cycle: c + 1, w_star: w / mass, work: w, amax_mid: fm[0], amin_mid: fm[1],
               amax_end: fe[0], amin_end: fe[1], a_mid: fm[2] };
    let sl = |a| { let o = []; for i in i0..(i1 + 1) { o.push(a[i]); } o };
    r.t = sl.call(t).map(|x| x - t0);
    r.length_hat = sl.call(l).map(|x| x / l0);
    for name in energy_densities() {
        let v = sl.call(tr["m." + name]);
        r[name] = v;
        r["mean_" + name] = mean(v);
    }
    r.stretch = sl.call(tr["m.fibre_stretch"]);
    r.pennation = sl.call(tr["m.pennation_angle"]);
    r.activation = sl.call(tr["m.activation"]);
    let d = tr["m.dissipated_energy"];
    r.dissipation = d[i1] - d[i0];
    // Kinetic energy: when it peaks, and its value at the longest and shortest lengths
    // (the samples of largest and smallest length) relative to the peak.
    let k = r.energy_density_kinetic;
    let ik = 0; let il = 0; let ish = 0;
    for i in 0..k.len() {
        if k[i] > k[ik] { ik = i; }
        if r.length_hat[i] > r.length_hat[il] { il = i; }
        if r.length_hat[i] < r.length_hat[ish] { ish = i; }
    }
    r.kinetic_peak_time = r.t[ik];
    r.kinetic_peak = k[ik];
    r.kinetic_at_longest = k[il] / k[ik];
    r.kinetic_at_shortest = k[ish] / k[ik];
    r.time_longest = r.t[il];
    r.time_shortest = r.t[ish];
    r
}

// ---------------------------------------------------------------------------------------
// inertia sensitivity (default mesh)

// Density factors whose sensitivity runs the default-mesh section tabulates when published.
let RHO_FACTORS_PUBLISHED = [2.0, 3.0, 5.5];

fn key_map(path) {
    let m = #{};
    for row in read_csv(path) { m[`${row.key}`] = row.value; }
    m
}
// The sensitivity table and its reading from the published key numbers (cycle 1) of the
// default-mesh run (factor 1, if written by this script) and of each `density_F` run.
fn sensitivity_md(factors) {
    let dir = "docs/reproduction/ch5_default_mesh";
    let sets = [];
    let base = `${dir}/key_numbers.csv`;
    if input_exists(base) {
        let k = key_map(base);
        if k.density_factor != () { sets.push([1.0, k]); }
    }
    let missing = [];
    for f in factors {
        let p = `${dir}/density_${f}/key_numbers.csv`;
        if input_exists(p) { sets.push([f, key_map(p)]); } else { missing.push(`${f}`); }
    }
    if sets.len() == 0 { return ""; }
    let spec = [["w_star_change_s3_5_mean_pct", thesis("ch5.w_change_s3_5")], ["beta0_effect_s3_5_points", thesis("ch5.pennation_gap_s3_5")],
                ["strain2_5_change_s3_5_pct", thesis("ch5.strain_2_5")], ["emax1_change_s3_5_pct", thesis("ch5.strain_5")], ["strain7_5_change_s3_5_pct", thesis("ch5.strain_7_5")]];
    let t = table(["density factor", `W* change s = 3.5, mean over beta0 (%; thesis ${fmt(thesis("ch5.w_change_s3_5"), 1)})`, `beta0 22.7 vs 11.5, s = 3.5 (points; thesis ${fmt(thesis("ch5.pennation_gap_s3_5"), 1)})`,
                   `strain 2.5 % (%; thesis ${fmt(thesis("ch5.strain_2_5"), 1)})`, `strain 5 % (%; thesis ${fmt(thesis("ch5.strain_5"), 1)})`, `strain 7.5 % (%; thesis ${fmt(thesis("ch5.strain_7_5"), 1)})`, "thesis / ours (W* rows)", "rows within tolerance"]);
    let best = -1; let best_n = -1; let best_miss = [];
    for i in 0..sets.len() {
        let f = sets[i][0]; let k = sets[i][1];
        let row = [fmt(f, 1)]; let n = 0; let miss = []; let ratios = [];
        for sp in spec {
            let v = k[sp[0]];
            row.push(fmt(v, 2));
            if verdict(sp[1], v) == "match" { n += 1; } else { miss.push(`${sp[1]}`); }
            if sp[0] != "beta0_effect_s3_5_points" { ratios.push(fmt(sp[1] / v, 1)); }
        }
        row.push(ratios.reduce(|a, b| a + " / " + b));
        row.push(`${n} of 5`);
        t.add(row);
        if n > best_n { best_n = n; best = f; best_miss = miss; }
    }
    let md = "\n**Inertia sensitivity** (not the model: the tissue density multiplied by a factor, cycle 1, default mesh, ";
    md += "the s = 1 and 3.5 runs of the comparison; `musclesim run ch5 --set mesh=default --set density_factor=F`):\n\n";
    md += t.markdown() + "\n";
    md += "Reading: a single inertial factor explains the thesis's rows if one density factor puts all five within tolerance ";
    md += "(sign and max(2 points, 30 %)) and the thesis/ours ratios in its row are near 1 together. ";
    if best_n == 5 {
        md += `Density x ${fmt(best, 1)} fits all five rows together. `;
    } else {
        md += `No single density factor of those run fits all five rows together; the best, x ${fmt(best, 1)}, fits ${best_n} of 5 (misses the thesis's ${best_miss.reduce(|a, b| a + ", " + b)}). `;
    }
    md += "The s = 2.5 rows are not part of the sensitivity runs";
    if missing.len() > 0 { md += `; density factors not yet run: ${missing.reduce(|a, b| a + ", " + b)}`; }
    md += ".\n";
    md
}

// ---------------------------------------------------------------------------------------
// the sweep

let pt = |a, s, e, emax| #{ alpha0: a, s: s, e: e, emax: emax, order: ORDER, refinement: REFINEMENT,
                            density: RHO * RHO_FACTOR, cycles: N_CYCLES };
let points = [];
if SENSITIVITY {
    for a in ALPHAS { for s in [1.0, 3.5] { points.push(pt.call(a, s, 0.05, 1.0)); } }
    for s in [1.0, 3.5] { for e in [0.025, 0.075] { points.push(pt.call(20.0, s, e, 1.0)); } }
} else {
    for a in ALPHAS { for s in SCALES { points.push(pt.call(a, s, 0.05, 1.0)); } }
    for s in SCALES {
        points.push(pt.call(20.0, s, 0.05, 0.4));
        points.push(pt.call(20.0, s, 0.025, 1.0));
        points.push(pt.call(20.0, s, 0.075, 1.0));
    }
}
let t0 = now_seconds();
let runs = par_map(points, |p| ch5_cycle(FMU, p));
let t_sweep = now_seconds() - t0;
let failures = [];
for r in runs {
    if !r.ok { failures.push(`alpha0 ${r.alpha0}, s ${r.s}, strain ${r.e}, e_max ${r.emax}: ${r.error}`); }
}
if failures.len() > 0 { throw "Chapter 5 runs failed:\n" + `${failures}`; }

// The runs' results of cycle c (0-based), with the run's parameters.
fn view(runs, c) {
    let v = [];
    for r in runs {
        let x = r.cycles[c];
        x.alpha0 = r.alpha0; x.s = r.s; x.e = r.e; x.emax = r.emax;
        v.push(x);
    }
    v
}
fn find(runs, a, s, e, emax) {
    for r in runs { if r.alpha0 == a && r.s == s && r.e == e && r.emax == emax { return r; } }
    throw `no run at alpha0 ${a}, s ${s}, strain ${e}, e_max ${emax}`;
}
fn change(runs, a, s, e, emax) { pct(find(runs, a, s, e, emax).w_star, find(runs, a, 1.0, e, emax).w_star) }
// Mean over beta0 of the W* change (e_max 1, 5 %).
fn mean_change(runs, s) {
    let v = [];
    for a in [15.0, 20.0, 25.0, 30.0] { v.push(change(runs, a, s, 0.05, 1.0)); }
    mean(v)
}
// a_max,end - a_max,mid (reduction of the mid maximum) and a_min,mid - a_min,end, relative
// to scale 1 (as Figure 5.9), alpha0 = 20, e_max 1, mean over the three strains.
fn dmax(r) { r.amax_end - r.amax_mid }
fn dmin(r) { r.amin_mid - r.amin_end }
fn acc_scale(runs, s, f) {
    let v = [];
    for e in [0.025, 0.05, 0.075] { v.push(f.call(find(runs, 20.0, s, e, 1.0)) - f.call(find(runs, 20.0, 1.0, e, 1.0))); }
    mean(v)
}
fn acc_strain(runs, e, f, scales) {
    let v = [];
    for s in scales { v.push(f.call(find(runs, 20.0, s, e, 1.0)) - f.call(find(runs, 20.0, s, 0.05, 1.0))); }
    mean(v)
}
// The Chapter 5 key numbers of one cycle's runs (full: the whole sweep; else the
// sensitivity's rows: s = 1 and 3.5 only, no e_max 0.4).
fn summarise(v, full) {
    let scales = if full { [1.0, 2.5, 3.5] } else { [1.0, 3.5] };
    let k = #{};
    k.m35 = mean_change(v, 3.5);
    k.db35 = change(v, 30.0, 3.5, 0.05, 1.0) - change(v, 15.0, 3.5, 0.05, 1.0);
    k.bseq = [];
    for a in [15.0, 20.0, 25.0, 30.0] { k.bseq.push(change(v, a, 3.5, 0.05, 1.0)); }
    k.e10 = change(v, 20.0, 3.5, 0.05, 1.0);
    k.st25 = change(v, 20.0, 3.5, 0.025, 1.0);
    k.st75 = change(v, 20.0, 3.5, 0.075, 1.0);
    k.r1 = find(v, 20.0, 1.0, 0.05, 1.0);
    k.r35 = find(v, 20.0, 3.5, 0.05, 1.0);
    k.k1 = k.r1.mean_energy_density_kinetic;
    k.k35 = k.r35.mean_energy_density_kinetic;
    k.apo1 = k.r1.mean_energy_density_aponeurosis;
    k.apo35 = k.r35.mean_energy_density_aponeurosis;
    k.base1 = k.r1.mean_energy_density_muscle_base;
    k.base35 = k.r35.mean_energy_density_muscle_base;
    k.dmax_s35 = acc_scale(v, 3.5, Fn("dmax"));
    k.dmin_s35 = acc_scale(v, 3.5, Fn("dmin"));
    k.dmax_e75 = acc_strain(v, 0.075, Fn("dmax"), scales);
    k.dmin_e75 = acc_strain(v, 0.075, Fn("dmin"), scales);
    if full {
        k.m25 = mean_change(v, 2.5);
        k.db25 = change(v, 30.0, 2.5, 0.05, 1.0) - change(v, 15.0, 2.5, 0.05, 1.0);
        k.e04 = change(v, 20.0, 3.5, 0.05, 0.4);
        k.r25 = find(v, 20.0, 2.5, 0.05, 1.0);
        k.k25 = k.r25.mean_energy_density_kinetic;
    }
    // Energy balance: the largest numerical dissipation of backward Euler over the cycle,
    // as a fraction of the work the muscle does.
    k.diss = 0.0;
    for r in v {
        let x = r.dissipation / r.work.abs();
        if x.abs() > k.diss.abs() { k.diss = x; }
    }
    k
}

let C1 = view(runs, 0);
let S1 = summarise(C1, !SENSITIVITY);
let C2 = if SENSITIVITY { () } else { view(runs, 1) };
let S2 = if SENSITIVITY { () } else { summarise(C2, true) };

// runs.csv: every run, cycle 1 and (full sweep) cycle 2.
let hdr = ["alpha0_deg", "scale", "strain", "e_max", "cycle", "w_star_J_per_kg", "w_star_change_vs_s1_pct",
           "mean_ed_aponeurosis", "mean_ed_muscle_base", "mean_ed_muscle_active",
           "mean_ed_muscle_passive", "mean_ed_muscle_volumetric", "mean_ed_kinetic",
           "a_max_mid", "a_min_mid", "a_max_end", "a_min_end", "kinetic_peak_time_s",
           "dissipation_over_work"];
let rt = table(hdr);
for v in (if SENSITIVITY { [C1] } else { [C1, C2] }) {
    for r in v {
        rt.add([r.alpha0, r.s, r.e, r.emax, r.cycle, r.w_star, change(v, r.alpha0, r.s, r.e, r.emax),
                r.mean_energy_density_aponeurosis, r.mean_energy_density_muscle_base, r.mean_energy_density_muscle_active,
                r.mean_energy_density_muscle_passive, r.mean_energy_density_muscle_volumetric, r.mean_energy_density_kinetic,
                r.amax_mid, r.amin_mid, r.amax_end, r.amin_end, r.kinetic_peak_time, r.dissipation / r.work.abs()]);
    }
}
write_csv(`${OUT}/runs.csv`, rt);

// Key numbers (cycle 1 unsuffixed: the primary comparison; cycle 2 with _cycle2).
let k = table(["key", "value"]);
let put = |sx, suffix, full| {
    k.add(["w_star_change_s3_5_mean_pct" + suffix, sx.m35]);
    k.add(["beta0_effect_s3_5_points" + suffix, sx.db35]);
    k.add(["emax1_change_s3_5_pct" + suffix, sx.e10]);
    k.add(["strain2_5_change_s3_5_pct" + suffix, sx.st25]);
    k.add(["strain7_5_change_s3_5_pct" + suffix, sx.st75]);
    k.add(["kinetic_density_s1" + suffix, sx.k1]);
    k.add(["kinetic_density_s3_5" + suffix, sx.k35]);
    k.add(["aponeurosis_density_s1" + suffix, sx.apo1]);
    k.add(["aponeurosis_density_s3_5" + suffix, sx.apo35]);
    k.add(["base_density_s1" + suffix, sx.base1]);
    k.add(["base_density_s3_5" + suffix, sx.base35]);
    k.add(["dmax_scale3_5" + suffix, sx.dmax_s35]);
    k.add(["dmin_scale3_5" + suffix, sx.dmin_s35]);
    k.add(["dmax_strain7_5" + suffix, sx.dmax_e75]);
    k.add(["dmin_strain7_5" + suffix, sx.dmin_e75]);
    k.add(["w_star_s1_alpha20" + suffix, sx.r1.w_star]);
    k.add(["w_star_s3_5_alpha20" + suffix, sx.r35.w_star]);
    k.add(["kinetic_peak_time_s3_5" + suffix, sx.r35.kinetic_peak_time]);
    k.add(["kinetic_at_longest_s3_5" + suffix, sx.r35.kinetic_at_longest]);
    k.add(["kinetic_at_shortest_s3_5" + suffix, sx.r35.kinetic_at_shortest]);
    k.add(["max_dissipation_over_work" + suffix, sx.diss]);
    if full {
        k.add(["w_star_change_s2_5_mean_pct" + suffix, sx.m25]);
        k.add(["beta0_effect_s2_5_points" + suffix, sx.db25]);
        k.add(["emax04_change_s3_5_pct" + suffix, sx.e04]);
        k.add(["kinetic_density_s2_5" + suffix, sx.k25]);
    }
};
put.call(S1, "", !SENSITIVITY);
let ss = 0.0;
if !SENSITIVITY {
    put.call(S2, "_cycle2", true);
    // Cycle 1 vs cycle 2 W*: largest change over the runs.
    for i in 0..C1.len() {
        let x = pct(C2[i].w_star, C1[i].w_star).abs();
        if x > ss { ss = x; }
    }
    k.add(["max_cycle_to_cycle_change_pct", ss]);
}
k.add(["density_factor", RHO_FACTOR]);
write_csv(`${OUT}/key_numbers.csv`, k);

// The sensitivity run ends here: its key numbers (published for the default mesh) are what
// the full run's section tabulates.
if SENSITIVITY {
    write_text(`${OUT}/timing.txt`, `${points.len()} runs in ${fmt(t_sweep, 1)} s`);
    if DEFAULT_MESH {
        for f in ["key_numbers.csv", "runs.csv", "timing.txt"] {
            publish(`${OUT}/${f}`, `reproduction/${BASE_OUT}/density_${RHO_FACTOR}/${f}`);
        }
        // The published default-mesh section gets the sensitivity table of every published run.
        let sec = `docs/reproduction/${BASE_OUT}/section.md`;
        if input_exists(sec) {
            let md = read_input(sec);
            let i = md.index_of("\n**Inertia sensitivity**");
            if i >= 0 { md = md.sub_string(0, i); }
            md += sensitivity_md(RHO_FACTORS_PUBLISHED);
            write_text(`${OUT}/section.md`, md);
            publish(`${OUT}/section.md`, `reproduction/${BASE_OUT}/section.md`);
        }
    }
    print(`ch5 (${MESH_NAME} mesh, density x ${RHO_FACTOR}): ${points.len()} runs in ${fmt(t_sweep, 1)} s; cycle 1 W* change at s = 3.5 ${fmt(S1.m35, 2)} % (thesis ${fmt(thesis("ch5.w_change_s3_5"), 1)})`);
    return;
}
let m25 = S1.m25; let m35 = S1.m35;
let r1 = S1.r1; let r25 = S1.r25; let r35 = S1.r35;
let apo1 = S1.apo1; let apo35 = S1.apo35; let base1 = S1.base1; let base35 = S1.base35;

// ---------------------------------------------------------------------------------------
// plots (Figures 5.3-5.10 style)

// Cycle 1 (the primary comparison); times from the cycle start.
let tt = r1.t;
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
    for s in SCALES { w.push(find(C1, a, s, 0.05, 1.0).w_star); rel.push(100.0 + change(C1, a, s, 0.05, 1.0)); }
    let b0 = ["11.5", "15.3", "19.0", "22.7"][ALPHAS.index_of(a)];
    ser.push(#{ name: `beta0 ${b0}, e_max 1`, x: SCALES, y: w, points: true });
    ser_rel.push(#{ name: `beta0 ${b0}, e_max 1`, x: SCALES, y: rel, points: true });
}
let w = []; let rel = [];
for s in SCALES { w.push(find(C1, 20.0, s, 0.05, 0.4).w_star); rel.push(100.0 + change(C1, 20.0, s, 0.05, 0.4)); }
ser.push(#{ name: "beta0 15.3, e_max 0.4", x: SCALES, y: w, points: true });
ser_rel.push(#{ name: "beta0 15.3, e_max 0.4", x: SCALES, y: rel, points: true });
ser_rel.push(#{ name: "thesis (mean over beta0, e_max 1)", x: SCALES, y: [100.0, 91.2, 82.9], points: true });
plot(`${OUT}/fig5_5a_w_star_vs_scale.svg`, #{ title: "W* vs scale (5 %)", x_label: "scale", y_label: "W* (J/kg)", series: ser });
plot(`${OUT}/fig5_5b_relative_w_star_vs_scale.svg`, #{ title: "W* relative to scale 1 (5 %)", x_label: "scale", y_label: "W* (% of scale 1)", series: ser_rel });
let ser = [];
for s in SCALES {
    let r = find(C1, 20.0, s, 0.05, 1.0);
    ser.push(#{ name: `pennation, s = ${s}`, x: tt, y: r.pennation });
}
plot(`${OUT}/fig5_6a_pennation.svg`, #{ title: "Mean fibre angle to x, alpha0 = 20 deg", x_label: "time in cycle (s)", y_label: "mean pennation (deg)", series: ser });
let ser = [#{ name: "muscle length / L", x: tt, y: r1.length_hat }];
for s in SCALES { ser.push(#{ name: `fibre stretch, s = ${s}`, x: tt, y: find(C1, 20.0, s, 0.05, 1.0).stretch }); }
plot(`${OUT}/fig5_6b_stretch.svg`, #{ title: "Normalised muscle length and mean fibre stretch, alpha0 = 20 deg", x_label: "time in cycle (s)", y_label: "stretch", series: ser });
let ser = [];
for e in [0.025, 0.05, 0.075] {
    let rel = [];
    for s in SCALES { rel.push(100.0 + change(C1, 20.0, s, e, 1.0)); }
    ser.push(#{ name: `ours, ${e * 100.0} %`, x: SCALES, y: rel, points: true });
}
ser.push(#{ name: "thesis (s = 3.5: 2.5 / 5 / 7.5 %)", x: [3.5, 3.5, 3.5], y: [91.7, 82.5, 65.5], points: true });
plot(`${OUT}/fig5_7_relative_w_star_vs_strain.svg`, #{ title: "W* relative to scale 1 by strain amplitude, beta0 15.3", x_label: "scale", y_label: "W* (% of scale 1)", series: ser });
let ser = [];
for e in [0.025, 0.05, 0.075] {
    let r = find(C1, 20.0, 1.0, e, 1.0);
    let tf = []; for i in 0..1000 { tf.push(i.to_float() * 0.5 / 1000.0); }
    ser.push(#{ name: `a_mid, ${e * 100.0} %`, x: tf, y: r.a_mid });
}
plot(`${OUT}/fig5_8_a_mid.svg`, #{ title: "Normalised mid-point x acceleration (3-harmonic fit), s = 1, beta0 15.3", x_label: "time in cycle (s)", y_label: "a_mid (1/s^2)", series: ser });
let x9 = []; let y9a = []; let y9b = [];
for s in SCALES { x9.push(s); y9a.push(acc_scale(C1, s, Fn("dmax"))); y9b.push(acc_scale(C1, s, Fn("dmin"))); }
plot(`${OUT}/fig5_9_accel_vs_scale.svg`, #{ title: "Mid vs end acceleration extremes relative to scale 1 (mean over strains)", x_label: "scale", y_label: "difference (1/s^2)",
    series: [#{ name: "(a_max,end - a_max,mid) - same at s = 1", x: x9, y: y9a, points: true },
             #{ name: "(a_min,mid - a_min,end) - same at s = 1", x: x9, y: y9b, points: true }] });
let x10 = [2.5, 5.0, 7.5]; let y10a = []; let y10b = [];
for e in [0.025, 0.05, 0.075] { y10a.push(acc_strain(C1, e, Fn("dmax"), SCALES)); y10b.push(acc_strain(C1, e, Fn("dmin"), SCALES)); }
plot(`${OUT}/fig5_10_accel_vs_strain.svg`, #{ title: "Mid vs end acceleration extremes relative to 5 % strain (mean over scales)", x_label: "strain amplitude (%)", y_label: "difference (1/s^2)",
    series: [#{ name: "(a_max,end - a_max,mid) - same at 5 %", x: x10, y: y10a, points: true },
             #{ name: "(a_min,mid - a_min,end) - same at 5 %", x: x10, y: y10b, points: true }] });

// Traces of the alpha0 = 20 deg, 5 % runs, cycle 1.
for s in SCALES {
    let r = find(C1, 20.0, s, 0.05, 1.0);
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

// The comparison rows of one cycle's key numbers: [quantity, thesis, ours, difference, verdict].
fn comparison_rows(x) {
    let rows = [];
    rows.push(["W* change s = 2.5 vs 1, mean over beta0 (%)", fmt(thesis("ch5.w_change_s2_5"), 1), fmt(x.m25, 2), fmt(x.m25 - thesis("ch5.w_change_s2_5"), 2), verdict(thesis("ch5.w_change_s2_5"), x.m25)]);
    rows.push(["W* change s = 3.5 vs 1, mean over beta0 (%)", fmt(thesis("ch5.w_change_s3_5"), 1), fmt(x.m35, 2), fmt(x.m35 - thesis("ch5.w_change_s3_5"), 2), verdict(thesis("ch5.w_change_s3_5"), x.m35)]);
    rows.push(["reduction smaller at beta0 22.7 than 11.5, s = 2.5 (points)", fmt(thesis("ch5.pennation_gap_s2_5"), 1), fmt(x.db25, 2), fmt(x.db25 - thesis("ch5.pennation_gap_s2_5"), 2), verdict(thesis("ch5.pennation_gap_s2_5"), x.db25)]);
    rows.push(["reduction smaller at beta0 22.7 than 11.5, s = 3.5 (points)", fmt(thesis("ch5.pennation_gap_s3_5"), 1), fmt(x.db35, 2), fmt(x.db35 - thesis("ch5.pennation_gap_s3_5"), 2), verdict(thesis("ch5.pennation_gap_s3_5"), x.db35)]);
    let b = x.bseq;
    let bmono = b[0] < b[1] && b[1] < b[2] && b[2] < b[3];
    rows.push(["reduction shrinks with every step in beta0 (s = 3.5; beta0 11.5 / 15.3 / 19.0 / 22.7, %)", "smaller at larger beta0",
               `${fmt(b[0], 2)} / ${fmt(b[1], 2)} / ${fmt(b[2], 2)} / ${fmt(b[3], 2)}`, "-", yes_no(bmono)]);
    rows.push(["W* change s = 3.5, strain 2.5 % (%)", fmt(thesis("ch5.strain_2_5"), 1), fmt(x.st25, 2), fmt(x.st25 - thesis("ch5.strain_2_5"), 2), verdict(thesis("ch5.strain_2_5"), x.st25)]);
    rows.push(["W* change s = 3.5, strain 5 % (%)", fmt(thesis("ch5.strain_5"), 1), fmt(x.e10, 2), fmt(x.e10 - thesis("ch5.strain_5"), 2), verdict(thesis("ch5.strain_5"), x.e10)]);
    rows.push(["W* change s = 3.5, strain 7.5 % (%)", fmt(thesis("ch5.strain_7_5"), 1), fmt(x.st75, 2), fmt(x.st75 - thesis("ch5.strain_7_5"), 2), verdict(thesis("ch5.strain_7_5"), x.st75)]);
    rows.push(["e_max 0.4 gives a larger relative reduction (s = 3.5, %)", "larger than at e_max 1", `${fmt(x.e04, 2)} vs ${fmt(x.e10, 2)}`, "-", yes_no(x.e04 < x.e10)]);
    rows.push(["greater strain gives a larger reduction (s = 3.5)", "-8.3 < -17.5 < -34.5 in size", `${fmt(x.st25, 2)} / ${fmt(x.e10, 2)} / ${fmt(x.st75, 2)}`, "-", yes_no(x.st75 < x.e10 && x.e10 < x.st25)]);
    rows.push(["kinetic energy density grows with scale (J/m^3)", "grows", `${fmt(x.k1, 2)} / ${fmt(x.k25, 2)} / ${fmt(x.k35, 2)}`, "-", yes_no(x.k35 > x.k25 && x.k25 > x.k1)]);
    let tk = x.r35.kinetic_peak_time;
    let near = (tk - x.r35.time_longest).abs() <= 0.05 || (tk - x.r35.time_shortest).abs() <= 0.05;
    rows.push(["kinetic energy greatest near the longest / shortest length (s = 3.5, alpha0 20; peak time in the cycle; K there / peak)",
               "near 0.125 / 0.375 s", `${fmt(tk, 2)} s; ${fmt(x.r35.kinetic_at_longest, 3)} / ${fmt(x.r35.kinetic_at_shortest, 3)}`, "-", yes_no(near)]);
    rows.push(["aponeurosis energy density larger at s = 3.5 (J/m^3)", "larger", `${fmt(x.apo1, 1)} -> ${fmt(x.apo35, 1)}`, fmt(x.apo35 - x.apo1, 2), yes_no(x.apo35 > x.apo1)]);
    rows.push(["base-material energy density smaller at s = 3.5 (J/m^3)", "smaller", `${fmt(x.base1, 1)} -> ${fmt(x.base35, 1)}`, fmt(x.base35 - x.base1, 2), yes_no(x.base35 < x.base1)]);
    rows.push(["a_max,mid falls relative to a_max,end with scale (s = 3.5 vs 1, 1/s^2)", "> 0", fmt(x.dmax_s35, 4), "-", yes_no(x.dmax_s35 > 0.0)]);
    rows.push(["a_min,mid rises relative to a_min,end with scale (s = 3.5 vs 1, 1/s^2)", "> 0", fmt(x.dmin_s35, 4), "-", yes_no(x.dmin_s35 > 0.0)]);
    rows.push(["a_max,mid falls relative to a_max,end with strain (7.5 vs 5 %, 1/s^2)", "> 0", fmt(x.dmax_e75, 4), "-", yes_no(x.dmax_e75 > 0.0)]);
    rows.push(["a_min,mid rises relative to a_min,end with strain (7.5 vs 5 %, 1/s^2)", "> 0", fmt(x.dmin_e75, 4), "-", yes_no(x.dmin_e75 > 0.0)]);
    rows
}
let rows1 = comparison_rows(S1);
let rows2 = comparison_rows(S2);
let cmp = table(["quantity", "thesis", "ours", "difference", "verdict", "cycle 2", "cycle 2 verdict"]);
let n1 = 0; let n2 = 0;
for i in 0..rows1.len() {
    let a = rows1[i]; let b = rows2[i];
    if a[4] == "match" { n1 += 1; }
    if b[4] == "match" { n2 += 1; }
    cmp.add([a[0], a[1], a[2], a[3], a[4], b[2], b[4]]);
}
record_verdicts(cmp);
let bmono = S1.bseq[0] < S1.bseq[1] && S1.bseq[1] < S1.bseq[2] && S1.bseq[2] < S1.bseq[3];

let md = "";
md += "The 3D continuum model (`crates/continuum`, FMU `dist/continuum.fmu`) in the Chapter 5 work-loop protocol; ";
md += `mesh ${MESH}; backward Euler at dt = 0.01 s (the lab's scheme and step); 2 cycles from the undeformed state at rest. `;
md += "**\"ours\" is cycle 1 (0-0.5 s)**, the cycle the thesis's figures show (its time stamps: longest and shortest lengths at 0.125 and ";
md += "0.375 s, \"t = 0.5 s\" at the initial length; spec section 10); cycle 2 (0.5-1.0 s, closer to a steady cycle: cycle 1 and 2 W* differ by up to ";
md += fmt(ss, 1) + " %) is beside it. Spec section 9 tolerance for reductions: ";
md += "the thesis's sign and within max(2 points, 30 %); qualitative rows compare the direction. ";
md += `Rows matched: ${n1} of ${rows1.len()} in cycle 1, ${n2} in cycle 2.` + "\n\n";
md += cmp.markdown() + "\n";
md += `W* at scale 1, alpha0 = 20 deg, 5 %, e_max 1: ${fmt(r1.w_star, 3)} J/kg (cycle 1), ${fmt(S2.r1.w_star, 3)} J/kg (cycle 2). `;
md += `Energy balance: backward Euler's numerical dissipation is at most ${fmt(100.0 * S1.diss.abs(), 1)} % (cycle 1) and ${fmt(100.0 * S2.diss.abs(), 1)} % (cycle 2) of the muscle's work. `;
md += `All runs, both cycles: [${OUT}/runs.csv](${OUT}/runs.csv); `;
md += "cycle-1 traces: `" + OUT + "/traces_alpha20_s*.csv`; plots show cycle 1.\n\n";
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
md += "W* = (trapezoidal -integral F_x dl over the cycle) / (muscle + aponeurosis mass at 1060 kg/m^3); mesh: " + MESH;
if DEFAULT_MESH {
    md += " (the lab's size, about 1e4 unknowns).\n\n";
} else {
    md += ", not the default 9009-unknown mesh (time budget of the main job; the default-mesh run is `musclesim run ch5 --set mesh=default`).\n\n";
}
let factor = if m35 < 0.0 { thesis("ch5.w_change_s3_5") / m35 } else { 0.0 };
let factor2 = if S2.m35 < 0.0 { thesis("ch5.w_change_s3_5") / S2.m35 } else { 0.0 };
md += "**Diagnosis of the mismatches** (measured in docs/continuum.md, section \"Chapter 5 mismatch\"): the W* mass effect ";
md += "has the thesis's sign and its strain and excitation trends";
md += if bmono { " and its beta0 trend" } else { "" };
md += `, but is ${fmt(factor, 1)} times smaller in cycle 1 on this mesh (${fmt(m35, 2)} % against ${fmt(thesis("ch5.w_change_s3_5"), 1)} % at s = 3.5; cycle 2: ${fmt(S2.m35, 2)} %, ${fmt(factor2, 1)} times). `;
md += "The thesis/ours ratio of the W* rows in cycle 1 is ";
md += `${fmt(thesis("ch5.w_change_s2_5") / m25, 1)} (s = 2.5), ${fmt(thesis("ch5.w_change_s3_5") / m35, 1)} (s = 3.5), ${fmt(thesis("ch5.strain_2_5") / S1.st25, 1)} / ${fmt(thesis("ch5.strain_5") / S1.e10, 1)} / ${fmt(thesis("ch5.strain_7_5") / S1.st75, 1)} (strain 2.5 / 5 / 7.5 %): `;
md += "nearly one inertial factor rather than a mechanism missing from one condition. ";
md += "With the spec's constants this model cannot give -17 %: the inertial stress rho (s L)^2 omega^2 eps / sigma0 is only ";
md += "4 % at s = 3.5; the thesis's own 1D mass-enhanced model (crates/muscle, N = 16) on a muscle of this length, 2 Hz, 5 %, ";
md += "slow fibres gives -0.5 %. Measured on cycle 2 (docs/continuum.md): the mesh is the largest numerical factor (s = 3.5 change ";
md += "-0.75 % on the level-1 mesh, -1.8 % at Q2 level 2, -2.5 % at the default mesh, a trend that flattens); on the default mesh ";
md += "half the step gives -2.39 % and the nearly energy-conserving BDF2 scheme -2.33 % / -2.20 % at 50 / 100 steps per cycle; ";
md += "tau_act (0.015-0.09 s) changes it by at most 1.5 points. ";
if DEFAULT_MESH {
    md += `The energy-distribution rows are effects of ${fmt(pct(apo35, apo1), 2)} % (aponeurosis) and ${fmt(pct(base35, base1), 2)} % (base) `;
    md += "of the densities. The mid-point acceleration rows compare the fitted extremes of the mid point and the end ";
    md += `(a_max,mid ${fmt(r1.amax_mid, 2)} -> ${fmt(r35.amax_mid, 2)} 1/s^2 from s = 1 to 3.5 at alpha0 = 20 deg in cycle 1, against the end's ${fmt(r1.amax_end, 2)}); `;
    md += "where the mid point's amplitude grows with scale, our interpretation is that the tissue, driven below its lowest natural ";
    md += "frequency, amplifies the end motion more as that frequency falls as 1/s, while the thesis reports attenuation. ";
} else {
    md += "The energy-distribution and acceleration trends with scale are effects of 0.1 % of the signal on this mesh and ";
    md += "follow the same diagnosis (their signs are not robust: compare the default-mesh table). ";
}
md += `The thesis says its kinetic energy peaked near the shortest and longest lengths; in cycle 1 ours peaks at ${fmt(r35.kinetic_peak_time, 2)} s (s = 3.5) `;
md += `and is ${fmt(r35.kinetic_at_longest, 3)} / ${fmt(r35.kinetic_at_shortest, 3)} of its peak at the longest / shortest length.` + "\n";
if DEFAULT_MESH { md += sensitivity_md(RHO_FACTORS_PUBLISHED); }
write_text(`${OUT}/section.md`, md);
write_text(`${OUT}/timing.txt`, `${points.len()} runs in ${fmt(t_sweep, 1)} s`);
// The default-mesh run is published for the main job to embed (docs/reproduction/ch5_default_mesh/).
if DEFAULT_MESH {
    let files = ["section.md", "runs.csv", "key_numbers.csv", "timing.txt"];
    for f in figs { files.push(f[1]); }
    for s in SCALES { files.push(`traces_alpha20_s${s}.csv`); }
    for f in files { publish(`${OUT}/${f}`, `reproduction/${OUT}/${f}`); }
}
print(`ch5 (${MESH_NAME} mesh): ${points.len()} runs in ${fmt(t_sweep, 1)} s; cycle 1 W* change ${fmt(m25, 2)} % / ${fmt(m35, 2)} % (thesis -8.8 / -17.1); cycle 2 ${fmt(S2.m25, 2)} % / ${fmt(S2.m35, 2)} %`);
