//! The closed loop: the Y axis of the paper (or both axes) stepping MuJoCo.
//!
//! Tick `k` at `t_k = k·Ts`:
//! 1. read the true position `x(t_k)` (MuJoCo `qpos`), record the tracking error there;
//! 2. the tick core ([`rust_ctrl::tick`]): the sensor turns `x` into `(q_k, v_k)` (0.5 µm
//!    rounding, backward difference, optional noise and velocity filter), the controller
//!    returns `v_k`, the simulated dead-zone gives `w_k = D(v_k)`, a computation delay (if
//!    any) holds it back; `ctrl = w`; `qfrc_applied = M·f_u(t_k)` (M the plant's at t = 0: f_u
//!    is a force); a payload picked up or put down at t_k swaps the model in (see
//!    [`crate::model::PlantChange`]);
//! 3. `mj_step` × substeps (cogging, ripple and a friction shape, which depend on the
//!    position or the velocity, recomputed before each), then MuJoCo's warnings and the state are checked: a bad
//!    qpos/qvel/qacc/ctrl warning, a non-finite state or the end of travel stops the run
//!    with [`HarnessError::Diverged`] naming the step, the time and the quantity.
//!
//! With an X loop ([`XLoopSpec`], a two-axis run) the same tick also computes the
//! kinematics (MuJoCo `mj_kinematics`) to read the tool point at `t_k`, measures X with its
//! own encoder, steps X's controller and sets X's motor (X has no dead-zone). Both axes
//! share one model and one `mj_step`, so every coupling the model has (a squareness error's
//! off-diagonal mass, a yaw hinge) acts between them.
//!
//! The loop is given a stop flag: when it is set the run ends at the next tick with
//! [`HarnessError::Interrupted`] (so its log can still be finished). The trace is allocated
//! before the loop (`Vec::with_capacity`), so the loop allocates nothing.
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use mujoco_rs::mujoco_c::mjtWarning;
use mujoco_rs::prelude::*;
use rust_ctrl::DeadZone;
use rust_ctrl::interface::{Breakdown, Controller, Reference};
use rust_ctrl::reference::Trajectory;
use rust_ctrl::sensor::Sensor;
use rust_ctrl::tick::TickCore;

use crate::effects::{AmplifierState, Disturbance, Effects, FrictionForce};
use crate::error::{HarnessError, SettingError};
use crate::model::Gantry;
use rust_ctrl::norms::Norms;

/// Everything about one closed-loop run besides the model and the controller.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopSpec {
    /// Control period Ts (s).
    pub ts: f64,
    /// Simulated time (s).
    pub duration: f64,
    /// The metrics are taken over the last `metric_period` seconds (trajectory (35): 10 s).
    pub metric_period: f64,
    /// Encoder resolution (m) and measurement noise (m, standard deviation) with its seed.
    pub resolution: f64,
    pub noise_std: f64,
    pub seed: u64,
    /// The simulated dead-zone in front of the motor (volts, without E).
    pub dead_zone: DeadZone,
    pub trajectory: Trajectory,
    pub disturbance: Disturbance,
    /// The hardware effects on the Y axis (none by default; see [`crate::effects`]).
    pub effects: Effects,
    /// The X axis's own closed loop (a two-axis run), or none: X is left alone.
    pub x_axis: Option<XLoopSpec>,
    /// The most ticks kept for figures ([`TRACE_CAP`]; see [`RunResult`]); not a scenario
    /// key: a test of the loop's memory sets it smaller.
    pub trace_cap: usize,
}

/// The X axis in a two-axis run: its reference. X has no dead-zone; its encoder has Y's
/// resolution and noise level, with its own noise stream (seed `seed ^ X_SEED_SALT`).
#[derive(Clone, Debug, PartialEq)]
pub struct XLoopSpec {
    pub trajectory: Trajectory,
}

/// Mixed into the scenario's seed for the X encoder's noise, so X's and Y's noise differ.
pub const X_SEED_SALT: u64 = 0x9E37_79B9_7F4A_7C15;

impl LoopSpec {
    /// The paper's Experiment I settings: 20 s of trajectory (35), dead-zone (36).
    pub fn paper() -> Self {
        Self {
            ts: rust_ctrl::TS_PAPER,
            duration: 20.0,
            metric_period: 10.0,
            resolution: 0.5e-6,
            noise_std: 0.0,
            seed: 0,
            dead_zone: DeadZone::EXP1,
            trajectory: Trajectory::paper(),
            disturbance: Disturbance::default(),
            effects: Effects::default(),
            x_axis: None,
            trace_cap: TRACE_CAP,
        }
    }

    /// Number of control ticks.
    pub fn steps(&self) -> usize {
        (self.duration / self.ts).round() as usize
    }

