//! The drawn part of a sweep's set-up: the `[sweep]` ranges of a scenario file and the
//! draws from them. A draw depends only on the seed, its index and the ranges.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use serde::Deserialize;

/// An invalid `[sweep]` range (the scenario reports it as an invalid field).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid value for `{field}`: {reason}")]
pub struct RangeError {
    /// Dotted field path, e.g. `sweep.k_e`.
    pub field: &'static str,
    /// What is wrong.
    pub reason: String,
}

/// Deserialises a `[f64; 2]` field from an array of exactly two numbers (serde's
/// fixed-size arrays would ignore extra elements).
pub fn exact_pair<'de, D: serde::Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
    let v: Vec<f64> = Vec::deserialize(d)?;
    match v[..] {
        [a, b] => Ok([a, b]),
        _ => Err(serde::de::Error::invalid_length(
            v.len(),
            &"an array of exactly 2 numbers",
        )),
    }
}

/// How the wall stiffness is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum StiffnessDistribution {
    /// `ln k_e` uniform on `[ln lo, ln hi]` (default: every factor of stiffness equally
    /// represented, 300–5000 N/m spans a factor of 17).
    LogUniform,
    /// `k_e` uniform on `[lo, hi]`.
    Uniform,
}

/// Ranges of a sweep (`[sweep]` section of a scenario file). Every range is `[lo, hi]`
/// with `lo ≤ hi` (`lo = hi` fixes the parameter); draws are uniform on the range,
/// except the wall stiffness (see [`StiffnessDistribution`]). The base scenario supplies
/// everything that is not drawn; the controller's model is never changed by a draw.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SweepSection {
    /// Unmodelled point payload at the tip of link 2 of the true arm (kg), written to
    /// `plant.payload_kg`. Default [0, 3].
    #[serde(deserialize_with = "exact_pair")]
    pub payload_kg: [f64; 2],
    /// Unmodelled viscous joint friction of the true arm (N·m·s/rad), one value drawn
    /// per run and applied to both joints (`plant.viscous_friction`). Default [0, 5].
    #[serde(deserialize_with = "exact_pair")]
    pub viscous_friction: [f64; 2],
    /// True wall stiffness `k_e` (N/m), `wall.k_e`. Default [300, 5000].
    #[serde(deserialize_with = "exact_pair")]
    pub k_e: [f64; 2],
    /// Distribution of `k_e`: "log-uniform" (default) or "uniform".
    pub k_e_distribution: StiffnessDistribution,
    /// The controller's estimate `k̂_e` (N/m), fixed for every draw
    /// (`controller.ke_hat`). Default 1000.
    pub ke_hat: f64,
    /// Desired force level `F` (N), `task.force_n`. Default [5, 20].
    #[serde(deserialize_with = "exact_pair")]
    pub force_n: [f64; 2],
    /// How far past the wall the normal approach quintic aims (mm):
    /// `task.normal_target_x = wall.x_e + overshoot`. Default [0.5, 5].
    #[serde(deserialize_with = "exact_pair")]
    pub overshoot_mm: [f64; 2],
}

impl Default for SweepSection {
    fn default() -> Self {
        Self {
            payload_kg: [0.0, 3.0],
            viscous_friction: [0.0, 5.0],
            k_e: [300.0, 5000.0],
            k_e_distribution: StiffnessDistribution::LogUniform,
            ke_hat: 1000.0,
            force_n: [5.0, 20.0],
            overshoot_mm: [0.5, 5.0],
        }
    }
}

fn invalid(field: &'static str, reason: String) -> RangeError {
    RangeError { field, reason }
}

fn check_range(r: [f64; 2], field: &'static str, min: f64, min_inclusive: bool) -> Result<(), RangeError> {
    let [lo, hi] = r;
    if !(lo.is_finite() && hi.is_finite()) {
        return Err(invalid(field, format!("bounds must be finite, got [{lo}, {hi}]")));
    }
    if lo > hi {
        return Err(invalid(
            field,
            format!("lower bound {lo} is above the upper bound {hi} (expected [lo, hi])"),
        ));
    }
    let ok = if min_inclusive { lo >= min } else { lo > min };
    if !ok {
        let rel = if min_inclusive { "≥" } else { ">" };
        return Err(invalid(field, format!("lower bound must be {rel} {min}, got {lo}")));
    }
    Ok(())
}

impl StiffnessDistribution {
    /// Label in scenario files, summaries and on the command line.
    pub fn label(self) -> &'static str {
        match self {
            Self::LogUniform => "log-uniform",
            Self::Uniform => "uniform",
        }
    }
}

