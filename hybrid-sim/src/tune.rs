//! Tuning the fuzzy controller's scaling factors (`hybrid-sim tune`).
//!
//! * **Cost.** A run's cost is `rms_tangent_error_m / tangent_scale_m + rms_force_error_n /
//!   force_scale_n` (defaults: 1 mm of RMS tangent error weighs as much as 1 N of RMS
//!   force error), `+∞` when the run did not complete (diverged, controller failed, set-up
//!   failed) or made no contact. The cost of a set of factors is the `quantile` (default
//!   0.95, linear interpolation as in the sweep's summary) of the run costs over the
//!   training draws × force profiles: `+∞` as soon as more than 5 % of the runs fail.
//! * **Training and test sets.** Draws `0 .. train_draws` of the seed train; draws
//!   `train_draws .. train_draws + test_draws` of the same seed are held out (disjoint
//!   indices, so the optimiser never sees a test draw). Draws are the sweep's
//!   ([`crate::draws`]), from the base scenario's `[sweep]` ranges.
//! * **Search space.** The six factors of `[fuzzy]` in log-space relative to the base
//!   scenario's (the paper's in the shipped scenarios): `g = g_base · eᵡ`, each `x`
//!   bounded to `[−ln B, ln B]` (default B = 1000). For each eq. (24) reading asked for
//!   ([`Reading`]) one optimisation runs; the reading with the lower training cost wins.
//! * **Optimiser.** argmin's Nelder–Mead, started from the base factors (`x = 0`) with an
//!   initial simplex of steps `ln initial_step` along each axis, at most `max_iters`
//!   iterations. Nelder–Mead needs finite, ordered costs, so it minimises a stand-in
//!   ([`penalised_run_cost`]): a failed run costs `PENALTY · (2 − t_stop / t_end)` with
//!   [`PENALTY`] = 10⁴ (a later failure is better), a completed run `min(cost, PENALTY)`, and a point outside
//!   the bounds is evaluated at its projection plus `PENALTY · (distance)²`. Where the
//!   stated cost is finite and below [`PENALTY`] the two are equal.
//! * **Determinism.** The cost's runs go through [`run_sweep`] (parallel with rayon, results
//!   in job order) and Nelder–Mead is sequential and deterministic, so the tuned factors
//!   are bit-identical for any thread count.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

use argmin::core::observers::{Observe, ObserverMode};
use argmin::core::{CostFunction, Error as ArgminError, Executor, IterState, State, KV};
use argmin::solver::neldermead::NelderMead;

use crate::compare::ControllerKind;
use crate::scenario::{FuzzySection, Scenario};
use crate::sweep::{quantile, run_sweep, FuzzyOverride, SweepConfig, SweepController, SweepRun, MAX_DRAWS};
use crate::trajectory::ForceShape;

/// The stand-in cost of a failed run (and the cap of a completed one) for the optimiser.
pub const PENALTY: f64 = 1e4;

/// Most Nelder–Mead iterations per reading.
pub const MAX_ITERS: u64 = 100_000;

/// Which reading of eq. (24) a tuned controller uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum Reading {
    /// Eq. (24) as printed: `a_NZ = (1/k̂_e)(f̈_Nd + u_NZ)`.
    Printed,
    /// The fuzzy term without `1/k̂_e`: `a_NZ = f̈_Nd/k̂_e + u_NZ`.
    #[cfg_attr(feature = "cli", value(name = "no_inv_ke", alias = "no-inv-ke"))]
    NoInvKe,
}

impl Reading {
    /// Both readings, as printed first.
    pub const ALL: [Reading; 2] = [Reading::Printed, Reading::NoInvKe];

    /// `controller.fuzzy_force_inv_ke` for this reading.
    pub fn inv_ke(self) -> bool {
        self == Reading::Printed
    }

    /// Label in tables and on the command line.
    pub fn label(self) -> &'static str {
        match self {
            Reading::Printed => "printed",
            Reading::NoInvKe => "no_inv_ke",
        }
    }
}

/// Weights of a run's cost: each RMS error is divided by its scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostWeights {
    /// RMS tangent error worth one unit of cost (m). Default 1 mm.
    pub tangent_scale_m: f64,
    /// RMS force error worth one unit of cost (N). Default 1 N.
    pub force_scale_n: f64,
}

impl Default for CostWeights {
    fn default() -> Self {
        Self {
            tangent_scale_m: 1e-3,
            force_scale_n: 1.0,
        }
    }
}