    /// Number of ticks the metrics are taken over (the last ones).
    pub fn metric_steps(&self) -> usize {
        ((self.metric_period / self.ts).round() as usize).min(self.steps())
    }

    /// The one check of the loop's settings, each error naming its scenario key. A scenario
    /// is checked with it when it is loaded; the loop itself only `debug_assert!`s it.
    pub fn validate(&self) -> Result<(), SettingError> {
        let positive = |key: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(SettingError::new(key, v, "must be a positive number"))
            }
        };
        positive("duration", self.duration)?;
        positive("metric_period", self.metric_period)?;
        positive("control.ts", self.ts)?;
        if self.metric_period > self.duration {
            return Err(SettingError::new(
                "metric_period",
                self.metric_period,
                format!("must not be longer than duration = {}", self.duration),
            ));
        }
        let steps = self.duration / self.ts;
        if steps > MAX_STEPS {
            return Err(SettingError::new(
                "duration",
                self.duration,
                format!(
                    "is {steps:.3e} control ticks at control.ts = {} s; at most {MAX_STEPS:.0e} (about {:.1} days of simulated time, an hour of computing per run)",
                    self.ts,
                    MAX_STEPS * self.ts / 86_400.0
                ),
            ));
        }
        let window = self.metric_period / self.ts;
        if window > MAX_WINDOW as f64 {
            return Err(SettingError::new(
                "metric_period",
                self.metric_period,
                format!(
                    "is {window:.3e} ticks at control.ts = {} s, which a run keeps in memory for its metrics; at most {MAX_WINDOW} ({:.0} s)",
                    self.ts,
                    MAX_WINDOW as f64 * self.ts
                ),
            ));
        }
        if self.duration < self.ts {
            return Err(SettingError::new(
                "duration",
                self.duration,
                format!("must be at least one control period (control.ts = {})", self.ts),
            ));
        }
        for (key, v) in [
            ("sensor.resolution", self.resolution),
            ("sensor.noise_std", self.noise_std),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(SettingError::new(key, v, "must be >= 0 (m)"));
            }
        }
        self.dead_zone
            .validate("dead_zone")
            .map_err(|e| SettingError::param("dead_zone", e))?;
        self.trajectory
            .validate("trajectory")
            .map_err(|e| SettingError::param("trajectory", e))?;
        self.disturbance.validate()?;
        self.effects.validate()?;
        if let Some(xl) = &self.x_axis {
            xl.trajectory
                .validate("x_axis.trajectory")
                .map_err(|e| SettingError::param("x_axis.trajectory", e))?;
        }
        Ok(())
    }

    /// What the settings need of the model: every reference inside its axis's travel, a
    /// tool site for a two-axis run, and a LuGre friction's bristle spring stable on the
    /// carriage at the physics step.
    pub fn check_model(&self, g: &Gantry) -> Result<(), SettingError> {
        if let Some(fr) = self.effects.friction {
            FrictionForce::new(
                fr,
                g.truth_y.a * g.truth_y.mass,
                g.truth_y.mass,
                self.ts / g.substeps as f64,
            )?;
        }
        let within = |key: &str, axis: &str, traj: &Trajectory, range: Option<[f64; 2]>| {
            if let Some([lo, hi]) = range {
                let (min, max) = traj.sampled_range(self.ts, self.steps());
                if min < lo || max > hi {
                    return Err(SettingError::new(
                        key,
                        format!("[{min:.4}, {max:.4}] m"),
                        format!("may leave the {axis} travel [{lo}, {hi}] m of {}", g.path.display()),
                    ));
                }
            }
            Ok(())
        };
        within("trajectory", "Y", &self.trajectory, g.y.range)?;
        if let Some(xl) = &self.x_axis {
            let (x, _) = g.x_or("x_axis")?;
            within("x_axis.trajectory", "X", &xl.trajectory, x.range)?;
            if g.tool_site.is_none() {
                return Err(SettingError::new(
                    "x_axis",
                    "a two-axis run",
                    format!("needs a site named '{}' in {}", g.plant.tool_site, g.path.display()),
                ));
            }
        }
        Ok(())
    }

    /// The Y axis's tick core: its sensor (with the effects' noise and velocity estimate),
    /// the dead-zone and the delay. (Settings that [`LoopSpec::validate`] passed never fail
    /// here; a spec made by hand that it would refuse fails with the sensor's own error.)
    pub(crate) fn y_core(&self) -> Result<TickCore, SettingError> {
        let fx = &self.effects;
        // The sensor's own noise and the effect's are independent: their variances add.
        let noise = self.noise_std.hypot(fx.noise_std);
        let sensor = Sensor::new(self.resolution, self.ts, noise, self.seed)
            .map_err(|e| SettingError::param("sensor", e))?
            .with_velocity(fx.velocity_window.unwrap_or(1), fx.velocity_cutoff_hz, self.ts);
        TickCore::new(sensor, Some(self.dead_zone), fx.delay).map_err(|e| SettingError::param("effects.delay", e))
    }

    /// The X axis's tick core: Y's encoder settings, its own noise stream, no dead-zone.
    pub(crate) fn x_core(&self) -> Result<TickCore, SettingError> {
        let sensor = Sensor::new(self.resolution, self.ts, self.noise_std, self.seed ^ X_SEED_SALT)
            .map_err(|e| SettingError::param("sensor", e))?;
        TickCore::new(sensor, None, 0).map_err(|e| SettingError::param("x_axis", e))
    }
}

