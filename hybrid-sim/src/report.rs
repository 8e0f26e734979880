//! Writing an experiment's results: the files of `hybrid-sim compare` (per-run CSV and
//! figure, PD-vs-fuzzy overlays, `metrics.csv`, `metrics.md`) and of `hybrid-sim tune`
//! (`summary.md`, the held-out `runs.csv`, the tuned scenario file). The compare tables
//! are formatted by [`crate::compare`], the sweep statistics by [`crate::sweep`], the
//! figures drawn by [`crate::plot`].

use std::fmt::Write as _;
use std::path::Path;

use thiserror::Error;

use crate::compare::{metrics_csv, metrics_markdown, sig_digits, RunResult};
use crate::output::{write_trace_csv_file, OutputError};
use crate::plot::{self, Curve, PlotError};
use crate::scenario::{with_fuzzy_factors, FuzzySection, Scenario, ScenarioError};
use crate::sim::RunStatus;
use crate::sweep::{runs_csv, summary_markdown, FuzzyOverride};
use crate::tune::{HeldOut, TuneConfig, TuneResult, PENALTY};

/// Errors writing a report.
#[derive(Debug, Error)]
pub enum ReportError {
    /// A CSV or text file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// The tuned scenario file could not be made from the base scenario's text.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
}

/// Legend label of a run: the controller, and where the run stopped early.
pub fn curve_label(r: &RunResult) -> String {
    let name = r.controller.title();
    match &r.outcome.status {
        RunStatus::Completed => name.to_string(),
        RunStatus::Diverged { t, .. } => format!("{name}, diverged at {t:.2} s"),
        RunStatus::ControllerFailed { t, .. } => format!("{name}, failed at {t:.2} s"),
    }
}

fn write_text(path: &Path, text: &str) -> Result<(), OutputError> {
    std::fs::write(path, text).map_err(|source| OutputError::Io {
        path: path.display().to_string(),
        source,
    })
}

/// Writes the files of `hybrid-sim compare` into `out` (which must exist): for each run
/// `<stem>.csv`, `<stem>.png`, `<stem>.svg`; for each scenario × force profile with more
/// than one controller the overlay `compare_<scenario>_<force>.{png,svg}`; and the metrics
/// table as `metrics.csv` (6 significant digits) and `metrics.md` (4). Returns the
/// Markdown table. File names come from the runs' (sanitised) scenario names.
pub fn write_compare(results: &[RunResult], out: &Path) -> Result<String, ReportError> {
    for r in results {
        write_trace_csv_file(&r.trace, &out.join(format!("{}.csv", r.stem())))?;
        let title = format!(
            "{} scenario, {}, {} controller",
            r.scenario,
            r.force.title(),
            r.controller.title()
        );
        let label = curve_label(r);
        let curve = [Curve {
            label: &label,
            trace: &r.trace,
        }];
        plot::write_figure(
            &title,
            &curve,
            r.f_final,
            &out.join(format!("{}.png", r.stem())),
            &out.join(format!("{}.svg", r.stem())),
        )?;
    }
    for group in results.chunk_by(|a, b| a.scenario == b.scenario && a.force == b.force) {
        if group.len() < 2 {
            continue;
        }
        let labels: Vec<String> = group.iter().map(curve_label).collect();
        let curves: Vec<Curve<'_>> = group
            .iter()
            .zip(&labels)
            .map(|(r, label)| Curve { label, trace: &r.trace })
            .collect();
        let names: Vec<&str> = group.iter().map(|r| r.controller.title()).collect();
        let (scenario, force) = (&group[0].scenario, group[0].force);
        let title = format!("{scenario} scenario, {}: {}", force.title(), names.join(" vs "));
        let base = format!("compare_{scenario}_{}", force.label());
        plot::write_figure(
            &title,
            &curves,
            group[0].f_final,
            &out.join(format!("{base}.png")),
            &out.join(format!("{base}.svg")),
        )?;
    }
    let md = metrics_markdown(results, 4);
    write_text(&out.join("metrics.csv"), &metrics_csv(results, 6))?;
    write_text(&out.join("metrics.md"), &md)?;
    Ok(md)
}