/// What to tune and how (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct TuneConfig {
    /// Seed of the draws.
    pub seed: u64,
    /// Training draws (indices `0 .. train_draws`).
    pub train_draws: usize,
    /// Held-out draws (the next `test_draws` indices).
    pub test_draws: usize,
    /// Force profiles of every training and test draw.
    pub forces: Vec<ForceShape>,
    /// Readings of eq. (24) to tune (one optimisation each).
    pub readings: Vec<Reading>,
    /// Most Nelder–Mead iterations per reading.
    pub max_iters: u64,
    /// Each factor stays within `[base / bound, base · bound]`.
    pub bound: f64,
    /// The initial simplex multiplies one factor at a time by this.
    pub initial_step: f64,
    /// Quantile of the run costs that is minimised.
    pub quantile: f64,
    /// Weights of a run's cost.
    pub weights: CostWeights,
}

impl TuneConfig {
    /// The defaults of `hybrid-sim tune`: 16 training and 100 test draws of seed 1, both
    /// profiles and readings, 60 iterations, bounds ×/÷ 1000, initial steps ×4, p95.
    pub fn new(seed: u64) -> Self {
        Self {
            seed,
            train_draws: 16,
            test_draws: 100,
            forces: ForceShape::ALL.to_vec(),
            readings: Reading::ALL.to_vec(),
            max_iters: 60,
            bound: 1000.0,
            initial_step: 4.0,
            quantile: 0.95,
            weights: CostWeights::default(),
        }
    }

    /// Checks the settings; the message names the option.
    pub fn check(&self) -> Result<(), String> {
        let draws_ok = |n: usize| (1..=MAX_DRAWS).contains(&n);
        if !draws_ok(self.train_draws) || !draws_ok(self.test_draws) {
            return Err(format!(
                "--train-draws and --test-draws must be 1 to {MAX_DRAWS}, got {} and {}",
                self.train_draws, self.test_draws
            ));
        }
        if self.train_draws + self.test_draws > MAX_DRAWS {
            return Err(format!("at most {MAX_DRAWS} training and test draws together"));
        }
        if self.forces.is_empty() || self.readings.is_empty() {
            return Err("at least one force profile and one reading are needed".into());
        }
        if !(1..=MAX_ITERS).contains(&self.max_iters) {
            return Err(format!("--max-iters must be 1 to {MAX_ITERS}, got {}", self.max_iters));
        }
        let above_one = |v: f64| v.is_finite() && v > 1.0;
        if !above_one(self.bound) || !above_one(self.initial_step) || self.initial_step > self.bound {
            return Err(format!(
                "--bound and --initial-step must be finite and above 1, the step at most the bound; got {} and {}",
                self.bound, self.initial_step
            ));
        }
        if !(0.0..=1.0).contains(&self.quantile) {
            return Err(format!("--quantile must be in [0, 1], got {}", self.quantile));
        }
        let w = self.weights;
        if !(w.tangent_scale_m.is_finite()
            && w.tangent_scale_m > 0.0
            && w.force_scale_n.is_finite()
            && w.force_scale_n > 0.0)
        {
            return Err("--tangent-scale-m and --force-scale-n must be positive and finite".into());
        }
        Ok(())
    }

    fn sweep(&self, first_draw: usize, runs: usize, controllers: Vec<SweepController>) -> SweepConfig {
        SweepConfig {
            runs,
            first_draw,
            seed: self.seed,
            forces: self.forces.clone(),
            controllers,
        }
    }

    /// The training set's sweep of one controller.
    pub fn training(&self, c: SweepController) -> SweepConfig {
        self.sweep(0, self.train_draws, vec![c])
    }

    /// The held-out sweep: PD, the base factors (both readings) and `tuned`.
    pub fn held_out(&self, tuned: FuzzyOverride) -> SweepConfig {
        let mut cs: Vec<SweepController> = [ControllerKind::Pd, ControllerKind::Fuzzy, ControllerKind::FuzzyNoInvKe]
            .map(SweepController::from)
            .to_vec();
        cs.push(SweepController::tuned(tuned));
        self.sweep(self.train_draws, self.test_draws, cs)
    }
}

/// A run's cost: the weighted sum of its RMS errors; `+∞` if it did not complete, made
/// no contact, or has no finite errors.
pub fn run_cost(r: &SweepRun, w: &CostWeights) -> f64 {
    match (&r.metrics, r.completed()) {
        (Some(m), true) if m.t_sw.is_some() => {
            let c = m.rms_tangent_error_m / w.tangent_scale_m + m.rms_force_error_n / w.force_scale_n;
            if c.is_nan() {
                f64::INFINITY
            } else {
                c
            }
        }
        _ => f64::INFINITY,
    }
}