/// One tick's record.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Tick {
    pub t: f64,
    pub reference: Reference,
    /// True position and velocity (MuJoCo) at the control instant.
    pub x: f64,
    pub xdot: f64,
    /// Measured position and velocity.
    pub q: f64,
    pub qv: f64,
    /// Controller output v and the dead-zone output w (= ctrl).
    pub v: f64,
    pub w: f64,
    /// Disturbance f_u applied over this period (m/s²).
    pub f_u: f64,
    pub breakdown: Breakdown,
}

/// One tick of the X axis and the tool point in a two-axis run (same index as [`Tick`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct XTick {
    pub reference: Reference,
    /// True and measured X position (m), X's command (V).
    pub x: f64,
    pub q: f64,
    pub v: f64,
    /// The tool point in the world (m), MuJoCo's site position at the control instant.
    pub tool: [f64; 3],
}

/// The X loop's state during a two-axis run.
struct XLoop<'a> {
    spec: &'a XLoopSpec,
    ctrl: &'a mut dyn Controller,
    core: TickCore,
    /// The tool-point site.
    site: usize,
    /// X's controller at the latest tick.
    last: Breakdown,
}

/// The X axis's part of a two-axis run.
#[derive(Clone, Debug)]
pub struct XResult {
    pub controller: String,
    /// X's ticks at the same indices as Y's [`RunResult::trace`].
    pub trace: Vec<XTick>,
    /// X's ticks of the metric window, where the trace is decimated (see [`RunResult::window`]).
    window: Option<Vec<XTick>>,
    /// X's tracking error ‖e‖ over the last period from MuJoCo's true position (m).
    pub truth: Norms,
    /// X's controller at the last tick (final estimates).
    pub last: Breakdown,
}

/// The outcome of a run.
///
/// **Memory.** A run keeps every tick up to [`TRACE_CAP`] ticks (52 s at Ts = 0.2 ms:
/// every scenario of the repository), and beyond that a trace decimated to at most
/// `TRACE_CAP` ticks for the figures, plus the metric window's ticks in full: what it holds
/// grows with `metric_period`, not with `duration`. The decimated trace keeps, of each run of
/// `stride` consecutive ticks, the first one and the one with the largest |x − x_d| (the
/// peaks a plot must show), and the run's last tick. Metrics never read a decimated trace:
/// ‖e‖ comes from the window, `estimates_outside_bounds` from every tick's estimates
/// ([`RunResult::theta_extent`]), the MCAP log gets every tick as it happens.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// The ticks the figures are drawn from: every tick, or the decimated trace (see above).
    pub trace: Vec<Tick>,
    /// The metric window's ticks where the trace is decimated; none: the trace's last ones.
    window: Option<Vec<Tick>>,
    /// The run's number of ticks.
    pub steps: usize,
    /// Every estimate's smallest and largest value over all ticks, and whether it was NaN.
    pub theta_extent: ThetaExtent,
    /// ‖e‖ over the last period from MuJoCo's true position (m).
    pub truth: Norms,
    /// The same from the measured position (m).
    pub measured: Norms,
    /// Number of ticks the metrics were taken over (the last ones).
    pub n_metric: usize,
    /// The X axis and the tool point, in a two-axis run.
    pub x_axis: Option<XResult>,
    /// The ticks whose command Y's actuator clipped (see [`crate::model::AxisIndex::ctrl_limit`]).
    pub saturation: Saturation,
}

/// How often an actuator's limits clipped a command in a run: MuJoCo applies the clipped
/// value, so the plant got less than the controller asked for.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Saturation {
    /// Ticks whose dead-zone output w lay outside the limits.
    pub ticks: usize,
    /// The first such tick's time (s).
    pub first_t: Option<f64>,
}

impl Saturation {
    #[inline]
    fn count(&mut self, w: f64, limit: Option<[f64; 2]>, t: f64) {
        if let Some([lo, hi]) = limit
            && (w < lo || w > hi)
        {
            self.ticks += 1;
            self.first_t.get_or_insert(t);
        }
    }
}

