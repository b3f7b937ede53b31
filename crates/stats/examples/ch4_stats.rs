//! Chapter 4 statistics (thesis section 4.2.4) re-derived from Table 4.2.
//!
//! ```sh
//! cargo run -p musclestats --example ch4_stats -- [--data FILE] [--json FILE] [--csv FILE]
//! ```
//!
//! Prints a Markdown table `quantity | thesis | ours` and the four fitted models; `--json`
//! writes the full report (every model, coefficient, test and comparison row), `--csv` the
//! comparison table.

use musclestats::chapter4::{analyse, Chapter4Report};
use musclestats::data::{default_data_path, load_csv};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

struct Args {
    data: PathBuf,
    json: Option<PathBuf>,
    csv: Option<PathBuf>,
}

fn parse_args() -> Result<Args, String> {
    let mut args = Args {
        data: default_data_path(),
        json: None,
        csv: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        let mut value = || {
            it.next()
                .map(PathBuf::from)
                .ok_or(format!("{a} needs a file name"))
        };
        match a.as_str() {
            "--data" => args.data = value()?,
            "--json" => args.json = Some(value()?),
            "--csv" => args.csv = Some(value()?),
            "-h" | "--help" => {
                return Err("usage: ch4_stats [--data FILE] [--json FILE] [--csv FILE]".to_string());
            }
            other => return Err(format!("unknown argument `{other}`")),
        }
    }
    Ok(args)
}

fn markdown(report: &Chapter4Report) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "| model | quantity | thesis | ours | matches |");
    let _ = writeln!(s, "|---|---|---|---|---|");
    for r in &report.comparison {
        let d = r.decimals as usize;
        let _ = writeln!(
            s,
            "| {} | {} | {:.d$} | {:.d$} ({:.6}) | {} |",
            r.model,
            r.quantity,
            r.thesis,
            r.ours,
            r.ours,
            if r.matches { "yes" } else { "NO" }
        );
    }
    for m in &report.models {
        let _ = writeln!(
            s,
            "\n### {} ({}; n = {}, {} rats)\n",
            m.key, m.description, m.n_obs, m.n_subjects
        );
        let _ = writeln!(
            s,
            "log-likelihood {:.4}, AIC {:.4}, sigma^2 = {:.6e}, sigma_b^2 = {:.6e}, ratio = {:.4}{}, profile gradient {:.1e}\n",
            m.loglik,
            m.aic,
            m.sigma2,
            m.sigma2_subject,
            m.variance_ratio,
            if m.at_boundary { " (boundary)" } else { "" },
            m.profile_gradient
        );
        let _ = writeln!(
            s,
            "| coefficient | estimate | SE | z | p |\n|---|---|---|---|---|"
        );
        for c in &m.coefficients {
            let _ = writeln!(
                s,
                "| {} | {:.6e} | {:.6e} | {:.3} | {:.4} |",
                c.name, c.estimate, c.std_error, c.z, c.p_value
            );
        }
        let _ = writeln!(s, "\n| main effect | Wald chi2 | df | p (Wald) | LR | p (LR) |\n|---|---|---|---|---|---|");
        for e in &m.main_effects {
            let _ = writeln!(
                s,
                "| {} | {:.4} | {} | {:.4} | {:.4} | {:.4} |",
                e.term, e.wald.statistic, e.wald.df, e.wald.p_value, e.lrt.statistic, e.lrt.p_value
            );
        }
        let _ = writeln!(
            s,
            "\n| comparison | estimate | SE | z | p raw | p Holm | change (%) |\n|---|---|---|---|---|---|---|"
        );
        for p in &m.pairwise {
            let c = &p.comparison;
            let _ = writeln!(
                s,
                "| {} {} - {} | {:.6e} | {:.6e} | {:.3} | {:.4} | {:.4} | {:.2} +- {:.2} |",
                c.term,
                c.level_b,
                c.level_a,
                c.test.estimate,
                c.test.std_error,
                c.test.z,
                c.test.p_value,
                c.p_holm,
                p.percent,
                p.percent_se
            );
        }
    }
    s
}

fn csv(report: &Chapter4Report) -> String {
    let mut s = String::from("model,quantity,source,thesis,decimals,ours,matches\n");
    for r in &report.comparison {
        let _ = writeln!(
            s,
            "{},\"{}\",{},{},{},{:.12e},{}",
            r.model, r.quantity, r.source, r.thesis, r.decimals, r.ours, r.matches
        );
    }
    s
}

/// Writes `text` to `path`, creating missing parent directories.
fn write(path: &std::path::Path, text: &str) -> Result<(), String> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

fn run() -> Result<(), String> {
    let args = parse_args()?;
    let records = load_csv(&args.data).map_err(|e| e.to_string())?;
    let report = analyse(&records).map_err(|e| e.to_string())?;
    println!(
        "## Chapter 4 statistics (section 4.2.4), data {}\n",
        args.data.display()
    );
    print!("{}", markdown(&report));
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
        write(path, &text)?;
    }
    if let Some(path) = &args.csv {
        std::fs::write(path, csv(&report))
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        eprintln!("wrote {}", path.display());
    }
    let missed = report.comparison.iter().filter(|r| !r.matches).count();
    println!(
        "\n{} of {} reported numbers reproduced",
        report.comparison.len() - missed,
        report.comparison.len()
    );
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("ch4_stats: {e}");
            ExitCode::FAILURE
        }
    }
}
