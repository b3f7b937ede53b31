//! A 100-simulation sweep through the scenario engine: wall time, share of time inside
//! `fmi2DoStep`, and use of both cores.
//!
//! `cargo xtask dist && cargo bench -p musclesim --bench sweep [-- N_MASSES [RUNS]]`
//!
//! The sweep is the Chapter 3 duty-cycle search: the control condition (fast fibres,
//! f = 1 Hz, u_max = 1) with the mass-enhanced muscle FMU (default N = 16) driving the
//! oscillator FMU, Gauss-Seidel at 1 ms, each run to steady state, 100 duty cycles in
//! [0.3, 0.7], run by `par_map` on 2 workers and then on 1.

use std::path::PathBuf;
use std::time::Instant;

use musclesim::script::{run_source, ScriptOptions};

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let n_masses: u32 = args.first().and_then(|a| a.parse().ok()).unwrap_or(16);
    let runs: u32 = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(100);
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    if !root.join("dist/mtu.fmu").is_file() {
        eprintln!("dist/mtu.fmu is missing: run `cargo xtask dist` first");
        std::process::exit(1);
    }
    let script = format!(
        r#"
let mtu = fmu("dist/mtu.fmu");
let osc = fmu("dist/oscillator.fmu");
let duties = linspace(0.3, 0.7, {runs});
let res = par_map(duties, |d| {{
    let s = muscle_oscillator(mtu, osc, #{{ n_masses: {n_masses}, duty: d }});
    let c = steady(s, #{{ force: "mtu.force", length: "osc.position", work: "mtu.work", mass: 1.0 }});
    [d, c.p_star, c.cycles, c.stats.do_step_seconds, c.stats.wall_seconds, c.stats.macro_steps]
}});
let t = table(["duty", "p_star_per_kg_mass_1", "cycles", "do_step_s", "run_wall_s", "macro_steps"]);
for r in res {{ t.add(r); }}
write_csv("sweep.csv", t);
"#
    );
    let out = std::env::temp_dir().join(format!("musclesim-bench-{}", std::process::id()));
    let mut rows_by_jobs = Vec::new();
    for jobs in [2usize, 1] {
        let opts = ScriptOptions {
            out_dir: out.join(format!("jobs{jobs}")),
            base_dir: root.clone(),
            jobs,
            ..ScriptOptions::default()
        };
        let cpu0 = cpu_seconds();
        let t = Instant::now();
        if let Err(e) = run_source("bench-sweep.rhai", &script, &opts) {
            eprintln!("{e}");
            std::process::exit(1);
        }
        let wall = t.elapsed().as_secs_f64();
        let cpu = cpu_seconds() - cpu0;
        let csv = std::fs::read_to_string(opts.out_dir.join("sweep.csv")).unwrap_or_default();
        let (mut dostep, mut runwall, mut steps, mut cycles) = (0.0, 0.0, 0.0, 0.0);
        for line in csv.lines().skip(1) {
            let v: Vec<f64> = line.split(',').filter_map(|x| x.parse().ok()).collect();
            if v.len() == 6 {
                cycles += v[2];
                dostep += v[3];
                runwall += v[4];
                steps += v[5];
            }
        }
        println!(
            "jobs {jobs}: {runs} simulations (N = {n_masses}), wall {wall:.2} s, process CPU {cpu:.2} s \
             ({:.0} % of {jobs} core(s)), cycles {cycles}, macro steps {steps}, \
             inside DoStep {dostep:.2} s = {:.1} % of the simulations' own time, {:.1} % of the core time",
            100.0 * cpu / (wall * jobs as f64),
            100.0 * dostep / runwall,
            100.0 * dostep / (wall * jobs as f64),
        );
        rows_by_jobs.push((jobs, wall));
    }
    if let [(_, w2), (_, w1)] = rows_by_jobs[..] {
        println!("speed-up 1 -> 2 workers: {:.2}x", w1 / w2);
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// User + system CPU seconds of this process (Linux /proc/self/stat), 0 elsewhere.
fn cpu_seconds() -> f64 {
    let Ok(s) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    let Some(rest) = s.rsplit(')').next() else {
        return 0.0;
    };
    let f: Vec<&str> = rest.split_whitespace().collect();
    let tick = 100.0; // USER_HZ on Linux
    let ut: f64 = f.get(11).and_then(|x| x.parse().ok()).unwrap_or(0.0);
    let st: f64 = f.get(12).and_then(|x| x.parse().ok()).unwrap_or(0.0);
    (ut + st) / tick
}
