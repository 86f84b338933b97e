//! The encoder a real controller reads: position quantized to the resolution, velocity by
//! the backward difference of two consecutive quantized positions (Section IV):
//!
//! ```text
//! q_k = res·round(x_k/res),   v_k = (q_k − q_{k−1})/Ts,   v_0 = 0
//! ```
//!
//! With the paper's 0.5 µm and Ts = 0.2 ms the velocity resolution is 0.0025 m/s. Rounding
//! (rather than truncating) makes the quantization error zero-mean, ±res/2; the counter's
//! zero is the position at reset. Note the backward difference belongs to `t − Ts/2`, so
//! compared with `ẋ_d(t)` it carries a lag: the paper's hardware did the same.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Encoder {
    resolution: f64,
    inv_ts: f64,
    prev: Option<f64>,
}

impl Encoder {
    /// Paper's encoder resolution (m).
    pub const RESOLUTION_PAPER: f64 = 0.5e-6;

    pub fn new(resolution: f64, ts: f64) -> Self {
        Self {
            resolution,
            inv_ts: 1.0 / ts,
            prev: None,
        }
    }

    pub fn resolution(&self) -> f64 {
        self.resolution
    }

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
}
