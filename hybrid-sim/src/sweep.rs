//! Monte-Carlo robustness sweep (`hybrid-sim sweep`): draws plants and environments
//! from documented ranges, runs every controller and force profile on each identical
//! draw, in parallel (rayon), and summarises the metrics.
//!
//! * Ranges come from the `[sweep]` section of the base scenario ([`SweepSection`],
//!   defaults below), overridable from the command line.
//! * Draw `i` of a sweep with seed `s` uses its own generator, a PCG-64
//!   ([`rand_pcg::Pcg64`]) seeded from `mix(s, i)`, and draws in a fixed order: payload,
//!   viscous friction, wall stiffness, desired force, approach overshoot, sensor seed.
//!   A draw therefore depends only on `(s, i)` and the ranges, never on scheduling or on
//!   the number of threads, and every controller and force profile sees the same draw.
//! * Every run is independent and pure, and results are collected in job order, so the
//!   whole sweep is bit-for-bit reproducible for a given seed whatever the thread count.
//! * A run that diverges, whose controller fails, whose setup cannot be built, or that
//!   panics is recorded with its status and parameters; it never aborts the sweep.

use std::fmt::Write as _;
use std::panic::{catch_unwind, AssertUnwindSafe};

use rayon::prelude::*;

use crate::compare::{sig_digits, ControllerKind};
use crate::metrics::{Metrics, MetricsObserver};
use crate::scenario::{FuzzySection, Scenario};
use crate::sim::RunStatus;
use crate::trajectory::ForceShape;

pub use crate::draws::{draw_seed, Draw, StiffnessDistribution, SweepSection};

impl Draw {
    /// The base scenario with this draw applied.
    pub fn apply(&self, base: &Scenario) -> Scenario {
        let mut s = base.clone();
        s.plant.payload_kg = self.payload_kg;
        s.plant.viscous_friction = [self.viscous_friction; 2];
        s.wall.k_e = self.k_e;
        s.controller.ke_hat = self.ke_hat;
        s.task.force_n = self.force_n;
        s.task.normal_target_x = s.wall.x_e + 1e-3 * self.overshoot_mm;
        s.sensor.seed = self.sensor_seed;
        s
    }
}

/// A fuzzy controller's scaling factors and eq. (24) reading, replacing the base
/// scenario's `[fuzzy]` section and `controller.fuzzy_force_inv_ke` (a tuned controller,
/// see [`crate::tune`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FuzzyOverride {
    /// The scaling factors.
    pub factors: FuzzySection,
    /// Eq. (24) as printed (`1/k̂_e` on the fuzzy term) when `true`.
    pub inv_ke: bool,
}

impl FuzzyOverride {
    /// Writes the factors and the reading into `scenario`.
    pub fn apply(&self, scenario: &mut Scenario) {
        scenario.fuzzy = self.factors;
        scenario.controller.fuzzy_force_inv_ke = self.inv_ke;
    }
}

/// A controller of a sweep: a built-in kind with the base scenario's factors, or the
/// fuzzy controller with tuned ones (labelled `tuned`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepController {
    /// The controller built for each run.
    pub kind: ControllerKind,
    /// Factors and reading replacing the base scenario's (fuzzy kinds only).
    pub tuned: Option<FuzzyOverride>,
}

impl From<ControllerKind> for SweepController {
    fn from(kind: ControllerKind) -> Self {
        Self { kind, tuned: None }
    }
}

impl SweepController {
    /// The fuzzy controller with tuned factors and reading.
    pub fn tuned(o: FuzzyOverride) -> Self {
        Self {
            kind: ControllerKind::Fuzzy,
            tuned: Some(o),
        }
    }

    /// Label in tables, `runs.csv` and file names (`tuned` for a tuned controller).
    pub fn label(self) -> &'static str {
        match self.tuned {
            Some(_) => "tuned",
            None => self.kind.label(),
        }
    }

    /// Title in figures and legends.
    pub fn title(self) -> &'static str {
        match self.tuned {
            Some(_) => "fuzzy (tuned factors)",
            None => self.kind.title(),
        }
    }

    /// The PD controller (the reference of the "beats PD" table).
    pub fn is_pd(self) -> bool {
        self.kind == ControllerKind::Pd && self.tuned.is_none()
    }
}

