//! `hybrid-sim` command-line interface.
//!
//! * `hybrid-sim run --scenario FILE --controller pd|fuzzy|fuzzy-no-inv-ke --force exp|step --out DIR`
//!   writes `DIR/<scenario>_<controller>_<force>.csv` (time series) and
//!   `DIR/<...>_metrics.toml`, prints the metrics to stdout and progress/timing to stderr.
//! * `hybrid-sim compare [--scenario FILE]... [--out DIR]` (defaults: the two shipped
//!   scenarios, both force profiles, PD and fuzzy, `out/`) writes one CSV and one figure
//!   (PNG + SVG, Figs. 6–9 layout) per run, PD-vs-fuzzy overlay figures
//!   `compare_<scenario>_<force>.{png,svg}`, `metrics.csv` and `metrics.md`, and prints
//!   the metrics table (Markdown) on stdout; progress and timing go to stderr.
//! * `hybrid-sim sweep [--runs N] [--seed S] [--scenario FILE] [--out DIR]` draws N
//!   plants/environments (ranges: the base scenario's `[sweep]` section and the range
//!   options), runs every controller and force profile on each draw in parallel, writes
//!   `runs.csv`, `summary.md` (also printed on stdout) and the sweep figures; a progress
//!   bar goes to stderr when it is a terminal.

use std::path::PathBuf;
use std::time::Instant;

use clap::{Parser, Subcommand, ValueEnum};
use hybrid_sim::compare::{self, force_label, RunResult};
use hybrid_sim::output::{metrics_text, write_trace_csv_file};
use hybrid_sim::plot::{self, Curve};
use hybrid_sim::scenario::Scenario;
use hybrid_sim::trajectory::ForceShape;
use miette::{miette, IntoDiagnostic, Result, WrapErr};

#[derive(Parser)]
#[command(name = "hybrid-sim", version, about = "Hybrid force/position control simulator")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run one scenario with one controller and one force profile.
    Run {
        /// Scenario TOML file (see hybrid-sim/scenarios/).
        #[arg(long)]
        scenario: PathBuf,
        /// Controller.
        #[arg(long, value_enum, default_value_t = ControllerKind::Pd)]
        controller: ControllerKind,
        /// Desired normal force profile.
        #[arg(long, value_enum, default_value_t = ForceArg::Exp)]
        force: ForceArg,
        /// Output directory (created if missing).
        #[arg(long)]
        out: PathBuf,
    },
    /// Run every scenario × force profile × controller; write CSVs, figures and metrics.
    Compare {
        /// Scenario TOML file (repeatable). Default: the shipped nominal and uncertain
        /// scenarios (built into the binary).
        #[arg(long)]
        scenario: Vec<PathBuf>,
        /// Force profile (repeatable). Default: exp and step.
        #[arg(long, value_enum)]
        force: Vec<ForceArg>,
        /// Controller (repeatable). Default: pd and fuzzy.
        #[arg(long, value_enum)]
        controller: Vec<ControllerKind>,
        /// Output directory (created if missing).
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Override every scenario's simulated duration (s).
        #[arg(long)]
        duration: Option<f64>,
    },
    /// Monte-Carlo robustness sweep: draw plants/environments from ranges, run every
    /// controller and force profile on each draw (in parallel); write runs.csv,
    /// summary.md and figures.
    Sweep(SweepArgs),
}

