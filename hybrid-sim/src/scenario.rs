//! Scenario files (TOML, see `hybrid-sim/scenarios/`): what the plant really is, what the
//! controller believes, the task and the simulation settings. Every section and field is
//! optional and defaults to the values documented here (the simulator's defaults, which
//! the paper does not give); unknown fields are rejected with an error naming them.
//!
//! The force-profile shape (exponential/step) is *not* part of the file: it is a run
//! parameter passed to [`Scenario::build`].

use std::ops::Range;
use std::path::Path;

use nalgebra::Vector2;
use serde::Deserialize;
use thiserror::Error;

use crate::control::fuzzy::{FuzzyGains, FuzzyHybrid, FuzzyLoop, SelfTuningRules};
use crate::control::{HybridCore, PdGains, PdHybrid, PdPair};
use crate::dynamics::{ArmParams, Elbow, JointFriction, KinematicsError};
use crate::environment::{ForceSensor, Wall};
use crate::plant::{Plant, State};
use crate::rules::PaperRules;
use crate::sim::{self, Observer, RunOutcome, SimConfig, SimError};
use crate::trajectory::{ForceProfile, ForceShape, Quintic, TaskReference, TrajectoryError};

/// Errors loading or building a scenario.
#[derive(Debug, Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario file {path}: {source}")]
    Io {
        /// File path.
        path: String,
        /// Underlying error.
        source: std::io::Error,
    },
    /// The file is larger than [`MAX_FILE_BYTES`] or not a regular file.
    #[error("scenario file {path}: {reason}")]
    NotAScenarioFile {
        /// File path.
        path: String,
        /// What is wrong.
        reason: String,
    },
    /// TOML syntax error, unknown field, or wrong type (the message names the field).
    #[error("invalid scenario file: {0}")]
    Parse(toml::de::Error),
    /// A field has an invalid value.
    #[error("invalid value for `{field}`: {reason}")]
    Invalid {
        /// Dotted field path, e.g. `wall.k_e`.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// The start pose cannot be reached.
    #[error("task.start: {0}")]
    Kinematics(KinematicsError),
    /// A trajectory could not be built.
    #[error("task: {0}")]
    Trajectory(TrajectoryError),
    /// An error at a place in a scenario text: `origin:line:column: error`.
    #[error("{origin}:{line}:{column}: {error}")]
    At {
        /// File path, or a description of the text (`built-in scenarios/nominal.toml`).
        origin: String,
        /// 1-based line.
        line: usize,
        /// 1-based column (in characters).
        column: usize,
        /// Byte range in the text.
        span: Range<usize>,
        /// The error.
        error: Box<ScenarioError>,
    },
}

impl ScenarioError {
    /// The error without its location.
    pub fn inner(&self) -> &ScenarioError {
        match self {
            Self::At { error, .. } => error.inner(),
            e => e,
        }
    }

    /// The dotted field the error is about, if any.
    pub fn field(&self) -> Option<&'static str> {
        match self.inner() {
            Self::Invalid { field, .. } => Some(field),
            Self::Kinematics(_) => Some("task.start"),
            _ => None,
        }
    }

    /// Attaches the place in `text` (the TOML the scenario came from) where the error is:
    /// the span of a TOML error, or the value of the field the error names (its table
    /// header, or the top of the file, if the field is not written).
    pub fn located(self, origin: &str, text: &str) -> Self {
        if matches!(self, Self::At { .. } | Self::Io { .. } | Self::NotAScenarioFile { .. }) {
            return self;
        }
        let span = match &self {
            Self::Parse(e) => e.span(),
            _ => self.field().map(|f| field_span(text, f)),
        }
        .unwrap_or(0..0);
        let (line, column) = line_column(text, span.start);
        Self::At {
            origin: origin.to_string(),
            line,
            column,
            span,
            error: Box::new(self),
        }
    }
}

/// A warning about a legitimate but questionable scenario (see [`Scenario::check`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    /// Dotted field path the warning is about.
    pub field: &'static str,
    /// What is questionable, with the numbers.
    pub message: String,
}

impl Warning {
    /// `origin:line:column: field: message`, the field located in `text`.
    pub fn located(&self, origin: &str, text: &str) -> String {
        let (line, column) = line_column(text, field_span(text, self.field).start);
        format!("{origin}:{line}:{column}: `{}`: {}", self.field, self.message)
    }
}

/// 1-based line and column (in characters) of byte `offset` in `text`.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = text.get(..offset).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// Byte span of the value of dotted `field` (`wall.k_e`) in the TOML `text`; the
/// table's header if the key is absent, the start of the text if the table is too (or
/// the text does not parse).
pub fn field_span(text: &str, field: &str) -> Range<usize> {
    let Ok(doc) = toml::de::DeTable::parse(text) else {
        return 0..0;
    };
    let mut table = doc.get_ref();
    let mut best = 0..0;
    for part in field.split('.') {
        let Some((k, v)) = table.iter().find(|(k, _)| k.get_ref().as_ref() == part) else {
            return best;
        };
        best = match v.get_ref() {
            toml::de::DeValue::Table(_) => k.span(),
            _ => v.span(),
        };
        match v.get_ref() {
            toml::de::DeValue::Table(t) => table = t,
            _ => return best,
        }
    }
    best
}

