//! Chapter 4: rat plantaris in situ work loops with added mass (simulated and measured).
//
// Writes under out_dir()/ch4/: section.md (the report section), the CSVs of every run, the
// work loops and the work vs strain / added mass plots (SVG), key_numbers.csv (what the
// tests assert). Spec section 9, Chapter 4; thesis sections 4.2.5 and 4.3.
//
// Condition (Table 4.1 preset `rat_plantaris`, N = 16 point masses): the moving end follows
// L0 (1 + e cos 2 pi f t) at f = 2 Hz (shortening starts at t = 0); excitation 1 (supramaximal)
// for 40 % of the cycle starting 5 % of the cycle (25 ms) before shortening; d = 0 (active)
// as in Chapters 2-4. Added mass is a percentage of the muscle mass m_m, lumped on point mass
// 9 of 16 (56 % of the length from the fixed end, where the pin was) or spread evenly over
// all 16. Work per cycle is the change of the FMU's cumulative `work` output over a
// steady-state cycle (cycle-to-cycle change below 1e-5).

let Q = quick();
let OUT = "ch4";
// Loaded once here and handed to the workers (every worker shares the unpacked FMU).
let FMU = fmu("dist/mtu.fmu");
let DATA = "data/insitu_work_loops.csv";

// The thesis's strains and added masses; the simulations extend them to +-20 % and 400 %.
let STRAINS = if Q { [0.05, 0.075, 0.1] } else { [0.05, 0.075, 0.1, 0.15, 0.2] };
let MASSES = if Q { [0.0, 0.85, 1.23] } else { [0.0, 0.85, 1.23, 2.0, 4.0] };
let SCALES = [1.0, 25.0];

// ---------------------------------------------------------------------------------------
// helpers

fn pct(a, b) { (a / b - 1.0) * 100.0 }

fn word(ok) { if ok { "match" } else { "**mismatch**" } }

// One comparison row, recorded as a verdict; `t` is the thesis's value, `ok` the verdict.
fn compared(q, t, ours, diff, ok) {
    record_verdict(#{ quantity: q, thesis: t, ours: ours, verdict: word(ok), ok: ok });
    `| ${q} | ${t} | ${ours} | ${diff} | ${word(ok)} |`
}

// A reduction against the thesis's value `key` of data/thesis.toml; spec section 9: it
// matches when it has the thesis's sign and lies within max(2 percentage points, 30 % of the
// thesis value) (rule "reduction").
fn row(q, key, ours, decimals) {
    let t = thesis(key);
    compared(q, fmt(t, decimals), fmt(ours, decimals), fmt(ours - t, decimals), verdict(t, ours, "reduction"))
}

fn mass_label(a) { `${fmt(a * 100.0, 0)} %` }
fn strain_label(e) { `+-${fmt(e * 100.0, 1)} %` }

// One work-loop system: preset rat_plantaris, N = 16, scale s, strain amplitude e, added
// mass a (fraction of m_m), lumped on mass 9 or distributed, excitation amplitude u,
// damping d.
fn ch4_system(mtu, s, e, a, distributed, u, d) {
    let sys = system();
    sys.add("mtu", mtu, #{
        preset: "rat_plantaris", n_masses: 16, scale: s, damping: d,
        added_mass_index: 9, added_mass_distributed: distributed,
        probe_index: 9, metabolics: false
    });
    let l0 = sys.initial("mtu.scaled_optimal_length");
    let m = sys.initial("mtu.muscle_mass");
    sys.set("mtu.added_mass", a * m);
    sys.sine("length", #{ frequency: 2.0, amplitude: e * l0, offset: l0, phase: 0.25 });
    sys.square("u", #{ frequency: 2.0, duty: 0.4, amplitude: u, phase: -0.05 });
    sys.connect("length", "mtu.mtu_length");
    sys.connect("u", "mtu.excitation");
    #{ sys: sys, l0: l0, m: m, f0: sys.initial("mtu.max_isometric_force") }
}

fn ch4_cycle(mtu, p) {
    let b = ch4_system(mtu, p.s, p.e, p.a, p.dist, p.u, p.d);
    let c = steady(b.sys, #{
        period: 0.5, force: "mtu.force", length: "mtu.muscle_length", work: "mtu.work",
        mass: b.m, max_cycles: p.max_cycles, keep_going: true,
        record: ["mtu.probe_acceleration"]
    });
    let acc = c.get("mtu.probe_acceleration");
    let amax = 0.0;
    for x in acc { if x.abs() > amax { amax = x.abs(); } }
    // Rigid-body acceleration amplitude of point mass 9 (9/16 of the end's).
    let a_rigid = p.e * b.l0 * (4.0 * 3.141592653589793) ** 2 * 9.0 / 16.0;
    let f = c.get("mtu.force");
    let l = c.get("mtu.muscle_length");
    let fh = []; for x in f { fh.push(x / b.f0); }
    let eh = []; for x in l { eh.push((x / b.l0 - 1.0) * 100.0); }
    #{
        s: p.s, e: p.e, a: p.a, dist: p.dist, u: p.u, d: p.d,
        ok: c.ok, steady: c.steady, cycles: c.cycles, work: c.work, w_star: c.w_star,
        work_hat: c.work / (b.f0 * b.l0), history: c.work_history,
        ringing: amax / a_rigid, f_hat: fh, strain_pct: eh
    }
}

