//! The command-line front end (feature `cli`): the options of `hybrid-sim run`,
//! `compare`, `sweep` and `tune` (clap), and the commands, which load scenarios, call the
//! experiments and the report writers, print progress to stderr and results to stdout.
//! `src/main.rs` only parses the arguments and calls these.
//!
//! Exit status: 0 when every run completed (for `sweep` and `tune`: when they finished,
//! their diverging runs being results), 2 when `run` or `compare` carried out their runs but
//! one of them diverged or its controller failed (the status is in the outputs), 1 on
//! an error (bad scenario or option, I/O), with a located message on stderr.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use miette::{miette, IntoDiagnostic, Result, WrapErr};

use crate::compare::{self, ControllerKind};
use crate::draws::StiffnessDistribution;
use crate::output::metrics_text;
use crate::scenario::Scenario;
use crate::trajectory::ForceShape;

/// `--force` (repeatable), shared by `compare`, `sweep` and `tune`.
#[derive(Debug, Clone, clap::Args)]
pub struct ForceArgs {
    /// Force profile (repeatable). Default: exp and step.
    #[arg(long, value_enum)]
    pub force: Vec<ForceShape>,
}

impl ForceArgs {
    /// The profiles given, or both ([`ForceShape::ALL`]) when none is.
    pub fn shapes(&self) -> Vec<ForceShape> {
        if self.force.is_empty() {
            ForceShape::ALL.to_vec()
        } else {
            self.force.clone()
        }
    }
}

/// `--duration` of the commands built on one base scenario (`sweep`, `tune`).
#[derive(Debug, Clone, clap::Args)]
pub struct BaseDurationArgs {
    /// Override the base scenario's simulated duration (s).
    #[arg(long)]
    pub duration: Option<f64>,
}

/// Options of `hybrid-sim run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Scenario TOML file (see hybrid-sim/scenarios/). Default: the shipped nominal
    /// scenario (built into the binary).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Controller.
    #[arg(long, value_enum, default_value_t = ControllerKind::Pd)]
    pub controller: ControllerKind,
    /// Desired normal force profile.
    #[arg(long, value_enum, default_value_t = ForceShape::Exponential)]
    pub force: ForceShape,
    /// Output directory (created if missing).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
}

/// Options of `hybrid-sim compare`.
#[derive(Debug, clap::Args)]
pub struct CompareArgs {
    /// Scenario TOML file (repeatable). Default: the shipped nominal and uncertain
    /// scenarios (built into the binary).
    #[arg(long)]
    pub scenario: Vec<PathBuf>,
    #[command(flatten)]
    pub forces: ForceArgs,
    /// Controller (repeatable). Default: pd and fuzzy.
    #[arg(long, value_enum)]
    pub controller: Vec<ControllerKind>,
    /// Output directory (created if missing).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Override every scenario's simulated duration (s).
    #[arg(long)]
    pub duration: Option<f64>,
}

/// Options of `hybrid-sim sweep`. Range options take `LO,HI` (or one value to fix the
/// parameter) and override the base scenario's `[sweep]` section.
#[derive(clap::Args)]
pub struct SweepArgs {
    /// Number of draws.
    #[arg(long, default_value_t = 1000)]
    pub runs: usize,
    /// Seed of the sweep (draw i depends only on the seed and i).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Base scenario TOML file (supplies everything not drawn, and the `[sweep]` ranges).
    /// Default: the shipped uncertain scenario (built into the binary).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Output directory (created if missing).
    #[arg(long, default_value = "out/sweep")]
    pub out: PathBuf,
    #[command(flatten)]
    pub forces: ForceArgs,
    /// Controller (repeatable). Default: pd, fuzzy and fuzzy-no-inv-ke.
    #[arg(long, value_enum)]
    pub controller: Vec<ControllerKind>,
    #[command(flatten)]
    pub base_duration: BaseDurationArgs,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Skip the figures.
    #[arg(long)]
    pub no_figures: bool,
    /// Range of the unmodelled tip payload on link 2 (kg) [default 0,3].
    #[arg(long, value_name = "LO,HI", value_parser = parse_range)]
    pub payload_kg: Option<[f64; 2]>,
    /// Range of the unmodelled viscous friction, both joints (N·m·s/rad) [default 0,5].
    #[arg(long, value_name = "LO,HI", value_parser = parse_range)]
    pub viscous_friction: Option<[f64; 2]>,
    /// Range of the true wall stiffness (N/m) [default 300,5000].
    #[arg(long, value_name = "LO,HI", value_parser = parse_range)]
    pub k_e: Option<[f64; 2]>,
    /// Distribution of the wall stiffness [default log-uniform].
    #[arg(long, value_enum)]
    pub k_e_distribution: Option<StiffnessDistribution>,
    /// The controller's stiffness estimate, fixed for every draw (N/m) [default 1000].
    #[arg(long)]
    pub ke_hat: Option<f64>,
    /// Range of the desired force level (N) [default 5,20].
    #[arg(long, value_name = "LO,HI", value_parser = parse_range)]
    pub force_n: Option<[f64; 2]>,
    /// Range of the approach overshoot past the wall (mm) [default 0.5,5].
    #[arg(long, value_name = "LO,HI", value_parser = parse_range)]
    pub overshoot_mm: Option<[f64; 2]>,
}