/// Options of `hybrid-sim sweep`. Range options take `LO,HI` (or one value to fix the
/// parameter) and override the base scenario's `[sweep]` section.
#[derive(clap::Args)]
struct SweepArgs {
    /// Number of draws.
    #[arg(long, default_value_t = 1000)]
    runs: usize,
    /// Seed of the sweep (draw i depends only on the seed and i).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Base scenario TOML file (supplies everything not drawn, and the `[sweep]` ranges).
    /// Default: the shipped uncertain scenario (built into the binary).
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Output directory (created if missing).
    #[arg(long, default_value = "out/sweep")]
    out: PathBuf,
    /// Force profile (repeatable). Default: exp and step.
    #[arg(long, value_enum)]
    force: Vec<ForceArg>,
    /// Controller (repeatable). Default: pd, fuzzy and fuzzy-no-inv-ke.
    #[arg(long, value_enum)]
    controller: Vec<ControllerKind>,
    /// Override the base scenario's simulated duration (s).
    #[arg(long)]
    duration: Option<f64>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Skip the figures.
    #[arg(long)]
    no_figures: bool,
    /// Range of the unmodelled tip payload on link 2 (kg) [default 0,3].
    #[arg(long, value_name = "LO,HI", value_parser = parse_range)]
    payload_kg: Option<[f64; 2]>,
    /// Range of the unmodelled viscous friction, both joints (N·m·s/rad) [default 0,5].
    #[arg(long, value_name = "LO,HI", value_parser = parse_range)]
    viscous_friction: Option<[f64; 2]>,
    /// Range of the true wall stiffness (N/m) [default 300,5000].
    #[arg(long, value_name = "LO,HI", value_parser = parse_range)]
    k_e: Option<[f64; 2]>,
    /// Distribution of the wall stiffness [default log-uniform].
    #[arg(long, value_enum)]
    k_e_distribution: Option<StiffnessArg>,
    /// The controller's stiffness estimate, fixed for every draw (N/m) [default 1000].
    #[arg(long)]
    ke_hat: Option<f64>,
    /// Range of the desired force level (N) [default 5,20].
    #[arg(long, value_name = "LO,HI", value_parser = parse_range)]
    force_n: Option<[f64; 2]>,
    /// Range of the approach overshoot past the wall (mm) [default 0.5,5].
    #[arg(long, value_name = "LO,HI", value_parser = parse_range)]
    overshoot_mm: Option<[f64; 2]>,
}

#[derive(Clone, Copy, ValueEnum)]
enum StiffnessArg {
    /// ln k_e uniform.
    LogUniform,
    /// k_e uniform.
    Uniform,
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
const SHIPPED: [(&str, &str); 2] = [
    ("scenarios/nominal.toml", include_str!("../scenarios/nominal.toml")),
    ("scenarios/uncertain.toml", include_str!("../scenarios/uncertain.toml")),
];

#[derive(Clone, Copy, ValueEnum)]
enum ControllerKind {
    /// Conventional PD hybrid force/position controller (eqs. 14–21).
    Pd,
    /// Self-tuning fuzzy hybrid controller (eqs. 22–25), eq. (24) as set in the scenario.
    Fuzzy,
    /// The fuzzy controller with `fuzzy_force_inv_ke = false` forced (a_N = f̈_d/k̂_e + u_N).
    FuzzyNoInvKe,
}

impl ControllerKind {
    fn kind(self) -> compare::ControllerKind {
        match self {
            Self::Pd => compare::ControllerKind::Pd,
            Self::Fuzzy => compare::ControllerKind::Fuzzy,
            Self::FuzzyNoInvKe => compare::ControllerKind::FuzzyNoInvKe,
        }
    }
    fn label(self) -> &'static str {
        self.kind().label()
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum ForceArg {
    /// F (1 − exp(−(t − t_sw)/T)).
    Exp,
    /// F for t ≥ t_sw.
    Step,
}

impl ForceArg {
    fn shape(self) -> ForceShape {
        match self {
            Self::Exp => ForceShape::Exponential,
            Self::Step => ForceShape::Step,
        }
    }
    fn label(self) -> &'static str {
        match self {
            Self::Exp => "exp",
            Self::Step => "step",
        }
    }
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Run {
            scenario,
            controller,
            force,
            out,
        } => run(scenario, controller, force, out),
        Command::Compare {
            scenario,
            force,
            controller,
            out,
            duration,
        } => compare_cmd(scenario, force, controller, out, duration),
        Command::Sweep(args) => sweep_cmd(args),
    }
}