/// The optimiser's stand-in for [`run_cost`]: `min(cost, PENALTY)` for a run with a finite
/// cost, `PENALTY · (2 − t_stop / t_end)` otherwise (`t_end` the simulated duration).
pub fn penalised_run_cost(r: &SweepRun, w: &CostWeights, t_end: f64) -> f64 {
    let c = run_cost(r, w);
    if c.is_finite() {
        c.min(PENALTY)
    } else {
        PENALTY * (2.0 - (r.t_end / t_end).clamp(0.0, 1.0))
    }
}

/// The `q`-quantile of `costs` (sorted here; `+∞` sorts last and propagates).
pub fn cost_quantile(mut costs: Vec<f64>, q: f64) -> f64 {
    costs.sort_by(f64::total_cmp);
    quantile(&costs, q)
}

/// A set of factors' cost on a set of runs: the stated one and the optimiser's stand-in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cost {
    /// The quantile of [`run_cost`] (`+∞` allowed).
    pub stated: f64,
    /// The quantile of [`penalised_run_cost`] (finite).
    pub penalised: f64,
}

impl Cost {
    /// The costs of `runs`.
    pub fn of(runs: &[SweepRun], cfg: &TuneConfig, t_end: f64) -> Self {
        let w = &cfg.weights;
        Self {
            stated: cost_quantile(runs.iter().map(|r| run_cost(r, w)).collect(), cfg.quantile),
            penalised: cost_quantile(
                runs.iter().map(|r| penalised_run_cost(r, w, t_end)).collect(),
                cfg.quantile,
            ),
        }
    }
}

/// The factors at log-offsets `x` from `base` (order g_ep, g_dep, g_up, g_ef, g_def, g_uf).
pub fn factors_at(base: &FuzzySection, x: &[f64]) -> FuzzySection {
    let g = |b: f64, i: usize| b * x.get(i).copied().unwrap_or(0.0).exp();
    FuzzySection {
        g_ep: g(base.g_ep, 0),
        g_dep: g(base.g_dep, 1),
        g_up: g(base.g_up, 2),
        g_ef: g(base.g_ef, 3),
        g_def: g(base.g_def, 4),
        g_uf: g(base.g_uf, 5),
    }
}

/// The training cost of one reading, as seen by Nelder–Mead.
struct TrainingCost<'a> {
    base: &'a Scenario,
    cfg: &'a TuneConfig,
    reading: Reading,
    evaluations: &'a AtomicUsize,
}

impl TrainingCost<'_> {
    fn limit(&self) -> f64 {
        self.cfg.bound.ln()
    }

    /// The cost of the factors at the projection of `x` onto the bounds.
    fn evaluate(&self, x: &[f64]) -> Cost {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        let l = self.limit();
        let inside: Vec<f64> = x.iter().map(|v| v.clamp(-l, l)).collect();
        let o = FuzzyOverride {
            factors: factors_at(&self.base.fuzzy, &inside),
            inv_ke: self.reading.inv_ke(),
        };
        let cfg = self.cfg.training(SweepController::tuned(o));
        let runs = run_sweep(self.base, &cfg, &|| {});
        Cost::of(&runs, self.cfg, self.base.sim.t_end)
    }
}

impl CostFunction for TrainingCost<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Self::Param) -> Result<f64, ArgminError> {
        let l = self.limit();
        let outside: f64 = x.iter().map(|v| (v.abs() - l).max(0.0).powi(2)).sum();
        Ok(self.evaluate(x).penalised + PENALTY * outside)
    }
}

/// Where an optimisation is (for a progress bar).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TuneProgress {
    /// Index of the reading in [`TuneConfig::readings`].
    pub reading_index: usize,
    /// Iterations done for this reading.
    pub iteration: u64,
    /// Best penalised training cost so far.
    pub best: f64,
}

/// Called after every Nelder–Mead iteration.
pub type ProgressFn = Arc<dyn Fn(TuneProgress) + Send + Sync>;

struct ProgressObserver {
    reading_index: usize,
    on_progress: ProgressFn,
}

impl Observe<IterState<Vec<f64>, (), (), (), (), f64>> for ProgressObserver {
    fn observe_iter(&mut self, state: &IterState<Vec<f64>, (), (), (), (), f64>, _kv: &KV) -> Result<(), ArgminError> {
        (self.on_progress)(TuneProgress {
            reading_index: self.reading_index,
            iteration: state.get_iter(),
            best: state.get_best_cost(),
        });
        Ok(())
    }
}

