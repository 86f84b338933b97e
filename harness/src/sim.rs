//! The closed loop of one axis (the Y axis of the paper), stepping MuJoCo.
//!
//! Tick `k` at `t_k = k·Ts`:
//! 1. read the true position `x(t_k)` (MuJoCo `qpos`), record the tracking error there;
//! 2. the sensor turns it into `(q_k, v_k)` (0.5 µm rounding, backward difference, optional noise);
//! 3. `v_k = controller.step(t_k, r(t_k), q_k, v_k)`;
//! 4. `w_k = D(v_k)` (the simulated dead-zone), `ctrl = w_k`; `qfrc_applied = M·f_u(t_k)`;
//! 5. `mj_step` × substeps, then MuJoCo's warnings and the state are checked: a bad
//!    qpos/qvel/qacc/ctrl warning, a non-finite state or the end of travel stops the run
//!    with [`HarnessError::Diverged`] naming the step, the time and the quantity.
//!
//! With an X loop ([`XLoopSpec`], issue 6's two-axis runs) the same tick also: computes the
//! kinematics (MuJoCo `mj_kinematics`) to read the tool point at `t_k`, measures X with its
//! own encoder, steps X's controller and sets X's motor. Both axes share one model and one
//! `mj_step`, so every coupling the model has (a squareness error's off-diagonal mass, a
//! yaw hinge) acts between them.
//!
//! The trace is allocated before the loop (`Vec::with_capacity`), so the loop allocates nothing.
use std::sync::Once;
use std::sync::atomic::{AtomicBool, Ordering};

use mujoco_rs::mujoco_c::mjtWarning;
use mujoco_rs::prelude::*;
use rust_ctrl::DeadZone;
use rust_ctrl::interface::{Breakdown, Controller, Input, Measurement, Reference};
use rust_ctrl::reference::Trajectory;
use serde::{Deserialize, Serialize};

use crate::HarnessError;
use crate::effects::{Effects, MAX_DELAY};
use crate::metrics::Norms;
use crate::model::Gantry;
use crate::sensor::Sensor;

/// Routes MuJoCo's messages to stderr (instead of stdout and a MUJOCO_LOG.TXT file in the
/// working directory). Installed once, before the first model is loaded.
pub fn install_mujoco_log_handler() {
    static ONCE: Once = Once::new();
    fn handler(msg: &MjLogMessage) {
        // Warnings and errors only: MuJoCo 3.17 also logs compile timings at INFO level.
        if (msg.level() as u32) >= (mujoco_rs::mujoco_c::mjtLogLevel::mjLOG_WARNING as u32) {
            eprintln!("mujoco {:?}: {}", msg.level(), msg.body().unwrap_or(""));
        }
    }
    ONCE.call_once(|| {
        // SAFETY: called once, before any model exists, so no other thread uses MuJoCo yet
        // (the harness loads every model through `Gantry`, which calls this first).
        #[allow(unsafe_code)]
        unsafe {
            set_log_handler(handler)
        };
    });
}

/// A lumped disturbance `f_u(t) = constant + amplitude·sin(omega·t + phase)` (m/s²),
/// applied as the generalized force `M·f_u` on the axis.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Disturbance {
    pub constant: f64,
    pub amplitude: f64,
    pub omega: f64,
    pub phase: f64,
}

impl Disturbance {
    #[inline]
    pub fn at(&self, t: f64) -> f64 {
        self.constant + self.amplitude * (self.omega * t + self.phase).sin()
    }