/// Largest scenario file read (bytes); a scenario is a few kilobytes.
pub const MAX_FILE_BYTES: u64 = 1 << 20;

pub use crate::sim::MAX_STEPS;

/// Longest scenario name kept in file names (characters).
pub const MAX_NAME_CHARS: usize = 100;

/// The file-name stem for a scenario `name`: path separators and `.`/`..` components
/// dropped, every character outside `[A-Za-z0-9_.-]` replaced by `_`, no leading `.`,
/// at most [`MAX_NAME_CHARS`] characters, so `<out>/<stem>…` always stays inside `<out>`.
/// `None` when nothing usable is left (e.g. `..`, `/`, or only dots).
pub fn file_stem(name: &str) -> Option<String> {
    let parts: Vec<&str> = name
        .split(['/', '\\'])
        .filter(|p| !p.is_empty() && *p != "." && *p != "..")
        .collect();
    let joined = parts.join("_");
    let cleaned: String = joined
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect();
    let stem: String = cleaned.trim_start_matches('.').chars().take(MAX_NAME_CHARS).collect();
    (!stem.is_empty() && stem.chars().any(|c| c.is_ascii_alphanumeric())).then_some(stem)
}

// Manual `From` impls (not `#[from]`) so that the inner message, already part of the
// outer one, is not repeated as a `source` in diagnostic chains.
impl From<toml::de::Error> for ScenarioError {
    fn from(e: toml::de::Error) -> Self {
        Self::Parse(e)
    }
}

impl From<KinematicsError> for ScenarioError {
    fn from(e: KinematicsError) -> Self {
        Self::Kinematics(e)
    }
}

impl From<TrajectoryError> for ScenarioError {
    fn from(e: TrajectoryError) -> Self {
        Self::Trajectory(e)
    }
}

/// Simulation settings (`[sim]`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimSection {
    /// Simulated duration (s). Default 6.
    pub t_end: f64,
    /// RK4 step (s). Default 1e-4.
    pub dt: f64,
    /// Controller sampling rate (Hz); `1/rate` must be a whole multiple of `dt`. Default 1000.
    pub control_rate_hz: f64,
    /// Divergence guard on |q̇_i| (rad/s). Default 1000.
    pub max_joint_speed: f64,
}

impl Default for SimSection {
    fn default() -> Self {
        let c = SimConfig::default();
        Self {
            t_end: c.t_end,
            dt: c.dt,
            control_rate_hz: 1.0 / c.control_period,
            max_joint_speed: c.max_joint_speed,
        }
    }
}

/// The true arm (`[plant]`): Appendix A plus unmodelled effects.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantSection {
    /// Point payload at the tip of link 2 (kg). Default 0.
    pub payload_kg: f64,
    /// Viscous joint friction per joint (N·m·s/rad). Default [0, 0].
    #[serde(deserialize_with = "exact_pair")]
    pub viscous_friction: [f64; 2],
    /// Coulomb joint friction per joint (N·m). Default [0, 0].
    #[serde(deserialize_with = "exact_pair")]
    pub coulomb_friction: [f64; 2],
}

/// The wall (`[wall]`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WallSection {
    /// Wall location `x_e` along +x (m). Default 1.2.
    pub x_e: f64,
    /// True stiffness `k_e` (N/m). Default 1000.
    pub k_e: f64,
    /// Contact damping (N·s/m), only while in contact, never pulling. Default 0.
    pub damping: f64,
}

impl Default for WallSection {
    fn default() -> Self {
        let w = Wall::default();
        Self {
            x_e: w.x_e,
            k_e: w.k_e,
            damping: w.damping,
        }
    }
}

/// The force sensor (`[sensor]`).
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorSection {
    /// Standard deviation of additive Gaussian noise (N); 0 = noiseless. Default 0.
    pub noise_std_n: f64,
    /// Seed of the noise generator. Default 0.
    pub seed: u64,
}

/// What the controller knows and its settings (`[controller]`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerSection {
    /// Payload the controller's model assumes (kg). Default 0.
    pub payload_kg: f64,
    /// Viscous friction the model assumes (N·m·s/rad). Default [0, 0].
    #[serde(deserialize_with = "exact_pair")]
    pub viscous_friction: [f64; 2],
    /// Coulomb friction the model assumes (N·m). Default [0, 0].
    #[serde(deserialize_with = "exact_pair")]
    pub coulomb_friction: [f64; 2],
    /// Estimate `k̂_e` of the wall stiffness (N/m). Default 1000.
    pub ke_hat: f64,
    /// Proportional gain of every PD loop. Default 100.
    pub kp: f64,
    /// Derivative gain of every PD loop. Default 20.
    pub kv: f64,
    /// Contact is detected at the first sample with sensed force above this (N). Default 0.05.
    pub contact_threshold_n: f64,
    /// Fuzzy controller only, eq. (24): `true` (default, as printed) gives
    /// `a_NZ = (1/k̂_e)(f̈_Nd + u_NZ)`; `false` gives `a_NZ = f̈_Nd/k̂_e + u_NZ` (the fuzzy
    /// term loses the `1/k̂_e`, the feed-forward keeps it).
    pub fuzzy_force_inv_ke: bool,
}