/// Options of `hybrid-sim tune`.
#[derive(clap::Args)]
pub struct TuneArgs {
    /// Training draws (indices 0 .. N of the seed).
    #[arg(long, default_value_t = 16)]
    pub train_draws: usize,
    /// Held-out draws (the next indices, never seen by the optimiser).
    #[arg(long, default_value_t = 100)]
    pub test_draws: usize,
    /// Seed of the draws.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Base scenario TOML file (its [fuzzy] factors are the starting point, its [sweep]
    /// section the ranges of the draws). Default: the shipped uncertain scenario.
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Output directory (created if missing): summary.md, runs.csv, tuned.toml.
    #[arg(long, default_value = "out/tune")]
    pub out: PathBuf,
    #[command(flatten)]
    pub forces: ForceArgs,
    /// Eq. (24) reading to tune (repeatable; one optimisation each, the better one is
    /// kept). Default: printed and no_inv_ke.
    #[arg(long, value_enum)]
    pub reading: Vec<crate::tune::Reading>,
    /// Most Nelder–Mead iterations per reading.
    #[arg(long, default_value_t = 60)]
    pub max_iters: u64,
    /// Each factor stays within [base / B, base · B].
    #[arg(long, default_value_t = 1000.0)]
    pub bound: f64,
    /// The initial simplex multiplies one factor at a time by this.
    #[arg(long, default_value_t = 4.0)]
    pub initial_step: f64,
    /// Quantile of the run costs that is minimised.
    #[arg(long, default_value_t = 0.95)]
    pub quantile: f64,
    /// RMS tangent error worth one unit of cost (m).
    #[arg(long, default_value_t = 1e-3)]
    pub tangent_scale_m: f64,
    /// RMS force error worth one unit of cost (N).
    #[arg(long, default_value_t = 1.0)]
    pub force_scale_n: f64,
    #[command(flatten)]
    pub base_duration: BaseDurationArgs,
    /// Worker threads (default: all cores); the result does not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
}

/// `LO,HI` or a single value `V` (= `V,V`).
fn parse_range(s: &str) -> std::result::Result<[f64; 2], String> {
    let num = |t: &str| {
        t.trim()
            .parse::<f64>()
            .map_err(|e| format!("`{}` is not a number: {e}", t.trim()))
    };
    match s.split_once(',') {
        Some((a, b)) => Ok([num(a)?, num(b)?]),
        None => {
            let v = num(s)?;
            Ok([v, v])
        }
    }
}

/// The shipped scenarios, built in so that `compare` works from any directory.
pub const SHIPPED: [(&str, &str); 2] = [
    ("scenarios/nominal.toml", include_str!("../scenarios/nominal.toml")),
    ("scenarios/uncertain.toml", include_str!("../scenarios/uncertain.toml")),
];

/// The file-name stem of a scenario loaded from `path` (sanitised: always inside `--out`).
fn stem_of(sc: &Scenario, path: &Path) -> String {
    let fallback = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    sc.file_stem(&fallback)
}

/// Loads a scenario file; prints its warnings to stderr.
fn load(path: &Path) -> Result<Scenario> {
    let (sc, warnings) = Scenario::load_with_warnings(path).into_diagnostic()?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    Ok(sc)
}

/// Parses a built-in scenario; prints its warnings to stderr.
fn builtin(path: &str, text: &str) -> Result<Scenario> {
    let (sc, warnings) = Scenario::parse(text, &format!("built-in {path}")).into_diagnostic()?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    Ok(sc)
}

/// Creates the output directory `out` (and its parents).
fn create_out(out: &Path) -> Result<()> {
    std::fs::create_dir_all(out)
        .into_diagnostic()
        .wrap_err_with(|| format!("creating {}", out.display()))
}

