//! Desired trajectories: the quintic position trajectory of eq. (26) and the desired
//! normal force profiles `f_Nd(t)` (exponential and step) of Section 4.

use thiserror::Error;

/// Errors building a trajectory.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TrajectoryError {
    /// Duration must be positive and finite.
    #[error("trajectory duration t_f must be positive and finite, got {0}")]
    BadDuration(f64),
    /// Time constant must be positive and finite.
    #[error("force time constant T must be positive and finite, got {0}")]
    BadTimeConstant(f64),
    /// Some input is not finite.
    #[error("trajectory parameter `{0}` is not finite")]
    NonFinite(&'static str),
}

/// A sample of a scalar trajectory: value and its first two time derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    /// Value.
    pub pos: f64,
    /// First derivative.
    pub vel: f64,
    /// Second derivative.
    pub acc: f64,
}

/// Fifth-order polynomial of eq. (26),
/// `y(t) = a0 + a1 t + a2 t² + a3 t³ + a4 t⁴ + a5 t⁵`, with the coefficients exactly as
/// printed: `a0 = y(0)`, `a1 = ẏ(0)`, `a2 = 0`,
/// `a3 = 10 Δ/t_f³ − 6 ẏ(0)/t_f²`, `a4 = −15 Δ/t_f⁴ + 8 ẏ(0)/t_f³`,
/// `a5 = 6 Δ/t_f⁵ − 3 ẏ(0)/t_f⁴`, `Δ = y(f) − y(0)`.
/// These give zero initial acceleration and zero final velocity and acceleration.
/// For `t > t_f` the trajectory holds `y(f)` with zero velocity and acceleration;
/// for `t < 0` it is evaluated at `t = 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quintic {
    /// Coefficients `a0..a5`.
    pub a: [f64; 6],
    /// Duration `t_f` (s).
    pub tf: f64,
    /// Final position `y(f)`.
    pub y_final: f64,
}

impl Quintic {
    /// Builds eq. (26) from `y(0)`, `ẏ(0)`, `y(f)` and `t_f`.
    pub fn new(y0: f64, yd0: f64, yf: f64, tf: f64) -> Result<Self, TrajectoryError> {
        if !(tf.is_finite() && tf > 0.0) {
            return Err(TrajectoryError::BadDuration(tf));
        }
        for (v, n) in [(y0, "y(0)"), (yd0, "ẏ(0)"), (yf, "y(f)")] {
            if !v.is_finite() {
                return Err(TrajectoryError::NonFinite(n));
            }
        }
        let d = yf - y0;
        let a = [
            y0,
            yd0,
            0.0,
            10.0 * d / tf.powi(3) - 6.0 * yd0 / tf.powi(2),
            -15.0 * d / tf.powi(4) + 8.0 * yd0 / tf.powi(3),
            6.0 * d / tf.powi(5) - 3.0 * yd0 / tf.powi(4),
        ];
        Ok(Self { a, tf, y_final: yf })
    }

    /// Position, velocity and acceleration at time `t`.
    pub fn eval(&self, t: f64) -> Sample {
        if t >= self.tf {
            return Sample {
                pos: self.y_final,
                vel: 0.0,
                acc: 0.0,
            };
        }
        let t = t.max(0.0);
        let a = &self.a;
        let pos = a[0] + t * (a[1] + t * (a[2] + t * (a[3] + t * (a[4] + t * a[5]))));
        let vel = a[1] + t * (2.0 * a[2] + t * (3.0 * a[3] + t * (4.0 * a[4] + t * 5.0 * a[5])));
        let acc = 2.0 * a[2] + t * (6.0 * a[3] + t * (12.0 * a[4] + t * 20.0 * a[5]));
        Sample { pos, vel, acc }
    }
}

/// Shape of the desired normal force `f_Nd`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum ForceShape {
    /// `F (1 − e^{−(t − t_sw)/T})` (Figs. 6–7).
    #[serde(alias = "exp")]
    #[cfg_attr(feature = "cli", value(name = "exp", alias = "exponential"))]
    Exponential,
    /// `F` for `t ≥ t_sw` (Figs. 8–9).
    Step,
}

impl ForceShape {
    /// Both shapes, in the order of the paper's figures.
    pub const ALL: [Self; 2] = [Self::Exponential, Self::Step];

    /// Label in file names, tables and on the command line (`exp` / `step`).
    pub fn label(self) -> &'static str {
        match self {
            Self::Exponential => "exp",
            Self::Step => "step",
        }
    }

    /// Title in figures (`exponential force` / `step force`).
    pub fn title(self) -> &'static str {
        match self {
            Self::Exponential => "exponential force",
            Self::Step => "step force",
        }
    }
}

/// Desired normal force profile `f_Nd(t)`, started at the contact-detection time `t_sw`.
/// Before `t_sw` (or while no contact has been detected) it is zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ForceProfile {
    /// `f_Nd = F (1 − e^{−(t − t_sw)/T})`, `ḟ = (F/T) e^{−s/T}`, `f̈ = −(F/T²) e^{−s/T}`.
    Exponential {
        /// Final force `F` (N).
        f: f64,
        /// Time constant `T` (s).
        tau: f64,
    },
    /// `f_Nd = F` for `t ≥ t_sw`; derivatives zero (the impulse at `t_sw` is not modelled).
    Step {
        /// Force level `F` (N).
        f: f64,
    },
}