/// How one sweep run ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SweepStatus {
    /// Reached the end of the simulated time.
    Completed,
    /// Stopped by the divergence guard (message says when and why).
    Diverged(String),
    /// The controller returned an error.
    ControllerFailed(String),
    /// The run could not be set up or panicked (no metrics).
    Failed(String),
}

impl SweepStatus {
    /// Short label for tables (`completed`, `diverged`, `controller_failed`, `failed`).
    pub fn label(&self) -> &'static str {
        match self {
            Self::Completed => "completed",
            Self::Diverged(_) => "diverged",
            Self::ControllerFailed(_) => "controller_failed",
            Self::Failed(_) => "failed",
        }
    }

    /// The detail message (empty for completed runs).
    pub fn message(&self) -> &str {
        match self {
            Self::Completed => "",
            Self::Diverged(m) | Self::ControllerFailed(m) | Self::Failed(m) => m,
        }
    }
}

/// One run of the sweep: a draw, a force profile and a controller.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRun {
    /// The drawn parameters.
    pub draw: Draw,
    /// Force profile.
    pub force: ForceShape,
    /// Controller.
    pub controller: SweepController,
    /// How it ended.
    pub status: SweepStatus,
    /// Simulated time reached (s); 0 for failed runs.
    pub t_end: f64,
    /// Metrics of the samples recorded until the end (`None` for failed runs).
    pub metrics: Option<Metrics>,
}

impl SweepRun {
    /// Reached the end of the simulated time.
    pub fn completed(&self) -> bool {
        self.status == SweepStatus::Completed
    }
}

/// Most draws of one sweep (10⁶ draws × 6 runs of 8 ms ≈ 13 core-hours).
pub const MAX_DRAWS: usize = 1_000_000;

/// What to sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepConfig {
    /// Number of draws.
    pub runs: usize,
    /// Index of the first draw (draws `first_draw .. first_draw + runs` of the seed; 0 for
    /// `hybrid-sim sweep`, disjoint ranges for a tuner's training and test sets).
    pub first_draw: usize,
    /// Seed of the sweep.
    pub seed: u64,
    /// Force profiles run on every draw.
    pub forces: Vec<ForceShape>,
    /// Controllers run on every draw and profile.
    pub controllers: Vec<SweepController>,
}

impl SweepConfig {
    /// The default controllers: PD, fuzzy (eq. 24 as printed) and fuzzy without `1/k̂_e`.
    pub const CONTROLLERS: [ControllerKind; 3] =
        [ControllerKind::Pd, ControllerKind::Fuzzy, ControllerKind::FuzzyNoInvKe];

    /// `runs` draws with the default profiles (exp, step) and controllers.
    pub fn new(runs: usize, seed: u64) -> Self {
        Self {
            runs,
            first_draw: 0,
            seed,
            forces: vec![ForceShape::Exponential, ForceShape::Step],
            controllers: Self::CONTROLLERS.map(SweepController::from).to_vec(),
        }
    }

    /// Total number of runs (draws × profiles × controllers), saturating.
    pub fn total_runs(&self) -> usize {
        self.runs
            .saturating_mul(self.forces.len())
            .saturating_mul(self.controllers.len())
    }

    /// Checks the counts: 1 to [`MAX_DRAWS`] draws, at least one profile and controller.
    pub fn check(&self) -> Result<(), String> {
        if self.runs == 0 || self.runs.saturating_add(self.first_draw) > MAX_DRAWS {
            return Err(format!(
                "the number of draws must be 1 to {MAX_DRAWS}, got {}",
                self.runs
            ));
        }
        if self.forces.is_empty() || self.controllers.is_empty() {
            return Err("at least one force profile and one controller are needed".into());
        }
        Ok(())
    }
}

