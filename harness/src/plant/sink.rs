//! Where each tick goes as it happens: a [`TickSink`] (the MCAP log's, or [`NoSink`]),
//! with the bodies' [`Pose`]s every so many ticks for a 3D view.
use crate::error::HarnessError;
use crate::plant::trace::{Tick, XTick};

/// Receives each tick as it happens (for example an MCAP log). An error stops the run.
pub trait TickSink {
    /// Tick `k`'s record, after the physics of its period.
    fn tick(&mut self, k: usize, tick: &Tick) -> Result<(), HarnessError>;
    /// Every this many ticks the sink takes the bodies' poses ([`TickSink::poses`]); 0: never.
    fn pose_every(&self) -> usize {
        0
    }
    /// Every body's pose in the world (index: body id, 0 the world) and the tool site's, at
    /// tick `k` (before [`TickSink::tick`]).
    fn poses(&mut self, _k: usize, _bodies: &[Pose], _tool: Option<Pose>) -> Result<(), HarnessError> {
        Ok(())
    }
    /// The X axis and tool point of tick `k` in a two-axis run (before [`TickSink::tick`]).
    fn x_tick(&mut self, _k: usize, _x: &XTick) -> Result<(), HarnessError> {
        Ok(())
    }
}

/// A frame's pose in the world: translation (m) and rotation `[w, x, y, z]` (MuJoCo's
/// order), what [`TickSink::poses`] gets of each body.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Pose {
    /// The translation (m).
    pub pos: [f64; 3],
    /// The rotation, `[w, x, y, z]`.
    pub quat: [f64; 4],
}

/// A sink that keeps nothing.
#[derive(Debug, Default)]
pub struct NoSink;

impl TickSink for NoSink {
    #[inline]
    fn tick(&mut self, _k: usize, _tick: &Tick) -> Result<(), HarnessError> {
        Ok(())
    }
}

/// Two sinks, each tick to both: the first also takes the poses (an MCAP log), the second
/// only the ticks (a worker streaming its ticks to the suite, `run::isolate`).
#[derive(Debug)]
pub struct Tee<'a, A, B>(pub &'a mut A, pub &'a mut B);

impl<A: TickSink, B: TickSink> TickSink for Tee<'_, A, B> {
    #[inline]
    fn tick(&mut self, k: usize, tick: &Tick) -> Result<(), HarnessError> {
        self.0.tick(k, tick)?;
        self.1.tick(k, tick)
    }
    fn pose_every(&self) -> usize {
        self.0.pose_every()
    }
    fn poses(&mut self, k: usize, bodies: &[Pose], tool: Option<Pose>) -> Result<(), HarnessError> {
        self.0.poses(k, bodies, tool)
    }
    #[inline]
    fn x_tick(&mut self, k: usize, x: &XTick) -> Result<(), HarnessError> {
        self.0.x_tick(k, x)
    }
}

/// The unit quaternion `[w, x, y, z]` of a row-major rotation matrix (as MuJoCo's
/// `mju_mat2Quat`: the largest of the four candidates' divisors, for accuracy).
pub(crate) fn mat_to_quat(m: &[f64; 9]) -> [f64; 4] {
    let tr = m[0] + m[4] + m[8];
    let q = if tr > 0.0 {
        let s = 2.0 * (tr + 1.0).sqrt();
        [0.25 * s, (m[7] - m[5]) / s, (m[2] - m[6]) / s, (m[3] - m[1]) / s]
    } else if m[0] > m[4] && m[0] > m[8] {
        let s = 2.0 * (1.0 + m[0] - m[4] - m[8]).sqrt();
        [(m[7] - m[5]) / s, 0.25 * s, (m[1] + m[3]) / s, (m[2] + m[6]) / s]
    } else if m[4] > m[8] {
        let s = 2.0 * (1.0 + m[4] - m[0] - m[8]).sqrt();
        [(m[2] - m[6]) / s, (m[1] + m[3]) / s, 0.25 * s, (m[5] + m[7]) / s]
    } else {
        let s = 2.0 * (1.0 + m[8] - m[0] - m[4]).sqrt();
        [(m[3] - m[1]) / s, (m[2] + m[6]) / s, (m[5] + m[7]) / s, 0.25 * s]
    };
    let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    if n > 0.0 {
        q.map(|v| v / n)
    } else {
        [1.0, 0.0, 0.0, 0.0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rotation_matrix_gives_its_quaternion() {
        assert_eq!(
            mat_to_quat(&[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]),
            [1.0, 0.0, 0.0, 0.0]
        );
        // 90° about z: x → y.
        let q = mat_to_quat(&[0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
        let h = std::f64::consts::FRAC_1_SQRT_2;
        for (a, b) in q.iter().zip([h, 0.0, 0.0, h]) {
            assert!((a - b).abs() < 1e-15, "{q:?}");
        }
        // 180° about x (trace −1: the second branch).
        let q = mat_to_quat(&[1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0]);
        assert_eq!(q, [0.0, 1.0, 0.0, 0.0]);
    }
}