    pub fn is_zero(&self) -> bool {
        self.constant == 0.0 && self.amplitude == 0.0
    }
}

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
        }
    }

    /// Number of control ticks.
    pub fn steps(&self) -> usize {
        (self.duration / self.ts).round() as usize
    }

    pub fn validate(&self, g: &Gantry) -> Result<(), HarnessError> {
        let pos = |key: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(HarnessError::setting(key, v, "must be a positive number"))
            }
        };
        pos("control.ts", self.ts)?;
        pos("duration", self.duration)?;
        pos("metric_period", self.metric_period)?;
        if self.duration < self.ts {
            return Err(HarnessError::setting(
                "duration",
                self.duration,
                "shorter than one control period",
            ));
        }
        if self.metric_period > self.duration {
            return Err(HarnessError::setting(
                "metric_period",
                self.metric_period,
                "longer than the run's duration",
            ));
        }
        self.dead_zone.validate("dead_zone")?;
        self.trajectory.validate("trajectory")?;
        self.effects.validate()?;
        for (k, v) in [
            ("disturbance.constant", self.disturbance.constant),
            ("disturbance.amplitude", self.disturbance.amplitude),
            ("disturbance.omega", self.disturbance.omega),
            ("disturbance.phase", self.disturbance.phase),
        ] {
            if !v.is_finite() {
                return Err(HarnessError::setting(k, v, "must be a finite number"));
            }
        }
        let within = |key: &str, axis: &str, traj: &Trajectory, range: Option<[f64; 2]>| {
            if let Some([lo, hi]) = range {
                let (min, max) = traj.range();
                if min < lo || max > hi {
                    return Err(HarnessError::setting(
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
            xl.trajectory.validate("x_axis.trajectory")?;
            within("x_axis.trajectory", "X", &xl.trajectory, g.x.range)?;
            if g.tool_site.is_none() {
                return Err(HarnessError::setting(
                    "x_axis",
                    "a two-axis run",
                    format!("needs a site named 'tool' in {}", g.path.display()),
                ));
            }
        }
        Ok(())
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
    sensor: Sensor,
    trace: Vec<XTick>,
    /// The tool-point site.
    site: usize,
    /// X's controller at the latest tick.
    last: Breakdown,
}

/// The X axis's part of a two-axis run.
#[derive(Clone, Debug)]
pub struct XResult {
    pub controller: String,
    pub trace: Vec<XTick>,
    /// X's tracking error ‖e‖ over the last period from MuJoCo's true position (m).
    pub truth: Norms,
    /// X's controller at the last tick (final estimates).
    pub last: Breakdown,
}

/// The outcome of a run.
#[derive(Clone, Debug)]
pub struct RunResult {
    pub trace: Vec<Tick>,
    /// ‖e‖ over the last period from MuJoCo's true position (m).
    pub truth: Norms,
    /// The same from the measured position (m).
    pub measured: Norms,
    /// Number of ticks the metrics were taken over (the last ones).
    pub n_metric: usize,
    /// The X axis and the tool point, in a two-axis run.
    pub x_axis: Option<XResult>,
}

impl RunResult {
    /// The last tick's breakdown (final estimates).
    pub fn last(&self) -> Breakdown {
        self.trace.last().map(|t| t.breakdown).unwrap_or_default()
    }
}

/// Receives each tick as it happens (for example an MCAP log). An error stops the run.
pub trait TickSink {
    fn tick(&mut self, k: usize, tick: &Tick) -> Result<(), HarnessError>;
    /// The X axis and tool point of tick `k` in a two-axis run (before [`TickSink::tick`]).
    fn x_tick(&mut self, _k: usize, _x: &XTick) -> Result<(), HarnessError> {
        Ok(())
    }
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

static STOP: AtomicBool = AtomicBool::new(false);

/// Asks every running loop to stop at its next tick (Ctrl-C): each returns
/// [`HarnessError::Interrupted`], so its log can be finished properly.
pub fn request_stop() {
    STOP.store(true, Ordering::Relaxed);
}

/// Whether a stop was requested.
pub fn stop_requested() -> bool {
    STOP.load(Ordering::Relaxed)
}

/// The Y-axis closed loop over a MuJoCo model. Keeps its `MjData` between runs.
#[derive(Debug)]
pub struct AxisLoop<'g> {
    pub gantry: &'g Gantry,
    data: MjData<std::sync::Arc<MjModel>>,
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

    /// Runs `ctrl` from the model's initial state (X(0) = [0, 0]) for `spec.duration`.
    pub fn run(&mut self, spec: &LoopSpec, ctrl: &mut dyn Controller) -> Result<RunResult, HarnessError> {
        self.run_with(spec, ctrl, &mut NoSink)
    }

    /// As [`AxisLoop::run`], handing every tick to `sink` as it happens.
    pub fn run_with<S: TickSink>(
        &mut self,
        spec: &LoopSpec,
        ctrl: &mut dyn Controller,
        sink: &mut S,
    ) -> Result<RunResult, HarnessError> {
        self.run_axes(spec, ctrl, None, sink)
    }

    /// Both axes under control: Y with `ctrl` (through the dead-zone), X with `ctrl_x` (no
    /// dead-zone) tracking `spec.x_axis`'s reference, in one model and one step. With
    /// `ctrl_x = None` this is [`AxisLoop::run_with`].
    pub fn run_axes<S: TickSink>(
        &mut self,
        spec: &LoopSpec,
        ctrl: &mut dyn Controller,
        ctrl_x: Option<&mut dyn Controller>,
        sink: &mut S,
    ) -> Result<RunResult, HarnessError> {
        spec.validate(self.gantry)?;
        if ctrl_x.is_some() != spec.x_axis.is_some() {
            return Err(HarnessError::setting(
                "x_axis",
                "",
                "a two-axis run needs both the X reference and the X controller",
            ));
        }
        let g = self.gantry;
        let n = spec.steps();
        let n_metric = ((spec.metric_period / spec.ts).round() as usize).min(n);
        let fx = &spec.effects;
        // The sensor's own noise and the effect's are independent: their variances add.
        let noise = spec.noise_std.hypot(fx.noise_std);
        let mut sensor = Sensor::new(spec.resolution, spec.ts, noise, spec.seed)?.with_velocity(
            fx.velocity_window.unwrap_or(1),
            fx.velocity_cutoff_hz,
            spec.ts,
        );
        let mut trace = Vec::with_capacity(n);
        self.data.reset();
        ctrl.reset();
        let (iq, idof, ia) = (g.y.qpos, g.y.dof, g.y.actuator);
        let range = g.y.range.unwrap_or([f64::NEG_INFINITY, f64::INFINITY]);
        let force_per_accel = g.truth_y.mass;
        let has_fu = !spec.disturbance.is_zero() || fx.f_u.is_some();
        let per_step_force = fx.has_position_force();
        let gear = g.truth_y.e * g.truth_y.mass;
        // The computation delay: outputs wait in a ring for `delay` periods (zero before).
        let delay = fx.delay;
        let mut pending = [0.0f64; MAX_DELAY];
        // The X loop's state, allocated up front like the trace.
        let mut xs = match (&spec.x_axis, ctrl_x) {
            (Some(xl), Some(ctrl)) => {
                ctrl.reset();
                Some(XLoop {
                    spec: xl,
                    ctrl,
                    sensor: Sensor::new(spec.resolution, spec.ts, spec.noise_std, spec.seed ^ X_SEED_SALT)?,
                    trace: Vec::with_capacity(n),
                    site: g.tool_site.expect("checked by validate"),
                    last: Breakdown::default(),
                })
            }
            _ => None,
        };
        let xrange = g.x.range.unwrap_or([f64::NEG_INFINITY, f64::INFINITY]);
        if let Some(xl) = &xs {
            // A two-axis run starts each slide at rest where its reference starts (a path
            // such as a circle does not start at the model's qpos0). A Y-only run starts at
            // qpos0, the paper's X(0) = [0, 0].
            self.data.qpos_mut()[g.x.qpos] = xl.spec.trajectory.at(0.0).x;
            self.data.qpos_mut()[iq] = spec.trajectory.at(0.0).x;
        }

        for k in 0..n {
            let t = k as f64 * spec.ts;
            let r = spec.trajectory.at(t);
            let x = self.data.qpos()[iq];
            let xdot = self.data.qvel()[idof];
            let (q, qv) = sensor.read(x);
            let out = ctrl.step(&Input {
                t,
                reference: r,
                measured: Measurement { x: q, v: qv },
            });
            if !out.v.is_finite() {
                return Err(HarnessError::Diverged {
                    step: k,
                    t,
                    what: format!("controller {} output v = {}", ctrl.name(), out.v),
                });
            }
            let mut w = spec.dead_zone.apply(out.v);
            if delay > 0 {
                w = std::mem::replace(&mut pending[k % delay], w);
            }
            self.data.ctrl_mut()[ia] = w;
            if let Some(xl) = xs.as_mut() {
                // Positions of every body and site at t_k (mj_step computes them too, but
                // for the state it starts from only after it has been called).
                self.data.kinematics();
                let tool = self.data.site_xpos()[xl.site];
                let rx = xl.spec.trajectory.at(t);
                let xx = self.data.qpos()[g.x.qpos];
                let (qx, vx) = xl.sensor.read(xx);
                let ox = xl.ctrl.step(&Input {
                    t,
                    reference: rx,
                    measured: Measurement { x: qx, v: vx },
                });
                if !ox.v.is_finite() {
                    return Err(HarnessError::Diverged {
                        step: k,
                        t,
                        what: format!("X controller {} output v = {}", xl.ctrl.name(), ox.v),
                    });
                }
                self.data.ctrl_mut()[g.x.actuator] = ox.v;
                xl.last = ox.breakdown;
                let xt = XTick {
                    reference: rx,
                    x: xx,
                    q: qx,
                    v: ox.v,
                    tool,
                };
                sink.x_tick(k, &xt)?;
                xl.trace.push(xt);
            }
            let f_u = if has_fu {
                spec.disturbance.at(t) + fx.f_u.map_or(0.0, |d| d.at(t))
            } else {
                0.0
            };
            if has_fu {
                self.data.qfrc_applied_mut()[idof] = force_per_accel * f_u;
            }
            for _ in 0..g.substeps {
                if per_step_force {
                    // Cogging and ripple depend on the position: computed before every physics step.
                    let y = self.data.qpos()[iq];
                    self.data.qfrc_applied_mut()[idof] = force_per_accel * f_u + fx.force(y, gear * w);
                }
                self.data.step();
            }
            self.check(k, t + spec.ts, iq, range)?;
            if xs.is_some() {
                self.check_travel(k, t + spec.ts, "x", g.x.qpos, xrange)?;
            }
            let tick = Tick {
                t,
                reference: r,
                x,
                xdot,
                q,
                qv,
                v: out.v,
                w,
                f_u,
                breakdown: out.breakdown,
            };
            sink.tick(k, &tick)?;
            trace.push(tick);
            if STOP.load(Ordering::Relaxed) {
                return Err(HarnessError::Interrupted {
                    step: k,
                    t: t + spec.ts,
                });
            }
        }
        let last = &trace[n - n_metric..];
        let truth = Norms::of(last.iter().map(|tk| tk.x - tk.reference.x));
        let measured = Norms::of(last.iter().map(|tk| tk.q - tk.reference.x));
        let x_axis = xs.map(|xl| {
            let truth = Norms::of(xl.trace[n - n_metric..].iter().map(|tk| tk.x - tk.reference.x));
            XResult {
                controller: xl.ctrl.name().to_string(),
                trace: xl.trace,
                truth,
                last: xl.last,
            }
        });
        Ok(RunResult {
            trace,
            truth,
            measured,
            n_metric,
            x_axis,
        })
    }

    #[inline]
    fn check(&self, step: usize, t: f64, iq: usize, range: [f64; 2]) -> Result<(), HarnessError> {
        let warnings = self.data.warning();
        for (w, what) in BAD_WARNINGS {
            if warnings[w as usize].number > 0 {
                return Err(HarnessError::Diverged {
                    step,
                    t,
                    what: what.into(),
                });
            }
        }
        self.check_travel(step, t, "y", iq, range)
    }

    /// The axis (`name`, qpos index `iq`) is finite and inside its travel.
    #[inline]
    fn check_travel(&self, step: usize, t: f64, name: &str, iq: usize, range: [f64; 2]) -> Result<(), HarnessError> {
        let x = self.data.qpos()[iq];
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