/// Runs one draw with one profile and one controller; never panics or fails.
pub fn run_draw(base: &Scenario, draw: &Draw, force: ForceShape, controller: SweepController) -> SweepRun {
    let failed = |msg: String| SweepRun {
        draw: *draw,
        force,
        controller,
        status: SweepStatus::Failed(msg),
        t_end: 0.0,
        metrics: None,
    };
    let mut scenario = draw.apply(base);
    if let Some(o) = controller.tuned {
        o.apply(&mut scenario);
    }
    let setup = match scenario.build(force) {
        Ok(s) => s,
        Err(e) => return failed(format!("setup: {e}")),
    };
    let result = catch_unwind(AssertUnwindSafe(|| {
        let mut ctrl = controller.kind.build(&setup);
        let mut acc = MetricsObserver::new(setup.reference.force.final_force());
        let outcome = setup.run(ctrl.as_mut(), &mut acc)?;
        Ok::<_, crate::sim::SimError>((outcome, acc.metrics()))
    }));
    match result {
        Ok(Ok((outcome, metrics))) => {
            let status = match &outcome.status {
                RunStatus::Completed => SweepStatus::Completed,
                s @ RunStatus::Diverged { .. } => SweepStatus::Diverged(s.to_string()),
                s @ RunStatus::ControllerFailed { .. } => SweepStatus::ControllerFailed(s.to_string()),
            };
            SweepRun {
                draw: *draw,
                force,
                controller,
                status,
                t_end: outcome.t_final,
                metrics: Some(metrics),
            }
        }
        Ok(Err(e)) => failed(format!("simulation settings: {e}")),
        Err(p) => {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown panic".into());
            failed(format!("panic: {msg}"))
        }
    }
}

/// Runs the sweep on the current rayon pool. `on_done` is called after each finished run
/// (from worker threads; for a progress bar). Results are ordered by draw, then force
/// profile, then controller, whatever the scheduling.
pub fn run_sweep(base: &Scenario, cfg: &SweepConfig, on_done: &(dyn Fn() + Sync)) -> Vec<SweepRun> {
    let nf = cfg.forces.len();
    let nc = cfg.controllers.len();
    let ranges = &base.sweep;
    (0..cfg.total_runs())
        .into_par_iter()
        .map(|j| {
            let draw = ranges.draw(cfg.seed, cfg.first_draw + j / (nf * nc));
            let force = cfg.forces[(j / nc) % nf];
            let controller = cfg.controllers[j % nc];
            let r = run_draw(base, &draw, force, controller);
            on_done();
            r
        })
        .collect()
}

/// Columns of `runs.csv`.
pub const RUN_COLUMNS: [&str; 22] = [
    "draw",
    "payload_kg",
    "viscous_friction",
    "k_e",
    "ke_hat",
    "force_n",
    "overshoot_mm",
    "sensor_seed",
    "force",
    "controller",
    "status",
    "t_end_s",
    "rms_tangent_error_m",
    "max_tangent_error_m",
    "rms_force_error_n",
    "max_force_error_n",
    "force_overshoot_n",
    "settling_time_s",
    "contact_lost",
    "t_sw_s",
    "completed",
    "message",
];

