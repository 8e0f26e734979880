//! Writing an experiment's results: the files of `hybrid-sim compare` (per-run CSV and
//! figure, PD-vs-fuzzy overlays, `metrics.csv`, `metrics.md`). The tables are formatted by
//! [`crate::compare`], the figures drawn by [`crate::plot`].

use std::path::Path;

use thiserror::Error;

use crate::compare::{metrics_csv, metrics_markdown, RunResult};
use crate::output::{write_trace_csv_file, OutputError};
use crate::plot::{self, Curve, PlotError};
use crate::sim::RunStatus;

/// Errors writing a report.
#[derive(Debug, Error)]
pub enum ReportError {
    /// A CSV or text file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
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
