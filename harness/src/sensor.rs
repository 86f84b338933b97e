//! The measurement chain: true position + optional seeded Gaussian noise, then the paper's
//! encoder ([`rust_ctrl::sensor::Encoder`]: round to the resolution, backward-difference
//! velocity). The noise stream is ChaCha8 seeded by the scenario, so a run repeats bit for
//! bit; with `noise_std = 0` no random number is drawn.
//!
//! The velocity is the paper's backward difference by default; [`Sensor::with_velocity`]
//! makes it a difference over N periods, `(q_k − q_{k−N})/(N·Ts)` (over the k periods there
//! are while k < N), optionally low-passed by a first-order filter (Tustin) at `cutoff` Hz.
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use rust_ctrl::sensor::Encoder;

use crate::HarnessError;

#[derive(Clone, Debug)]
pub struct Sensor {
    encoder: Encoder,
    noise: Option<(Normal<f64>, ChaCha8Rng)>,
    velocity: Option<Velocity>,
}

/// A longer difference window and/or a low-pass filter on the velocity.
#[derive(Clone, Debug)]
struct Velocity {
    ts: f64,
    /// The last `window` quantized positions (a ring), and how many have been seen.
    history: Vec<f64>,
    seen: usize,
    /// Tustin coefficient `a = ω_c·Ts/2` of the low-pass, and its state (input, output).
    lowpass: Option<f64>,
    prev_in: f64,
    prev_out: f64,
}

impl Sensor {
    /// `resolution` (m, 0 = no quantization), `noise_std` (m, ≥ 0), `seed` of the noise.
    pub fn new(resolution: f64, ts: f64, noise_std: f64, seed: u64) -> Result<Self, HarnessError> {
        if !(resolution.is_finite() && resolution >= 0.0) {
            return Err(HarnessError::setting(
                "sensor.resolution",
                resolution,
                "must be a finite number >= 0 (m)",
            ));
        }
        if !(noise_std.is_finite() && noise_std >= 0.0) {
            return Err(HarnessError::setting(
                "sensor.noise_std",
                noise_std,
                "must be a finite number >= 0 (m)",
            ));
        }
        let noise = (noise_std > 0.0).then(|| (Normal::new(0.0, noise_std).unwrap(), ChaCha8Rng::seed_from_u64(seed)));
        Ok(Self {
            encoder: Encoder::new(resolution, ts),
            noise,
            velocity: None,
        })
    }

    /// The velocity from a difference over `window` periods (1 = the backward difference),
    /// then low-passed at `cutoff_hz` if given.
    pub fn with_velocity(mut self, window: usize, cutoff_hz: Option<f64>, ts: f64) -> Self {
        if window > 1 || cutoff_hz.is_some() {
            self.velocity = Some(Velocity {
                ts,
                history: vec![0.0; window.max(1)],
                seen: 0,
                lowpass: cutoff_hz.map(|f| std::f64::consts::PI * f * ts),
                prev_in: 0.0,
                prev_out: 0.0,
            });
        }
        self
    }

    /// Measures the true position: `(q, v)`.
    #[inline]
    pub fn read(&mut self, x_true: f64) -> (f64, f64) {
        let x = match &mut self.noise {
            Some((dist, rng)) => x_true + dist.sample(rng),
            None => x_true,
        };
        let Some(v) = &mut self.velocity else {
            return self.encoder.read(x);
        };
        let q = self.encoder.quantize(x);
        let n = v.history.len();
        // The oldest stored position is N periods back (or the first one, early on).
        let slot = v.seen % n;
        let (back, periods) = if v.seen >= n {
            (v.history[slot], n)
        } else {
            (v.history[0], v.seen)
        };
        let raw = if periods == 0 {
            0.0
        } else {
            (q - back) / (periods as f64 * v.ts)
        };
        v.history[slot] = q;
        v.seen += 1;
        let vel = match v.lowpass {
            None => raw,
            Some(a) => {
                let out = ((1.0 - a) * v.prev_out + a * (raw + v.prev_in)) / (1.0 + a);
                v.prev_in = raw;
                v.prev_out = out;
                out
            }
        };
        (q, vel)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeded_noise_repeats_and_seeds_differ() {
        let xs: Vec<f64> = (0..200).map(|k| k as f64 * 1e-7).collect();
        let run = |seed| {
            let mut s = Sensor::new(0.5e-6, 2e-4, 1e-6, seed).unwrap();
            xs.iter().map(|&x| s.read(x).0).collect::<Vec<_>>()
        };
        assert_eq!(run(7), run(7));
        assert_ne!(run(7), run(8));
        // Every reading is a whole number of counts.
        for q in run(7) {
            let counts = q / 0.5e-6;
            assert!((counts - counts.round()).abs() < 1e-6);
        }
    }

    #[test]
    fn a_window_of_n_periods_differences_n_periods_back() {
        // A ramp of 1e-4 m per period: every estimate of its velocity is 0.5 m/s.
        let mut s = Sensor::new(0.0, 2e-4, 0.0, 0).unwrap().with_velocity(4, None, 2e-4);
        let vs: Vec<f64> = (0..10).map(|k| s.read(k as f64 * 1e-4).1).collect();
        assert_eq!(vs[0], 0.0);
        for v in &vs[1..] {
            assert!((v - 0.5).abs() < 1e-9, "{vs:?}");
        }
        // A step: the 4-period window spreads it over 4 readings.
        let mut s = Sensor::new(0.0, 1.0, 0.0, 0).unwrap().with_velocity(4, None, 1.0);
        let vs: Vec<f64> = [0.0, 0.0, 0.0, 0.0, 0.0, 4.0, 4.0, 4.0, 4.0, 4.0]
            .iter()
            .map(|&x| s.read(x).1)
            .collect();
        assert_eq!(&vs[5..], &[1.0, 1.0, 1.0, 1.0, 0.0]);
        // The low-pass converges to a constant velocity.
        let mut s = Sensor::new(0.0, 2e-4, 0.0, 0)
            .unwrap()
            .with_velocity(1, Some(100.0), 2e-4);
        let v = (0..2000).map(|k| s.read(k as f64 * 1e-4).1).last().unwrap();
        assert!((v - 0.5).abs() < 1e-6, "{v}");
    }

    #[test]
    fn bad_settings_are_named() {
        let e = Sensor::new(0.5e-6, 2e-4, -1.0, 0).unwrap_err();
        assert!(e.to_string().contains("sensor.noise_std"));
        let e = Sensor::new(f64::NAN, 2e-4, 0.0, 0).unwrap_err();
        assert!(e.to_string().contains("sensor.resolution"));
    }
}
