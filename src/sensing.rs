//! What a controller measures instead of the true state: a simulated IMU on a planar pendulum
//! body (gyro rate and accelerometer, with seeded noise and bias) and the tilt Kalman filter of
//! Farooqui and Tiwari 2022 (eqs. (19)–(21)): predict x̂⁻ = x̂ + h u_k, σ⁻ = σ + Q; update
//! G = σ⁻/(σ⁻ + ρ), x̂ = x̂⁻ + G (z_k − x̂⁻), σ = (1 − G) σ⁻. The controller gets the state with
//! the angle replaced by the estimate and the angle rate by the gyro; encoders (position and its
//! rate) are exact.
//!
//! Accelerometer: the specific force f = a − g at the IMU, `height_m` up the body from the axle,
//! in body axes; at rest it reads g along the body's z, so the tilt from it is
//! atan2(−f_bx, f_bz). Accelerations come from the state's rates differenced over one physics step.
//!
//! Reference: Farooqui, U. A. and Tiwari, C. M., "A dynamical model of a mobile inverted pendulum
//! with linear and non linear controllers with time difference", Vol. 71 No. 4, 1044–1062, 2022.

use nalgebra::DVector;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::Deserialize;

/// `[sensors]` as written.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SensorsSection {
    pub imu: ImuSection,
    pub kalman: Option<KalmanSection>,
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ImuSection {
    /// The states of the axle's forward position and the body's tilt (their rates are found by
    /// name: `{name}_dot`).
    pub position: String,
    pub angle: String,
    /// IMU height above the axle along the body, m.
    pub height_m: f64,
    #[serde(default)]
    pub gyro_noise_std_rad_s: f64,
    #[serde(default)]
    pub gyro_bias_rad_s: f64,
    #[serde(default)]
    pub accel_noise_std_m_s2: f64,
    pub seed: u64,
}

/// The paper's scalar filter: x̂⁻ = x̂ + h ω, σ⁻ = σ + Q; G = σ⁻/(σ⁻ + ρ), x̂ = x̂⁻ + G (z − x̂⁻),
/// σ = (1 − G) σ⁻, with h the controller period, ω the gyro and z the accelerometer tilt.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct KalmanSection {
    /// Process noise variance per sample, rad².
    pub q_rad2: f64,
    /// Accelerometer-tilt variance, rad².
    pub rho_rad2: f64,
}

/// Resolved state indices and parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct SensingSpec {
    pub position: usize,
    pub angle: usize,
    pub position_rate: usize,
    pub angle_rate: usize,
    pub imu: ImuSection,
    pub kalman: Option<KalmanSection>,
    pub gravity: f64,
}

/// One plant's sensors and filter, run at the controller's samples.
#[derive(Clone, Debug)]
pub struct Sensing {
    spec: SensingSpec,
    rng: ChaCha8Rng,
    estimate: Option<(f64, f64)>,
    /// The last readings: gyro, accelerometer tilt, estimate, true tilt.
    last: [f64; 4],
}

impl Sensing {
    pub fn new(spec: SensingSpec) -> Self {
        Self {
            rng: ChaCha8Rng::seed_from_u64(spec.imu.seed),
            spec,
            estimate: None,
            last: [0.0; 4],
        }
    }

    fn noise(&mut self, std: f64) -> f64 {
        if std > 0.0 {
            Normal::new(0.0, std)
                .expect("checked: finite non-negative std")
                .sample(&mut self.rng)
        } else {
            0.0
        }
    }

    /// The state the controller sees, from the true state `x` and the one a physics step `dt_s`
    /// before it; `h_s` is the controller period (the filter's prediction step).
    pub fn measure(
        &mut self,
        x: &DVector<f64>,
        before: &DVector<f64>,
        dt_s: f64,
        h_s: f64,
    ) -> DVector<f64> {
        let s = self.spec.clone();
        let (phi, w) = (x[s.angle], x[s.angle_rate]);
        let ax = (x[s.position_rate] - before[s.position_rate]) / dt_s;
        let alpha = (x[s.angle_rate] - before[s.angle_rate]) / dt_s;
        let d = s.imu.height_m;
        let (sn, cs) = phi.sin_cos();
        // IMU position (x + d sin φ, r + d cos φ): acceleration, then the specific force.
        let acc_x = ax + d * (cs * alpha - sn * w * w);
        let acc_z = -d * (sn * alpha + cs * w * w);
        let (fx, fz) = (acc_x, acc_z + s.gravity);
        let f_bx = fx * cs - fz * sn + self.noise(s.imu.accel_noise_std_m_s2);
        let f_bz = fx * sn + fz * cs + self.noise(s.imu.accel_noise_std_m_s2);
        let z = (-f_bx).atan2(f_bz);
        let gyro = w + s.imu.gyro_bias_rad_s + self.noise(s.imu.gyro_noise_std_rad_s);
        let estimate = match &s.kalman {
            None => z,
            Some(k) => {
                // The first sample starts the filter at the accelerometer tilt with variance ρ.
                let next = match self.estimate {
                    None => (z, k.rho_rad2),
                    Some((xh, sigma)) => {
                        let (xp, sp) = (xh + h_s * gyro, sigma + k.q_rad2);
                        let g = sp / (sp + k.rho_rad2);
                        (xp + g * (z - xp), (1.0 - g) * sp)
                    }
                };
                self.estimate = Some(next);
                next.0
            }
        };
        self.last = [gyro, z, estimate, phi];
        let mut seen = x.clone();
        seen[s.angle] = estimate;
        seen[s.angle_rate] = gyro;
        seen
    }

    /// The last readings, for the recording.
    /// The names of [`Self::signals`].
    pub fn signal_names(&self) -> Vec<String> {
        self.signals().into_iter().map(|(n, _)| n).collect()
    }

    /// The values of [`Self::signals`], into a reused buffer.
    pub fn signal_values(&self, out: &mut Vec<f64>) {
        let [gyro, z, est, truth] = self.last;
        out.clear();
        out.extend([gyro, z, est, est - truth]);
    }

    pub fn signals(&self) -> Vec<(String, f64)> {
        let [gyro, z, est, truth] = self.last;
        vec![
            ("gyro".into(), gyro),
            ("accel_tilt".into(), z),
            ("tilt_estimate".into(), est),
            ("estimate_error".into(), est - truth),
        ]
    }
}