/// `runs.csv`: one row per run, numbers in Rust's shortest round-trip form (so equal
/// text means bit-identical results); an empty field for an absent settling or contact time,
/// `NaN` for force metrics without contact, empty metrics for failed runs.
pub fn runs_csv(runs: &[SweepRun]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(RUN_COLUMNS).expect("in-memory CSV");
    for r in runs {
        let d = &r.draw;
        let opt = |v: Option<f64>| v.map_or_else(String::new, |x| x.to_string());
        let mut row = vec![
            d.index.to_string(),
            d.payload_kg.to_string(),
            d.viscous_friction.to_string(),
            d.k_e.to_string(),
            d.ke_hat.to_string(),
            d.force_n.to_string(),
            d.overshoot_mm.to_string(),
            d.sensor_seed.to_string(),
            r.force.label().to_string(),
            r.controller.label().to_string(),
            r.status.label().to_string(),
            r.t_end.to_string(),
        ];
        match &r.metrics {
            Some(m) => row.extend([
                m.rms_tangent_error_m.to_string(),
                m.max_tangent_error_m.to_string(),
                m.rms_force_error_n.to_string(),
                m.max_force_error_n.to_string(),
                m.force_overshoot_n.to_string(),
                opt(m.settling_time_s),
                m.contact_lost.to_string(),
                opt(m.t_sw),
            ]),
            None => row.extend(std::iter::repeat_n(String::new(), 8)),
        }
        row.push(r.completed().to_string());
        row.push(r.status.message().to_string());
        w.write_record(&row).expect("in-memory CSV");
    }
    String::from_utf8(w.into_inner().expect("in-memory CSV")).expect("UTF-8")
}

/// A metric summarised in `summary.md`.
#[derive(Debug, Clone, Copy)]
pub struct SummaryMetric {
    /// Column name (as in `runs.csv`).
    pub name: &'static str,
    /// Value of a run: `None` to leave the run out (no metrics, or no contact for force
    /// metrics); `+∞` for "never" (settling).
    pub get: fn(&Metrics) -> Option<f64>,
}

fn finite_or_skip(v: f64) -> Option<f64> {
    (!v.is_nan()).then_some(v)
}

/// The metrics of `summary.md`.
pub const SUMMARY_METRICS: [SummaryMetric; 6] = [
    SummaryMetric {
        name: "rms_tangent_error_m",
        get: |m| finite_or_skip(m.rms_tangent_error_m),
    },
    SummaryMetric {
        name: "max_tangent_error_m",
        get: |m| finite_or_skip(m.max_tangent_error_m),
    },
    SummaryMetric {
        name: "rms_force_error_n",
        get: |m| finite_or_skip(m.rms_force_error_n),
    },
    SummaryMetric {
        name: "max_force_error_n",
        get: |m| finite_or_skip(m.max_force_error_n),
    },
    SummaryMetric {
        name: "force_overshoot_n",
        get: |m| finite_or_skip(m.force_overshoot_n),
    },
    SummaryMetric {
        name: "settling_time_s",
        get: |m| m.t_sw.map(|_| m.settling_time_s.unwrap_or(f64::INFINITY)),
    },
];

/// Quantile `p ∈ [0, 1]` of sorted values, linear interpolation between order
/// statistics (Hyndman–Fan type 7, as R's and NumPy's default); `+∞` values sort last
/// and propagate.
pub fn quantile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let h = (sorted.len() - 1) as f64 * p.clamp(0.0, 1.0);
    let (i, frac) = (h.floor() as usize, h - h.floor());
    let lo = sorted[i];
    if frac == 0.0 || i + 1 >= sorted.len() {
        return lo;
    }
    let hi = sorted[i + 1];
    if hi.is_infinite() {
        return hi;
    }
    lo + frac * (hi - lo)
}

/// Median, 95th percentile and worst (largest) value of a metric over runs.
pub fn stats(values: &mut [f64]) -> (f64, f64, f64) {
    values.sort_by(f64::total_cmp);
    (
        quantile(values, 0.5),
        quantile(values, 0.95),
        values.last().copied().unwrap_or(f64::NAN),
    )
}

fn fmt_stat(v: f64, sig: usize) -> String {
    if v == f64::INFINITY {
        "never".into()
    } else if v.is_nan() {
        "–".into()
    } else {
        sig_digits(v, sig)
    }
}

fn pct(k: usize, n: usize) -> String {
    if n == 0 {
        "–".into()
    } else {
        format!("{:.1} %", 100.0 * k as f64 / n as f64)
    }
}

