//! The PD-vs-fuzzy comparison (`hybrid-sim compare`): runs every scenario × force
//! profile × controller, keeps the finished traces and metrics, and formats the metrics
//! table. Pure computation: writing files and figures is done by [`crate::output`] and
//! [`crate::plot`] on the finished [`RunResult`]s.

use std::time::{Duration, Instant};

use crate::metrics::Metrics;
use crate::scenario::Setup;
use crate::sim::{RunOutcome, SimError, Trace};
use crate::trajectory::ForceShape;

pub use crate::scenario::ControllerKind;

/// One finished run.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// Scenario name.
    pub scenario: String,
    /// Force profile.
    pub force: ForceShape,
    /// Controller.
    pub controller: ControllerKind,
    /// Desired force level `F` (N).
    pub f_final: f64,
    /// The recorded time series.
    pub trace: Trace,
    /// How the run ended.
    pub outcome: RunOutcome,
    /// Metrics of the trace.
    pub metrics: Metrics,
    /// Wall-clock time of the simulation (s).
    pub wall_time: Duration,
}

impl RunResult {
    /// `<scenario>_<controller>_<force>` (as `hybrid-sim run` names its files).
    pub fn stem(&self) -> String {
        format!("{}_{}_{}", self.scenario, self.controller.label(), self.force.label())
    }
}

/// Runs one setup with one controller into a preallocated trace.
pub fn run_one(setup: &Setup, scenario: &str, controller: ControllerKind) -> Result<RunResult, SimError> {
    let n = setup.sim.samples();
    if n > crate::sim::MAX_TRACE_SAMPLES {
        return Err(SimError::TraceTooLong {
            samples: n,
            limit: crate::sim::MAX_TRACE_SAMPLES,
        });
    }
    let mut ctrl = controller.build(setup);
    let mut trace = Trace::with_capacity(n + 1);
    let t0 = Instant::now();
    let outcome = setup.run(ctrl.as_mut(), &mut trace)?;
    let wall_time = t0.elapsed();
    let f_final = setup.reference.force.final_force();
    let metrics = Metrics::from_trace(&trace, f_final);
    Ok(RunResult {
        scenario: scenario.to_string(),
        force: setup.reference.force.shape(),
        controller,
        f_final,
        trace,
        outcome,
        metrics,
        wall_time,
    })
}

/// Why a comparison could not be carried out (a run that diverges is a result, not an
/// error).
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// A scenario could not be turned into a runnable set-up.
    #[error("building scenario {scenario}: {source}")]
    Setup {
        /// Scenario name.
        scenario: String,
        /// The error.
        source: crate::scenario::ScenarioError,
    },
    /// The simulation settings were refused.
    #[error("scenario {scenario}: {source}")]
    Sim {
        /// Scenario name.
        scenario: String,
        /// The error.
        source: SimError,
    },
}

/// The comparison: every scenario (named by its file stem) × force profile × controller,
/// in that order. Pure computation; [`crate::report::write_compare`] writes the files.
pub fn run_compare(
    scenarios: &[(String, crate::scenario::Scenario)],
    forces: &[ForceShape],
    controllers: &[ControllerKind],
) -> Result<Vec<RunResult>, CompareError> {
    let mut results = Vec::new();
    for (name, sc) in scenarios {
        for &force in forces {
            let setup = sc.build(force).map_err(|source| CompareError::Setup {
                scenario: name.clone(),
                source,
            })?;
            for &kind in controllers {
                let r = run_one(&setup, name, kind).map_err(|source| CompareError::Sim {
                    scenario: name.clone(),
                    source,
                })?;
                results.push(r);
            }
        }
    }
    Ok(results)
}

/// Columns of `metrics.csv` / `metrics.md`.
pub const METRIC_COLUMNS: [&str; 13] = [
    "scenario",
    "force",
    "controller",
    "rms_tangent_error_m",
    "max_tangent_error_m",
    "rms_force_error_n",
    "max_force_error_n",
    "force_overshoot_n",
    "settling_time_s",
    "contact_lost",
    "t_sw_s",
    "completed",
    "t_end_s",
];

/// Formats a number with `sig` significant digits (plain or exponent notation, whichever
/// `{:e}`-style rounding makes shorter and unambiguous); NaN as `nan`.
pub fn sig_digits(v: f64, sig: usize) -> String {
    if v.is_nan() {
        return "nan".into();
    }
    if v == 0.0 {
        return "0".into();
    }
    let e = format!("{:.*e}", sig.saturating_sub(1), v);
    let (mant, exp) = e.split_once('e').unwrap_or((&e, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    if (-3..6).contains(&exp) {
        let decimals = (sig as i32 - 1 - exp).max(0) as usize;
        let rounded: f64 = e.parse().unwrap_or(v);
        format!("{rounded:.decimals$}")
    } else {
        format!("{mant}e{exp}")
    }
}

/// One metrics-table row, numbers rounded to `sig` significant digits.
pub fn metrics_row(r: &RunResult, sig: usize) -> Vec<String> {
    let m = &r.metrics;
    // An absent value (never settled, no contact) is an empty field, as CSV readers expect.
    let opt = |v: Option<f64>| v.map_or_else(String::new, |x| sig_digits(x, sig));
    vec![
        r.scenario.clone(),
        r.force.label().to_string(),
        r.controller.label().to_string(),
        sig_digits(m.rms_tangent_error_m, sig),
        sig_digits(m.max_tangent_error_m, sig),
        sig_digits(m.rms_force_error_n, sig),
        sig_digits(m.max_force_error_n, sig),
        sig_digits(m.force_overshoot_n, sig),
        opt(m.settling_time_s),
        m.contact_lost.to_string(),
        opt(m.t_sw),
        r.outcome.status.is_completed().to_string(),
        sig_digits(r.outcome.t_final, sig),
    ]
}

/// The metrics table as CSV text (header + one line per run).
pub fn metrics_csv(results: &[RunResult], sig: usize) -> String {
    let mut s = METRIC_COLUMNS.join(",");
    s.push('\n');
    for r in results {
        s.push_str(&metrics_row(r, sig).join(","));
        s.push('\n');
    }
    s
}

/// The metrics table as a Markdown table.
pub fn metrics_markdown(results: &[RunResult], sig: usize) -> String {
    let mut s = format!("| {} |\n", METRIC_COLUMNS.join(" | "));
    s.push_str(&format!("|{}\n", " --- |".repeat(METRIC_COLUMNS.len())));
    for r in results {
        s.push_str(&format!("| {} |\n", metrics_row(r, sig).join(" | ")));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn significant_digits() {
        assert_eq!(sig_digits(0.0158533, 4), "0.01585");
        assert_eq!(sig_digits(4.148677e-6, 4), "4.149e-6");
        assert_eq!(sig_digits(8.197334, 4), "8.197");
        assert_eq!(sig_digits(284.0783, 4), "284.1");
        assert_eq!(sig_digits(1.965, 4), "1.965");
        assert_eq!(sig_digits(6.0, 4), "6.000");
        assert_eq!(sig_digits(-0.5, 2), "-0.50");
        assert_eq!(sig_digits(f64::NAN, 4), "nan");
        assert_eq!(sig_digits(0.0, 4), "0");
        assert_eq!(sig_digits(9.9996, 4), "10.00");
    }
}