impl RunResult {
    /// The last tick's breakdown (final estimates).
    pub fn last(&self) -> Breakdown {
        self.trace.last().map(|t| t.breakdown).unwrap_or_default()
    }

    /// The metric window: the run's last `n_metric` ticks, every one.
    pub fn window(&self) -> &[Tick] {
        match &self.window {
            Some(w) => w,
            None => &self.trace[self.trace.len() - self.n_metric.min(self.trace.len())..],
        }
    }

    /// Whether [`RunResult::trace`] is decimated (a run longer than [`TRACE_CAP`] ticks).
    pub fn is_decimated(&self) -> bool {
        self.window.is_some()
    }

    /// Lets the ticks go, keeping the first and the last (and X's): for a caller that needs
    /// a finished run's figures of merit and not its figures (the ablation's rows). Every
    /// [`crate::metrics::Metric`] reads the norms, extents and final estimates, which stay;
    /// the metric window and the figures do not survive, so draw before shedding.
    pub fn shed_ticks(&mut self) {
        fn ends<T: Copy>(v: &mut Vec<T>) {
            if let (Some(&a), Some(&b)) = (v.first(), v.last()) {
                *v = if v.len() == 1 { vec![a] } else { vec![a, b] };
            }
        }
        ends(&mut self.trace);
        self.window = None;
        if let Some(x) = &mut self.x_axis {
            ends(&mut x.trace);
            x.window = None;
        }
    }
}

impl XResult {
    /// X's ticks of the metric window (see [`RunResult::window`]).
    pub fn window(&self, n_metric: usize) -> &[XTick] {
        match &self.window {
            Some(w) => w,
            None => &self.trace[self.trace.len() - n_metric.min(self.trace.len())..],
        }
    }
}

/// The most control ticks a run may have (2e9: 4.6 days at Ts = 0.2 ms, roughly an hour of
/// computing for one run on a 2-core machine). A longer duration is a typo, not a run.
pub const MAX_STEPS: f64 = 2e9;

/// The most ticks a metric window may hold (2^20: 210 s at Ts = 0.2 ms, about 200 MB): the
/// window is kept in full (see [`RunResult`]), so its length bounds a run's memory.
pub const MAX_WINDOW: usize = 1 << 20;

/// The most ticks a run keeps for its figures (see [`RunResult`]).
pub const TRACE_CAP: usize = 1 << 18;

/// Every estimate's range over a run, for `estimates_outside_bounds`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThetaExtent {
    pub min: [f64; rust_ctrl::interface::MAX_THETA],
    pub max: [f64; rust_ctrl::interface::MAX_THETA],
    pub nan: [bool; rust_ctrl::interface::MAX_THETA],
    /// How many estimates the controller has.
    pub n: usize,
}

impl Default for ThetaExtent {
    fn default() -> Self {
        Self {
            min: [f64::INFINITY; rust_ctrl::interface::MAX_THETA],
            max: [f64::NEG_INFINITY; rust_ctrl::interface::MAX_THETA],
            nan: [false; rust_ctrl::interface::MAX_THETA],
            n: 0,
        }
    }
}

impl ThetaExtent {
    #[inline]
    fn add(&mut self, b: &Breakdown) {
        let th = b.theta();
        self.n = self.n.max(th.len());
        for (i, &v) in th.iter().enumerate() {
            if v.is_nan() {
                self.nan[i] = true;
            } else {
                self.min[i] = self.min[i].min(v);
                self.max[i] = self.max[i].max(v);
            }
        }
    }
}

/// The ticks a run keeps (see [`RunResult`]): all of them, or the decimated trace and the
/// metric window. Its vectors are allocated before the loop; `push` allocates nothing.
struct Keeper {
    n: usize,
    /// First tick of the metric window.
    w0: usize,
    /// Ticks per decimation bucket; 0: keep every tick.
    stride: usize,
    two_axis: bool,
    trace: Vec<Tick>,
    x_trace: Vec<XTick>,
    window: Vec<Tick>,
    x_window: Vec<XTick>,
    /// The current bucket's first tick and its peak (|e|, index), with their X ticks.
    first: Option<(usize, Tick, XTick)>,
    peak: Option<(f64, usize, Tick, XTick)>,
}

impl Keeper {
    fn new(n: usize, n_metric: usize, cap: usize, two_axis: bool) -> Self {
        let cap = cap.max(4);
        let stride = if n <= cap { 0 } else { n.div_ceil(cap / 2 - 1) };
        let kept = if stride == 0 { n } else { cap };
        let window = if stride == 0 { 0 } else { n_metric };
        let x = |m: usize| if two_axis { m } else { 0 };
        Self {
            n,
            w0: n - n_metric.min(n),
            stride,
            two_axis,
            trace: Vec::with_capacity(kept),
            x_trace: Vec::with_capacity(x(kept)),
            window: Vec::with_capacity(window),
            x_window: Vec::with_capacity(x(window)),
            first: None,
            peak: None,
        }
    }