/// Does `c` beat `pd` on a metric? `c` must have completed, and either PD did not
/// complete or `c`'s value is strictly smaller.
fn beats(c: &SweepRun, pd: &SweepRun, get: fn(&Metrics) -> f64) -> bool {
    let (Some(mc), true) = (&c.metrics, c.completed()) else {
        return false;
    };
    match (&pd.metrics, pd.completed()) {
        (Some(mp), true) => get(mc) < get(mp),
        _ => true,
    }
}

/// `summary.md`: settings, per controller and profile the median, 95th percentile and
/// worst of each metric, run outcomes, and how often each fuzzy variant beats PD on the
/// same draw. Numbers to `sig` significant digits.
pub fn summary_markdown(base: &Scenario, cfg: &SweepConfig, runs: &[SweepRun], sig: usize) -> String {
    let mut s = String::new();
    let r = &base.sweep;
    let dist = r.k_e_distribution.label();
    let range = |v: [f64; 2]| format!("{} – {}", sig_digits(v[0], sig), sig_digits(v[1], sig));
    let _ = writeln!(s, "# Sweep summary\n");
    let _ = writeln!(
        s,
        "{} draws{}, seed {}, base scenario `{}`, {} s simulated, dt = {} s, controller {} Hz.\n",
        cfg.runs,
        if cfg.first_draw == 0 {
            String::new()
        } else {
            format!(" (indices {} to {})", cfg.first_draw, cfg.first_draw + cfg.runs - 1)
        },
        cfg.seed,
        base.name,
        sig_digits(base.sim.t_end, sig),
        base.sim.dt,
        sig_digits(base.sim.control_rate_hz, sig)
    );
    let _ = writeln!(s, "| drawn parameter | range | distribution |");
    let _ = writeln!(s, "| --- | --- | --- |");
    let _ = writeln!(s, "| payload on link 2 (kg) | {} | uniform |", range(r.payload_kg));
    let _ = writeln!(
        s,
        "| viscous friction, both joints (N·m·s/rad) | {} | uniform |",
        range(r.viscous_friction)
    );
    let _ = writeln!(s, "| true wall stiffness k_e (N/m) | {} | {dist} |", range(r.k_e));
    let _ = writeln!(s, "| desired force F (N) | {} | uniform |", range(r.force_n));
    let _ = writeln!(
        s,
        "| approach overshoot past the wall (mm) | {} | uniform |",
        range(r.overshoot_mm)
    );
    let _ = writeln!(
        s,
        "\nThe controller's model is the base scenario's (payload {} kg, viscous friction [{}, {}] \
         N·m·s/rad), its stiffness estimate k̂_e = {} N/m.\n",
        sig_digits(base.controller.payload_kg, sig),
        sig_digits(base.controller.viscous_friction[0], sig),
        sig_digits(base.controller.viscous_friction[1], sig),
        sig_digits(r.ke_hat, sig)
    );
    let _ = writeln!(
        s,
        "Statistics over every run with metrics (diverged runs included, with the metrics of \
         the samples until they stopped); force metrics over runs that made contact; \
         settling `never` = outside the 2 % band at the end. p95 = 95th percentile \
         (linear interpolation).\n"
    );

    let select = |f: ForceShape, c: SweepController| runs.iter().filter(move |r| r.force == f && r.controller == c);
    for &force in &cfg.forces {
        let _ = writeln!(s, "## {} force profile\n", force.label());
        let mut header = String::from("| metric |");
        let mut rule = String::from("| --- |");
        for &c in &cfg.controllers {
            let _ = write!(header, " {0} median | {0} p95 | {0} worst |", c.label());
            rule.push_str(" --- | --- | --- |");
        }
        let _ = writeln!(s, "{header}\n{rule}");
        for m in SUMMARY_METRICS {
            let _ = write!(s, "| {} |", m.name);
            for &c in &cfg.controllers {
                let mut v: Vec<f64> = select(force, c)
                    .filter_map(|r| r.metrics.as_ref().and_then(|x| (m.get)(x)))
                    .collect();
                let (med, p95, worst) = stats(&mut v);
                let _ = write!(
                    s,
                    " {} | {} | {} |",
                    fmt_stat(med, sig),
                    fmt_stat(p95, sig),
                    fmt_stat(worst, sig)
                );
            }
            s.push('\n');
        }
        s.push('\n');
    }

    let _ = writeln!(s, "## Outcomes\n");
    let _ = writeln!(
        s,
        "| force | controller | runs | completed | diverged | controller failed | failed | no contact | contact lost | settled |"
    );
    let _ = writeln!(s, "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    for &force in &cfg.forces {
        for &c in &cfg.controllers {
            let rs: Vec<&SweepRun> = select(force, c).collect();
            let n = rs.len();
            let count = |p: &dyn Fn(&SweepRun) -> bool| rs.iter().filter(|r| p(r)).count();
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                force.label(),
                c.label(),
                n,
                pct(count(&|r| r.completed()), n),
                pct(count(&|r| matches!(r.status, SweepStatus::Diverged(_))), n),
                pct(count(&|r| matches!(r.status, SweepStatus::ControllerFailed(_))), n),
                pct(count(&|r| matches!(r.status, SweepStatus::Failed(_))), n),
                pct(count(&|r| r.metrics.is_some_and(|m| m.t_sw.is_none())), n),
                pct(count(&|r| r.metrics.is_some_and(|m| m.contact_lost)), n),
                pct(
                    count(&|r| r.completed() && r.metrics.is_some_and(|m| m.settling_time_s.is_some())),
                    n
                ),
            );
        }
    }
    s.push('\n');

    if cfg.controllers.iter().any(|c| c.is_pd()) && cfg.controllers.len() > 1 {
        let _ = writeln!(s, "## Fuzzy vs PD on the same draw\n");
        let _ = writeln!(
            s,
            "Fraction of draws where the controller beats PD: it completed, and PD did not or \
             its value is strictly smaller.\n"
        );
        let _ = writeln!(
            s,
            "| force | controller | lower rms_tangent_error_m | lower rms_force_error_n | both |"
        );
        let _ = writeln!(s, "| --- | --- | --- | --- | --- |");
        let nf = cfg.forces.len();
        let nc = cfg.controllers.len();
        let pd_i = cfg.controllers.iter().position(|c| c.is_pd()).unwrap_or(0);
        for (fi, &force) in cfg.forces.iter().enumerate() {
            for (ci, &c) in cfg.controllers.iter().enumerate() {
                if c.is_pd() {
                    continue;
                }
                let (mut wt, mut wf, mut wb, mut n) = (0, 0, 0, 0);
                for d in 0..cfg.runs {
                    let base_j = d * nf * nc + fi * nc;
                    let (Some(rc), Some(rp)) = (runs.get(base_j + ci), runs.get(base_j + pd_i)) else {
                        continue;
                    };
                    n += 1;
                    let t = beats(rc, rp, |m| m.rms_tangent_error_m);
                    let f = beats(rc, rp, |m| m.rms_force_error_n);
                    wt += t as usize;
                    wf += f as usize;
                    wb += (t && f) as usize;
                }
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {} | {} |",
                    force.label(),
                    c.label(),
                    pct(wt, n),
                    pct(wf, n),
                    pct(wb, n)
                );
            }
        }
        s.push('\n');
    }
    let _ = writeln!(
        s,
        "Controllers: {}.",
        cfg.controllers
            .iter()
            .map(|&c| format!("`{}` = {}", c.label(), c.title()))
            .collect::<Vec<_>>()
            .join(", ")
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles() {
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&v, 0.5), 2.5);
        assert_eq!(quantile(&v, 0.0), 1.0);
        assert_eq!(quantile(&v, 1.0), 4.0);
        assert!((quantile(&v, 0.95) - 3.85).abs() < 1e-12);
        assert_eq!(quantile(&[1.0, f64::INFINITY], 0.5), f64::INFINITY);
        assert!(quantile(&[], 0.5).is_nan());
        let mut w = vec![3.0, 1.0, 2.0];
        assert_eq!(stats(&mut w), (2.0, 2.9, 3.0));
    }
}