impl ForceProfile {
    /// Builds a profile of the given shape; `tau` is used only by the exponential.
    pub fn new(shape: ForceShape, f: f64, tau: f64) -> Result<Self, TrajectoryError> {
        if !f.is_finite() {
            return Err(TrajectoryError::NonFinite("F"));
        }
        match shape {
            ForceShape::Exponential => {
                if !(tau.is_finite() && tau > 0.0) {
                    return Err(TrajectoryError::BadTimeConstant(tau));
                }
                Ok(Self::Exponential { f, tau })
            }
            ForceShape::Step => Ok(Self::Step { f }),
        }
    }

    /// Final (steady) force level `F` (N).
    pub fn final_force(&self) -> f64 {
        match *self {
            Self::Exponential { f, .. } | Self::Step { f } => f,
        }
    }

    /// Shape of this profile.
    pub fn shape(&self) -> ForceShape {
        match self {
            Self::Exponential { .. } => ForceShape::Exponential,
            Self::Step { .. } => ForceShape::Step,
        }
    }

    /// `f_Nd`, `ḟ_Nd`, `f̈_Nd` at time `t` given the switching time `t_sw`
    /// (`None`: no contact yet, all zero).
    pub fn eval(&self, t: f64, t_sw: Option<f64>) -> Sample {
        let Some(t_sw) = t_sw else {
            return Sample::default();
        };
        let s = t - t_sw;
        if s < 0.0 {
            return Sample::default();
        }
        match *self {
            Self::Exponential { f, tau } => {
                let e = (-s / tau).exp();
                Sample {
                    pos: f * (1.0 - e),
                    vel: f / tau * e,
                    acc: -f / (tau * tau) * e,
                }
            }
            Self::Step { f } => Sample {
                pos: f,
                vel: 0.0,
                acc: 0.0,
            },
        }
    }
}

/// Complete task reference: normal (x) and tangent (y) quintics and the force profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskReference {
    /// Desired normal position `x_Nd(t)` used in free motion (eq. 16).
    pub normal: Quintic,
    /// Desired tangent position `x_Td(t)` (eq. 15).
    pub tangent: Quintic,
    /// Desired normal force `f_Nd(t)` used after contact (eq. 20/21).
    pub force: ForceProfile,
}

impl TaskReference {
    /// Desired task position `[x_Nd, x_Td]` samples at `t`.
    pub fn position(&self, t: f64) -> [Sample; 2] {
        [self.normal.eval(t), self.tangent.eval(t)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quintic_boundary_conditions() {
        for &(y0, yd0, yf, tf) in &[(0.2, 0.0, 1.0, 5.0), (1.0, 0.3, 1.201, 2.0), (-1.0, -2.0, 3.0, 0.7)] {
            let q = Quintic::new(y0, yd0, yf, tf).unwrap();
            let s0 = q.eval(0.0);
            assert_eq!(s0.pos, y0);
            assert_eq!(s0.vel, yd0);
            assert_eq!(s0.acc, 0.0);
            // evaluate the polynomial at t_f itself (just below, to bypass the clamp)
            let sf = q.eval(tf * (1.0 - 1e-12));
            assert!((sf.pos - yf).abs() < 1e-9);
            assert!(sf.vel.abs() < 1e-9);
            assert!(sf.acc.abs() < 1e-8);
            let after = q.eval(tf + 3.0);
            assert_eq!(
                after,
                Sample {
                    pos: yf,
                    vel: 0.0,
                    acc: 0.0
                }
            );
        }
    }

    #[test]
    fn quintic_derivatives_consistent() {
        let q = Quintic::new(0.2, 0.1, 1.0, 5.0).unwrap();
        let h = 1e-6;
        for k in 1..50 {
            let t = k as f64 * 0.1;
            let s = q.eval(t);
            let vfd = (q.eval(t + h).pos - q.eval(t - h).pos) / (2.0 * h);
            let afd = (q.eval(t + h).vel - q.eval(t - h).vel) / (2.0 * h);
            assert!((vfd - s.vel).abs() < 1e-8);
            assert!((afd - s.acc).abs() < 1e-7);
        }
    }

    #[test]
    fn quintic_rejects_bad_duration() {
        assert!(Quintic::new(0.0, 0.0, 1.0, 0.0).is_err());
        assert!(Quintic::new(0.0, 0.0, 1.0, f64::NAN).is_err());
        assert!(Quintic::new(f64::INFINITY, 0.0, 1.0, 1.0).is_err());
    }

    #[test]
    fn force_profiles() {
        let p = ForceProfile::new(ForceShape::Exponential, 10.0, 0.5).unwrap();
        assert_eq!(p.eval(3.0, None), Sample::default());
        assert_eq!(p.eval(1.0, Some(2.0)), Sample::default());
        let s = p.eval(2.0, Some(2.0));
        assert_eq!(s.pos, 0.0);
        assert!((s.vel - 20.0).abs() < 1e-12);
        assert!((s.acc + 40.0).abs() < 1e-12);
        let s = p.eval(2.5, Some(2.0));
        assert!((s.pos - 10.0 * (1.0 - (-1.0f64).exp())).abs() < 1e-12);
        let h = 1e-6;
        let vfd = (p.eval(2.7 + h, Some(2.0)).pos - p.eval(2.7 - h, Some(2.0)).pos) / (2.0 * h);
        assert!((vfd - p.eval(2.7, Some(2.0)).vel).abs() < 1e-6);
        let st = ForceProfile::new(ForceShape::Step, 10.0, f64::NAN).unwrap();
        assert_eq!(st.eval(1.9, Some(2.0)).pos, 0.0);
        assert_eq!(st.eval(2.0, Some(2.0)).pos, 10.0);
        assert_eq!(st.final_force(), 10.0);
        assert!(ForceProfile::new(ForceShape::Exponential, 10.0, 0.0).is_err());
    }
}