    fn keep(&mut self, tick: Tick, xt: XTick) {
        self.trace.push(tick);
        if self.two_axis {
            self.x_trace.push(xt);
        }
    }

    fn flush(&mut self) {
        let first = self.first.take();
        let peak = self.peak.take();
        if let Some((k, t, x)) = first {
            self.keep(t, x);
            if let Some((_, kp, tp, xp)) = peak
                && kp != k
            {
                self.keep(tp, xp);
            }
        }
    }

    #[inline]
    fn push(&mut self, k: usize, tick: Tick, xt: XTick) {
        if self.stride == 0 {
            self.keep(tick, xt);
            return;
        }
        if k >= self.w0 {
            self.window.push(tick);
            if self.two_axis {
                self.x_window.push(xt);
            }
        }
        if k.is_multiple_of(self.stride) {
            self.flush();
            self.first = Some((k, tick, xt));
        }
        let e = (tick.x - tick.reference.x).abs();
        if self.peak.is_none_or(|p| e > p.0) {
            self.peak = Some((e, k, tick, xt));
        }
        if k + 1 == self.n {
            let last = (k, tick, xt);
            self.flush();
            if self.trace.last().is_none_or(|t| t.t != last.1.t) {
                self.keep(last.1, last.2);
            }
        }
    }
}