impl Default for ControllerSection {
    fn default() -> Self {
        Self {
            payload_kg: 0.0,
            viscous_friction: [0.0; 2],
            coulomb_friction: [0.0; 2],
            ke_hat: 1000.0,
            kp: 100.0,
            kv: 20.0,
            contact_threshold_n: crate::control::DEFAULT_CONTACT_THRESHOLD,
            fuzzy_force_inv_ke: true,
        }
    }
}

/// Scaling factors of the self-tuning fuzzy controller (`[fuzzy]`), named as in
/// Section 4. Defaults are the paper's values. The position set is used by the tangent
/// loop and by the normal loop before contact; the force set by the normal loop after
/// contact. Inputs are normalised as `clip(−G_e e)`, `clip(−G_ė ė)` (see
/// [`crate::control::fuzzy`] for the sign convention) and `u = G_u α u_f`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FuzzySection {
    /// `G_ep`: error scaling of the position loops (1/m). Default 100.
    pub g_ep: f64,
    /// `G_ėp` (printed "G_ip"): error-rate scaling of the position loops (s/m). Default 5.
    pub g_dep: f64,
    /// `G_up`: output scaling of the position loops (m/s²). Default 200.
    pub g_up: f64,
    /// `G_ef`: error scaling of the force loop (1/N). Default 10.
    pub g_ef: f64,
    /// `G_ėf` (printed as a second "G_ef" / "G_if"): error-rate scaling of the force loop
    /// (s/N). Default 0.05.
    pub g_def: f64,
    /// `G_uf`: output scaling of the force loop (N/s², divided by `k̂_e` in eq. 24).
    /// Default 500.
    pub g_uf: f64,
}

impl Default for FuzzySection {
    fn default() -> Self {
        let p = FuzzyLoop::PAPER_POSITION;
        let f = FuzzyLoop::PAPER_FORCE;
        Self {
            g_ep: p.g_e,
            g_dep: p.g_de,
            g_up: p.g_u,
            g_ef: f.g_e,
            g_def: f.g_de,
            g_uf: f.g_u,
        }
    }
}

impl FuzzySection {
    /// The three channels' scaling factors.
    pub fn gains(&self) -> FuzzyGains {
        let pos = FuzzyLoop {
            g_e: self.g_ep,
            g_de: self.g_dep,
            g_u: self.g_up,
        };
        FuzzyGains {
            tangent: pos,
            normal_position: pos,
            force: FuzzyLoop {
                g_e: self.g_ef,
                g_de: self.g_def,
                g_u: self.g_uf,
            },
        }
    }
}

/// The task (`[task]`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TaskSection {
    /// Start position of the end effector `[x, y]` (m). Default [1.0, 0.2].
    #[serde(deserialize_with = "exact_pair")]
    pub start: [f64; 2],
    /// Start velocity of the end effector `[ẋ, ẏ]` (m/s), also the quintics' ẏ(0). Default [0, 0].
    #[serde(deserialize_with = "exact_pair")]
    pub start_velocity: [f64; 2],
    /// Elbow branch for the start pose: "down" (q2 ≥ 0) or "up". Default "down".
    pub elbow: Elbow,
    /// Final x of the normal approach quintic (m). Default 1.201 (1 mm past the wall).
    pub normal_target_x: f64,
    /// Duration of the normal approach (s). Default 2.
    pub normal_duration_s: f64,
    /// Final y of the tangent quintic (m). Default 1.0.
    pub tangent_target_y: f64,
    /// Duration of the tangent motion (s). Default 5.
    pub tangent_duration_s: f64,
    /// Desired force level `F` (N). Default 10.
    pub force_n: f64,
    /// Time constant `T` of the exponential force profile (s). Default 0.5.
    pub force_time_constant_s: f64,
}

impl Default for TaskSection {
    fn default() -> Self {
        Self {
            start: [1.0, 0.2],
            start_velocity: [0.0, 0.0],
            elbow: Elbow::Down,
            normal_target_x: 1.201,
            normal_duration_s: 2.0,
            tangent_target_y: 1.0,
            tangent_duration_s: 5.0,
            force_n: 10.0,
            force_time_constant_s: 0.5,
        }
    }
}

/// A scenario file.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// Name (free text).
    pub name: String,
    /// Description (free text).
    pub description: String,
    /// Simulation settings.
    pub sim: SimSection,
    /// The true arm.
    pub plant: PlantSection,
    /// The wall.
    pub wall: WallSection,
    /// The force sensor.
    pub sensor: SensorSection,
    /// The controller's knowledge and settings.
    pub controller: ControllerSection,
    /// Scaling factors of the fuzzy controller.
    pub fuzzy: FuzzySection,
    /// The task.
    pub task: TaskSection,
    /// Ranges of `hybrid-sim sweep` (ignored by `run` and `compare`).
    pub sweep: crate::draws::SweepSection,
}

