//! The self-tuning fuzzy hybrid force/position controller of Section 3 (eqs. 22–25).
//!
//! Each channel is a fuzzy PD-type loop with an on-line output scaling factor `α`
//! (Mudi & Pal's gain-updating scheme, Fig. 4):
//!
//! ```text
//! e_n  = clip(−G_e · e,  [−1, 1])      (e  = x_d − x  or f_d − f, eqs. 13 / 20)
//! ė_n  = clip(−G_ė · ė,  [−1, 1])
//! (u_f, α) = self_tuning(e_n, ė_n)     (Table 1 → u_f, Table 2 → α)
//! u    = G_u · α · u_f                  (eqs. 24–25)
//! ```
//!
//! **Sign convention.** Table 1 as printed is odd-symmetric and zero on the line
//! `e = −ė`, i.e. `u_f ≈ −(e + ė)`. Fed with the paper's error `e = x_d − x` (eq. 13) it
//! would be positive feedback and the loop would diverge. The tables are kept exactly as
//! printed (`rules/self_tuning.fz`) and this controller feeds them the *negated*
//! normalised errors (`x − x_d`, `f − f_d`): `e_n = −G_e e`, `ė_n = −G_ė ė`. That makes
//! `u_f ≈ G_e e + G_ė ė`, a stabilising PD-like law. Table 2 (`α`) is even-symmetric,
//! `α(−e, −ė) = α(e, ė)`, so the negation does not change `α`.
//!
//! Channels (one [`FuzzyLoop`] each; they are stateless, so "one instance per channel"
//! is one gain set per channel):
//! * tangent, always: `a_TZ = ẍ_Td + u_TZ` (eq. 25; the printed `q̈_dT` is read as the
//!   task-space `ẍ_Td`), position gains;
//! * normal, `t < t_sw`: position control `a_N = ẍ_Nd + u_N` with the position gains
//!   (the paper gives no fuzzy law for free motion; this mirrors eq. 16);
//! * normal, `t ≥ t_sw`: force control, eq. (24) as printed (default,
//!   `inv_ke_on_fuzzy_term = true`): `a_NZ = (1/k̂_e)(f̈_Nd + u_NZ)`; with the scenario
//!   option `fuzzy_force_inv_ke = false`: `a_NZ = f̈_Nd/k̂_e + u_NZ` (the feed-forward
//!   keeps its `1/k̂_e`, the fuzzy term does not), force gains.
//!
//! Then `τ` from eq. (22) (= eq. 10 with `ast = [a_NZ, a_TZ]`).
//!
//! The inference itself is abstracted by [`SelfTuningRules`] so that the production
//! controller uses the code generated at compile time from `rules/self_tuning.fz` by
//! `fuzzy::fuzzy!` ([`crate::rules::PaperRules`]) while tests can plug in the
//! interpreter or a hand-written law.

use nalgebra::Vector2;

use crate::dynamics::Trig;

use super::{Alphas, Command, ControlError, Controller, HybridCore, Measurement, Mode, TaskContext};

/// The fuzzy inference of the self-tuning controller: Tables 1 and 2 evaluated at
/// normalised inputs `(e, ė) ∈ [−1, 1]²`, returning `(u_f, α)` with `u_f ∈ [−1, 1]` and
/// `α ∈ [0, 1]`. Inputs are already clipped by the caller.
pub trait SelfTuningRules {
    /// `(u_f, α)` at the normalised error `e` and error rate `de`.
    fn infer(&self, e: f64, de: f64) -> (f64, f64);
}

impl<F: Fn(f64, f64) -> (f64, f64)> SelfTuningRules for F {
    fn infer(&self, e: f64, de: f64) -> (f64, f64) {
        self(e, de)
    }
}

/// Scaling factors of one fuzzy loop.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct FuzzyLoop {
    /// Input scaling of the error, `G_e`.
    pub g_e: f64,
    /// Input scaling of the error rate, `G_ė`.
    pub g_de: f64,
    /// Output scaling `G_u`.
    pub g_u: f64,
}

impl FuzzyLoop {
    /// Position loops (Section 4): `G_ep = 100`, `G_ėp = 5` (printed "G_ip"), `G_up = 200`.
    pub const PAPER_POSITION: Self = Self {
        g_e: 100.0,
        g_de: 5.0,
        g_u: 200.0,
    };
    /// Force loop (Section 4): `G_ef = 10`, `G_ėf = 0.05` (printed as a second "G_ef",
    /// "G_if" in the step-force paragraph), `G_uf = 500`.
    pub const PAPER_FORCE: Self = Self {
        g_e: 10.0,
        g_de: 0.05,
        g_u: 500.0,
    };

    /// Normalised, sign-flipped inputs fed to the tables: `(clip(−G_e e), clip(−G_ė ė))`.
    /// The negation is the sign convention described in the [module docs](self).
    #[inline]
    pub fn normalise(&self, e: f64, de: f64) -> (f64, f64) {
        ((-self.g_e * e).clamp(-1.0, 1.0), (-self.g_de * de).clamp(-1.0, 1.0))
    }