/// The file-name stem of a scenario loaded from `path` (sanitised: always inside `--out`).
fn stem_of(sc: &Scenario, path: &std::path::Path) -> String {
    let fallback = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    sc.file_stem(&fallback)
}

/// Loads a scenario file; prints its warnings to stderr.
fn load(path: &std::path::Path) -> Result<Scenario> {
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

fn controller_title(kind: compare::ControllerKind) -> &'static str {
    match kind {
        compare::ControllerKind::Pd => "PD",
        compare::ControllerKind::Fuzzy => "fuzzy",
        compare::ControllerKind::FuzzyNoInvKe => "fuzzy (no 1/k_e)",
    }
}

/// Legend label: the controller, and where a run stopped early.
fn curve_label(r: &RunResult) -> String {
    let name = controller_title(r.controller);
    match &r.outcome.status {
        hybrid_sim::sim::RunStatus::Completed => name.to_string(),
        hybrid_sim::sim::RunStatus::Diverged { t, .. } => format!("{name}, diverged at {t:.2} s"),
        hybrid_sim::sim::RunStatus::ControllerFailed { t, .. } => format!("{name}, failed at {t:.2} s"),
    }
}

fn force_title(shape: ForceShape) -> &'static str {
    match shape {
        ForceShape::Exponential => "exponential force",
        ForceShape::Step => "step force",
    }
}

fn compare_cmd(
    scenarios: Vec<PathBuf>,
    forces: Vec<ForceArg>,
    controllers: Vec<ControllerKind>,
    out: PathBuf,
    duration: Option<f64>,
) -> Result<()> {
    let t_all = Instant::now();
    let mut loaded = Vec::new();
    if scenarios.is_empty() {
        for (path, text) in SHIPPED {
            let sc = builtin(path, text)?;
            loaded.push((stem_of(&sc, std::path::Path::new(path)), sc));
        }
    } else {
        for path in &scenarios {
            let sc = load(path)?;
            loaded.push((stem_of(&sc, path), sc));
        }
    }
    if let Some(d) = duration {
        for (name, sc) in &mut loaded {
            sc.sim.t_end = d;
            sc.validate()
                .into_diagnostic()
                .wrap_err_with(|| format!("--duration {d} for scenario {name}"))?;
        }
    }
    let forces = if forces.is_empty() {
        vec![ForceArg::Exp, ForceArg::Step]
    } else {
        forces
    };
    let kinds: Vec<compare::ControllerKind> = if controllers.is_empty() {
        compare::ControllerKind::DEFAULT.to_vec()
    } else {
        controllers.iter().map(|c| c.kind()).collect()
    };
    std::fs::create_dir_all(&out)
        .into_diagnostic()
        .wrap_err_with(|| format!("creating {}", out.display()))?;

    let mut results: Vec<RunResult> = Vec::new();
    let mut sim_time = 0.0;
    for (name, sc) in &loaded {
        for &force in &forces {
            let setup = sc
                .build(force.shape())
                .into_diagnostic()
                .wrap_err_with(|| format!("building scenario {name}"))?;
            let first = results.len();
            for &kind in &kinds {
                let r = compare::run_one(&setup, name, kind)
                    .into_diagnostic()
                    .wrap_err("simulation settings")?;
                sim_time += r.wall_time.as_secs_f64();
                eprintln!(
                    "{:<40} {:>8.2} ms  {} samples, {}",
                    r.stem(),
                    1e3 * r.wall_time.as_secs_f64(),
                    r.outcome.samples,
                    r.outcome.status
                );
                let csv_path = out.join(format!("{}.csv", r.stem()));
                write_trace_csv_file(&r.trace, &csv_path).into_diagnostic()?;
                let title = format!(
                    "{name} scenario, {}, {} controller",
                    force_title(r.force),
                    controller_title(kind)
                );
                let label = curve_label(&r);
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
                )
                .into_diagnostic()?;
                results.push(r);
            }
            let group = &results[first..];
            if group.len() > 1 {
                let labels: Vec<String> = group.iter().map(curve_label).collect();
                let curves: Vec<Curve<'_>> = group
                    .iter()
                    .zip(&labels)
                    .map(|(r, label)| Curve { label, trace: &r.trace })
                    .collect();
                let labels: Vec<&str> = group.iter().map(|r| controller_title(r.controller)).collect();
                let title = format!(
                    "{name} scenario, {}: {}",
                    force_title(force.shape()),
                    labels.join(" vs ")
                );
                let base = format!("compare_{name}_{}", force_label(force.shape()));
                plot::write_figure(
                    &title,
                    &curves,
                    group[0].f_final,
                    &out.join(format!("{base}.png")),
                    &out.join(format!("{base}.svg")),
                )
                .into_diagnostic()?;
            }
        }
    }
    let csv = compare::metrics_csv(&results, 6);
    let md = compare::metrics_markdown(&results, 4);
    for (file, text) in [("metrics.csv", &csv), ("metrics.md", &md)] {
        let p = out.join(file);
        std::fs::write(&p, text)
            .into_diagnostic()
            .wrap_err_with(|| format!("writing {}", p.display()))?;
    }
    eprintln!(
        "{} runs: {:.1} ms simulating ({:.2} ms per run), {:.2} s in total; wrote {}",
        results.len(),
        1e3 * sim_time,
        1e3 * sim_time / results.len().max(1) as f64,
        t_all.elapsed().as_secs_f64(),
        out.display()
    );
    print!("{md}");
    Ok(())
}

