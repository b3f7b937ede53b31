//! Chapter 6: mass effects on work, metabolic cost and efficiency; tendon and its stiffness.
//
// Writes under out_dir()/ch6/: section.md (the report section), CSVs of every run, SVG plots,
// key_numbers.csv (what crates/musclesim/tests/scenarios_ch6.rs asserts). Spec section 9,
// Chapter 6; thesis sections 6.3-6.4.
//
// Fibre bundles (presets fibre_bundle_fast / _slow, root l0 = 0.02 m, aspect ratio 100),
// d = 0.08 in every model (massless and mass-enhanced), mass model N = 16 at s = 10 and 100;
// the massless model is the root model (n_masses = 0, scale-invariant, run at s = 10).
// Sinusoidal cycles: muscle length l0 (1 + 0.1 cos 2 pi t), 1 Hz; square-wave excitation of
// duty D from 2.6 % of the cycle before shortening (motor) or shifted by +50 % (brake).
// Oscillator cycles: Table 2.3 load (dist/oscillator.fmu with use_scaling), D = 0.46, onset
// at t = 0, Gauss-Seidel coupling with 1 ms macro steps. Work per cycle = change of the FMU's
// cumulative `work` over a steady-state cycle; E* per cost model = change of
// metabolic_energy(_abs)_<m> over that cycle divided by the muscle mass.

let Q = quick();
let OUT = "ch6";
// Loaded once and handed to the workers.
let MTU = fmu("dist/mtu.fmu");
let OSC = fmu("dist/oscillator.fmu");

// ---------------------------------------------------------------------------------------
// helpers

fn cost_models() { ["b04", "h06", "lw05", "ma97", "u03", "u10"] }
fn pct(a, b) { (a / b - 1.0) * 100.0 }
fn word(ok) { if ok { "match" } else { "**mismatch**" } }
// One comparison row (with its newline), recorded as a verdict.
fn compared(q, t, ours, diff, ok) {
    record_verdict(#{ quantity: q, thesis: t, ours: ours, verdict: word(ok), ok: ok });
    `| ${q} | ${t} | ${ours} | ${diff} | ${word(ok)} |
`
}
// A change against the thesis's value `key` of data/thesis.toml, judged by the spec section 9
// rule for reductions (rule "reduction": same sign, within max(2 points, 30 %)).
fn row(q, key, ours, decimals) {
    let t = thesis(key);
    compared(q, fmt(t, decimals), fmt(ours, decimals), fmt(ours - t, decimals), verdict(t, ours, "reduction"))
}
fn label(p) {
    let m = if p.n == 0 { "massless" } else { `s = ${fmt(p.s, 0)}` };
    let t = if p.tendon { `, tendon k_t = ${p.kt}` } else { "" };
    `${p.kind} ${p.fibre} u_max ${p.u} D ${p.duty} phase ${fmt(p.phase, 3)} ${m} d ${p.d}${t}`
}
// Wrap to (-0.5, 0.5].
fn wrap(x) { x - (x + 0.5 - 1e-12).floor() }

// Time of the maximum of `y` over the trace (parabolic refinement), modulo the period 1 s.
fn time_of_max(t, y) {
    let i = argmax(y);
    let n = y.len();
    let tm = t[i];
    if i > 0 && i < n - 1 {
        let den = y[i - 1] - 2.0 * y[i] + y[i + 1];
        if den != 0.0 { tm += 0.5 * (y[i - 1] - y[i + 1]) / den * (t[i + 1] - t[i]); }
    }
    tm - tm.floor()
}

// One steady-state cycle. p: kind ("sinusoid"/"oscillator"), fibre, n, s, u, duty, phase,
// d, tendon, kt, trace (keep the normalised trace).
fn run6(mtu, osc, p) {
    let sys = system();
    sys.add("mtu", mtu, #{
        preset: `fibre_bundle_${p.fibre}`, n_masses: p.n, scale: p.s, damping: p.d,
        tendon: p.tendon, tendon_stiffness_factor: p.kt
    });
    let l0 = sys.initial("mtu.scaled_optimal_length");
    let m = sys.initial("mtu.muscle_mass");
    let f0 = sys.initial("mtu.max_isometric_force");
    sys.square("u", #{ frequency: 1.0, duty: p.duty, amplitude: p.u, phase: p.phase });
    sys.connect("u", "mtu.excitation");
    if p.kind == "oscillator" {
        sys.add("osc", osc, #{ use_scaling: true, scale: p.s, initial_position: l0 });
        sys.connect("osc.position", "mtu.mtu_length");
        sys.connect("mtu.force", "osc.force");
    } else {
        let mean = l0 * (1.0 + p.extra);
        if p.tendon { mean += sys.initial("mtu.scaled_tendon_slack_length"); }
        sys.sine("length", #{ frequency: 1.0, amplitude: p.amp * l0, offset: mean, phase: 0.25 });
        sys.connect("length", "mtu.mtu_length");
    }
    let en = [];
    for k in cost_models() { en.push(`mtu.metabolic_energy_${k}`); en.push(`mtu.metabolic_energy_abs_${k}`); }
    let c = steady(sys, #{
        force: "mtu.force", length: "mtu.mtu_length", work: "mtu.work", mass: m,
        energies: en, record: ["mtu.muscle_length", "mtu.tendon_length"]
    });
    let e = []; let e_abs = []; let eta = []; let eta_abs = [];
    for k in cost_models() {
        let x = c.e_star(`mtu.metabolic_energy_${k}`);
        let xa = c.e_star(`mtu.metabolic_energy_abs_${k}`);
        e.push(x); e_abs.push(xa); eta.push(c.w_star / x); eta_abs.push(c.w_star / xa);
    }
    let t = c.time;
    let lm = c.get("mtu.muscle_length");
    let r = #{
        kind: p.kind, fibre: p.fibre, n: p.n, s: p.s, u: p.u, duty: p.duty, phase: p.phase,
        d: p.d, tendon: p.tendon, kt: p.kt,
        w_star: c.w_star, cycles: c.cycles, steady: c.steady,
        e: e, e_abs: e_abs, eta: eta, eta_abs: eta_abs,
        peak_power: c.peak_power / m,
        t_muscle_max: time_of_max(t, lm)
    };
    if p.trace {
        let f = c.get("mtu.force");
        let lt = c.get("mtu.mtu_length");
        let tt = []; let fh = []; let em = []; let emtu = []; let pw = []; let tp = [];
        for i in 0..t.len() {
            tt.push(t[i] - t[0]); fh.push(f[i] / f0); em.push((lm[i] / l0 - 1.0) * 100.0);
            emtu.push(lt[i] / l0);
            if i > 0 {
                tp.push(0.5 * (t[i] + t[i - 1]) - t[0]);
                pw.push(-0.5 * (f[i] + f[i - 1]) * (lt[i] - lt[i - 1]) / (t[i] - t[i - 1]) / m);
            }
        }
        r.t = tt; r.f_hat = fh; r.strain_pct = em; r.mtu_hat = emtu; r.tp = tp; r.power = pw;
    }
    r
}

// The tendon runs: the excitation phase relative to the MTU sinusoid is solved by the secant
// method (as the thesis) so that excitation starts 2.6 % of the cycle before the muscle
// starts to shorten (its length maximum). Residual g = onset - muscle maximum - target, in
// cycles, wrapped to (-0.5, 0.5]. When g does not respond to the phase (the muscle starts
// shortening at the onset whatever the phase) the target is unreachable: the run is then
// repeated at the fallback phase p.fallback (relative to the MTU) and flagged.
fn run_tendon(mtu, osc, p) {
    let target = p.target;
    let x0 = target;
    p.phase = x0;
    let r = run6(mtu, osc, p);
    let g0 = wrap(x0 - r.t_muscle_max - target);
    let lead0 = wrap(x0 - r.t_muscle_max);
    let x1 = x0 - g0;
    let evals = 1;
    let best = r; let best_g = g0;
    for it in 0..8 {
        if best_g.abs() < 2e-4 { break; }
        p.phase = x1;
        let r1 = run6(mtu, osc, p);
        evals += 1;
        let g1 = wrap(x1 - r1.t_muscle_max - target);
        if g1.abs() < best_g.abs() { best = r1; best_g = g1; }
        if (g1 - g0).abs() < 1e-3 { break; }
        let x2 = x1 - g1 * (x1 - x0) / (g1 - g0);
        // keep the step within a quarter cycle
        if x2 > x1 + 0.25 { x2 = x1 + 0.25; }
        if x2 < x1 - 0.25 { x2 = x1 - 0.25; }
        x0 = x1; g0 = g1; x1 = wrap(x2);
    }
    let solved = best_g.abs() < 2e-3;
    if !solved {
        if p.fallback == target {
            best = r;
        } else {
            p.phase = p.fallback;
            best = run6(mtu, osc, p);
            evals += 1;
        }
    }
    best.solved = solved;
    best.residual = best_g;
    best.lead_at_target = lead0;
    best.evaluations = evals;
    best
}

fn find(rs, kind, fibre, n, s, u, duty, phase, d) {
    for r in rs {
        if r.kind == kind && r.fibre == fibre && r.n == n && r.s == s && r.u == u && r.duty == duty
            && r.phase == phase && r.d == d && !r.tendon { return r; }
    }
    throw `no run ${kind} ${fibre} n ${n} s ${s} u ${u} D ${duty} phase ${phase} d ${d}`;
}

fn base(kind, fibre, n, s, u, duty, phase, d) {
    #{ kind: kind, fibre: fibre, n: n, s: s, u: u, duty: duty, phase: phase, d: d,
       tendon: false, kt: 1.0, trace: false, amp: 0.1, extra: 0.0 }
}