/// Everything needed to run a scenario, built by [`Scenario::build`].
#[derive(Debug, Clone, PartialEq)]
pub struct Setup {
    /// Scenario name.
    pub name: String,
    /// The true system.
    pub plant: Plant,
    /// Sensor noise standard deviation (N) and seed.
    pub sensor_noise: (f64, u64),
    /// Loop settings.
    pub sim: SimConfig,
    /// Initial plant state.
    pub initial: State,
    /// Desired trajectories.
    pub reference: TaskReference,
    /// The controller's model of the arm.
    pub controller_model: ArmParams,
    /// Controller's estimate `k̂_e` (N/m).
    pub ke_hat: f64,
    /// Contact-detection threshold (N).
    pub contact_threshold: f64,
    /// PD gains (all loops).
    pub pd_gains: PdGains,
    /// See [`ControllerSection::fuzzy_force_inv_ke`].
    pub fuzzy_force_inv_ke: bool,
    /// Scaling factors of the fuzzy controller (`[fuzzy]`).
    pub fuzzy_gains: FuzzyGains,
}

impl Setup {
    /// A fresh force sensor for this setup.
    pub fn sensor(&self) -> ForceSensor {
        ForceSensor::with_noise(self.sensor_noise.0, self.sensor_noise.1)
    }

    /// The shared hybrid-controller core (model, reference, `k̂_e`, contact detector).
    pub fn hybrid_core(&self) -> HybridCore {
        HybridCore::new(
            self.controller_model,
            self.reference,
            self.ke_hat,
            self.contact_threshold,
        )
    }

    /// The PD hybrid controller for this setup.
    pub fn pd_controller(&self) -> PdHybrid {
        PdHybrid::new(self.hybrid_core(), self.pd_gains)
    }

    /// The self-tuning fuzzy controller for this setup, with the rule base generated at
    /// compile time from `rules/self_tuning.fz`.
    pub fn fuzzy_controller(&self) -> FuzzyHybrid<PaperRules> {
        self.fuzzy_controller_with(PaperRules)
    }

    /// The fuzzy controller with another implementation of the rule base (tests).
    pub fn fuzzy_controller_with<R: SelfTuningRules>(&self, rules: R) -> FuzzyHybrid<R> {
        FuzzyHybrid::new(self.hybrid_core(), self.fuzzy_gains, self.fuzzy_force_inv_ke, rules)
    }

    /// Runs the setup with the given controller.
    pub fn run(
        &self,
        controller: &mut dyn crate::control::Controller,
        observer: &mut dyn Observer,
    ) -> Result<RunOutcome, SimError> {
        let mut sensor = self.sensor();
        sim::run(&self.plant, &mut sensor, controller, self.initial, &self.sim, observer)
    }
}

/// Which controller to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum ControllerKind {
    /// Conventional PD hybrid controller (eqs. 14–21).
    Pd,
    /// Self-tuning fuzzy hybrid controller (eqs. 22–25), eq. (24) reading taken from the
    /// scenario (`controller.fuzzy_force_inv_ke`, default: as printed).
    Fuzzy,
    /// The fuzzy controller with `fuzzy_force_inv_ke = false` forced, whatever the
    /// scenario says: `a_NZ = f̈_Nd/k̂_e + u_NZ`.
    #[cfg_attr(feature = "cli", value(name = "fuzzy_no_inv_ke", alias = "fuzzy-no-inv-ke"))]
    FuzzyNoInvKe,
}

impl ControllerKind {
    /// The default comparison: PD and fuzzy.
    pub const DEFAULT: [Self; 2] = [Self::Pd, Self::Fuzzy];

    /// Title in figures and summaries.
    pub fn title(self) -> &'static str {
        match self {
            Self::Pd => "PD",
            Self::Fuzzy => "fuzzy (eq. 24 as printed)",
            Self::FuzzyNoInvKe => "fuzzy (no 1/k_e)",
        }
    }

    /// Label in file names, tables and on the command line.
    pub fn label(self) -> &'static str {
        match self {
            Self::Pd => "pd",
            Self::Fuzzy => "fuzzy",
            Self::FuzzyNoInvKe => "fuzzy_no_inv_ke",
        }
    }

    /// The controller for a setup.
    pub fn build(self, setup: &Setup) -> Box<dyn crate::control::Controller> {
        match self {
            Self::Pd => Box::new(setup.pd_controller()),
            Self::Fuzzy => Box::new(setup.fuzzy_controller()),
            Self::FuzzyNoInvKe => {
                let mut c = setup.fuzzy_controller();
                c.inv_ke_on_fuzzy_term = false;
                Box::new(c)
            }
        }
    }
}

fn check(ok: bool, field: &'static str, reason: &str) -> Result<(), ScenarioError> {
    if ok {
        Ok(())
    } else {
        Err(ScenarioError::Invalid {
            field,
            reason: reason.to_string(),
        })
    }
}

fn positive(v: f64, field: &'static str) -> Result<(), ScenarioError> {
    check(
        v.is_finite() && v > 0.0,
        field,
        &format!("must be positive and finite, got {v}"),
    )
}

fn non_negative(v: f64, field: &'static str) -> Result<(), ScenarioError> {
    check(
        v.is_finite() && v >= 0.0,
        field,
        &format!("must be non-negative and finite, got {v}"),
    )
}