/// The worker pool of `sweep` and `tune`: `threads` threads, all cores when `None`.
fn worker_pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .into_diagnostic()
        .wrap_err("starting the worker threads")
}

/// 0 when everything completed, 2 otherwise (see the module documentation).
fn exit_status(all_completed: bool) -> ExitCode {
    if all_completed {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(2)
    }
}

/// `hybrid-sim compare`: every scenario × force profile × controller; writes the CSVs,
/// figures and metrics tables ([`crate::report::write_compare`]), prints the table.
pub fn compare(a: CompareArgs) -> Result<ExitCode> {
    let t_all = Instant::now();
    let mut loaded = Vec::new();
    if a.scenario.is_empty() {
        for (path, text) in SHIPPED {
            let sc = builtin(path, text)?;
            loaded.push((stem_of(&sc, Path::new(path)), sc));
        }
    } else {
        for path in &a.scenario {
            let sc = load(path)?;
            loaded.push((stem_of(&sc, path), sc));
        }
    }
    if let Some(d) = a.duration {
        for (name, sc) in &mut loaded {
            sc.sim.t_end = d;
            sc.validate()
                .into_diagnostic()
                .wrap_err_with(|| format!("--duration {d} for scenario {name}"))?;
        }
    }
    let forces = a.forces.shapes();
    let kinds = if a.controller.is_empty() {
        ControllerKind::DEFAULT.to_vec()
    } else {
        a.controller
    };
    create_out(&a.out)?;
    let results = compare::run_compare(&loaded, &forces, &kinds).into_diagnostic()?;
    for r in &results {
        eprintln!(
            "{:<40} {:>8.2} ms  {} samples, {}",
            r.stem(),
            1e3 * r.wall_time.as_secs_f64(),
            r.outcome.samples,
            r.outcome.status
        );
    }
    let md = crate::report::write_compare(&results, &a.out).into_diagnostic()?;
    let sim_time: f64 = results.iter().map(|r| r.wall_time.as_secs_f64()).sum();
    eprintln!(
        "{} runs: {:.1} ms simulating ({:.2} ms per run), {:.2} s in total; wrote {}",
        results.len(),
        1e3 * sim_time,
        1e3 * sim_time / results.len().max(1) as f64,
        t_all.elapsed().as_secs_f64(),
        a.out.display()
    );
    print!("{md}");
    Ok(exit_status(results.iter().all(|r| r.outcome.status.is_completed())))
}