/// The outcome of one reading's optimisation.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadingResult {
    /// The reading.
    pub reading: Reading,
    /// Training cost of the base factors.
    pub base_cost: Cost,
    /// Training cost of the tuned factors.
    pub tuned_cost: Cost,
    /// The tuned factors.
    pub factors: FuzzySection,
    /// Nelder–Mead iterations done.
    pub iterations: u64,
    /// Training-cost evaluations (each `train_draws × profiles` runs).
    pub evaluations: usize,
}

/// An error of the optimiser (a bug, not bad input: the settings are checked first).
#[derive(Debug, thiserror::Error)]
#[error("the optimiser failed: {0}")]
pub struct TuneError(String);

/// Tunes the factors for one reading.
pub fn tune_reading(
    base: &Scenario,
    cfg: &TuneConfig,
    reading_index: usize,
    on_progress: ProgressFn,
) -> Result<ReadingResult, TuneError> {
    let reading = cfg.readings[reading_index];
    let evaluations = AtomicUsize::new(0);
    let problem = || TrainingCost {
        base,
        cfg,
        reading,
        evaluations: &evaluations,
    };
    let base_cost = problem().evaluate(&[0.0; 6]);
    let step = cfg.initial_step.ln();
    let mut simplex = vec![vec![0.0; 6]];
    for i in 0..6 {
        let mut v = vec![0.0; 6];
        v[i] = step;
        simplex.push(v);
    }
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(1e-9)
        .map_err(|e| TuneError(e.to_string()))?;
    let observer = ProgressObserver {
        reading_index,
        on_progress,
    };
    let res = Executor::new(problem(), solver)
        .configure(|s| s.max_iters(cfg.max_iters))
        .add_observer(observer, ObserverMode::Always)
        .run()
        .map_err(|e| TuneError(e.to_string()))?;
    let state = res.state();
    let l = cfg.bound.ln();
    let best: Vec<f64> = state
        .get_best_param()
        .ok_or_else(|| TuneError("no best point".into()))?
        .iter()
        .map(|v| v.clamp(-l, l))
        .collect();
    let iterations = state.get_iter();
    let tuned_cost = problem().evaluate(&best);
    // The simplex starts at the base factors, so Nelder–Mead's best is never worse; keep
    // the base factors if the projection onto the bounds made it so.
    let (factors, tuned_cost) = if tuned_cost.penalised <= base_cost.penalised {
        (factors_at(&base.fuzzy, &best), tuned_cost)
    } else {
        (base.fuzzy, base_cost)
    };
    Ok(ReadingResult {
        reading,
        base_cost,
        tuned_cost,
        factors,
        iterations,
        evaluations: evaluations.into_inner(),
    })
}

/// The held-out comparison: the test draws' runs of PD, the base factors and the tuned
/// controller, and each controller's stated cost over them.
#[derive(Debug, Clone, PartialEq)]
pub struct HeldOut {
    /// The test sweep ([`TuneConfig::held_out`]).
    pub sweep: SweepConfig,
    /// Its runs, in the sweep's order.
    pub runs: Vec<SweepRun>,
    /// Each controller's cost over its test runs (both profiles), in the sweep's order.
    pub costs: Vec<(SweepController, Cost)>,
}

/// Runs the held-out draws with PD, the base factors and `tuned`.
pub fn held_out(base: &Scenario, cfg: &TuneConfig, tuned: FuzzyOverride, on_done: &(dyn Fn() + Sync)) -> HeldOut {
    let sweep = cfg.held_out(tuned);
    let runs = run_sweep(base, &sweep, on_done);
    let costs = sweep
        .controllers
        .iter()
        .map(|&c| {
            let mine: Vec<SweepRun> = runs.iter().filter(|r| r.controller == c).cloned().collect();
            (c, Cost::of(&mine, cfg, base.sim.t_end))
        })
        .collect();
    HeldOut { sweep, runs, costs }
}

/// Everything `hybrid-sim tune` found.
#[derive(Debug, Clone, PartialEq)]
pub struct TuneResult {
    /// One optimisation per reading, in [`TuneConfig::readings`] order.
    pub readings: Vec<ReadingResult>,
    /// The winner: the tuned factors and reading with the lowest penalised training cost
    /// (the first on a tie).
    pub best: FuzzyOverride,
    /// The held-out comparison.
    pub held_out: HeldOut,
}