fn finite(v: &[f64], field: &'static str) -> Result<(), ScenarioError> {
    check(v.iter().all(|x| x.is_finite()), field, "must be finite")
}

pub use crate::draws::exact_pair;

/// Largest `|λ| dt` of the stiffest contact mode accepted by [`Scenario::check`]; RK4's
/// stability region reaches 2.78 on the negative real axis and 2.83 on the imaginary one.
pub const RK4_STABLE_LIMIT: f64 = 2.5;

/// Above this `|λ| dt` [`Scenario::check`] warns that RK4 is stable but inaccurate
/// (per-step amplitude error of the contact oscillation above ~1e-4).
pub const RK4_ACCURATE_LIMIT: f64 = 0.5;

/// A start inside the wall is refused when its contact force exceeds this many times the
/// desired force `max(|F|, 1 N)` (and warned about otherwise).
pub const START_FORCE_FACTOR: f64 = 10.0;

/// The stiffest contact mode of the arm on the wall, for the RK4 stability check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactMode {
    /// Smallest effective mass of the end effector along the wall normal,
    /// `1/(J M⁻¹ Jᵀ)_NN` over the contact poses checked (kg).
    pub m_eff: f64,
    /// Largest eigenvalue modulus of the contact spring–damper on that mass,
    /// `c/2m + √((c/2m)² + k_e/m)` (1/s).
    pub lambda: f64,
    /// `lambda · dt`.
    pub lambda_dt: f64,
}

/// The scenario text `text` with its name, description, `[fuzzy]` factors and
/// `controller.fuzzy_force_inv_ke` replaced, every other field and comment kept, and
/// `header` (comment lines, without `#`) put first. `text` must be a valid scenario.
pub fn with_fuzzy_factors(
    text: &str,
    header: &str,
    name: &str,
    description: &str,
    factors: &FuzzySection,
    inv_ke: bool,
) -> Result<String, ScenarioError> {
    Scenario::from_toml_str(text)?;
    let mut doc: toml_edit::DocumentMut = text.parse().map_err(|e: toml_edit::TomlError| ScenarioError::Invalid {
        field: "(scenario text)",
        reason: e.to_string(),
    })?;
    doc["name"] = toml_edit::value(name);
    doc["description"] = toml_edit::value(description);
    doc["controller"]["fuzzy_force_inv_ke"] = toml_edit::value(inv_ke);
    let f = &mut doc["fuzzy"];
    for (key, v) in [
        ("g_ep", factors.g_ep),
        ("g_dep", factors.g_dep),
        ("g_up", factors.g_up),
        ("g_ef", factors.g_ef),
        ("g_def", factors.g_def),
        ("g_uf", factors.g_uf),
    ] {
        f[key] = toml_edit::value(v);
    }
    let mut out: String = header.lines().map(|l| format!("# {l}\n")).collect();
    out.push('\n');
    out.push_str(&doc.to_string());
    Ok(out)
}

impl Scenario {
    /// Parses and checks a scenario from TOML text (errors are not located; see
    /// [`Scenario::parse`]). This is the function fuzzed as "scenario TOML → validate":
    /// any text gives `Ok` or `Err`, never a panic.
    pub fn from_toml_str(text: &str) -> Result<Self, ScenarioError> {
        let s: Scenario = toml::from_str(text)?;
        s.validate()?;
        Ok(s)
    }

    /// [`Scenario::from_toml_str`] with the error located in `text` (`origin` names it, a
    /// path or `built-in …`), and the warnings of [`Scenario::check`], located.
    pub fn parse(text: &str, origin: &str) -> Result<(Self, Vec<String>), ScenarioError> {
        let s = Self::from_toml_str(text).map_err(|e| e.located(origin, text))?;
        let warnings = s.check().map_err(|e| e.located(origin, text))?;
        Ok((s, warnings.iter().map(|w| w.located(origin, text)).collect()))
    }

    /// Reads a scenario file (a regular file of at most [`MAX_FILE_BYTES`]) as text.
    pub fn read(path: impl AsRef<Path>) -> Result<String, ScenarioError> {
        use std::io::Read;
        let path = path.as_ref();
        let io = |source| ScenarioError::Io {
            path: path.display().to_string(),
            source,
        };
        let not = |reason: String| ScenarioError::NotAScenarioFile {
            path: path.display().to_string(),
            reason,
        };
        let meta = std::fs::metadata(path).map_err(io)?;
        if !meta.is_file() {
            return Err(not("not a regular file".into()));
        }
        let file = std::fs::File::open(path).map_err(io)?;
        let mut bytes = Vec::new();
        file.take(MAX_FILE_BYTES + 1).read_to_end(&mut bytes).map_err(io)?;
        if bytes.len() as u64 > MAX_FILE_BYTES {
            return Err(not(format!("larger than {MAX_FILE_BYTES} bytes")));
        }
        String::from_utf8(bytes).map_err(|e| not(format!("not UTF-8 text ({e})")))
    }