/// `hybrid-sim run`: one scenario, one controller, one force profile; the trace streams to
/// `<out>/<scenario>_<controller>_<force>.csv`, the metrics to `…_metrics.toml` and stdout.
pub fn run(a: RunArgs) -> Result<ExitCode> {
    let RunArgs {
        scenario,
        controller: kind,
        force,
        out,
    } = a;
    use crate::metrics::MetricsObserver;
    use crate::output::CsvObserver;
    use crate::sim::FnObserver;

    let (path, sc) = match &scenario {
        Some(p) => (p.clone(), load(p)?),
        None => {
            let (p, text) = SHIPPED[0];
            (PathBuf::from(p), builtin(p, text)?)
        }
    };
    let setup = sc.build(force).into_diagnostic().wrap_err("building scenario")?;
    let mut ctrl = kind.build(&setup);
    let stem = stem_of(&sc, &path);
    eprintln!(
        "running {stem} with {} controller, {} force profile: {} s, dt = {} s, controller {} Hz",
        kind.label(),
        force.label(),
        setup.sim.t_end,
        setup.sim.dt,
        1.0 / setup.sim.control_period
    );
    create_out(&out)?;
    let base = format!("{stem}_{}_{}", kind.label(), force.label());
    let csv_path = out.join(format!("{base}.csv"));
    let file = std::fs::File::create(&csv_path)
        .into_diagnostic()
        .wrap_err_with(|| format!("creating {}", csv_path.display()))?;
    // The trace streams to the CSV file; the metrics are accumulated as the run goes.
    let mut csv = CsvObserver::new(std::io::BufWriter::new(file));
    let mut metrics = MetricsObserver::new(setup.reference.force.final_force());
    let samples = setup.sim.samples();
    let pb = indicatif::ProgressBar::new(samples as u64);
    pb.set_style(
        indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {percent} % simulated, ETA {eta}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    let stride = (samples / 1000).max(1);
    let mut seen = 0usize;
    let mut progress = FnObserver(|_: &crate::sim::TraceRow| {
        seen += 1;
        if seen % stride == 0 {
            pb.set_position(seen as u64);
        }
    });
    let t0 = Instant::now();
    let outcome = setup
        .run(ctrl.as_mut(), &mut (&mut csv, (&mut metrics, &mut progress)))
        .into_diagnostic()
        .wrap_err("simulation settings")?;
    let elapsed = t0.elapsed();
    pb.finish_and_clear();
    csv.finish()
        .into_diagnostic()
        .wrap_err_with(|| format!("writing {}", csv_path.display()))?;
    eprintln!(
        "finished in {:.3} s wall time ({} controller samples): {}",
        elapsed.as_secs_f64(),
        outcome.samples,
        outcome.status
    );
    let metrics = metrics.metrics();
    let mut text = metrics_text(&metrics);
    text.push_str(&format!("status = \"{}\"\n", outcome.status));
    let metrics_path = out.join(format!("{base}_metrics.toml"));
    std::fs::write(&metrics_path, &text)
        .into_diagnostic()
        .wrap_err_with(|| format!("writing {}", metrics_path.display()))?;
    eprintln!("wrote {} and {}", csv_path.display(), metrics_path.display());
    print!("{text}");
    Ok(exit_status(outcome.status.is_completed()))
}

/// `hybrid-sim sweep`: the Monte-Carlo sweep; writes `runs.csv`, `summary.md` (also on
/// stdout) and the figures. Diverging runs are results of a sweep: exit status 0.
pub fn sweep(a: SweepArgs) -> Result<ExitCode> {
    use crate::sweep::{self, SweepConfig};
    use std::io::IsTerminal;

    let t_all = Instant::now();
    let (label, mut sc) = match &a.scenario {
        Some(path) => (path.display().to_string(), load(path)?),
        None => {
            let (path, text) = SHIPPED[1];
            (format!("built-in {path}"), builtin(path, text)?)
        }
    };
    if sc.name.is_empty() {
        sc.name = a
            .scenario
            .as_deref()
            .map(|p| stem_of(&sc, p))
            .unwrap_or_else(|| "scenario".into());
    }
    if let Some(d) = a.base_duration.duration {
        sc.sim.t_end = d;
    }
    let r = &mut sc.sweep;
    if let Some(v) = a.payload_kg {
        r.payload_kg = v;
    }
    if let Some(v) = a.viscous_friction {
        r.viscous_friction = v;
    }
    if let Some(v) = a.k_e {
        r.k_e = v;
    }
    if let Some(d) = a.k_e_distribution {
        r.k_e_distribution = d;
    }
    if let Some(v) = a.ke_hat {
        r.ke_hat = v;
    }
    if let Some(v) = a.force_n {
        r.force_n = v;
    }
    if let Some(v) = a.overshoot_mm {
        r.overshoot_mm = v;
    }
    sc.validate()
        .into_diagnostic()
        .wrap_err_with(|| format!("sweep settings (base scenario {label} and options)"))?;
    let mut cfg = SweepConfig::new(a.runs, a.seed);
    cfg.forces = a.forces.shapes();
    if !a.controller.is_empty() {
        cfg.controllers = a.controller.iter().map(|&c| c.into()).collect();
    }
    cfg.check().map_err(|e| miette!("--runs: {e}"))?;
    create_out(&a.out)?;

    let pool = worker_pool(a.threads)?;
    let threads = pool.current_num_threads();
    let total = cfg.total_runs();
    eprintln!(
        "sweep: {} draws × {} profiles × {} controllers = {total} runs of {} s on {threads} threads, seed {}, base {label}",
        cfg.runs,
        cfg.forces.len(),
        cfg.controllers.len(),
        sc.sim.t_end,
        cfg.seed
    );
    let pb = if std::io::stderr().is_terminal() {
        let pb = indicatif::ProgressBar::new(total as u64);
        pb.set_style(
            indicatif::ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40.cyan/blue}] {pos}/{len} runs, {per_sec}, ETA {eta}",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        pb
    } else {
        indicatif::ProgressBar::hidden()
    };
    let t_sim = Instant::now();
    let runs = pool.install(|| sweep::run_sweep(&sc, &cfg, &|| pb.inc(1)));
    let sim_s = t_sim.elapsed().as_secs_f64();
    pb.finish_and_clear();

    let csv = sweep::runs_csv(&runs);
    let md = sweep::summary_markdown(&sc, &cfg, &runs, 4);
    for (file, text) in [("runs.csv", &csv), ("summary.md", &md)] {
        let p = a.out.join(file);
        std::fs::write(&p, text)
            .into_diagnostic()
            .wrap_err_with(|| format!("writing {}", p.display()))?;
    }
    if !a.no_figures {
        crate::sweep_plot::write_sweep_figures(&runs, &a.out).into_diagnostic()?;
    }
    let not_completed = runs.iter().filter(|r| !r.completed()).count();
    eprintln!(
        "{total} runs in {sim_s:.2} s on {threads} threads ({:.2} ms per run per thread, {:.0} runs/s); \
         {not_completed} did not complete; {:.2} s in total; wrote {}",
        1e3 * sim_s * threads as f64 / total.max(1) as f64,
        total as f64 / sim_s.max(1e-9),
        t_all.elapsed().as_secs_f64(),
        a.out.display()
    );
    print!("{md}");
    Ok(ExitCode::SUCCESS)
}