// ---------------------------------------------------------------------------------------
// 1. no tendon: sinusoidal motor (D 0.46, 0.3) and brake (D 0.46, 0.3), oscillator (D 0.46);
//    fast/slow x u_max 0.2/1 x massless/s 10/s 100

let MOTOR = -0.026;
let BRAKE = 0.474;
let FIBRES = ["fast", "slow"];
let UMAX = [0.2, 1.0];
let MODELS = [[0, 10.0], [16, 10.0], [16, 100.0]];
let pts = [];
for fibre in FIBRES { for u in UMAX { for nm in MODELS {
    for duty in [0.46, 0.3] {
        for phase in [MOTOR, BRAKE] {
            let p = base("sinusoid", fibre, nm[0], nm[1], u, duty, phase, 0.08);
            p.trace = fibre == "fast" && u == 1.0;
            pts.push(p);
        }
    }
    pts.push(base("oscillator", fibre, nm[0], nm[1], u, 0.46, 0.0, 0.08));
}}}
let t0 = now_seconds();
let rs = par_map(pts, |p| run6(MTU, OSC, p));
let t_main = now_seconds() - t0;

let tab = table(["kind", "fibre", "n_masses", "scale", "u_max", "duty", "phase", "damping", "w_star_J_per_kg", "peak_power_W_per_kg", "cycles", "steady",
    "E_b04", "E_h06", "E_lw05", "E_ma97", "E_u03", "E_u10", "Eabs_b04", "Eabs_h06", "Eabs_lw05", "Eabs_ma97", "Eabs_u03", "Eabs_u10"]);
let all_steady = true;
for r in rs {
    if !r.steady { all_steady = false; }
    tab.add([r.kind, r.fibre, r.n, r.s, r.u, r.duty, r.phase, r.d, r.w_star, r.peak_power, r.cycles, r.steady] + r.e + r.e_abs);
}
write_csv(`${OUT}/cycles.csv`, tab);

// Mean over u_max {0.2, 1} x fast/slow of the change vs massless (%), of W* or of a
// per-cost-model quantity averaged over the six models.
fn mean_change(rs, kind, s, duty, phase, what) {
    let v = [];
    for fibre in ["fast", "slow"] { for u in [0.2, 1.0] {
        let a = find(rs, kind, fibre, 16, s, u, duty, phase, 0.08);
        let b = find(rs, kind, fibre, 0, 10.0, u, duty, phase, 0.08);
        if what == "w_star" { v.push(pct(a.w_star, b.w_star)); }
        else {
            let per = [];
            for k in 0..6 { per.push(pct(a[what][k], b[what][k])); }
            v.push(mean(per));
        }
    }}
    mean(v)
}
let sin10 = mean_change(rs, "sinusoid", 10.0, 0.46, MOTOR, "w_star");
let sin100 = mean_change(rs, "sinusoid", 100.0, 0.46, MOTOR, "w_star");
let osc10 = mean_change(rs, "oscillator", 10.0, 0.46, 0.0, "w_star");
let osc100 = mean_change(rs, "oscillator", 100.0, 0.46, 0.0, "w_star");
let sin10_eta = mean_change(rs, "sinusoid", 10.0, 0.46, MOTOR, "eta_abs");
let sin100_eta = mean_change(rs, "sinusoid", 100.0, 0.46, MOTOR, "eta_abs");
let osc10_eta = mean_change(rs, "oscillator", 10.0, 0.46, 0.0, "eta_abs");
let osc100_eta = mean_change(rs, "oscillator", 100.0, 0.46, 0.0, "eta_abs");
let brake10 = mean_change(rs, "sinusoid", 10.0, 0.46, BRAKE, "w_star");
let brake100 = mean_change(rs, "sinusoid", 100.0, 0.46, BRAKE, "w_star");
let sin100_d3 = mean_change(rs, "sinusoid", 100.0, 0.3, MOTOR, "w_star");
let sin100_eabs = mean_change(rs, "sinusoid", 100.0, 0.46, MOTOR, "e_abs");