/// `q` as a percentile label: `95` for 0.95.
fn percentile(q: f64) -> String {
    let p = 100.0 * q;
    if (p - p.round()).abs() < 1e-9 {
        format!("{}", p.round())
    } else {
        format!("{p}")
    }
}

/// A cost for a table: `∞` for an infinite one.
fn fmt_cost(v: f64, sig: usize) -> String {
    if v == f64::INFINITY {
        "∞".into()
    } else {
        sig_digits(v, sig)
    }
}

fn profiles(cfg: &TuneConfig) -> String {
    cfg.forces.iter().map(|f| f.label()).collect::<Vec<_>>().join(", ")
}

fn factor_cells(f: &FuzzySection, sig: usize) -> String {
    [f.g_ep, f.g_dep, f.g_up, f.g_ef, f.g_def, f.g_uf]
        .map(|v| sig_digits(v, sig))
        .join(" | ")
}

/// The held-out part of `hybrid-sim tune`'s summary: each controller's cost on the test
/// draws, then the sweep's statistics of the test runs ([`summary_markdown`], headings one
/// level down). It depends only on the base scenario, `cfg`'s test set and cost, and the
/// tuned factors, so it can be recomputed from a tuned scenario file.
pub fn held_out_markdown(base: &Scenario, cfg: &TuneConfig, held: &HeldOut, sig: usize) -> String {
    let mut s = String::new();
    let last = cfg.train_draws + cfg.test_draws - 1;
    let _ = writeln!(
        s,
        "## Held-out draws\n\n{} draws never seen by the optimiser (indices {} to {last} of seed {}), each with the force profile(s) {}. \
         Cost of each controller over its runs (p{} of the run costs, ∞ = more than {} % of its runs did not complete):\n",
        cfg.test_draws,
        cfg.train_draws,
        cfg.seed,
        profiles(cfg),
        percentile(cfg.quantile),
        percentile(1.0 - cfg.quantile),
    );
    let _ = writeln!(s, "| controller | cost |\n| --- | --- |");
    for (c, cost) in &held.costs {
        let _ = writeln!(s, "| {} | {} |", c.label(), fmt_cost(cost.stated, sig));
    }
    s.push('\n');
    let summary = summary_markdown(base, &held.sweep, &held.runs, sig);
    for line in summary.lines().skip_while(|l| l.starts_with("# ") || l.is_empty()) {
        if line.starts_with("## ") {
            s.push('#');
        }
        s.push_str(line);
        s.push('\n');
    }
    s
}

/// The line of `summary.md` naming the chosen reading and factors.
pub fn chosen_line(best: &FuzzyOverride, sig: usize) -> String {
    let f = &best.factors;
    format!(
        "Chosen (lowest penalised training cost): reading `{}` (`controller.fuzzy_force_inv_ke = {}`), \
         g_ep = {}, g_dep = {}, g_up = {}, g_ef = {}, g_def = {}, g_uf = {}.",
        if best.inv_ke { "printed" } else { "no_inv_ke" },
        best.inv_ke,
        sig_digits(f.g_ep, sig),
        sig_digits(f.g_dep, sig),
        sig_digits(f.g_up, sig),
        sig_digits(f.g_ef, sig),
        sig_digits(f.g_def, sig),
        sig_digits(f.g_uf, sig),
    )
}

