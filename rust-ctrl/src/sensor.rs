//! The measurement chain a real controller reads, as the paper's dSPACE system had it
//! (Section IV), and the simulation's additions to it.
//!
//! [`Encoder`]: the position quantized to the resolution, the velocity by the backward
//! difference of two consecutive quantized positions:
//!
//! ```text
//! q_k = res·round(x_k/res),   v_k = (q_k − q_{k−1})/Ts,   v_0 = 0
//! ```
//!
//! With the paper's 0.5 µm and Ts = 0.2 ms the velocity resolution is 0.0025 m/s. Rounding
//! (rather than truncating) makes the quantization error zero-mean, ±res/2; the counter's
//! zero is the position at reset. Note the backward difference belongs to `t − Ts/2`, so
//! compared with `ẋ_d(t)` it carries a lag: the paper's hardware did the same.
//!
//! [`Sensor`]: the encoder behind optional seeded Gaussian noise on the position (ChaCha8
//! seeded by the scenario, so a run repeats bit for bit; with `noise_std = 0` no random
//! number is drawn), and optionally a longer velocity difference, `(q_k − q_{k−N})/(N·Ts)`
//! (over the k periods there are while k < N), low-passed by a first-order filter (Tustin)
//! at `cutoff` Hz. On a real-time target the encoder reading takes its place.
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::error::{ParamError, check};

/// The incremental encoder: positions rounded to its resolution, the velocity their
/// backward difference over one period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Encoder {
    resolution: f64,
    inv_ts: f64,
    prev: Option<f64>,
}

impl Encoder {
    /// Paper's encoder resolution (m).
    pub const RESOLUTION_PAPER: f64 = 0.5e-6;

    /// An encoder of `resolution` (m; 0: no rounding) read every `ts` s.
    pub fn new(resolution: f64, ts: f64) -> Self {
        Self {
            resolution,
            inv_ts: 1.0 / ts,
            prev: None,
        }
    }

    /// Its resolution (m).
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// Forgets the previous reading (the next velocity is 0).
    pub fn reset(&mut self) {
        self.prev = None;
    }

    /// Quantizes a position.
    #[inline]
    pub fn quantize(&self, x: f64) -> f64 {
        if self.resolution > 0.0 {
            (x / self.resolution).round() * self.resolution
        } else {
            x
        }
    }

    /// Reads position `x` (m, with any noise already added): `(q_k, v_k)`.
    #[inline]
    pub fn read(&mut self, x: f64) -> (f64, f64) {
        let q = self.quantize(x);
        let v = self.prev.map_or(0.0, |p| (q - p) * self.inv_ts);
        self.prev = Some(q);
        (q, v)
    }
}

/// What a controller is measured through: the encoder, optional Gaussian noise before its
/// rounding (a seeded ChaCha8 stream), and an optional velocity estimate over several
/// periods with a low-pass.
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
    pub fn new(resolution: f64, ts: f64, noise_std: f64, seed: u64) -> Result<Self, ParamError> {
        check::non_negative("sensor.resolution", resolution)?;
        check::non_negative("sensor.noise_std", noise_std)?;
        check::positive("ts", ts)?;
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
    use approx::assert_relative_eq;

    #[test]
    fn quantization_step_and_velocity_resolution() {
        let mut enc = Encoder::new(0.5e-6, 2e-4);
        let (q0, v0) = enc.read(1.26e-6);
        assert_relative_eq!(q0, 1.5e-6, epsilon = 1e-18);
        assert_eq!(v0, 0.0);
        let (q1, v1) = enc.read(1.74e-6);
        assert_relative_eq!(q1, 1.5e-6, epsilon = 1e-18);
        assert_eq!(v1, 0.0);
        let (_, v2) = enc.read(2.0e-6);
        // One count in one period: 0.5 µm / 0.2 ms = 0.0025 m/s.
        assert_relative_eq!(v2, 0.0025, epsilon = 1e-12);
    }

    /// The encoder's accessors and reset; the low-pass on the velocity is the Tustin filter
    /// with `a = π·f_c·Ts`: its first output after a unit difference is `a/(1 + a)`.
    #[test]
    fn the_encoder_resets_and_the_velocity_low_pass_has_its_coefficient() {
        let mut enc = Encoder::new(0.5e-6, 1e-3);
        assert_eq!(enc.resolution(), 0.5e-6);
        enc.read(0.0);
        assert_eq!(enc.read(1e-6).1, 1e-3);
        enc.reset();
        assert_eq!(enc.read(2e-6).1, 0.0, "no previous position after a reset");
        let (ts, fc) = (1e-3, 100.0);
        let mut s = Sensor::new(0.0, ts, 0.0, 0).unwrap().with_velocity(1, Some(fc), ts);
        assert_eq!(s.read(0.0), (0.0, 0.0));
        let a = std::f64::consts::PI * fc * ts;
        let (_, v) = s.read(1e-3); // raw difference 1 m/s
        assert_relative_eq!(v, a / (1.0 + a), epsilon = 1e-15);
        let (_, v2) = s.read(2e-3);
        assert_relative_eq!(v2, ((1.0 - a) * v + a * 2.0) / (1.0 + a), epsilon = 1e-15);
    }

    #[test]
    fn seeded_noise_repeats_and_seeds_differ() {
        let xs: Vec<f64> = (0..200).map(|k| k as f64 * 1e-7).collect();
        let run = |seed| {
            let mut s = Sensor::new(0.5e-6, 2e-4, 1e-6, seed).unwrap();
            xs.iter().map(|&x| s.read(x).0).collect::<Vec<_>>()
        };
        assert_eq!(run(7), run(7));
        assert_ne!(run(7), run(8));
        // The noise is added to the position: the stream of Normal(0, σ) over ChaCha8
        // seeded with the seed, sample by sample (no quantization here).
        let mut bare = Sensor::new(0.0, 2e-4, 1e-6, 7).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let n = Normal::new(0.0, 1e-6).unwrap();
        for &x in &xs[..20] {
            assert_eq!(bare.read(x + 0.1).0, x + 0.1 + n.sample(&mut rng));
        }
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