// Efficiency lower with mass under every cost model: count (model, condition) pairs where
// eta and eta_abs at s = 100 are below massless, for the motor cycles (sinusoid D 0.46 and
// 0.3, oscillator) over fibre x u_max.
let eta_pairs = 0; let eta_lower = 0; let eta_abs_lower = 0;
let eta_table = table(["cost_model", "condition", "eta_massless", "eta_s100", "eta_abs_massless", "eta_abs_s100", "eta_abs_change_pct"]);
let per_model_eta_abs = [];
for k in 0..6 {
    let ch = [];
    for cond in [["sinusoid", 0.46, MOTOR], ["sinusoid", 0.3, MOTOR], ["oscillator", 0.46, 0.0]] {
        for fibre in FIBRES { for u in UMAX {
            let a = find(rs, cond[0], fibre, 16, 100.0, u, cond[1], cond[2], 0.08);
            let b = find(rs, cond[0], fibre, 0, 10.0, u, cond[1], cond[2], 0.08);
            eta_pairs += 1;
            if a.eta[k] < b.eta[k] { eta_lower += 1; }
            if a.eta_abs[k] < b.eta_abs[k] { eta_abs_lower += 1; }
            eta_table.add([cost_models()[k], `${cond[0]} D ${cond[1]} ${fibre} u ${u}`, b.eta[k], a.eta[k], b.eta_abs[k], a.eta_abs[k], pct(a.eta_abs[k], b.eta_abs[k])]);
            if cond[0] == "sinusoid" && cond[1] == 0.46 { ch.push(pct(a.eta_abs[k], b.eta_abs[k])); }
        }}
    }
    per_model_eta_abs.push(mean(ch));
}
write_csv(`${OUT}/efficiency_s100.csv`, eta_table);

// Peak instantaneous power (fast, u_max 1, no tendon), mean over D 0.46 and 0.3.
fn peak_change(rs, s) {
    let v = [];
    for duty in [0.46, 0.3] {
        v.push(pct(find(rs, "sinusoid", "fast", 16, s, 1.0, duty, -0.026, 0.08).peak_power,
                   find(rs, "sinusoid", "fast", 0, 10.0, 1.0, duty, -0.026, 0.08).peak_power));
    }
    mean(v)
}
let peak10 = peak_change(rs, 10.0);
let peak100 = peak_change(rs, 100.0);

// ---------------------------------------------------------------------------------------
// 2. sensitivity runs for the s = 10 mismatch (the thesis's -9.2 % at s = 10)