/// Tunes every reading of `cfg` on the training draws, picks the best, and evaluates it
/// on the held-out draws. Runs on the current rayon pool.
pub fn run_tune(base: &Scenario, cfg: &TuneConfig, on_progress: ProgressFn) -> Result<TuneResult, TuneError> {
    let readings = (0..cfg.readings.len())
        .map(|i| tune_reading(base, cfg, i, on_progress.clone()))
        .collect::<Result<Vec<_>, _>>()?;
    let winner = readings
        .iter()
        .reduce(|a, b| {
            if b.tuned_cost.penalised < a.tuned_cost.penalised {
                b
            } else {
                a
            }
        })
        .ok_or_else(|| TuneError("no reading to tune".into()))?;
    let best = FuzzyOverride {
        factors: winner.factors,
        inv_ke: winner.reading.inv_ke(),
    };
    let held_out = held_out(base, cfg, best, &|| {});
    Ok(TuneResult {
        readings,
        best,
        held_out,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::Metrics;
    use crate::sweep::SweepStatus;

    fn run(status: SweepStatus, t_end: f64, rms_t: f64, rms_f: f64) -> SweepRun {
        let base = crate::scenario::Scenario::default();
        let mut r = crate::sweep::run_draw(
            &base,
            &base.sweep.draw(1, 0),
            ForceShape::Step,
            ControllerKind::Pd.into(),
        );
        let m: &mut Metrics = r.metrics.as_mut().unwrap();
        m.rms_tangent_error_m = rms_t;
        m.rms_force_error_n = rms_f;
        r.status = status;
        r.t_end = t_end;
        r
    }

    #[test]
    fn costs_and_penalties() {
        let w = CostWeights::default();
        let ok = run(SweepStatus::Completed, 6.0, 2e-3, 0.5);
        assert!((run_cost(&ok, &w) - 2.5).abs() < 1e-12);
        assert_eq!(penalised_run_cost(&ok, &w, 6.0), run_cost(&ok, &w));
        let bad = run(SweepStatus::Diverged("x".into()), 3.0, 1e-3, 1.0);
        assert_eq!(run_cost(&bad, &w), f64::INFINITY);
        assert_eq!(penalised_run_cost(&bad, &w, 6.0), 1.5 * PENALTY);
        // A later divergence is cheaper, and every failure costs more than any success.
        let later = run(SweepStatus::Diverged("x".into()), 5.0, 1e-3, 1.0);
        assert!(penalised_run_cost(&later, &w, 6.0) < penalised_run_cost(&bad, &w, 6.0));
        let huge = run(SweepStatus::Completed, 6.0, 100.0, 1e9);
        assert_eq!(penalised_run_cost(&huge, &w, 6.0), PENALTY);
        assert!(penalised_run_cost(&later, &w, 6.0) > PENALTY);
        // p95 of 19 successes and one failure is infinite, of 20 successes finite.
        let mut v = vec![1.0; 19];
        v.push(f64::INFINITY);
        assert_eq!(cost_quantile(v, 0.95), f64::INFINITY);
        assert_eq!(cost_quantile(vec![1.0; 20], 0.95), 1.0);
    }

    #[test]
    fn factors_are_log_offsets() {
        let b = FuzzySection::default();
        assert_eq!(factors_at(&b, &[0.0; 6]), b);
        let f = factors_at(&b, &[0.0, 0.0, 0.0, 0.0, 0.0, 2f64.ln()]);
        assert!((f.g_uf - 2.0 * b.g_uf).abs() < 1e-9);
        assert_eq!(f.g_ep, b.g_ep);
    }

    #[test]
    fn bad_settings_name_the_option() {
        let ok = TuneConfig::new(1);
        assert!(ok.check().is_ok());
        let e = TuneConfig {
            bound: 1.0,
            ..ok.clone()
        }
        .check()
        .unwrap_err();
        assert!(e.contains("--bound"), "{e}");
        let e = TuneConfig {
            train_draws: 0,
            ..ok.clone()
        }
        .check()
        .unwrap_err();
        assert!(e.contains("--train-draws"), "{e}");
        let e = TuneConfig {
            quantile: 1.5,
            ..ok.clone()
        }
        .check()
        .unwrap_err();
        assert!(e.contains("--quantile"), "{e}");
        let e = TuneConfig { max_iters: 0, ..ok }.check().unwrap_err();
        assert!(e.contains("--max-iters"), "{e}");
    }
}