impl SweepSection {
    /// Checks the ranges; errors name the field (`sweep.<name>`).
    pub fn validate(&self) -> Result<(), RangeError> {
        check_range(self.payload_kg, "sweep.payload_kg", 0.0, true)?;
        check_range(self.viscous_friction, "sweep.viscous_friction", 0.0, true)?;
        check_range(self.k_e, "sweep.k_e", 0.0, false)?;
        if !(self.ke_hat.is_finite() && self.ke_hat > 0.0) {
            return Err(invalid(
                "sweep.ke_hat",
                format!("must be positive and finite, got {}", self.ke_hat),
            ));
        }
        check_range(self.force_n, "sweep.force_n", 0.0, false)?;
        check_range(self.overshoot_mm, "sweep.overshoot_mm", f64::NEG_INFINITY, false)?;
        Ok(())
    }

    /// Draw `index` of a sweep seeded with `seed` (see the module documentation).
    pub fn draw(&self, seed: u64, index: usize) -> Draw {
        let mut rng = Pcg64::seed_from_u64(draw_seed(seed, index as u64));
        let mut uniform = |[lo, hi]: [f64; 2]| {
            let u: f64 = rng.random();
            lo + (hi - lo) * u
        };
        let payload_kg = uniform(self.payload_kg);
        let viscous_friction = uniform(self.viscous_friction);
        let k_e = match self.k_e_distribution {
            StiffnessDistribution::Uniform => uniform(self.k_e),
            StiffnessDistribution::LogUniform => uniform([self.k_e[0].ln(), self.k_e[1].ln()])
                .exp()
                .clamp(self.k_e[0], self.k_e[1]),
        };
        let force_n = uniform(self.force_n);
        let overshoot_mm = uniform(self.overshoot_mm);
        let sensor_seed = rng.random();
        Draw {
            index,
            payload_kg,
            viscous_friction,
            k_e,
            ke_hat: self.ke_hat,
            force_n,
            overshoot_mm,
            sensor_seed,
        }
    }
}

/// Seed of draw `index`: SplitMix64's finaliser applied to `seed` and then to the sum
/// with the index (distinct, well-mixed seeds for neighbouring indices and seeds).
pub fn draw_seed(seed: u64, index: u64) -> u64 {
    fn mix(mut z: u64) -> u64 {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    mix(mix(seed).wrapping_add(index))
}

/// One drawn plant/environment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Draw {
    /// Index of the draw in the sweep.
    pub index: usize,
    /// True tip payload (kg).
    pub payload_kg: f64,
    /// True viscous friction of both joints (N·m·s/rad).
    pub viscous_friction: f64,
    /// True wall stiffness (N/m).
    pub k_e: f64,
    /// The controller's stiffness estimate (N/m).
    pub ke_hat: f64,
    /// Desired force level (N).
    pub force_n: f64,
    /// Approach overshoot past the wall (mm).
    pub overshoot_mm: f64,
    /// Seed of the force-sensor noise (used only if the base scenario has noise).
    pub sensor_seed: u64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_are_in_range_and_reproducible() {
        let r = SweepSection::default();
        for i in 0..500 {
            let d = r.draw(7, i);
            assert_eq!(d, r.draw(7, i));
            assert!((0.0..=3.0).contains(&d.payload_kg));
            assert!((0.0..=5.0).contains(&d.viscous_friction));
            assert!((300.0..=5000.0).contains(&d.k_e));
            assert!((5.0..=20.0).contains(&d.force_n));
            assert!((0.5..=5.0).contains(&d.overshoot_mm));
            assert_eq!(d.ke_hat, 1000.0);
        }
        assert_ne!(r.draw(7, 0), r.draw(7, 1));
        assert_ne!(r.draw(7, 0).k_e, r.draw(8, 0).k_e);
        // Log-uniform: about half the draws below the geometric mean of the bounds.
        let gm = (300.0f64 * 5000.0).sqrt();
        let below = (0..2000).filter(|&i| r.draw(1, i).k_e < gm).count();
        assert!((900..1100).contains(&below), "{below}");
        let fixed = SweepSection {
            payload_kg: [1.5, 1.5],
            ..SweepSection::default()
        };
        assert_eq!(fixed.draw(3, 4).payload_kg, 1.5);
    }

    #[test]
    fn bad_ranges_name_the_field() {
        let bad = SweepSection {
            force_n: [20.0, 5.0],
            ..SweepSection::default()
        };
        assert!(bad.validate().unwrap_err().to_string().contains("sweep.force_n"));
        let bad = SweepSection {
            k_e: [0.0, 5.0],
            ..SweepSection::default()
        };
        assert!(bad.validate().unwrap_err().to_string().contains("sweep.k_e"));
        assert!(SweepSection::default().validate().is_ok());
    }
}