/// Receives each tick as it happens (for example an MCAP log). An error stops the run.
pub trait TickSink {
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
    pub pos: [f64; 3],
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

/// What a controller says of its failed step, as the end of an error message.
#[cold]
fn reason(ctrl: &dyn Controller) -> String {
    ctrl.error().map(|e| format!(" ({e})")).unwrap_or_default()
}

/// The unit quaternion `[w, x, y, z]` of a row-major rotation matrix (as MuJoCo's
/// `mju_mat2Quat`: the largest of the four candidates' divisors, for accuracy).
fn mat_to_quat(m: &[f64; 9]) -> [f64; 4] {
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

/// MuJoCo's warnings and Y's travel after the physics of tick `step` (ending at `t`): a bad
/// qpos/qvel/qacc/ctrl, a non-finite position or the end of travel is a divergence.
#[inline]
pub(crate) fn check(
    data: &MjData<Arc<MjModel>>,
    step: usize,
    t: f64,
    iq: usize,
    range: [f64; 2],
) -> Result<(), HarnessError> {
    let warnings = data.warning();
    for (w, what) in BAD_WARNINGS {
        if warnings[w as usize].number > 0 {
            return Err(HarnessError::Diverged {
                step,
                t,
                what: what.into(),
            });
        }
    }
    check_travel(data, step, t, "y", iq, range)
}

/// The axis (`name`, qpos index `iq`) is finite and inside its travel.
#[inline]
pub(crate) fn check_travel(
    data: &MjData<Arc<MjModel>>,
    step: usize,
    t: f64,
    name: &str,
    iq: usize,
    range: [f64; 2],
) -> Result<(), HarnessError> {
    let x = data.qpos()[iq];
    if !x.is_finite() {
        return Err(HarnessError::Diverged {
            step,
            t,
            what: format!("{name} position = {x}"),
        });
    }
    if x < range[0] || x > range[1] {
        return Err(HarnessError::Diverged {
            step,
            t,
            what: format!(
                "{name} position {x:.6} m reached the end of travel [{}, {}] m",
                range[0], range[1]
            ),
        });
    }
    Ok(())
}

/// Y's plant over one control period besides the tick core: the converter, the motor
/// command and its clipping count, f_u, a plant change, and the physics steps with the
/// effects that act between them (the amplifier, the force constant, cogging, ripple and a
/// friction shape). The closed loop ([`AxisLoop::run_axes`]) and the stepped plant
/// ([`crate::plant::Plant`], the gantry as an FMU) both step through it, so the two give
/// the same plant bit for bit. Made per run; it allocates nothing.
#[derive(Debug)]
pub(crate) struct Drive {
    iq: usize,
    idof: usize,
    ia: usize,
    /// Y's travel (m).
    pub(crate) range: [f64; 2],
    force_per_accel: f64,
    gear: f64,
    /// The physics step, which the amplifier and a friction shape integrate over.
    h: f64,
    has_fu: bool,
    per_step_force: bool,
    per_step_drive: bool,
    friction: Option<FrictionForce>,
    amplifier: Option<AmplifierState>,
    next_change: usize,
    y_limit: Option<[f64; 2]>,
    pub(crate) saturation: Saturation,
}

impl Drive {
    pub(crate) fn new(g: &Gantry, spec: &LoopSpec) -> Result<Self, SettingError> {
        let fx = &spec.effects;
        let h = spec.ts / g.substeps as f64;
        // The Coulomb level a friction shape applies (taken out of MuJoCo: `Gantry::take_friction`).
        let f_c = g.truth_y.a * g.truth_y.mass;
        Ok(Self {
            iq: g.y.qpos,
            idof: g.y.dof,
            ia: g.y.actuator,
            range: g.y.range.unwrap_or([f64::NEG_INFINITY, f64::INFINITY]),
            force_per_accel: g.truth_y.mass,
            gear: g.truth_y.e * g.truth_y.mass,
            h,
            has_fu: !spec.disturbance.is_zero() || fx.f_u.is_some(),
            per_step_force: fx.has_per_step_force(),
            per_step_drive: fx.has_per_step_drive(),
            friction: fx
                .friction
                .map(|fr| FrictionForce::new(fr, f_c, g.truth_y.mass, h))
                .transpose()?,
            amplifier: fx.amplifier.map(|a| AmplifierState::new(a, h)),
            next_change: 0,
            y_limit: g.y.ctrl_limit,
            saturation: Saturation::default(),
        })
    }

    /// The converter writes the tick core's voltage `w` (D(v), delayed, if so) at the
    /// control instant `t`: Y's motor command, counted where the actuator clips it.
    #[inline]
    pub(crate) fn apply(&mut self, data: &mut MjData<Arc<MjModel>>, spec: &LoopSpec, t: f64, w: f64) -> f64 {
        let w = match &spec.effects.dac {
            Some(d) => d.convert(w),
            None => w,
        };
        data.ctrl_mut()[self.ia] = w;
        self.saturation.count(w, self.y_limit, t);
        w
    }

    /// The period from `t`: f_u, a payload change due at `t`, and the physics steps with Y's
    /// command `w` (from [`Drive::apply`]). Returns f_u (m/s²).
    #[inline]
    pub(crate) fn period(
        &mut self,
        g: &Gantry,
        spec: &LoopSpec,
        data: &mut MjData<Arc<MjModel>>,
        t: f64,
        w: f64,
    ) -> f64 {
        let fx = &spec.effects;
        let (iq, idof, ia) = (self.iq, self.idof, self.ia);
        let f_u = if self.has_fu {
            spec.disturbance.at(t) + fx.f_u.map_or(0.0, |d| d.at(t))
        } else {
            0.0
        };
        if self.has_fu {
            data.qfrc_applied_mut()[idof] = self.force_per_accel * f_u;
        }
        if let Some(c) = g.changes.get(self.next_change)
            && t >= c.at
        {
            // A payload picked up or put down at t_k: the plant of the next steps. The
            // state carries on (an Arc's count, no allocation).
            data.swap_model(c.model.clone());
            self.next_change += 1;
        }
        for _ in 0..g.substeps {
            let mut motor = w;
            let (y, ydot) = (data.qpos()[iq], data.qvel()[idof]);
            if self.per_step_drive {
                // The amplifier's mean output over the step, scaled by the force
                // constant where the carriage is.
                if let Some(a) = self.amplifier.as_mut() {
                    motor = a.step(motor);
                }
                if let Some(k) = &fx.force_constant {
                    motor *= k.factor(y);
                }
                data.ctrl_mut()[ia] = motor;
            }
            if self.per_step_force {
                // Cogging and ripple depend on the position, a friction shape on the
                // velocity: computed before every physics step.
                let fr = self.friction.as_mut().map_or(0.0, |f| f.step(ydot, self.h));
                data.qfrc_applied_mut()[idof] = self.force_per_accel * f_u + fx.force(y, fr, self.gear * motor);
            }
            data.step();
        }
        f_u
    }
}

/// A stop flag that is never set, for runs nobody interrupts.
pub static NEVER_STOP: AtomicBool = AtomicBool::new(false);

/// The closed loop over a MuJoCo model. Keeps its `MjData` between runs.
#[derive(Debug)]
pub struct AxisLoop<'g> {
    pub gantry: &'g Gantry,
    data: MjData<Arc<MjModel>>,
}

const BAD_WARNINGS: [(mjtWarning, &str); 4] = [
    (
        mjtWarning::mjWARN_BADQPOS,
        "MuJoCo reported a bad qpos (NaN, Inf or huge)",
    ),
    (
        mjtWarning::mjWARN_BADQVEL,
        "MuJoCo reported a bad qvel (NaN, Inf or huge)",
    ),
    (
        mjtWarning::mjWARN_BADQACC,
        "MuJoCo reported a bad qacc (NaN, Inf or huge)",
    ),
    (
        mjtWarning::mjWARN_BADCTRL,
        "MuJoCo reported a bad ctrl (NaN, Inf or huge)",
    ),
];

impl<'g> AxisLoop<'g> {
    pub fn new(gantry: &'g Gantry) -> Self {
        Self {
            gantry,
            data: MjData::new(gantry.model.clone()),
        }
    }