fn run(path: PathBuf, kind: ControllerKind, force: ForceArg, out: PathBuf) -> Result<()> {
    use hybrid_sim::metrics::MetricsObserver;
    use hybrid_sim::output::CsvObserver;
    use hybrid_sim::sim::FnObserver;

    let sc = load(&path)?;
    let setup = sc
        .build(force.shape())
        .into_diagnostic()
        .wrap_err("building scenario")?;
    let mut ctrl = kind.kind().build(&setup);
    let stem = stem_of(&sc, &path);
    eprintln!(
        "running {stem} with {} controller, {} force profile: {} s, dt = {} s, controller {} Hz",
        kind.label(),
        force.label(),
        setup.sim.t_end,
        setup.sim.dt,
        1.0 / setup.sim.control_period
    );
    std::fs::create_dir_all(&out)
        .into_diagnostic()
        .wrap_err_with(|| format!("creating {}", out.display()))?;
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
    let mut progress = FnObserver(|_: &hybrid_sim::sim::TraceRow| {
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
    if outcome.status.is_completed() {
        Ok(())
    } else {
        Err(miette!("run did not complete: {}", outcome.status))
    }
}

fn sweep_cmd(a: SweepArgs) -> Result<()> {
    use hybrid_sim::sweep::{self, StiffnessDistribution, SweepConfig};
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
    if let Some(d) = a.duration {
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
        r.k_e_distribution = match d {
            StiffnessArg::LogUniform => StiffnessDistribution::LogUniform,
            StiffnessArg::Uniform => StiffnessDistribution::Uniform,
        };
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
    if !a.force.is_empty() {
        cfg.forces = a.force.iter().map(|f| f.shape()).collect();
    }
    if !a.controller.is_empty() {
        cfg.controllers = a.controller.iter().map(|c| c.kind()).collect();
    }
    cfg.check().map_err(|e| miette!("--runs: {e}"))?;
    std::fs::create_dir_all(&a.out)
        .into_diagnostic()
        .wrap_err_with(|| format!("creating {}", a.out.display()))?;

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads.unwrap_or(0))
        .build()
        .into_diagnostic()
        .wrap_err("starting the worker threads")?;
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
        hybrid_sim::sweep_plot::write_sweep_figures(&runs, &a.out).into_diagnostic()?;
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
    Ok(())
}
