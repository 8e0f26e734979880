//! The task environment: a planar wall modelled as a one-sided spring (eq. 3 / eq. 17)
//! and a force sensor reading the contact force.
//!
//! Task frame (Fig. 2): the wall is the plane `x = x_e`; its normal direction `N` is +x and
//! its tangent direction `T` is +y, so the task vector is `x = [x_N, x_T] = [x, y]`.
//! The wall is frictionless: the contact force has no tangent component.

/// The wall `x = x_e` with stiffness `k_e` (eq. 17) and optional contact damping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall {
    /// Static location of the environment along the normal, `x_e` (m).
    pub x_e: f64,
    /// Environmental stiffness `k_e` (N/m).
    pub k_e: f64,
    /// Contact damping `b_e` (N·s/m), active only while in contact; 0 by default.
    pub damping: f64,
}

impl Default for Wall {
    /// `x_e = 1.2 m`, `k_e = 1000 N/m` (Section 4), no damping.
    fn default() -> Self {
        Self {
            x_e: 1.2,
            k_e: 1000.0,
            damping: 0.0,
        }
    }
}

impl Wall {
    /// Normal force `f_N` the end effector exerts on the wall (N, ≥ 0), eq. (17) made
    /// one-sided: `f_N = max(0, k_e (x_N − x_e) + b_e ẋ_N)` while `x_N > x_e`, else 0.
    /// The damping term never makes the wall pull on the end effector.
    pub fn normal_force(&self, x_n: f64, xd_n: f64) -> f64 {
        let pen = x_n - self.x_e;
        if pen > 0.0 {
            (self.k_e * pen + self.damping * xd_n).max(0.0)
        } else {
            0.0
        }
    }

    /// Energy stored in the wall's spring, `½ k_e (x_N − x_e)²` while in contact (J).
    /// The damping and the one-sided clipping only ever remove energy.
    pub fn potential_energy(&self, x_n: f64) -> f64 {
        let pen = (x_n - self.x_e).max(0.0);
        0.5 * self.k_e * pen * pen
    }
}

/// Small deterministic PRNG (SplitMix64) with Box–Muller Gaussian samples. Kept inline
/// so that noise sequences are reproducible from a seed with no external crate.
#[derive(Debug, Clone)]
pub struct SplitMix64 {
    state: u64,
    spare: Option<f64>,
}

impl SplitMix64 {
    /// New generator from a seed.
    pub fn new(seed: u64) -> Self {
        Self {
            state: seed,
            spare: None,
        }
    }

    /// Next raw 64-bit value.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform sample in the open interval (0, 1).
    pub fn next_open01(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// Standard normal sample (Box–Muller, both values used).
    pub fn next_gaussian(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let u1 = self.next_open01();
        let u2 = self.next_open01();
        let r = (-2.0 * u1.ln()).sqrt();
        let th = 2.0 * std::f64::consts::PI * u2;
        self.spare = Some(r * th.sin());
        r * th.cos()
    }
}

/// Force sensor at the end effector reading the normal contact force `f_N`, with optional
/// additive zero-mean Gaussian noise of standard deviation `noise_std` (N), seeded.
#[derive(Debug, Clone)]
pub struct ForceSensor {
    noise_std: f64,
    seed: u64,
    rng: SplitMix64,
}

impl ForceSensor {
    /// A noiseless sensor.
    pub fn ideal() -> Self {
        Self::with_noise(0.0, 0)
    }

    /// A sensor with Gaussian noise `noise_std` (N) drawn from a generator seeded by `seed`.
    pub fn with_noise(noise_std: f64, seed: u64) -> Self {
        Self {
            noise_std,
            seed,
            rng: SplitMix64::new(seed),
        }
    }

    /// Noise standard deviation (N).
    pub fn noise_std(&self) -> f64 {
        self.noise_std
    }

    /// Restarts the noise sequence from the seed.
    pub fn reset(&mut self) {
        self.rng = SplitMix64::new(self.seed);
    }

    /// Reads the true normal force `f_true` (N), adding noise if configured.
    pub fn read(&mut self, f_true: f64) -> f64 {
        if self.noise_std > 0.0 {
            f_true + self.noise_std * self.rng.next_gaussian()
        } else {
            f_true
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_sided_spring() {
        let w = Wall::default();
        assert_eq!(w.normal_force(1.0, 0.3), 0.0);
        assert_eq!(w.normal_force(1.2, 0.3), 0.0);
        assert!((w.normal_force(1.21, 0.0) - 10.0).abs() < 1e-9);
    }

    #[test]
    fn damping_never_pulls() {
        let w = Wall {
            damping: 50.0,
            ..Wall::default()
        };
        assert!((w.normal_force(1.201, 0.01) - 1.5).abs() < 1e-9);
        // leaving fast: spring 1 N, damping −5 N → clamped to 0
        assert_eq!(w.normal_force(1.201, -0.1), 0.0);
        // out of contact: no damping force at all
        assert_eq!(w.normal_force(1.19, 1.0), 0.0);
    }

    #[test]
    fn sensor_noise_is_seeded_and_gaussian() {
        let mut a = ForceSensor::with_noise(0.1, 42);
        let mut b = ForceSensor::with_noise(0.1, 42);
        let xa: Vec<f64> = (0..1000).map(|_| a.read(5.0)).collect();
        let xb: Vec<f64> = (0..1000).map(|_| b.read(5.0)).collect();
        assert_eq!(xa, xb);
        let n = 20000;
        let mut s = ForceSensor::with_noise(1.0, 7);
        let v: Vec<f64> = (0..n).map(|_| s.read(0.0)).collect();
        let mean = v.iter().sum::<f64>() / n as f64;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.03, "{mean}");
        assert!((var - 1.0).abs() < 0.05, "{var}");
        s.reset();
        assert_eq!(s.read(0.0), v[0]);
        assert_eq!(ForceSensor::ideal().read(3.5), 3.5);
    }
}