/// `summary.md` of `hybrid-sim tune`: the cost and optimiser, the training costs of the
/// base and tuned factors per reading, the chosen factors, and [`held_out_markdown`].
pub fn tune_markdown(base: &Scenario, cfg: &TuneConfig, r: &TuneResult, sig: usize) -> String {
    let mut s = String::new();
    let w = &cfg.weights;
    let _ = writeln!(s, "# Tuning summary\n");
    let _ = writeln!(
        s,
        "The six `[fuzzy]` scaling factors of base scenario `{}` ({} s simulated) tuned on {} training draws \
         (indices 0 to {} of seed {}), each with the force profile(s) {}.\n",
        base.name,
        sig_digits(base.sim.t_end, sig),
        cfg.train_draws,
        cfg.train_draws - 1,
        cfg.seed,
        profiles(cfg),
    );
    let _ = writeln!(
        s,
        "* Cost of a run: `rms_tangent_error_m / {} m + rms_force_error_n / {} N`, ∞ if the run did not complete \
         or made no contact. Cost of a set of factors: the p{} of its run costs (linear interpolation).",
        w.tangent_scale_m,
        w.force_scale_n,
        percentile(cfg.quantile),
    );
    let _ = writeln!(
        s,
        "* Optimiser: Nelder–Mead (argmin) on the logarithms of the factors relative to the base factors, from \
         the base factors, initial simplex steps ×{}, bounds ×/÷ {}, at most {} iterations per reading. It \
         minimises the same quantile with a failed run counted as {} × (2 − t_stop / t_end) instead of ∞ \
         (\"penalised\" below; equal to the cost where that is finite).\n",
        cfg.initial_step, cfg.bound, cfg.max_iters, PENALTY,
    );
    let _ = writeln!(s, "## Training\n");
    let _ = writeln!(
        s,
        "| reading | factors | cost | penalised | iterations | evaluations | g_ep | g_dep | g_up | g_ef | g_def | g_uf |"
    );
    let _ = writeln!(
        s,
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
    );
    for rr in &r.readings {
        let _ = writeln!(
            s,
            "| {} | base | {} | {} |  |  | {} |",
            rr.reading.label(),
            fmt_cost(rr.base_cost.stated, sig),
            sig_digits(rr.base_cost.penalised, sig),
            factor_cells(&base.fuzzy, sig)
        );
        let _ = writeln!(
            s,
            "| {} | tuned | {} | {} | {} | {} | {} |",
            rr.reading.label(),
            fmt_cost(rr.tuned_cost.stated, sig),
            sig_digits(rr.tuned_cost.penalised, sig),
            rr.iterations,
            rr.evaluations,
            factor_cells(&rr.factors, sig)
        );
    }
    let _ = writeln!(s, "\n{}\n", chosen_line(&r.best, sig));
    s.push_str(&held_out_markdown(base, cfg, &r.held_out, sig));
    s
}

/// The tuned scenario file: `base_text` with the chosen factors and reading, named
/// `<base>_tuned`, with a header saying how it was made.
pub fn tuned_scenario_text(
    base_text: &str,
    base: &Scenario,
    cfg: &TuneConfig,
    r: &TuneResult,
) -> Result<String, ReportError> {
    let name = if base.name.is_empty() {
        "tuned".to_string()
    } else {
        format!("{}_tuned", base.name)
    };
    let reading = if r.best.inv_ke { "printed" } else { "no_inv_ke" };
    let header = format!(
        "Written by `hybrid-sim tune` (seed {}, {} training draws, {} iterations per reading, p{} cost): the\n\
         base scenario `{}` with tuned [fuzzy] factors and eq. (24) reading `{reading}`. The base file's own\n\
         comments follow; those of [fuzzy] give the paper's values, the numbers are the tuned ones.",
        cfg.seed,
        cfg.train_draws,
        cfg.max_iters,
        percentile(cfg.quantile),
        base.name,
    );
    let description = format!(
        "{}; fuzzy factors tuned by hybrid-sim tune, reading {reading}",
        base.description
    );
    Ok(with_fuzzy_factors(
        base_text,
        &header,
        &name,
        &description,
        &r.best.factors,
        r.best.inv_ke,
    )?)
}

/// Writes the files of `hybrid-sim tune` into `out` (which must exist): `summary.md`
/// ([`tune_markdown`], 4 significant digits), `runs.csv` (the held-out runs, as the
/// sweep's) and `tuned.toml` ([`tuned_scenario_text`]). Returns the summary.
pub fn write_tune(
    base_text: &str,
    base: &Scenario,
    cfg: &TuneConfig,
    r: &TuneResult,
    out: &Path,
) -> Result<String, ReportError> {
    let md = tune_markdown(base, cfg, r, 4);
    write_text(&out.join("summary.md"), &md)?;
    write_text(&out.join("runs.csv"), &runs_csv(&r.held_out.runs))?;
    write_text(&out.join("tuned.toml"), &tuned_scenario_text(base_text, base, cfg, r)?)?;
    Ok(md)
}