// ---------------------------------------------------------------------------------------
// active work loops: every scale x strain x (unloaded + added mass x placement)

let points = [];
for s in SCALES {
    for e in STRAINS {
        points.push(#{ s: s, e: e, a: 0.0, dist: false, u: 1.0, d: 0.0, max_cycles: 60 });
        for a in MASSES {
            if a == 0.0 { continue; }
            for dist in [false, true] {
                points.push(#{ s: s, e: e, a: a, dist: dist, u: 1.0, d: 0.0, max_cycles: 60 });
            }
        }
    }
}
let t0 = now_seconds();
let runs = par_map(points, |p| ch4_cycle(FMU, p));
let t_active = now_seconds() - t0;

// Work relative to the unloaded run at the same scale and strain.
fn unloaded(runs, s, e) {
    for r in runs { if r.s == s && r.e == e && r.a == 0.0 { return r.work; } }
    throw `no unloaded run at s = ${s}, strain ${e}`;
}
fn find(runs, s, e, a, dist) {
    for r in runs { if r.s == s && r.e == e && r.a == a && r.dist == dist { return r; } }
    throw `no run at s = ${s}, strain ${e}, mass ${a}, distributed ${dist}`;
}

let all_ok = true;
let not_steady = [];
let t = table(["scale", "strain_amplitude", "added_mass_pct", "placement", "work_J", "w_star_J_per_kg", "work_over_F0L0", "relative_to_unloaded_pct", "cycles", "steady"]);
for r in runs {
    let rel = if r.a == 0.0 { 0.0 } else { pct(r.work, unloaded(runs, r.s, r.e)) };
    if !r.ok { all_ok = false; }
    if !r.steady { not_steady.push(`s = ${r.s}, ${strain_label(r.e)}, ${mass_label(r.a)}`); }
    t.add([r.s, r.e, r.a * 100.0, if r.a == 0.0 { "none" } else if r.dist { "distributed" } else { "lumped (mass 9)" },
           r.work, r.w_star, r.work_hat, rel, r.cycles, r.steady]);
}
write_csv(`${OUT}/active_work_loops.csv`, t);

// Mean over the thesis's three strains of the per-strain relative change (%).
fn mean_change(runs, s, a, dist) {
    let v = [];
    for e in [0.05, 0.075, 0.1] { v.push(pct(find(runs, s, e, a, dist).work, unloaded(runs, s, e))); }
    mean(v)
}
// Work relative to unloaded at strain e minus that at 5 %, mean over 85 and 123 % (points).
fn strain_effect(runs, s, e, dist) {
    let v = [];
    for a in [0.85, 1.23] {
        let r = pct(find(runs, s, e, a, dist).work, unloaded(runs, s, e));
        let r5 = pct(find(runs, s, 0.05, a, dist).work, unloaded(runs, s, 0.05));
        v.push(r - r5);
    }
    mean(v)
}

let s1_max = 0.0;
for r in runs {
    if r.s == 1.0 && r.a > 0.0 {
        let x = pct(r.work, unloaded(runs, 1.0, r.e)).abs();
        if x > s1_max { s1_max = x; }
    }
}
let lump85 = mean_change(runs, 25.0, 0.85, false);
let lump123 = mean_change(runs, 25.0, 1.23, false);
let dist85 = mean_change(runs, 25.0, 0.85, true);
let dist123 = mean_change(runs, 25.0, 1.23, true);
let se75 = strain_effect(runs, 25.0, 0.075, false);
let se10 = strain_effect(runs, 25.0, 0.1, false);
let se75d = strain_effect(runs, 25.0, 0.075, true);
let se10d = strain_effect(runs, 25.0, 0.1, true);

// ---------------------------------------------------------------------------------------
// passive cycles: undamped (rings) and with d = 0.08

let ppoints = [];
for s in SCALES {
    for d in [0.0, 0.08] {
        for a in [0.0, 0.85, 1.23] {
            ppoints.push(#{ s: s, e: 0.1, a: a, dist: false, u: 0.0, d: d, max_cycles: 12 });
        }
    }
}
let t0 = now_seconds();
let pruns = par_map(ppoints, |p| ch4_cycle(FMU, p));
let t_passive = now_seconds() - t0;
let pt = table(["scale", "damping", "added_mass_pct", "steady", "cycles", "work_last_cycle_J", "work_over_F0L0", "work_min_over_cycles_J", "work_max_over_cycles_J", "probe9_peak_accel_over_rigid"]);
for r in pruns {
    pt.add([r.s, r.d, r.a * 100.0, r.steady, r.cycles, r.work, r.work_hat, amin(r.history), amax(r.history), r.ringing]);
}
write_csv(`${OUT}/passive_work_loops.csv`, pt);
fn pfind(pruns, s, d, a) {
    for r in pruns { if r.s == s && r.d == d && r.a == a { return r; } }
    throw "no passive run";
}

// ---------------------------------------------------------------------------------------
// the measured data (Table 4.2) and the section 4.2.4 statistics

let stats = ch4_statistics(DATA);
let pairs = ch4_pairwise(DATA);
fn pair(pairs, model, a, b) {
    for p in pairs { if p.model == model && p.a == a && p.b == b { return p; } }
    throw `no pairwise comparison ${model} ${a} vs ${b}`;
}
let meas85 = pair(pairs, "active_absolute", "0", "85");
let meas123 = pair(pairs, "active_absolute", "0", "123");
let meas_s75 = pair(pairs, "active_relative", "5", "7.5");
let meas_s10 = pair(pairs, "active_relative", "5", "10");
let stats_all = true;
let st = table(["model", "quantity", "source", "thesis", "decimals", "ours", "matches"]);
for r in stats {
    st.add([r.model, r.quantity, r.source, r.thesis, r.decimals, r.ours, r.matches]);
    if !r.matches { stats_all = false; }
}
write_csv(`${OUT}/statistics.csv`, st);

// Raw means of the measured work relative to unloaded (same rat and strain), per mass.
let data = read_csv(DATA);
fn measured_relative(data, cond, mass) {
    let v = [];
    for r in data {
        if r.force_condition == cond && r.added_mass_pct == mass {
            for q in data {
                if q.force_condition == cond && q.added_mass_pct == 0.0 && q.rat == r.rat && q.strain_amplitude == r.strain_amplitude {
                    v.push(pct(r.mean_work, q.mean_work));
                }
            }
        }
    }
    mean(v)
}
let raw85 = measured_relative(data, "active", 85.0);
let raw123 = measured_relative(data, "active", 123.0);

// ---------------------------------------------------------------------------------------
// plots

// Work loops (force / F0 against strain) at s = 25, unloaded, per strain; and passive.
let series = [];
for e in STRAINS {
    let r = find(runs, 25.0, e, 0.0, false);
    series.push(#{ name: `active ${strain_label(e)}`, x: r.strain_pct, y: r.f_hat });
}
let pd = pfind(pruns, 25.0, 0.08, 0.0);
series.push(#{ name: "passive +-10 %, d = 0.08", x: pd.strain_pct, y: pd.f_hat });
plot(`${OUT}/work_loops.svg`, #{
    title: "Rat plantaris work loops, s = 25, unloaded (2 Hz, duty 0.4, onset -5 %)",
    x_label: "muscle strain (% of L0)", y_label: "force / F0", series: series
});
let pu = pfind(pruns, 25.0, 0.0, 0.0);
plot(`${OUT}/passive_ringing.svg`, #{
    title: "Passive cycle without damping (s = 25, +-10 %): the point masses ring",
    x_label: "muscle strain (% of L0)", y_label: "force / F0",
    series: [#{ name: "d = 0 (last of 12 cycles)", x: pu.strain_pct, y: pu.f_hat },
             #{ name: "d = 0.08 (steady)", x: pd.strain_pct, y: pd.f_hat }]
});

// Work relative to unloaded against strain, per added mass (s = 25).
for placement in [["lumped", false], ["distributed", true]] {
    let ss = [];
    for a in MASSES {
        if a == 0.0 { continue; }
        let xs = []; let ys = [];
        for e in STRAINS {
            xs.push(e * 100.0);
            ys.push(pct(find(runs, 25.0, e, a, placement[1]).work, unloaded(runs, 25.0, e)));
        }
        ss.push(#{ name: `${mass_label(a)} added`, x: xs, y: ys, points: true });
    }
    plot(`${OUT}/work_vs_strain_${placement[0]}.svg`, #{
        title: `Work relative to unloaded vs strain, s = 25, added mass ${placement[0]}`,
        x_label: "strain amplitude (% of L0)", y_label: "work change vs unloaded (%)", series: ss
    });
}
// Work relative to unloaded against added mass, per strain, lumped and distributed (s = 25),
// with the measured means (Table 4.2, model-based change from the mixed model).
let ss = [];
for e in STRAINS {
    for placement in [["lumped", false], ["distributed", true]] {
        let xs = [0.0]; let ys = [0.0];
        for a in MASSES {
            if a == 0.0 { continue; }
            xs.push(a * 100.0);
            ys.push(pct(find(runs, 25.0, e, a, placement[1]).work, unloaded(runs, 25.0, e)));
        }
        ss.push(#{ name: `${strain_label(e)} ${placement[0]}`, x: xs, y: ys, points: true });
    }
}
ss.push(#{ name: "measured (mixed model, mean over strains)", x: [0.0, 85.0, 123.0], y: [0.0, meas85.percent, meas123.percent], points: true });
plot(`${OUT}/work_vs_added_mass.svg`, #{
    title: "Work relative to unloaded vs added mass, s = 25 (simulated) and in situ (measured)",
    x_label: "added mass (% of muscle mass)", y_label: "work change vs unloaded (%)", series: ss
});

// ---------------------------------------------------------------------------------------
// key numbers (asserted by crates/musclesim/tests/scenarios_ch4.rs)

let k = table(["key", "value"]);
k.add(["s1_max_abs_mass_effect_pct", s1_max]);
k.add(["s25_lumped_85_pct", lump85]);
k.add(["s25_lumped_123_pct", lump123]);
k.add(["s25_distributed_85_pct", dist85]);
k.add(["s25_distributed_123_pct", dist123]);
k.add(["s25_lumped_strain_7_5_vs_5_pts", se75]);
k.add(["s25_lumped_strain_10_vs_5_pts", se10]);
k.add(["passive_undamped_s25_steady", if pu.steady { 1 } else { 0 }]);
k.add(["passive_undamped_s25_ringing", pu.ringing]);
k.add(["passive_damped_s25_steady", if pd.steady { 1 } else { 0 }]);
k.add(["passive_damped_s25_work_over_F0L0", pd.work_hat]);
k.add(["all_active_runs_ok", if all_ok { 1 } else { 0 }]);
k.add(["active_runs_not_steady", not_steady.len()]);
k.add(["statistics_all_match", if stats_all { 1 } else { 0 }]);
for r in stats { k.add([`stat ${r.model}: ${r.quantity}`, r.ours]); }
write_csv(`${OUT}/key_numbers.csv`, k);

// ---------------------------------------------------------------------------------------
// the report section

let md = "## Chapter 4: rat plantaris work loops with added mass\n\n";
md += "Preset `rat_plantaris` (Table 4.1: m_m = 5.71e-4 kg, L0 = 4.03e-2 m, F0 = 4.89 N, tau_act = 0.033 s, beta = 0.6, v0 = 5 1/s), N = 16 point masses, ";
md += "moving end `L0 (1 + e cos 2 pi f t)` at f = 2 Hz through `dist/mtu.fmu` (`mtu_length` driven by the master's sine source with exact derivatives), ";
md += "excitation 1 for 40 % of the cycle from 5 % (25 ms) before shortening, d = 0 for active cycles. ";
md += `Added mass lumped on point mass 9 of 16 (56 % of the length) or spread over all 16. Strains ${STRAINS.map(|e| strain_label(e))}, added masses ${MASSES.map(|a| mass_label(a))}`;
md += if Q { " (quick variant: the thesis's conditions only).\n\n" } else { " (the thesis's conditions extended to +-20 % and 400 %).\n\n" };
md += "Every work value is the change of the FMU's cumulative `work` output over one steady-state cycle (work per cycle changing by less than 1e-5 from the previous cycle).\n\n";

md += "### Comparison with the thesis (simulations and the measured data's statistics)\n\n";
md += "| quantity | thesis | ours | difference | verdict |\n|---|---|---|---|---|\n";
md += compared("s = 1: largest mass effect on work, any strain and added mass (%)", "< 1", sci(s1_max, 2), "-", s1_max < 1.0) + "\n";
md += row("s = 25, lumped on mass 9: 85 % added mass, mean work change (%)", "ch4.lumped_85", lump85, 2) + "\n";
md += row("s = 25, lumped on mass 9: 123 % added mass, mean work change (%)", "ch4.lumped_123", lump123, 2) + "\n";
md += row("s = 25, distributed: 85 % added mass, mean work change (%)", "ch4.distributed_85", dist85, 2) + "\n";
md += row("s = 25, distributed: 123 % added mass, mean work change (%)", "ch4.distributed_123", dist123, 2) + "\n";
md += row("s = 25, lumped: work relative to unloaded, 7.5 % vs 5 % strain (points)", "ch4.strain_7_5_vs_5", se75, 2) + "\n";
md += row("s = 25, lumped: work relative to unloaded, 10 % vs 5 % strain (points)", "ch4.strain_10_vs_5", se10, 2) + "\n";
md += compared("passive cycles without damping ring (no steady state)", "yes",
               `${if pu.steady { "no" } else { "yes" }}: s = 25, d = 0: no steady state in ${pu.cycles} cycles, work per cycle ${sci(amin(pu.history), 2)} .. ${sci(amax(pu.history), 2)} J, point mass 9 peaks at ${fmt(pu.ringing, 0)}x its rigid-body acceleration (s = 1: ${fmt(pfind(pruns, 1.0, 0.0, 0.0).ringing, 1)}x); with d = 0.08 steady in ${pd.cycles} cycles`,
               "-", !pu.steady && pd.steady) + "\n";
for r in stats {
    let d = r.decimals;
    md += compared(`measured data (Table 4.2), ${r.model}: ${r.quantity} (${r.source})`, fmt(r.thesis, d),
                   `${fmt(r.ours, d)} (${fmt(r.ours, d + 3)})`, fmt(r.ours - r.thesis, d + 1), r.matches) + "\n";
}
md += "\n";
md += "Mean work change = mean over the thesis's three strains (+-5, 7.5, 10 %) of the change relative to the unloaded run at the same strain. The strain effect is the mean over 85 and 123 % added mass of (work relative to unloaded at the strain) minus (the same at 5 %), in percentage points. ";
md += "Tolerance (spec section 9): same sign and within max(2 points, 30 % of the thesis value).\n\n";

// Full grid table at s = 25.
md += "Work relative to unloaded (%) at s = 25, lumped on mass 9 / distributed:\n\n";
let hdr = "| strain |"; let sep = "|---|";
for a in MASSES { if a == 0.0 { continue; } hdr += ` ${mass_label(a)} |`; sep += "---|"; }
md += hdr + "\n" + sep + "\n";
for e in STRAINS {
    let line = `| ${strain_label(e)} |`;
    for a in MASSES {
        if a == 0.0 { continue; }
        line += ` ${fmt(pct(find(runs, 25.0, e, a, false).work, unloaded(runs, 25.0, e)), 2)} / ${fmt(pct(find(runs, 25.0, e, a, true).work, unloaded(runs, 25.0, e)), 2)} |`;
    }
    md += line + "\n";
}
md += "\n";
if !Q {
    let l20 = pct(find(runs, 25.0, 0.2, 1.23, false).work, unloaded(runs, 25.0, 0.2));
    let d20 = pct(find(runs, 25.0, 0.2, 1.23, true).work, unloaded(runs, 25.0, 0.2));
    let lumped_larger = true;
    for e in [0.15, 0.2] { for a in MASSES { if a > 0.0 {
        if pct(find(runs, 25.0, e, a, false).work, unloaded(runs, 25.0, e)) > pct(find(runs, 25.0, e, a, true).work, unloaded(runs, 25.0, e)) { lumped_larger = false; }
    }}}
    let l10 = pct(find(runs, 25.0, 0.1, 1.23, false).work, unloaded(runs, 25.0, 0.1));
    let d10 = pct(find(runs, 25.0, 0.1, 1.23, true).work, unloaded(runs, 25.0, 0.1));
    if lumped_larger {
        md += `At +-20 % strain the thesis found the distributed reduction larger than the lumped one; we find the lumped one larger at +-15 and +-20 % for every added mass (123 %, +-20 %: lumped ${fmt(l20, 1)} %, distributed ${fmt(d20, 1)} %). **Not reproduced, not explained.** If the thesis's "20 %" meant the total shortening strain of the +-10 % condition, the statement fails as well (lumped ${fmt(l10, 2)} %, distributed ${fmt(d10, 2)} % at 123 %). The thesis gives no numbers there, so the size of its reversal cannot be checked.

`;
    } else {
        md += `At +-20 % strain the thesis found the distributed reduction larger than the lumped one; 123 %, +-20 %: lumped ${fmt(l20, 1)} %, distributed ${fmt(d20, 1)} % (see the table for every mass).

`;
    }
}
md += "Plots: [work loops](ch4/work_loops.svg), [work vs strain, lumped](ch4/work_vs_strain_lumped.svg), [work vs strain, distributed](ch4/work_vs_strain_distributed.svg), [work vs added mass](ch4/work_vs_added_mass.svg), [undamped passive cycle](ch4/passive_ringing.svg).\n\n";

md += "### Simulated vs measured (in situ, Table 4.2)\n\n";
md += "| effect | measured (mixed model) | measured (raw mean of per-rat ratios) | simulated s = 1 | simulated s = 25 lumped | simulated s = 25 distributed |\n|---|---|---|---|---|---|\n";
md += `| 85 % added mass: work change (%) | ${fmt(meas85.percent, 1)} +- ${fmt(meas85.percent_se, 1)} | ${fmt(raw85, 1)} | ${sci(mean_change(runs, 1.0, 0.85, false), 1)} | ${fmt(lump85, 2)} | ${fmt(dist85, 2)} |
`;
md += `| 123 % added mass: work change (%) | ${fmt(meas123.percent, 1)} +- ${fmt(meas123.percent_se, 1)} | ${fmt(raw123, 1)} | ${sci(mean_change(runs, 1.0, 1.23, false), 1)} | ${fmt(lump123, 2)} | ${fmt(dist123, 2)} |
`;
md += `| relative work, 7.5 % vs 5 % strain | ${fmt(meas_s75.percent, 1)} % +- ${fmt(meas_s75.percent_se, 1)} (of the 5 % level) | - | - | ${fmt(se75, 2)} points | ${fmt(se75d, 2)} points |
`;
md += `| relative work, 10 % vs 5 % strain | ${fmt(meas_s10.percent, 1)} % +- ${fmt(meas_s10.percent_se, 1)} (of the 5 % level) | - | - | ${fmt(se10, 2)} points | ${fmt(se10d, 2)} points |

`;
md += "The model reproduces the direction of every measured effect (less work with more added mass, more so at larger strain) but, as the thesis also found, not its size: at the muscle's real size (s = 1) the simulated effect is below 1e-3 %, more than three orders of magnitude below the measured -4.5 %. ";
md += "The thesis therefore amplified the inertia by scaling the model 25x (mass relative to force grows with s); even then the simulated effects are 2-5x smaller than measured. ";
md += "Diagnosis (thesis 4.4.1, not a fit): the 1D chain only accelerates mass along the line of action, while the pin, the movement arm and the bulging pennate muscle also move transversely; and the pin may restrict shape change and fibre rotation. A 1D model with the real mass cannot produce a -4.5 % effect at 2 Hz and +-5-10 %: the inertial force of the whole muscle at this acceleration is m_m (2 pi f)^2 e L0 = ";
md += `${sci(5.71e-4 * (4.0 * 3.141592653589793) ** 2 * 0.1 * 0.0403, 2)} N at 10 % strain, ${sci(5.71e-4 * (4.0 * 3.141592653589793) ** 2 * 0.1 * 0.0403 / 4.89 * 100.0, 2)} % of F0.

`;
let praw85 = measured_relative(data, "passive", 85.0);
let praw123 = measured_relative(data, "passive", 123.0);
let pm85 = pair(pairs, "passive_absolute", "0", "85");
let pm123 = pair(pairs, "passive_absolute", "0", "123");
md += `Passive cycles (+-10 %): with d = 0.08 the work per cycle is ${sci(pd.work_hat, 3)} F0 L0 at s = 25 and ${sci(pfind(pruns, 1.0, 0.08, 0.0).work_hat, 3)} F0 L0 at s = 1, negative as measured (the damper dissipates). Added mass (lumped) changes it by ${sci(pct(pfind(pruns, 1.0, 0.08, 0.85).work, pfind(pruns, 1.0, 0.08, 0.0).work), 1)} % / ${sci(pct(pfind(pruns, 1.0, 0.08, 1.23).work, pfind(pruns, 1.0, 0.08, 0.0).work), 1)} % (85 / 123 %) at s = 1 but by ${fmt(pct(pfind(pruns, 25.0, 0.08, 0.85).work, pd.work), 1)} % / ${fmt(pct(pfind(pruns, 25.0, 0.08, 1.23).work, pd.work), 1)} % at s = 25 (positive = more negative work: the masses, held only by the weak passive and damping forces, move relative to each other and the damper dissipates more). Measured (passive work normalised by the passive force at L0; same sign convention): ${fmt(pm85.percent, 1)} +- ${fmt(pm85.percent_se, 1)} % and ${fmt(pm123.percent, 1)} +- ${fmt(pm123.percent_se, 1)} % (mixed model; raw per-rat ratios ${fmt(praw85, 1)} and ${fmt(praw123, 1)} %), not significant (p = 0.078). The real-size model (s = 1) predicts no passive effect; the amplified s = 25 model predicts the measured direction but a 10-50x larger size, so s = 25 amplifies passive effects far more than active ones (passive forces are tiny, so the inertial load is relatively much larger).

`;

md += "### Statistics of section 4.2.4, re-derived from Table 4.2\n\n";
md += "Random-intercept linear mixed model (subject = rat), mass and strain categorical fixed effects, maximum likelihood by the exact profile likelihood in sigma_b^2/sigma^2 (`musclestats`, see `docs/statistics.md`); main effects by Wald chi-square, pairwise by Wald z with Holm's adjustment. A number matches when ours rounds to the reported value at the reported precision; the results are the \"measured data\" rows of the first table.\n\n";


md += "### Assumptions that affect the numbers\n\n";
md += "- Table 4.1 gives m_m and F0; the preset's geometry (A = m_m / (rho L0), sigma0 = F0 / A, aspect ratio 9.77) reproduces both exactly. Scaling to s = 25 scales L0 by s, F0 by s^2 and m_m by s^3 (spec section 4); added mass is the same fraction of the scaled m_m.\n";
md += "- The pin's position is taken as point mass 9 of 16 (56 % of the length from the fixed end; thesis: \"9th point mass\").\n";
md += "- The thesis's \"mean work change across the three strains\" is read as the mean of the per-strain relative changes; the strain effect as the difference of relative work between strains in percentage points (the thesis gives no formula).\n";
md += "- d = 0 for active cycles (Chapters 2-4). Passive cycles use d = 0.08 (the Chapter 6 value) because without damping they have no steady state (thesis 4.4.3, reproduced above).\n";
md += "- The excitation is a square wave of amplitude 1 into Zajac activation dynamics (tau_act = 33 ms, beta = 0.6), not a pulse train.\n\n";
if not_steady.len() > 0 {
    md += `**Runs that did not reach steady state in 60 cycles:** ${not_steady}.

`;
}
write_text(`${OUT}/section.md`, md);
print(`ch4: ${runs.len()} active runs in ${fmt(t_active, 1)} s + ${pruns.len()} passive runs in ${fmt(t_passive, 1)} s; s = 25 lumped ${fmt(lump85, 2)} / ${fmt(lump123, 2)} %, distributed ${fmt(dist85, 2)} / ${fmt(dist123, 2)} %`);