    /// Runs `ctrl` on the Y axis from the model's initial state (X(0) = [0, 0]) for
    /// `spec.duration`, to the end.
    pub fn run(&mut self, spec: &LoopSpec, ctrl: &mut dyn Controller) -> Result<RunResult, HarnessError> {
        self.run_axes(spec, ctrl, None, &mut NoSink, &NEVER_STOP)
    }

    /// Both axes under control: Y with `ctrl` (through the dead-zone), X with `ctrl_x` (no
    /// dead-zone) tracking `spec.x_axis`'s reference, in one model and one step; Y alone
    /// with `ctrl_x = None`. Every tick goes to `sink`; the run stops at the next tick once
    /// `stop` is set. `spec` must be valid for this model ([`LoopSpec::validate`],
    /// [`LoopSpec::check_model`]) and `ctrl_x` given exactly when `spec.x_axis` is.
    pub fn run_axes<S: TickSink>(
        &mut self,
        spec: &LoopSpec,
        ctrl: &mut dyn Controller,
        ctrl_x: Option<&mut dyn Controller>,
        sink: &mut S,
        stop: &AtomicBool,
    ) -> Result<RunResult, HarnessError> {
        debug_assert!(spec.validate().is_ok() && spec.check_model(self.gantry).is_ok());
        debug_assert_eq!(ctrl_x.is_some(), spec.x_axis.is_some());
        let g = self.gantry;
        let n = spec.steps();
        let n_metric = spec.metric_steps();
        let fx = &spec.effects;
        let mut core = spec.y_core()?;
        let mut keeper = Keeper::new(n, n_metric, spec.trace_cap, spec.x_axis.is_some());
        let mut extent = ThetaExtent::default();
        if !g.changes.is_empty() {
            // A run with a plant change starts on the plant at t = 0 (a previous run on
            // this data may have ended on another).
            self.data.swap_model(g.model.clone());
        }
        self.data.reset();
        ctrl.reset();
        let (iq, idof) = (g.y.qpos, g.y.dof);
        let mut drive = Drive::new(g, spec)?;
        // The X loop's state, allocated up front like the trace.
        let mut xs = match (&spec.x_axis, ctrl_x) {
            (Some(xl), Some(ctrl)) => {
                ctrl.reset();
                Some(XLoop {
                    spec: xl,
                    ctrl,
                    core: spec.x_core()?,
                    site: g.tool_site.ok_or_else(|| {
                        SettingError::new(
                            "x_axis",
                            "a two-axis run",
                            format!("needs a site named '{}'", crate::mjcf::TOOL_SITE),
                        )
                    })?,
                    last: Breakdown::default(),
                })
            }
            _ => None,
        };
        // The X axis's indices (a two-axis spec was checked against a model that has one).
        let gx = g.x.unwrap_or(g.y);
        let xrange = gx.range.unwrap_or([f64::NEG_INFINITY, f64::INFINITY]);
        if let Some(xl) = &xs {
            // A two-axis run starts each slide at rest where its reference starts (a path
            // such as a circle does not start at the model's qpos0). A Y-only run starts at
            // qpos0, the paper's X(0) = [0, 0].
            self.data.qpos_mut()[gx.qpos] = xl.spec.trajectory.at(0.0).x;
            self.data.qpos_mut()[iq] = spec.trajectory.at(0.0).x;
        }

        // The bodies' poses for a sink that logs them (`/tf`), allocated up front.
        let pose_every = sink.pose_every();
        let nbody = if pose_every > 0 {
            g.model.ffi().nbody as usize
        } else {
            0
        };
        let mut poses = vec![Pose::default(); nbody];

        for k in 0..n {
            let t = k as f64 * spec.ts;
            let r = spec.trajectory.at(t);
            let x = self.data.qpos()[iq];
            let xdot = self.data.qvel()[idof];
            let y = core.tick(t, r, fx.encoder_reading(x), ctrl);
            if !y.out.v.is_finite() {
                return Err(HarnessError::Diverged {
                    step: k,
                    t,
                    what: format!("controller {} output v = {}{}", ctrl.name(), y.out.v, reason(ctrl)),
                });
            }
            let w = drive.apply(&mut self.data, spec, t, y.w);
            let mut x_tick = XTick::default();
            if let Some(xl) = xs.as_mut() {
                // Positions of every body and site at t_k (mj_step computes them too, but
                // for the state it starts from only after it has been called).
                self.data.kinematics();
                let tool = self.data.site_xpos()[xl.site];
                let rx = xl.spec.trajectory.at(t);
                let xx = self.data.qpos()[gx.qpos];
                let ox = xl.core.tick(t, rx, xx, xl.ctrl);
                if !ox.out.v.is_finite() {
                    return Err(HarnessError::Diverged {
                        step: k,
                        t,
                        what: format!(
                            "X controller {} output v = {}{}",
                            xl.ctrl.name(),
                            ox.out.v,
                            reason(xl.ctrl)
                        ),
                    });
                }
                self.data.ctrl_mut()[gx.actuator] = ox.w;
                xl.last = ox.out.breakdown;
                let xt = XTick {
                    reference: rx,
                    x: xx,
                    q: ox.q,
                    v: ox.out.v,
                    tool,
                };
                sink.x_tick(k, &xt)?;
                x_tick = xt;
            }
            if pose_every > 0 && k.is_multiple_of(pose_every) {
                if xs.is_none() {
                    // Positions only; mj_step recomputes them from the same state.
                    self.data.kinematics();
                }
                for (i, p) in poses.iter_mut().enumerate() {
                    p.pos = self.data.xpos()[i];
                    p.quat = self.data.xquat()[i];
                }
                let tool = g.tool_site.map(|s| Pose {
                    pos: self.data.site_xpos()[s],
                    quat: mat_to_quat(&self.data.site_xmat()[s]),
                });
                sink.poses(k, &poses, tool)?;
            }
            let f_u = drive.period(g, spec, &mut self.data, t, w);
            check(&self.data, k, t + spec.ts, iq, drive.range)?;
            if xs.is_some() {
                check_travel(&self.data, k, t + spec.ts, "x", gx.qpos, xrange)?;
            }
            let tick = Tick {
                t,
                reference: r,
                x,
                xdot,
                q: y.q,
                qv: y.qv,
                v: y.out.v,
                w,
                f_u,
                breakdown: y.out.breakdown,
            };
            sink.tick(k, &tick)?;
            extent.add(&tick.breakdown);
            keeper.push(k, tick, x_tick);
            if stop.load(Ordering::Relaxed) {
                return Err(HarnessError::Interrupted {
                    step: k,
                    t: t + spec.ts,
                });
            }
        }
        let window: &[Tick] = if keeper.stride == 0 {
            &keeper.trace[n - n_metric..]
        } else {
            &keeper.window
        };
        let truth = Norms::of(window.iter().map(|tk| tk.x - tk.reference.x));
        let measured = Norms::of(window.iter().map(|tk| tk.q - tk.reference.x));
        let decimated = keeper.stride != 0;
        let x_axis = xs.map(|xl| {
            let xw: &[XTick] = if decimated {
                &keeper.x_window
            } else {
                &keeper.x_trace[n - n_metric..]
            };
            let truth = Norms::of(xw.iter().map(|tk| tk.x - tk.reference.x));
            XResult {
                controller: xl.ctrl.name().to_string(),
                trace: std::mem::take(&mut keeper.x_trace),
                window: decimated.then(|| std::mem::take(&mut keeper.x_window)),
                truth,
                last: xl.last,
            }
        });
        Ok(RunResult {
            trace: keeper.trace,
            window: decimated.then_some(keeper.window),
            steps: n,
            theta_extent: extent,
            truth,
            measured,
            n_metric,
            x_axis,
            saturation: drive.saturation,
        })
    }