/// `hybrid-sim tune`: tunes the fuzzy factors on training draws, evaluates them on held-out
/// draws against PD and the base factors; writes `summary.md` (also on stdout), `runs.csv`
/// and `tuned.toml` ([`crate::report::write_tune`]).
pub fn tune(a: TuneArgs) -> Result<ExitCode> {
    use crate::tune::{self, CostWeights, Reading, TuneConfig, TuneProgress};
    use std::io::IsTerminal;
    use std::sync::Arc;

    let t_all = Instant::now();
    let (label, text) = match &a.scenario {
        Some(path) => (path.display().to_string(), Scenario::read(path).into_diagnostic()?),
        None => {
            let (path, text) = SHIPPED[1];
            (format!("built-in {path}"), text.to_string())
        }
    };
    let (mut sc, warnings) = Scenario::parse(&text, &label).into_diagnostic()?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    if let Some(d) = a.base_duration.duration {
        sc.sim.t_end = d;
        sc.validate()
            .into_diagnostic()
            .wrap_err_with(|| format!("--duration {d} for base scenario {label}"))?;
    }
    let cfg = TuneConfig {
        seed: a.seed,
        train_draws: a.train_draws,
        test_draws: a.test_draws,
        forces: a.forces.shapes(),
        readings: if a.reading.is_empty() {
            Reading::ALL.to_vec()
        } else {
            a.reading.clone()
        },
        max_iters: a.max_iters,
        bound: a.bound,
        initial_step: a.initial_step,
        quantile: a.quantile,
        weights: CostWeights {
            tangent_scale_m: a.tangent_scale_m,
            force_scale_n: a.force_scale_n,
        },
    };
    cfg.check().map_err(|e| miette!("{e}"))?;
    create_out(&a.out)?;
    let pool = worker_pool(a.threads)?;
    let threads = pool.current_num_threads();
    eprintln!(
        "tune: {} reading(s) × at most {} Nelder–Mead iterations, each cost {} training draws × {} profiles of {} s; \
         then {} held-out draws × 4 controllers; {threads} threads, seed {}, base {label}",
        cfg.readings.len(),
        cfg.max_iters,
        cfg.train_draws,
        cfg.forces.len(),
        sc.sim.t_end,
        cfg.test_draws,
        cfg.seed
    );
    let total = cfg.readings.len() as u64 * cfg.max_iters;
    let pb = if std::io::stderr().is_terminal() {
        let pb = indicatif::ProgressBar::new(total);
        pb.set_style(
            indicatif::ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40.cyan/blue}] {pos}/{len} iterations, {msg}, ETA {eta}",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        pb
    } else {
        indicatif::ProgressBar::hidden()
    };
    let (bar, max_iters, readings) = (pb.clone(), cfg.max_iters, cfg.readings.clone());
    let on_progress: tune::ProgressFn = Arc::new(move |p: TuneProgress| {
        bar.set_position(p.reading_index as u64 * max_iters + p.iteration.min(max_iters));
        bar.set_message(format!("{}: best {:.4}", readings[p.reading_index].label(), p.best));
    });
    let result = pool
        .install(|| tune::run_tune(&sc, &cfg, on_progress))
        .into_diagnostic()?;
    pb.finish_and_clear();
    let md = crate::report::write_tune(&text, &sc, &cfg, &result, &a.out).into_diagnostic()?;
    let evaluations: usize = result.readings.iter().map(|r| r.evaluations).sum();
    eprintln!(
        "{evaluations} training-cost evaluations, {:.2} s in total on {threads} threads; wrote {}",
        t_all.elapsed().as_secs_f64(),
        a.out.display()
    );
    print!("{md}");
    Ok(ExitCode::SUCCESS)
}
