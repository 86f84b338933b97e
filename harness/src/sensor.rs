//! The measurement chain: true position + optional seeded Gaussian noise, then the paper's
//! encoder ([`rust_ctrl::sensor::Encoder`]: round to the resolution, backward-difference
//! velocity). The noise stream is ChaCha8 seeded by the scenario, so a run repeats bit for
//! bit; with `noise_std = 0` no random number is drawn.
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use rust_ctrl::sensor::Encoder;

use crate::HarnessError;

#[derive(Clone, Debug)]
pub struct Sensor {
    encoder: Encoder,
    noise: Option<(Normal<f64>, ChaCha8Rng)>,
}

impl Sensor {
    /// `resolution` (m, 0 = no quantization), `noise_std` (m, ≥ 0), `seed` of the noise.
    pub fn new(resolution: f64, ts: f64, noise_std: f64, seed: u64) -> Result<Self, HarnessError> {
        if !(resolution.is_finite() && resolution >= 0.0) {
            return Err(HarnessError::setting("sensor.resolution", resolution, "must be a finite number >= 0 (m)"));
        }
        if !(noise_std.is_finite() && noise_std >= 0.0) {
            return Err(HarnessError::setting("sensor.noise_std", noise_std, "must be a finite number >= 0 (m)"));
        }
        let noise = (noise_std > 0.0).then(|| (Normal::new(0.0, noise_std).unwrap(), ChaCha8Rng::seed_from_u64(seed)));
        Ok(Self { encoder: Encoder::new(resolution, ts), noise })
    }

    /// Measures the true position: `(q, v)`.
    #[inline]
    pub fn read(&mut self, x_true: f64) -> (f64, f64) {
        let x = match &mut self.noise {
            Some((dist, rng)) => x_true + dist.sample(rng),
            None => x_true,
        };
        self.encoder.read(x)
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
    fn bad_settings_are_named() {
        let e = Sensor::new(0.5e-6, 2e-4, -1.0, 0).unwrap_err();
        assert!(e.to_string().contains("sensor.noise_std"));
        let e = Sensor::new(f64::NAN, 2e-4, 0.0, 0).unwrap_err();
        assert!(e.to_string().contains("sensor.resolution"));
    }
}