let spts = [];
for fibre in FIBRES { for u in UMAX {
    spts.push(base("sinusoid", fibre, 0, 10.0, u, 0.46, MOTOR, 0.0));      // massless, undamped
    spts.push(base("oscillator", fibre, 0, 10.0, u, 0.46, 0.0, 0.0));
    spts.push(base("sinusoid", fibre, 16, 1.0, u, 0.46, MOTOR, 0.08));     // mass model, s = 1
    spts.push(base("sinusoid", fibre, 16, 10.0, u, 0.46, MOTOR, 0.16));    // doubled damping
    spts.push(base("sinusoid", fibre, 16, 100.0, u, 0.46, MOTOR, 0.16));
    spts.push(base("sinusoid", fibre, 0, 10.0, u, 0.46, BRAKE, 0.0));
}}
spts.push(base("sinusoid", "fast", 0, 10.0, 1.0, 0.3, MOTOR, 0.0));
let t0 = now_seconds();
let srs = par_map(spts, |p| run6(MTU, OSC, p));
let t_sens = now_seconds() - t0;
fn sens_change(rs, srs, kind, n, s, d, ref_d) {
    let v = [];
    for fibre in ["fast", "slow"] { for u in [0.2, 1.0] {
        let ph = if kind == "oscillator" { 0.0 } else { -0.026 };
        let pool = rs + srs;
        let a = find(pool, kind, fibre, n, s, u, 0.46, ph, d);
        let b = find(pool, kind, fibre, 0, 10.0, u, 0.46, ph, ref_d);
        v.push(pct(a.w_star, b.w_star));
    }}
    mean(v)
}
let sens_s1 = sens_change(rs, srs, "sinusoid", 16, 1.0, 0.08, 0.08);
let sens_und10 = sens_change(rs, srs, "sinusoid", 16, 10.0, 0.08, 0.0);
let sens_und100 = sens_change(rs, srs, "sinusoid", 16, 100.0, 0.08, 0.0);
let sens_osc_und10 = sens_change(rs, srs, "oscillator", 16, 10.0, 0.08, 0.0);
let sens_osc_und100 = sens_change(rs, srs, "oscillator", 16, 100.0, 0.08, 0.0);
let sens_d16_10 = sens_change(rs, srs, "sinusoid", 16, 10.0, 0.16, 0.0);
let sens_d16_100 = sens_change(rs, srs, "sinusoid", 16, 100.0, 0.16, 0.0);
// The damper's share: massless d = 0.08 vs d = 0 (sinusoid).
let sens_damp = sens_change(rs, srs, "sinusoid", 0, 10.0, 0.08, 0.0);
fn brake_change(rs, srs, s) {
    let v = [];
    let pool = rs + srs;
    for fibre in ["fast", "slow"] { for u in [0.2, 1.0] {
        v.push(pct(find(pool, "sinusoid", fibre, 16, s, u, 0.46, 0.474, 0.08).w_star, find(pool, "sinusoid", fibre, 0, 10.0, u, 0.46, 0.474, 0.0).w_star));
    }}
    mean(v)
}
let sens_brake10 = brake_change(rs, srs, 10.0);
let sens_brake100 = brake_change(rs, srs, 100.0);
fn peak_change_und(rs, srs, s) {
    let v = [];
    let pool = rs + srs;
    for duty in [0.46, 0.3] {
        v.push(pct(find(pool, "sinusoid", "fast", 16, s, 1.0, duty, -0.026, 0.08).peak_power, find(pool, "sinusoid", "fast", 0, 10.0, 1.0, duty, -0.026, 0.0).peak_power));
    }
    mean(v)
}
let sens_peak10 = peak_change_und(rs, srs, 10.0);
let sens_peak100 = peak_change_und(rs, srs, 100.0);
// The oscillator duty cycle that maximises the massless model's W* (fast, u_max 1).
let d_opt = maximize(|x| run6(MTU, OSC, base("oscillator", "fast", 0, 10.0, 1.0, x, 0.0, 0.08)).w_star, 0.3, 0.7, #{ xtol: 1e-3 });

// ---------------------------------------------------------------------------------------
// 3. tendon (fast, k_t = 1): D 0.46/0.3 x u_max 0.2/1 x s 10/100, phase solved by secant

let tpts = [];
for duty in [0.46, 0.3] { for u in UMAX { for s in [10.0, 100.0] {
    let p = base("sinusoid", "fast", 16, s, u, duty, MOTOR, 0.08);
    p.tendon = true; p.kt = 1.0; p.target = MOTOR; p.fallback = MOTOR;
    p.trace = u == 1.0 && s == 10.0;
    tpts.push(p);
}}}
let t0 = now_seconds();
let trs = par_map(tpts, |p| run_tendon(MTU, OSC, p));
let t_tendon = now_seconds() - t0;
// Sensitivity: the same tendon runs at the thesis's solved phase, -3.8 % of the cycle
// relative to the MTU.
let tpts38 = [];
for p in tpts { let q = p; q.phase = -0.038; q.trace = false; tpts38.push(q); }
let trs38 = par_map(tpts38, |p| run6(MTU, OSC, p));
// Sensitivity: does any MTU geometry let the excitation lead the muscle's shortening?
// MTU amplitude 0.1 or 0.2 l0, mean offset 0, 0.03 or 0.1 l0 above l0 + l_ts; phases -2.6,
// -6 and -10 % (fast, u_max 1, D 0.46, s = 10).
let gpts = [];
for g in [[0.1, 0.0], [0.2, 0.0], [0.1, 0.03], [0.1, 0.1], [0.2, 0.1]] { for ph in [-0.026, -0.06, -0.1] {
    let q = base("sinusoid", "fast", 16, 10.0, 1.0, 0.46, ph, 0.08);
    q.tendon = true; q.amp = g[0]; q.extra = g[1];
    gpts.push(q);
}}
let grs = par_map(gpts, |p| run6(MTU, OSC, p));
let geo_lead_max = 0.0;
for i in 0..grs.len() {
    let lead = wrap(gpts[i].phase - grs[i].t_muscle_max);
    if lead.abs() > geo_lead_max && lead > -0.05 { geo_lead_max = lead.abs(); }
}
let ttab = table(["duty", "u_max", "scale", "phase_solved", "phase_vs_mtu", "onset_lead_at_target_phase_cycles", "best_residual_cycles", "evaluations", "w_star_tendon", "w_star_no_tendon", "w_star_change_pct", "Eabs_mean_change_pct", "eta_abs_mean_change_pct", "w_star_change_at_phase_-0.038_pct", "cycles", "steady"]);
let tendon_w = #{}; let tendon_w38 = #{}; let tendon_eabs = []; let tendon_eta3 = []; let phases = [];
let n_solved = 0; let leads = [];
for i in 0..trs.len() {
    let r = trs[i];
    let r38 = trs38[i];
    let b = find(rs, "sinusoid", "fast", 16, r.s, r.u, r.duty, MOTOR, 0.08);
    let de = []; let dn = [];
    for k in 0..6 { de.push(pct(r.e_abs[k], b.e_abs[k])); dn.push(pct(r.eta_abs[k], b.eta_abs[k])); }
    let key = `${r.duty} ${r.s}`;
    if tendon_w.contains(key) { tendon_w[key].push(pct(r.w_star, b.w_star)); } else { tendon_w[key] = [pct(r.w_star, b.w_star)]; }
    if tendon_w38.contains(key) { tendon_w38[key].push(pct(r38.w_star, b.w_star)); } else { tendon_w38[key] = [pct(r38.w_star, b.w_star)]; }
    tendon_eabs.push(mean(de));
    if r.duty == 0.3 { tendon_eta3.push(mean(dn)); }
    if r.solved { n_solved += 1; phases.push(r.phase); }
    leads.push(r.lead_at_target);
    ttab.add([r.duty, r.u, r.s, r.solved, r.phase, r.lead_at_target, r.residual, r.evaluations, r.w_star, b.w_star, pct(r.w_star, b.w_star), mean(de), mean(dn), pct(r38.w_star, b.w_star), r.cycles, r.steady]);
}
write_csv(`${OUT}/tendon.csv`, ttab);

// ---------------------------------------------------------------------------------------
// 4. k_t sweep (fast, u_max 1), phase re-solved at every k_t

let KT = if Q { [0.3, 0.6, 1.0, 2.0] } else { [0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 1.0, 1.5, 2.0] };
let SWEEPS = if Q { [[0.46, 10.0]] } else { [[0.46, 10.0], [0.46, 100.0], [0.3, 10.0], [0.3, 100.0]] };
let kpts = [];
for sw in SWEEPS { for kt in KT {
    let p = base("sinusoid", "fast", 16, sw[1], 1.0, sw[0], MOTOR, 0.08);
    p.tendon = true; p.kt = kt; p.target = MOTOR; p.fallback = MOTOR;
    kpts.push(p);
}}
let t0 = now_seconds();
let krs = par_map(kpts, |p| run_tendon(MTU, OSC, p));
let t_kt = now_seconds() - t0;
let ktab = table(["duty", "scale", "k_t", "phase_vs_mtu", "w_star", "eta_abs_mean", "E_abs_mean", "steady"]);
for r in krs { ktab.add([r.duty, r.s, r.kt, r.phase, r.w_star, mean(r.eta_abs), mean(r.e_abs), r.steady]); }
write_csv(`${OUT}/kt_sweep.csv`, ktab);

// Location of the maximum of y(k_t): the grid argmax, refined by the parabola through it and
// its neighbours when it is interior. Returns #{ k, interior, y }.
fn sweep_max(xs, ys) {
    let i = argmax(ys);
    let n = xs.len();
    if i == 0 || i == n - 1 { return #{ k: xs[i], interior: false, y: ys[i] }; }
    let x0 = xs[i - 1]; let x1 = xs[i]; let x2 = xs[i + 1];
    let y0 = ys[i - 1]; let y1 = ys[i]; let y2 = ys[i + 1];
    let num = (x1 - x0) ** 2 * (y1 - y2) - (x1 - x2) ** 2 * (y1 - y0);
    let den = (x1 - x0) * (y1 - y2) - (x1 - x2) * (y1 - y0);
    let k = if den != 0.0 { x1 - 0.5 * num / den } else { x1 };
    #{ k: k, interior: true, y: ys[i] }
}
let kmax = #{};
let kplots = []; let eplots = [];
for sw in SWEEPS {
    let xs = []; let ws = []; let es = [];
    for r in krs { if r.duty == sw[0] && r.s == sw[1] { xs.push(r.kt); ws.push(r.w_star); es.push(mean(r.eta_abs)); } }
    let key = `${sw[0]} ${sw[1]}`;
    kmax[key] = #{ w: sweep_max(xs, ws), eta: sweep_max(xs, es) };
    kplots.push(#{ name: `D ${sw[0]}, s = ${fmt(sw[1], 0)}`, x: xs, y: ws, points: true });
    eplots.push(#{ name: `D ${sw[0]}, s = ${fmt(sw[1], 0)}`, x: xs, y: es, points: true });
}

// ---------------------------------------------------------------------------------------
// plots

let loops = []; let powers = [];
for nm in MODELS {
    let r = find(rs, "sinusoid", "fast", nm[0], nm[1], 1.0, 0.46, MOTOR, 0.08);
    let name = if nm[0] == 0 { "massless" } else { `s = ${fmt(nm[1], 0)}` };
    loops.push(#{ name: `${name}, motor`, x: r.strain_pct, y: r.f_hat });
    powers.push(#{ name: name, x: r.tp, y: r.power });
    let b = find(rs, "sinusoid", "fast", nm[0], nm[1], 1.0, 0.46, BRAKE, 0.08);
    loops.push(#{ name: `${name}, brake`, x: b.strain_pct, y: b.f_hat });
}
plot(`${OUT}/work_loops.svg`, #{
    title: "Sinusoidal work loops, fast fibres, u_max 1, D 0.46 (motor -2.6 %, brake +50 %)",
    x_label: "muscle strain (% of l0)", y_label: "force / F0", series: loops
});
plot(`${OUT}/power.svg`, #{
    title: "Instantaneous mass-specific power, sinusoidal motor, fast, u_max 1, D 0.46",
    x_label: "time in cycle (s)", y_label: "P* (W/kg)", series: powers
});
let tl = [];
for r in trs {
    if r.u == 1.0 && r.s == 10.0 {
        tl.push(#{ name: `D ${r.duty}: muscle strain (%)`, x: r.t, y: r.strain_pct });
        let mt = []; for x in r.mtu_hat { mt.push((x - 2.0) * 100.0); }
        tl.push(#{ name: `D ${r.duty}: MTU length - (l0 + l_ts) (% of l0)`, x: r.t, y: mt });
    }
}
plot(`${OUT}/tendon_lengths.svg`, #{
    title: "With tendon (k_t = 1), s = 10, fast, u_max 1: muscle and MTU length over a cycle",
    x_label: "time in cycle (s)", y_label: "% of l0", series: tl
});
plot(`${OUT}/kt_sweep_w.svg`, #{
    title: "W* vs tendon stiffness factor k_t (fast, u_max 1, phase re-solved)",
    x_label: "k_t", y_label: "W* (J/kg)", series: kplots
});
plot(`${OUT}/kt_sweep_eta.svg`, #{
    title: "eta_abs (mean of six cost models) vs k_t (fast, u_max 1)",
    x_label: "k_t", y_label: "eta_abs", series: eplots
});
let mx = []; for k in 0..6 { mx.push(k + 1); }
plot(`${OUT}/eta_abs_by_cost_model.svg`, #{
    title: "eta_abs change at s = 100 vs massless per cost model (1 B04, 2 H06, 3 LW05, 4 MA97, 5 U03, 6 U10), sinusoid D 0.46",
    x_label: "cost model", y_label: "eta_abs change (%)",
    series: [#{ name: "mean over fibre x u_max", x: mx, y: per_model_eta_abs, points: true }]
});

// ---------------------------------------------------------------------------------------
// key numbers (asserted by crates/musclesim/tests/scenarios_ch6.rs)

let w46 = kmax["0.46 10.0"].w;
let k = table(["key", "value"]);
k.add(["sin_s10_w_pct", sin10]); k.add(["sin_s100_w_pct", sin100]);
k.add(["osc_s10_w_pct", osc10]); k.add(["osc_s100_w_pct", osc100]);
k.add(["sin_s10_eta_abs_pct", sin10_eta]); k.add(["sin_s100_eta_abs_pct", sin100_eta]);
k.add(["osc_s10_eta_abs_pct", osc10_eta]); k.add(["osc_s100_eta_abs_pct", osc100_eta]);
k.add(["brake_s10_w_pct", brake10]); k.add(["brake_s100_w_pct", brake100]);
k.add(["peak_power_s10_pct", peak10]); k.add(["peak_power_s100_pct", peak100]);
k.add(["eta_pairs", eta_pairs]); k.add(["eta_lower_with_mass", eta_lower]); k.add(["eta_abs_lower_with_mass", eta_abs_lower]);
for i in 0..6 { k.add([`eta_abs_s100_pct_${cost_models()[i]}`, per_model_eta_abs[i]]); }
k.add(["kt_max_w_s10_d046", w46.k]); k.add(["kt_max_w_s10_d046_interior", if w46.interior { 1 } else { 0 }]);
k.add(["all_steady", if all_steady { 1 } else { 0 }]);
k.add(["sens_undamped_ref_s10_pct", sens_und10]); k.add(["oscillator_massless_optimal_duty", d_opt.x]); k.add(["sens_mass_s1_pct", sens_s1]);
write_csv(`${OUT}/key_numbers.csv`, k);

// ---------------------------------------------------------------------------------------
// the report section

let md = "## Chapter 6: metabolic cost and efficiency with muscle mass; the tendon\n\n";
md += "Fibre bundles (presets `fibre_bundle_fast`/`_slow`), d = 0.08 in the massless and mass models, mass model N = 16 at s = 10 and 100 against the massless root model, through `dist/mtu.fmu` (and `dist/oscillator.fmu` for the Table 2.3 load). ";
md += "Sinusoidal cycles: length l0 (1 + 0.1 cos 2 pi t) at 1 Hz; excitation of duty D from 2.6 % of the cycle before shortening (motor) or +50 % later (brake). Oscillator cycles: D = 0.46, onset at t = 0, Gauss-Seidel coupling, 1 ms steps. ";
md += "Every change is relative to the massless model at the same fibre type, u_max, D and phase, and is the mean over u_max {0.2, 1} x fast/slow unless stated. ";
md += "eta = W*/E*, eta_abs = W*/E*_abs per cost model (B04, H06, LW05, MA97, U03, U10; no heat floor, no negative-power clamp); efficiency changes are means over the six models.";
md += if Q { " Quick variant: the k_t sweep covers s = 10, D = 0.46 on 4 stiffnesses only.\n\n" } else { "\n\n" };

md += "| quantity | thesis | ours | difference | verdict |\n|---|---|---|---|---|\n";
md += row("W* sinusoidal motor D 0.46, s = 10 (%)", "ch6.sine_w_s10", sin10, 2);
md += row("W* sinusoidal motor D 0.46, s = 100 (%)", "ch6.sine_w_s100", sin100, 2);
md += row("W* oscillator, s = 10 (%)", "ch6.osc_w_s10", osc10, 2);
md += row("W* oscillator, s = 100 (%)", "ch6.osc_w_s100", osc100, 2);
md += row("eta_abs sinusoidal, s = 10 (%)", "ch6.sine_eta_s10", sin10_eta, 2);
md += row("eta_abs sinusoidal, s = 100 (%)", "ch6.sine_eta_s100", sin100_eta, 2);
md += row("eta_abs oscillator, s = 10 (%)", "ch6.osc_eta_s10", osc10_eta, 2);
md += row("eta_abs oscillator, s = 100 (%)", "ch6.osc_eta_s100", osc100_eta, 2);
md += row("W* brake D 0.46, s = 10 (%, negative = less energy absorbed)", "ch6.brake_w_s10", brake10, 2);
md += row("W* brake D 0.46, s = 100 (%)", "ch6.brake_w_s100", brake100, 2);
md += row("peak instantaneous power, fast u_max 1, mean of D 0.46/0.3, s = 10 (%)", "ch6.peak_power_s10", peak10, 2);
md += row("peak instantaneous power, s = 100 (%)", "ch6.peak_power_s100", peak100, 2);
md += row("tendon k_t = 1 vs none, W*, D 0.46, s = 10 (%)", "ch6.tendon_w_d046_s10", mean(tendon_w["0.46 10.0"]), 2);
md += row("tendon k_t = 1 vs none, W*, D 0.46, s = 100 (%)", "ch6.tendon_w_d046_s100", mean(tendon_w["0.46 100.0"]), 2);
md += row("tendon k_t = 1 vs none, W*, D 0.3, s = 10 (%)", "ch6.tendon_w_d03_s10", mean(tendon_w["0.3 10.0"]), 2);
md += row("tendon k_t = 1 vs none, W*, D 0.3, s = 100 (%)", "ch6.tendon_w_d03_s100", mean(tendon_w["0.3 100.0"]), 2);
md += row("tendon: E*_abs vs none, mean over D, s, u_max, models (%)", "ch6.tendon_e_abs", mean(tendon_eabs), 2);
md += row("tendon: eta_abs vs none, D 0.3 (%)", "ch6.tendon_eta_d03", mean(tendon_eta3), 2);
if n_solved > 0 {
    md += row(`tendon: solved excitation phase vs MTU shortening (% of cycle; ${n_solved} of ${trs.len()} solved)`, "ch6.tendon_phase", mean(phases) * 100.0, 2);
} else {
    md += compared("tendon: solved excitation phase vs MTU shortening (% of cycle)", fmt(thesis("ch6.tendon_phase"), 1),
                   `no solution (0 of ${trs.len()})`, "-", false);
}
let all6 = eta_lower == eta_pairs && eta_abs_lower == eta_pairs;
md += compared("all six cost models: eta and eta_abs lower with mass (s = 100, motor cycles)", "all",
               `eta ${eta_lower}/${eta_pairs}, eta_abs ${eta_abs_lower}/${eta_pairs}`, "-", all6);
let kt_thesis = #{ "0.46 10.0": 0.6, "0.46 100.0": 0.3, "0.3 10.0": 0.35, "0.3 100.0": 0.3 };
for sw in SWEEPS {
    let key = `${sw[0]} ${sw[1]}`;
    let th = kt_thesis[key];
    let km = kmax[key].w;
    // A stiffness matches when it lies within 30 % of the thesis's value and is interior.
    let ok = km.interior && (km.k - th).abs() <= 0.3 * th;
    md += compared(`k_t of the W* maximum, D ${sw[0]}, s = ${fmt(sw[1], 0)}`, `${th}`,
                   `${fmt(km.k, 2)}${if km.interior { "" } else { " (at the sweep's edge)" }}`, fmt(km.k - th, 2), ok);
}
if !Q {
    for sw in [[0.3, 10.0, 0.5], [0.3, 100.0, 0.7]] {
        let km = kmax[`${sw[0]} ${sw[1]}`].eta;
        let ok = km.interior && (km.k - sw[2]).abs() <= 0.3 * sw[2];
        md += compared(`k_t of the eta_abs maximum, D ${sw[0]}, s = ${fmt(sw[1], 0)}`, `${sw[2]}`,
                       `${fmt(km.k, 2)}${if km.interior { "" } else { " (at the sweep's edge)" }}`, fmt(km.k - sw[2], 2), ok);
    }
}
if !Q {
    for sc in [10.0, 100.0] {
        let km = kmax[`0.46 ${sc}`].eta;
        md += compared(`eta_abs maximum at the stiffest tendon, D 0.46, s = ${fmt(sc, 0)}`, "yes (highest k_t)",
                       `k_t = ${fmt(km.k, 2)}${if km.interior { " (interior)" } else { " (the sweep's edge)" }}`, "-",
                       !km.interior && km.k == KT[KT.len() - 1]);
    }
}
md += "\nTolerance (spec section 9): same sign and within max(2 points, 30 % of the thesis value); a stiffness within 30 % of the thesis's and inside the sweep. k_t maxima are the sweep's argmax refined by the parabola through its neighbours; the phase is re-solved at every k_t.\n\n";

md += "Per cost model, eta_abs change at s = 100 (sinusoid D 0.46, mean over fibre x u_max):";
for i in 0..6 { md += ` ${cost_models()[i]} ${fmt(per_model_eta_abs[i], 2)} %${if i < 5 { "," } else { "." }}`; }
md += ` Other numbers: sinusoid D 0.3 W* at s = 100 ${fmt(sin100_d3, 2)} %; E*_abs at s = 100 (D 0.46) ${fmt(sin100_eabs, 2)} %.

`;
md += "Plots: [work loops](ch6/work_loops.svg), [instantaneous power](ch6/power.svg), [muscle and MTU length with a tendon](ch6/tendon_lengths.svg), [W* vs k_t](ch6/kt_sweep_w.svg), [eta_abs vs k_t](ch6/kt_sweep_eta.svg), [eta_abs by cost model](ch6/eta_abs_by_cost_model.svg).\n\n";

md += "### Diagnosis: the sinusoidal W* reductions at s = 10 and s = 100\n\n";
md += `Our mass effect at s = 10 is ${fmt(sin10, 3)} % (thesis -9.2 %) and at s = 100 ${fmt(sin100, 2)} % (thesis -13.2 %); the oscillator (${fmt(osc10, 2)} / ${fmt(osc100, 2)} %) agrees with the thesis (0.0 / -4.5 %). The inertial load grows relative to the force as s (mass ~ s^3, force ~ s^2, accelerations of a fixed strain at 1 Hz ~ s), and its effect on work ~ s^2 for small effects, so s = 10 should show about 1 % of the s = 100 effect: the thesis's -9.2 % at s = 10 cannot be inertia. Sensitivity runs (sinusoid motor D 0.46, mean over fibre x u_max):

`;
md += "| run | W* change (%) |\n|---|---|\n";
md += `| mass model s = 1 (d 0.08) vs massless (d 0.08) | ${sci(sens_s1, 2)} |
| mass model s = 10 (d 0.08) vs massless (d 0.08): the reported comparison | ${fmt(sin10, 3)} |
| mass model s = 100 (d 0.08) vs massless (d 0.08): the reported comparison | ${fmt(sin100, 2)} |
| massless d 0.08 vs massless d 0: the damper alone | ${fmt(sens_damp, 2)} |
| mass model s = 10 (d 0.08) vs massless **undamped** | ${fmt(sens_und10, 2)} |
| mass model s = 100 (d 0.08) vs massless **undamped** | ${fmt(sens_und100, 2)} |
| mass model s = 10 with d = 0.16 vs massless undamped | ${fmt(sens_d16_10, 2)} |
| mass model s = 100 with d = 0.16 vs massless undamped | ${fmt(sens_d16_100, 2)} |
| oscillator: mass model s = 10 (d 0.08) vs massless undamped | ${fmt(sens_osc_und10, 2)} |
| oscillator: mass model s = 100 (d 0.08) vs massless undamped | ${fmt(sens_osc_und100, 2)} |

`;
md += "Reading: (1) the mass effect is scale-driven as expected (s = 1 and s = 10 are both ~0; the thesis also found \"minimal differences between the scale 1 and 10 simulations\"), so the thesis's s = 10 number must come from a difference between its massless and mass models that does not depend on mass. ";
md += `(2) The thesis (6.3.1) introduces the damper "to stabilize the distributed mass of the mass model"; if its massless reference had no damper, the damper's dissipation (larger for slow fibres and low u_max, where the work is small) appears as a "mass effect" at every scale: that closes ${fmt((sens_und10 - sin10) / (-9.2 - sin10) * 100.0, 0)} % of the gap at s = 10 and ${fmt((sens_und100 - sin100) / (-13.2 - sin100) * 100.0, 0)} % at s = 100. `;
md += `(3) A damper dissipating about twice ours (d = 0.16 in our normalisation, e.g. a different velocity normalisation of d in the segments) against an undamped massless reference gives ${fmt(sens_d16_10, 2)} % (s = 10, thesis -9.2 %) and ${fmt(sens_d16_100, 2)} % (s = 100, thesis -13.2 %). `;
md += `(4) But an undamped massless reference would also shift the oscillator comparison, which the thesis reports as 0.0 % at s = 10 and -4.5 % at s = 100, while an undamped massless reference gives ${fmt(sens_osc_und10, 2)} % and ${fmt(sens_osc_und100, 2)} %. `;
let brake_ok = verdict(thesis("ch6.brake_w_s10"), sens_brake10, "reduction");
let peak_ok = verdict(thesis("ch6.peak_power_s10"), sens_peak10, "reduction");
md += `(5) For the other s = 10 mismatches, an undamped massless reference gives a brake W* change of ${fmt(sens_brake10, 2)} % at s = 10 and ${fmt(sens_brake100, 2)} % at s = 100 (thesis -5.7 / -7.4 %; negative = less energy absorbed) and a peak power change (fast, u_max 1, mean of D 0.46/0.3) of ${fmt(sens_peak10, 2)} % at s = 10 and ${fmt(sens_peak100, 2)} % at s = 100 (thesis -4.7 / -10.7 %): ${if brake_ok && peak_ok { "consistent with the thesis at s = 10" } else if brake_ok { "the brake number becomes consistent, the peak power does not" } else if peak_ok { "the peak power becomes consistent, the brake number does not" } else { "neither is explained by the missing damper (the damper absorbs energy in brake cycles, so removing it from the reference moves the brake comparison the other way), so these s = 10 targets remain unexplained" }}. `;
md += "No single reading reproduces all the W* targets; we keep the spec's reading (d = 0.08 in both models), report the affected numbers as mismatches, and do not tune d. The efficiency targets follow W* (E*_abs barely changes with mass), so they inherit the same diagnosis.\n\n";
md += `Oscillator duty cycle: maximising the massless model's W* over D (fast, u_max 1, Table 2.3 load, Brent on [0.3, 0.7]) gives D = ${fmt(d_opt.x, 3)} (W* ${fmt(d_opt.f, 2)} J/kg; thesis: 0.46 "re-optimised for the massless model's W*"; the Chapter 2 optimum with this load is Table 2.3's D = 0.529 for P*). The thesis's value is used for every oscillator run above.

`;

md += "### Diagnosis: the tendon phase and the tendon's effect on W*\n\n";
let lead_max = 0.0;
for i in 0..trs.len() { if !trs[i].solved && trs[i].lead_at_target.abs() > lead_max { lead_max = trs[i].lead_at_target.abs(); } }
let solved_text = "";
for i in 0..trs.len() {
    let r = trs[i];
    if r.solved {
        let b = find(rs, "sinusoid", "fast", 16, r.s, r.u, r.duty, MOTOR, 0.08);
        solved_text += `Solved: D ${r.duty}, u_max ${r.u}, s = ${fmt(r.s, 0)} at phase ${fmt(r.phase * 100.0, 1)} % (W* ${fmt(pct(r.w_star, b.w_star), 1)} % vs no tendon). `;
    }
}
if n_solved > 0 { solved_text += "Where it converges the muscle keeps lengthening after the onset (the inertia of the larger muscle mass at low activation), and the solved phase differs strongly from the thesis's -3.8 %. "; }
md += `The secant target (excitation onset 2.6 % of the cycle before the muscle's length maximum) was reached in ${n_solved} of ${trs.len()} tendon conditions. With the MTU mean at l0 + l_ts the tendon is in its toe region (almost no force) when the passive muscle reaches its longest length; as soon as activation rises, the nearly unloaded muscle starts to shorten and takes up tendon slack, so its length maximum coincides with the onset (within ${fmt(lead_max * 1000.0, 1)} ms in every unsolved condition, at any phase): the residual does not respond to the phase and the target has no solution. ${solved_text}Unsolved conditions use the no-tendon onset (-2.6 % of the cycle relative to the MTU, i.e. the muscle starts shortening at the onset) and are marked in tendon.csv. `;
md += `The same holds for other MTU geometries (amplitude 0.1 or 0.2 l0, mean raised by 0, 0.03 or 0.1 l0; onsets at -2.6, -6 and -10 %; fast, u_max 1, D 0.46, s = 10): the muscle's length maximum follows the onset within ${fmt(geo_lead_max * 1000.0, 1)} ms whenever it follows it at all (a larger lead means the maximum came from the MTU motion, not the onset). `;
md += "The thesis's own solved phase, -3.8 % relative to the MTU, implies a tendon that carries force before the onset (a longer or pre-stretched MTU, or a tendon curve without a toe); neither is specified, so the tendon comparisons above inherit this assumption. Sensitivity at the thesis's phase (-3.8 % vs MTU, every condition):\n\n";
md += "| W* with tendon vs none (%) | thesis | at our phases | at phase -3.8 % |\n|---|---|---|---|\n";
for kk in [["0.46 10.0", 1.7, "D 0.46, s = 10"], ["0.46 100.0", 3.4, "D 0.46, s = 100"], ["0.3 10.0", 10.8, "D 0.3, s = 10"], ["0.3 100.0", 9.4, "D 0.3, s = 100"]] {
    md += `| ${kk[2]} | ${kk[1]} | ${fmt(mean(tendon_w[kk[0]]), 2)} | ${fmt(mean(tendon_w38[kk[0]]), 2)} |
`;
}
md += "\n" + `The k_t sweep uses the same phase rule. W* maximum (D 0.46, s = 10): k_t = ${fmt(w46.k, 2)}${if w46.interior { ", inside the sweep" } else { ", at the edge of the sweep" }} (thesis 0.6).`;
if w46.k > 0.78 { md += " A stiffer optimum than the thesis's is what a tendon that is slack at the onset gives: a compliant tendon then mostly delays force development instead of storing and returning energy."; }
md += "\n\n";

md += "### Assumptions that affect the numbers\n\n";
md += "- d = 0.08 in both the massless and the mass model (spec section 3); see the diagnosis for the alternative.\n";
md += "- Tendon: the spec's reconstructed curve (toe to strain 0.0294, slope 34 F0 per unit strain, strain 0.049 at F0 for k_t = 1; the thesis's control points are not published); slack length l_ts = l0 (scaled with s). The MTU length is prescribed as (l0 + l_ts) + 0.1 l0 cos 2 pi t: mean at l0 + l_ts and the same end excursion as without tendon (the thesis gives neither the mean nor whether +-10 % refers to l0 or the MTU).\n";
md += "- Tendon phase: the onset is solved by the secant method so that it lies 2.6 % of the cycle before the muscle's length maximum in the steady cycle (parabolic refinement of the 1 ms samples; iterated to 2e-4 cycles, accepted as solved within 2e-3 cycles = 2 ms); the reported phase is that onset relative to the MTU's length maximum.\n";
md += "- Oscillator: Table 2.3 values (c1 = 1.0941, c2 = 0.789365 kg/N, c3 = 1.30615, f_d = 0.859938 Hz) with the spec's scaling (m, k, b ~ s) and D = 0.46 as the thesis states (not re-optimised here); its onset at t = 0.\n";
md += "- Cost models per spec section 8 (seed equations with its corrections), E = H + Wdot and E_abs = H + |Wdot|; MA97 and U10 give E directly (E_abs = E).\n";
md += "- Brake cycles use D = 0.46 (the thesis does not say which D its brake means are for).\n\n";
if !all_steady { md += "**Some cycles did not reach steady state within 60 cycles; see cycles.csv.**\n\n"; }
write_text(`${OUT}/section.md`, md);
print(`ch6: ${rs.len()} cycles in ${fmt(t_main, 1)} s, ${srs.len()} sensitivity in ${fmt(t_sens, 1)} s, ${trs.len()} tendon in ${fmt(t_tendon, 1)} s, ${krs.len()} k_t points in ${fmt(t_kt, 1)} s`);
print(`ch6: sin W* s10 ${fmt(sin10, 3)} s100 ${fmt(sin100, 2)}; osc ${fmt(osc10, 3)} / ${fmt(osc100, 2)}; k_t max (D 0.46, s 10) ${fmt(w46.k, 2)}`);