    /// Bare stepping of the same model, replaying a recorded voltage sequence `w` (one
    /// value per control period): the benchmark's baseline, the same physics work as the
    /// closed loop (a carriage at rest is cheaper to step than one that slides).
    pub fn bare_replay(&mut self, w: &[f64]) {
        self.data.reset();
        let a = self.gantry.y.actuator;
        for &wk in w {
            self.data.ctrl_mut()[a] = wk;
            for _ in 0..self.gantry.substeps {
                self.data.step();
            }
        }
    }

    /// Open loop: drive the Y motor with voltage `w(t)` (no dead-zone, no controller) and
    /// return the true `(t, x, ẋ)` at each control instant.
    /// The run starts at rest at `x0`.
    pub fn open_loop(&mut self, ts: f64, duration: f64, x0: f64, w: impl Fn(f64) -> f64) -> Vec<(f64, f64, f64)> {
        let g = self.gantry;
        let n = (duration / ts).round() as usize;
        let mut out = Vec::with_capacity(n);
        self.data.reset();
        self.data.qpos_mut()[g.y.qpos] = x0;
        for k in 0..n {
            let t = k as f64 * ts;
            out.push((t, self.data.qpos()[g.y.qpos], self.data.qvel()[g.y.dof]));
            self.data.ctrl_mut()[g.y.actuator] = w(t);
            for _ in 0..g.substeps {
                self.data.step();
            }
        }
        out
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