    /// Reads, parses and checks a scenario file; errors are located (`path:line:column`).
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        Self::load_with_warnings(path).map(|(s, _)| s)
    }

    /// [`Scenario::load`] and the located warnings.
    pub fn load_with_warnings(path: impl AsRef<Path>) -> Result<(Self, Vec<String>), ScenarioError> {
        let path = path.as_ref();
        let text = Self::read(path)?;
        Self::parse(&text, &path.display().to_string())
    }

    /// The file-name stem of this scenario ([`file_stem`] of its name; `fallback`, e.g.
    /// the file's stem, when the name is empty).
    pub fn file_stem(&self, fallback: &str) -> String {
        let name = if self.name.is_empty() { fallback } else { &self.name };
        file_stem(name).unwrap_or_else(|| "scenario".into())
    }

    /// Checks value ranges and set-ups that cannot be simulated; errors name the
    /// offending field.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        self.check().map(|_| ())
    }

    /// [`Scenario::validate`], and warnings for questionable but runnable set-ups.
    pub fn check(&self) -> Result<Vec<Warning>, ScenarioError> {
        if !self.name.is_empty() && file_stem(&self.name).is_none() {
            return Err(ScenarioError::Invalid {
                field: "name",
                reason: format!(
                    "{:?} cannot be made a file name (it has no letter or digit outside path separators and dots)",
                    self.name
                ),
            });
        }
        positive(self.sim.t_end, "sim.t_end")?;
        positive(self.sim.dt, "sim.dt")?;
        positive(self.sim.control_rate_hz, "sim.control_rate_hz")?;
        positive(self.sim.max_joint_speed, "sim.max_joint_speed")?;
        self.check_steps()?;
        non_negative(self.plant.payload_kg, "plant.payload_kg")?;
        for v in self.plant.viscous_friction {
            non_negative(v, "plant.viscous_friction")?;
        }
        for v in self.plant.coulomb_friction {
            non_negative(v, "plant.coulomb_friction")?;
        }
        finite(&[self.wall.x_e], "wall.x_e")?;
        positive(self.wall.k_e, "wall.k_e")?;
        non_negative(self.wall.damping, "wall.damping")?;
        non_negative(self.sensor.noise_std_n, "sensor.noise_std_n")?;
        non_negative(self.controller.payload_kg, "controller.payload_kg")?;
        for v in self.controller.viscous_friction {
            non_negative(v, "controller.viscous_friction")?;
        }
        for v in self.controller.coulomb_friction {
            non_negative(v, "controller.coulomb_friction")?;
        }
        positive(self.controller.ke_hat, "controller.ke_hat")?;
        positive(self.controller.kp, "controller.kp")?;
        positive(self.controller.kv, "controller.kv")?;
        non_negative(self.controller.contact_threshold_n, "controller.contact_threshold_n")?;
        finite(&self.task.start, "task.start")?;
        finite(&self.task.start_velocity, "task.start_velocity")?;
        finite(&[self.task.normal_target_x], "task.normal_target_x")?;
        finite(&[self.task.tangent_target_y], "task.tangent_target_y")?;
        positive(self.task.normal_duration_s, "task.normal_duration_s")?;
        positive(self.task.tangent_duration_s, "task.tangent_duration_s")?;
        finite(&[self.task.force_n], "task.force_n")?;
        positive(self.task.force_time_constant_s, "task.force_time_constant_s")?;
        positive(self.fuzzy.g_ep, "fuzzy.g_ep")?;
        positive(self.fuzzy.g_dep, "fuzzy.g_dep")?;
        positive(self.fuzzy.g_up, "fuzzy.g_up")?;
        positive(self.fuzzy.g_ef, "fuzzy.g_ef")?;
        positive(self.fuzzy.g_def, "fuzzy.g_def")?;
        positive(self.fuzzy.g_uf, "fuzzy.g_uf")?;
        self.sweep.validate().map_err(|e| ScenarioError::Invalid {
            field: e.field,
            reason: e.reason,
        })?;
        self.check_physics()
    }

    /// Step and sample counts: at most [`MAX_STEPS`] RK4 steps, and a controller period
    /// that is a whole multiple of `dt` and no longer than the run.
    fn check_steps(&self) -> Result<(), ScenarioError> {
        let sim = &self.sim;
        let steps = sim.t_end / sim.dt;
        check(
            steps <= MAX_STEPS,
            if sim.dt < crate::integrator::DEFAULT_DT {
                "sim.dt"
            } else {
                "sim.t_end"
            },
            &format!(
                "t_end / dt = {} / {} = {steps:.3e} RK4 steps, more than the limit of {MAX_STEPS:.0e} per run",
                sim.t_end, sim.dt
            ),
        )?;
        let period = 1.0 / sim.control_rate_hz;
        check(
            period <= sim.t_end,
            "sim.control_rate_hz",
            &format!(
                "the controller period 1/{} Hz = {period:.3e} s is longer than the run (t_end = {} s)",
                sim.control_rate_hz, sim.t_end
            ),
        )?;
        let ratio = period / sim.dt;
        let n = ratio.round();
        check(
            n >= 1.0 && (ratio - n).abs() < 1e-6 * n,
            "sim.control_rate_hz",
            &format!(
                "the controller period 1/{} Hz = {period:.3e} s is not a whole multiple of dt = {} s",
                sim.control_rate_hz, sim.dt
            ),
        )
    }

    /// Physically degenerate set-ups: a start deep inside the wall (error; warning when
    /// slightly inside), a contact mode RK4
    /// cannot integrate at `dt` (error) or integrates inaccurately (warning), an
    /// approach that never reaches the wall (warning).
    fn check_physics(&self) -> Result<Vec<Warning>, ScenarioError> {
        let mut warnings = Vec::new();
        let t = &self.task;
        let x_e = self.wall.x_e;
        let p0 = t.start[0] - x_e;
        if p0 > 0.0 {
            let f0 = self.wall.k_e * p0;
            let limit = START_FORCE_FACTOR * t.force_n.abs().max(1.0);
            let what = format!(
                "the start x = {} m is {p0:.4} m inside the wall (wall.x_e = {x_e} m): {f0:.4} N at t = 0",
                t.start[0]
            );
            if f0 > limit {
                return Err(ScenarioError::Invalid {
                    field: "task.start",
                    reason: format!(
                        "{what}, more than {START_FORCE_FACTOR} × the desired force ({limit} N); start outside the wall (x < x_e)"
                    ),
                });
            }
            warnings.push(Warning {
                field: "task.start",
                message: format!("{what} (in contact from the start)"),
            });
        }
        if t.normal_target_x < x_e {
            warnings.push(Warning {
                field: "task.normal_target_x",
                message: format!(
                    "the approach ends at x = {} m, before the wall (x_e = {x_e} m): contact is made only by tracking error",
                    t.normal_target_x
                ),
            });
        }
        if let Some(mode) = self.contact_mode() {
            let dt = self.sim.dt;
            let numbers = format!(
                "k_e = {} N/m, damping {} N·s/m on the smallest effective mass {:.4} kg give |λ| = {:.4e} 1/s, \
                 |λ|·dt = {:.4} at dt = {dt} s",
                self.wall.k_e, self.wall.damping, mode.m_eff, mode.lambda, mode.lambda_dt
            );
            if mode.lambda_dt > RK4_STABLE_LIMIT {
                return Err(ScenarioError::Invalid {
                    field: "wall.k_e",
                    reason: format!(
                        "explicit RK4 is unstable on the contact mode: {numbers} (limit {RK4_STABLE_LIMIT}); \
                         reduce sim.dt below {:.3e} s or the stiffness",
                        RK4_STABLE_LIMIT / mode.lambda
                    ),
                });
            }
            if mode.lambda_dt > RK4_ACCURATE_LIMIT {
                warnings.push(Warning {
                    field: "wall.k_e",
                    message: format!(
                        "RK4 is stable but inaccurate on the contact mode: {numbers} (accurate below {RK4_ACCURATE_LIMIT}); \
                         dt ≤ {:.3e} s recommended",
                        RK4_ACCURATE_LIMIT / mode.lambda
                    ),
                });
            }
        }
        Ok(warnings)
    }

    /// The stiffest contact mode: the effective mass of the true arm along the wall
    /// normal, `m = 1/(J M⁻¹ Jᵀ)_NN` (eqs. 2, 5), minimised over contact poses on the wall
    /// between the start and target heights, and the spring–damper `k_e`, `c` on it.
    /// `None` if no contact pose is reachable (then the wall is never touched).
    pub fn contact_mode(&self) -> Option<ContactMode> {
        let arm = ArmParams::paper().with_payload(self.plant.payload_kg);
        let (y0, y1) = (self.task.start[1], self.task.tangent_target_y);
        let m_eff = (0..=16)
            .filter_map(|i| {
                let y = y0 + (y1 - y0) * f64::from(i) / 16.0;
                let q = arm
                    .inverse_kinematics(&Vector2::new(self.wall.x_e, y), self.task.elbow)
                    .ok()?;
                let m_inv = arm.M(&q).try_inverse()?;
                let j = arm.J(&q);
                let lam_inv = (j * m_inv * j.transpose())[(0, 0)];
                (lam_inv > 0.0 && lam_inv.is_finite()).then(|| 1.0 / lam_inv)
            })
            .fold(f64::INFINITY, f64::min);
        if !m_eff.is_finite() {
            return None;
        }
        let half = self.wall.damping / (2.0 * m_eff);
        let lambda = half + (half * half + self.wall.k_e / m_eff).sqrt();
        Some(ContactMode {
            m_eff,
            lambda,
            lambda_dt: lambda * self.sim.dt,
        })
    }

    /// Builds a runnable [`Setup`] with the given force-profile shape.
    pub fn build(&self, shape: ForceShape) -> Result<Setup, ScenarioError> {
        self.validate()?;
        let plant_arm = ArmParams::paper()
            .with_payload(self.plant.payload_kg)
            .with_friction(JointFriction {
                viscous: Vector2::from(self.plant.viscous_friction),
                coulomb: Vector2::from(self.plant.coulomb_friction),
            });
        let model = ArmParams::paper()
            .with_payload(self.controller.payload_kg)
            .with_friction(JointFriction {
                viscous: Vector2::from(self.controller.viscous_friction),
                coulomb: Vector2::from(self.controller.coulomb_friction),
            });
        let wall = Wall {
            x_e: self.wall.x_e,
            k_e: self.wall.k_e,
            damping: self.wall.damping,
        };
        let t = &self.task;
        let start = Vector2::from(t.start);
        let v0 = Vector2::from(t.start_velocity);
        let q0 = plant_arm.inverse_kinematics(&start, t.elbow)?;
        let qd0 = plant_arm.J_inv(&q0)? * v0;
        let reference = TaskReference {
            normal: Quintic::new(start[0], v0[0], t.normal_target_x, t.normal_duration_s)?,
            tangent: Quintic::new(start[1], v0[1], t.tangent_target_y, t.tangent_duration_s)?,
            force: ForceProfile::new(shape, t.force_n, t.force_time_constant_s)?,
        };
        let pair = PdPair {
            kp: self.controller.kp,
            kv: self.controller.kv,
        };
        Ok(Setup {
            name: self.name.clone(),
            plant: Plant { arm: plant_arm, wall },
            sensor_noise: (self.sensor.noise_std_n, self.sensor.seed),
            sim: SimConfig {
                dt: self.sim.dt,
                control_period: 1.0 / self.sim.control_rate_hz,
                t_end: self.sim.t_end,
                max_joint_speed: self.sim.max_joint_speed,
            },
            initial: State { q: q0, qd: qd0 },
            reference,
            controller_model: model,
            ke_hat: self.controller.ke_hat,
            contact_threshold: self.controller.contact_threshold_n,
            pd_gains: PdGains {
                tangent: pair,
                normal_position: pair,
                normal_force: pair,
            },
            fuzzy_force_inv_ke: self.controller.fuzzy_force_inv_ke,
            fuzzy_gains: self.fuzzy.gains(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fuzzy_factors_are_written_into_any_valid_scenario_text() {
        let f = FuzzySection {
            g_ep: 123.5,
            g_uf: 4.25e5,
            ..FuzzySection::default()
        };
        for text in [
            "",
            "name = \"x\"\n[fuzzy]\ng_ep = 50.0\n",
            "fuzzy = { g_dep = 2.0 }\ncontroller = { kp = 90.0 }\n",
            include_str!("../scenarios/uncertain.toml"),
        ] {
            let out = with_fuzzy_factors(text, "made by a test", "t", "d", &f, false).unwrap();
            assert!(out.starts_with("# made by a test\n"), "{out}");
            let s = Scenario::from_toml_str(&out).unwrap();
            assert_eq!(s.fuzzy, f, "{out}");
            assert!(!s.controller.fuzzy_force_inv_ke);
            assert_eq!((s.name.as_str(), s.description.as_str()), ("t", "d"));
        }
        assert!(with_fuzzy_factors("[wall]\nk_ee = 1.0\n", "", "t", "d", &f, true).is_err());
    }

    #[test]
    fn empty_file_gives_defaults() {
        let s = Scenario::from_toml_str("").unwrap();
        assert_eq!(s, Scenario::default());
        let setup = s.build(ForceShape::Exponential).unwrap();
        let x0 = setup.plant.arm.h(&setup.initial.q);
        assert!((x0 - Vector2::new(1.0, 0.2)).norm() < 1e-12);
        assert_eq!(setup.sim, SimConfig::default());
        assert!(setup.fuzzy_force_inv_ke);
        assert_eq!(setup.fuzzy_gains, FuzzyGains::default());
        let e = Scenario::from_toml_str("[fuzzy]\ng_up = 0.0\n").unwrap_err();
        assert!(e.to_string().contains("fuzzy.g_up"), "{e}");
        let e = Scenario::from_toml_str("[fuzzy]\ng_xx = 1.0\n").unwrap_err();
        assert!(e.to_string().contains("g_xx"), "{e}");
    }

    #[test]
    fn unknown_field_is_named() {
        let e = Scenario::from_toml_str("[wall]\nk_e = 1000.0\nstifness = 3.0\n").unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("stifness"), "{msg}");
        let e = Scenario::from_toml_str("colour = 1\n").unwrap_err();
        assert!(e.to_string().contains("colour"));
    }

    #[test]
    fn wrong_type_and_bad_value_are_named() {
        let e = Scenario::from_toml_str("[wall]\nk_e = \"stiff\"\n").unwrap_err();
        assert!(e.to_string().contains("k_e"), "{e}");
        let e = Scenario::from_toml_str("[wall]\nk_e = -5.0\n").unwrap_err();
        assert!(e.to_string().contains("wall.k_e"), "{e}");
        let e = Scenario::from_toml_str("[sim]\ndt = 1e-4\ncontrol_rate_hz = 0.0\n").unwrap_err();
        assert!(e.to_string().contains("sim.control_rate_hz"), "{e}");
    }

    #[test]
    fn unreachable_start_is_an_error() {
        let s = Scenario::from_toml_str("[task]\nstart = [-3.0, 0.0]\n").unwrap();
        let e = s.build(ForceShape::Step).unwrap_err();
        assert!(matches!(
            e,
            ScenarioError::Kinematics(KinematicsError::OutOfReach { .. })
        ));
    }
}