    /// The loop's action `(u, α)` with `u = G_u α u_f` for the error `e` and rate `ė` in
    /// the paper's convention (`e = desired − actual`).
    #[inline]
    pub fn action<R: SelfTuningRules + ?Sized>(&self, rules: &R, e: f64, de: f64) -> (f64, f64) {
        let (en, den) = self.normalise(e, de);
        let (uf, alpha) = rules.infer(en, den);
        (self.g_u * alpha * uf, alpha)
    }
}

/// Scaling factors of the three channels (`[fuzzy]` section of a scenario file).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FuzzyGains {
    /// Tangent position loop (eq. 25).
    pub tangent: FuzzyLoop,
    /// Normal position loop in free motion (`t < t_sw`).
    pub normal_position: FuzzyLoop,
    /// Normal force loop after contact (eq. 24).
    pub force: FuzzyLoop,
}

impl Default for FuzzyGains {
    /// The paper's values: position `100 / 5 / 200`, force `10 / 0.05 / 500`.
    fn default() -> Self {
        Self {
            tangent: FuzzyLoop::PAPER_POSITION,
            normal_position: FuzzyLoop::PAPER_POSITION,
            force: FuzzyLoop::PAPER_FORCE,
        }
    }
}

/// Self-tuning fuzzy hybrid force/position controller (eqs. 22–25), generic over the
/// fuzzy inference (see the [module docs](self) for the exact laws and sign convention).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FuzzyHybrid<R> {
    /// Shared hybrid machinery (contact latch, errors, eq. 22 torque).
    pub core: HybridCore,
    /// Scaling factors.
    pub gains: FuzzyGains,
    /// Eq. (24) reading: `true` = `(1/k̂_e)(f̈_Nd + u_NZ)` as printed; `false` =
    /// `f̈_Nd/k̂_e + u_NZ`.
    pub inv_ke_on_fuzzy_term: bool,
    /// Tables 1 and 2.
    pub rules: R,
}

impl<R: SelfTuningRules> FuzzyHybrid<R> {
    /// New fuzzy hybrid controller.
    pub fn new(core: HybridCore, gains: FuzzyGains, inv_ke_on_fuzzy_term: bool, rules: R) -> Self {
        Self {
            core,
            gains,
            inv_ke_on_fuzzy_term,
            rules,
        }
    }

    /// Task acceleration `ast = [a_NZ, a_TZ]` and the two `α`s for a context.
    pub fn task_acceleration(&self, ctx: &TaskContext) -> (Vector2<f64>, Alphas) {
        let g = &self.gains;
        let (u_t, alpha_t) = g.tangent.action(&self.rules, ctx.e_pos[1], ctx.e_pos_dot[1]);
        let a_t = ctx.desired[1].acc + u_t;
        let (a_n, alpha_n) = match ctx.mode {
            Mode::Free => {
                let (u_n, alpha) = g.normal_position.action(&self.rules, ctx.e_pos[0], ctx.e_pos_dot[0]);
                (ctx.desired[0].acc + u_n, alpha)
            }
            Mode::Contact => {
                let (u_n, alpha) = g.force.action(&self.rules, ctx.e_force, ctx.e_force_dot);
                let a = if self.inv_ke_on_fuzzy_term {
                    (ctx.force_d.acc + u_n) / self.core.ke_hat
                } else {
                    ctx.force_d.acc / self.core.ke_hat + u_n
                };
                (a, alpha)
            }
        };
        (
            Vector2::new(a_n, a_t),
            Alphas {
                normal: Some(alpha_n),
                tangent: Some(alpha_t),
            },
        )
    }
}

impl<R: SelfTuningRules> Controller for FuzzyHybrid<R> {
    fn name(&self) -> &str {
        "fuzzy"
    }

    fn reset(&mut self) {
        self.core.reset();
    }

    fn update(&mut self, t: f64, meas: &Measurement) -> Result<Command, ControlError> {
        self.update_with_trig(t, meas, &Trig::new(&meas.q))
    }

    fn update_with_trig(&mut self, t: f64, meas: &Measurement, trig: &Trig) -> Result<Command, ControlError> {
        let ctx = self.core.context_with_trig(t, meas, trig)?;
        let (a, alpha) = self.task_acceleration(&ctx);
        self.core.command(&ctx, meas, a, alpha)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A linear stand-in for Table 1 with the printed sign (`u ≈ −(e + ė)`), α = 1.
    fn linear(e: f64, de: f64) -> (f64, f64) {
        ((-(e + de) * 0.5).clamp(-1.0, 1.0), 1.0)
    }

    #[test]
    fn negated_inputs_give_negative_feedback() {
        let l = FuzzyLoop::PAPER_POSITION;
        // behind the target (e = x_d − x > 0): the action must push forward (u > 0)
        let (u, a) = l.action(&linear, 0.001, 0.0);
        assert!(u > 0.0 && a == 1.0, "{u}");
        let (u, _) = l.action(&linear, -0.001, 0.0);
        assert!(u < 0.0);
        // moving faster than the reference (ė = ẋ_d − ẋ < 0 while e = 0) is braked
        let (u, _) = l.action(&linear, 0.0, -0.01);
        assert!(u < 0.0);
        // saturation of the normalised inputs
        assert_eq!(l.normalise(1.0, -1.0), (-1.0, 1.0));
    }
}
