//! The loop's actuators and sensors, resolved for `N` coordinates: `sat(τ)`, the rate
//! limit, and the measurement model ([`super::Actuators`], [`super::Sensors`]).

use super::{SimConfig, SimError};
use crate::rng::Rng;
use fxt_control::Measurement;

/// Actuator limits and measurement model of one run.
pub(super) struct Actuation<const N: usize> {
    limit: [f64; N],
    rate: Option<[f64; N]>,
    quantization: [f64; N],
    noise_q: [f64; N],
    noise_qd: [f64; N],
    noisy: bool,
    rng: Rng,
    /// The torque applied over the previous sample (rate limit), `0` before the first.
    last: [f64; N],
}

/// `v` as `N` values: empty gives `default`, one value applies to every coordinate.
fn per_coord<const N: usize>(name: &str, v: &[f64], default: f64) -> Result<[f64; N], SimError> {
    match v.len() {
        0 => Ok([default; N]),
        1 => Ok([v[0]; N]),
        n if n == N => Ok(core::array::from_fn(|i| v[i])),
        n => Err(SimError::Config(format!(
            "{name} has {n} values; the model has {N} coordinates (give one value or {N})"
        ))),
    }
}

impl<const N: usize> Actuation<N> {
    /// The settings of `cfg` (validated by [`SimConfig::validate`]) for `N` coordinates.
    pub(super) fn new(cfg: &SimConfig) -> Result<Self, SimError> {
        let a = &cfg.actuators;
        let s = &cfg.sensors;
        let noise_q = per_coord::<N>("noise_q", &s.noise_q, 0.0)?;
        let noise_qd = per_coord::<N>("noise_qd", &s.noise_qd, 0.0)?;
        Ok(Self {
            limit: per_coord::<N>("torque_limit", &a.torque_limit, f64::INFINITY)?,
            rate: (!a.rate_limit.is_empty())
                .then(|| per_coord::<N>("torque_rate_limit", &a.rate_limit, 0.0))
                .transpose()?,
            quantization: per_coord::<N>("quantization", &s.quantization, 0.0)?,
            noisy: noise_q.iter().chain(&noise_qd).any(|x| *x > 0.0),
            noise_q,
            noise_qd,
            rng: Rng::new(s.seed, 0),
            last: [0.0; N],
        })
    }

    /// `sat(τ)`: each coordinate clamped to `±τ̄ᵢ`.
    #[inline]
    pub(super) fn saturate(&self, cmd: &[f64; N]) -> [f64; N] {
        core::array::from_fn(|i| cmd[i].clamp(-self.limit[i], self.limit[i]))
    }

    /// The torque held over the sample of period `ts` that starts now: `sat(τ)`, then
    /// moved at most `rᵢ·ts` from the previous sample's.
    pub(super) fn hold(&mut self, cmd: &[f64; N], ts: f64) -> [f64; N] {
        let mut u = self.saturate(cmd);
        if let Some(r) = &self.rate {
            for i in 0..N {
                let step = r[i] * ts;
                u[i] = u[i].clamp(self.last[i] - step, self.last[i] + step);
            }
        }
        self.last = u;
        u
    }

    /// What the controller measures of the true state `m`.
    pub(super) fn measure(&mut self, m: &Measurement<N>) -> Measurement<N> {
        let mut out = *m;
        for i in 0..N {
            if self.noisy {
                out.q[i] += self.noise_q[i] * self.rng.normal();
                out.qd[i] += self.noise_qd[i] * self.rng.normal();
            }
            let d = self.quantization[i];
            if d > 0.0 {
                out.q[i] = d * (out.q[i] / d).round();
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{Actuators, ControlMode, Sensors};

    fn cfg(actuators: Actuators, sensors: Sensors) -> SimConfig {
        SimConfig {
            mode: ControlMode::Sampled { rate_hz: 1000.0 },
            actuators,
            sensors,
            ..SimConfig::default()
        }
    }

    /// Saturation clamps each coordinate to its own limit, and the rate limit moves the
    /// held torque at most r·ts per sample, starting from zero.
    #[test]
    fn saturation_then_rate_limit() {
        let c = cfg(
            Actuators {
                torque_limit: vec![1.0, 10.0],
                rate_limit: vec![1000.0],
            },
            Sensors::default(),
        );
        let mut a = Actuation::<2>::new(&c).unwrap();
        assert_eq!(a.saturate(&[5.0, -5.0]), [1.0, -5.0]);
        assert_eq!(a.hold(&[5.0, -5.0], 1e-3), [1.0, -1.0]);
        assert_eq!(a.hold(&[5.0, -5.0], 1e-3), [1.0, -2.0]);
        assert_eq!(a.hold(&[0.5, -5.0], 1e-3), [0.5, -3.0]);
    }

    /// Quantization rounds to the encoder step; noise has the stated spread and the same
    /// seed gives the same stream.
    #[test]
    fn measurement_model() {
        let step = 2.0 * core::f64::consts::PI / f64::from(1u32 << 20);
        let c = cfg(
            Actuators::default(),
            Sensors {
                quantization: vec![step],
                noise_q: vec![0.0],
                noise_qd: vec![1e-3],
                seed: 7,
            },
        );
        let m = Measurement {
            t: 0.0,
            q: [0.123_456_789],
            qd: [0.0],
        };
        let mut a = Actuation::<1>::new(&c).unwrap();
        let mut b = Actuation::<1>::new(&c).unwrap();
        let (mut sum, mut sq) = (0.0, 0.0);
        let n = 20_000;
        for _ in 0..n {
            let x = a.measure(&m);
            assert_eq!(x, b.measure(&m));
            assert!((x.q[0] - m.q[0]).abs() <= step / 2.0);
            assert_eq!((x.q[0] / step).round() * step, x.q[0]);
            sum += x.qd[0];
            sq += x.qd[0] * x.qd[0];
        }
        let mean = sum / n as f64;
        let sd = (sq / n as f64 - mean * mean).sqrt();
        assert!(mean.abs() < 3e-5, "mean {mean}");
        assert!((sd - 1e-3).abs() < 3e-5, "sd {sd}");
    }

    /// A vector of the wrong length is a configuration error naming the setting.
    #[test]
    fn wrong_length_is_an_error() {
        let c = cfg(
            Actuators {
                torque_limit: vec![1.0, 2.0],
                rate_limit: vec![],
            },
            Sensors::default(),
        );
        let e = Actuation::<3>::new(&c).err().unwrap().to_string();
        assert!(e.contains("torque_limit has 2 values"), "{e}");
    }
}
