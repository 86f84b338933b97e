//! The closed loop: the Y axis of the paper (or both axes) stepping MuJoCo.
//!
//! Tick `k` at `t_k = k·Ts`:
//! 1. read the true position `x(t_k)` (MuJoCo `qpos`), record the tracking error there;
//! 2. the tick core ([`rust_ctrl::tick`]): the sensor turns `x` into `(q_k, v_k)` (0.5 µm
//!    rounding, backward difference, optional noise and velocity filter), the controller
//!    returns `v_k`, the simulated dead-zone gives `w_k = D(v_k)`, a computation delay (if
//!    any) holds it back; `ctrl = w`; `qfrc_applied = M·f_u(t_k)` (M the plant's at t = 0: f_u
//!    is a force); a payload picked up or put down at t_k swaps the model in (see
//!    [`crate::plant::model::PlantChange`]);
//! 3. `mj_step` × substeps (cogging, ripple and a friction shape, which depend on the
//!    position or the velocity, recomputed before each), then MuJoCo's warnings and the state are checked: a bad
//!    qpos/qvel/qacc/ctrl warning or a non-finite state stops the run with
//!    [`HarnessError::Diverged`] naming the step, the time and the quantity, the end of
//!    travel with [`HarnessError::EndOfTravel`].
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

use mujoco_rs::prelude::*;
use rust_ctrl::interface::{Breakdown, Controller, Update};
use rust_ctrl::tick::TickCore;

use crate::error::{Divergence, HarnessError, SettingError};
use crate::plant::mjcf;
use crate::plant::model::{AxisIndex, Gantry};
use crate::plant::period::{PlantPeriod, check, check_travel};
use crate::plant::settings::{LoopSpec, XLoopSpec};
use crate::plant::sink::{NoSink, Pose, TickSink, mat_to_quat};
use crate::plant::trace::{Keeper, MassRange, RunResult, ThetaExtent, Tick, XTick};

/// The X loop's state during a two-axis run.
struct XLoop<'s, 'c> {
    spec: &'s XLoopSpec,
    ctrl: &'c mut dyn Controller,
    core: TickCore,
    /// The tool-point site.
    site: usize,
    /// X's indices and travel.
    axis: AxisIndex,
    range: [f64; 2],
    /// X's controller at the latest tick.
    last: Breakdown,
}

impl XLoop<'_, '_> {
    /// X's part of tick `k` at `t`: the tool point and X's position at the control instant
    /// (the kinematics computed for them), X's tick core, X's motor command.
    #[inline]
    fn tick(&mut self, data: &mut MjData<Arc<MjModel>>, k: usize, t: f64) -> Result<XTick, HarnessError> {
        // Positions of every body and site at t_k (mj_step computes them too, but for the
        // state it starts from only after it has been called).
        data.kinematics();
        let tool = data.site_xpos()[self.site];
        let rx = self.spec.trajectory.at(t);
        let xx = data.qpos()[self.axis.qpos];
        let ox = self.core.tick(t, rx, xx, self.ctrl);
        if !ox.out.v.is_finite() {
            return Err(controller_failed(k, t, "X ", self.ctrl, ox.out.v));
        }
        data.ctrl_mut()[self.axis.actuator] = ox.w;
        self.last = ox.out.breakdown;
        Ok(XTick {
            reference: rx,
            x: xx,
            q: ox.q,
            v: ox.out.v,
            tool,
        })
    }
}

/// A controller's command at tick `k` is not a finite number (`axis`: "" for Y, "X " for
/// X), with what the controller says of it.
#[cold]
fn controller_failed(k: usize, t: f64, axis: &'static str, ctrl: &dyn Controller, v: f64) -> HarnessError {
    HarnessError::Diverged {
        step: k,
        t,
        what: Divergence::Controller {
            axis,
            name: ctrl.name().to_string(),
            v,
            reason: ctrl.error().map(|e| format!(" ({e})")).unwrap_or_default(),
        },
    }
}

/// The bodies' poses for a sink that logs them (`/tf`), every `every` ticks; allocated up
/// front.
struct PoseTaker {
    every: usize,
    poses: Vec<Pose>,
}

impl PoseTaker {
    fn new(every: usize, g: &Gantry) -> Self {
        let nbody = if every > 0 { g.model.ffi().nbody as usize } else { 0 };
        Self {
            every,
            poses: vec![Pose::default(); nbody],
        }
    }

    /// At tick `k`, if due: every body's pose and the tool site's to `sink`. `kinematics`:
    /// whether the positions of tick `k` are still to be computed (a two-axis tick has).
    #[inline]
    fn take<S: TickSink>(
        &mut self,
        data: &mut MjData<Arc<MjModel>>,
        g: &Gantry,
        k: usize,
        kinematics: bool,
        sink: &mut S,
    ) -> Result<(), HarnessError> {
        if self.every == 0 || !k.is_multiple_of(self.every) {
            return Ok(());
        }
        if kinematics {
            // Positions only; mj_step recomputes them from the same state.
            data.kinematics();
        }
        for (i, p) in self.poses.iter_mut().enumerate() {
            p.pos = data.xpos()[i];
            p.quat = data.xquat()[i];
        }
        let tool = g.tool_site.map(|s| Pose {
            pos: data.site_xpos()[s],
            quat: mat_to_quat(&data.site_xmat()[s]),
        });
        sink.poses(k, &self.poses, tool)
    }
}

/// The mass the Y axis sees, sampled after each tick's physics where a joint no axis drives
/// rides on or carries it (see [`MassRange`]); its buffers are allocated before the loop.
struct MassWatch {
    dof: usize,
    nv: usize,
    /// The dense mass matrix, then its Cholesky factor (row-major, nv × nv).
    m: Vec<f64>,
    /// The solution of `M z = e_y`.
    z: Vec<f64>,
    range: Option<MassRange>,
}

impl MassWatch {
    fn new(g: &Gantry) -> Option<Self> {
        if !g.other_joints.iter().any(|o| o.couples()) {
            return None;
        }
        let nv = g.model.ffi().nv as usize;
        Some(Self {
            dof: g.y.dof,
            nv,
            m: vec![0.0; nv * nv],
            z: vec![0.0; nv],
            range: None,
        })
    }

    /// `M_yy` and `1/(M⁻¹)_yy` at the state MuJoCo last computed the mass matrix for.
    #[inline]
    fn sample(&mut self, data: &MjData<Arc<MjModel>>) {
        let (n, a) = (self.nv, self.dof);
        if data.full_m(&mut self.m).is_err() {
            return;
        }
        let qm = self.m[a * n + a];
        // Cholesky M = L·Lᵀ in place (lower triangle), then L·Lᵀ z = e_a.
        for j in 0..n {
            let mut d = self.m[j * n + j];
            for k in 0..j {
                d -= self.m[j * n + k] * self.m[j * n + k];
            }
            if d <= 0.0 {
                return;
            }
            let d = d.sqrt();
            self.m[j * n + j] = d;
            for i in j + 1..n {
                let mut s = self.m[i * n + j];
                for k in 0..j {
                    s -= self.m[i * n + k] * self.m[j * n + k];
                }
                self.m[i * n + j] = s / d;
            }
        }
        for i in 0..n {
            let mut s = if i == a { 1.0 } else { 0.0 };
            for k in 0..i {
                s -= self.m[i * n + k] * self.z[k];
            }
            self.z[i] = s / self.m[i * n + i];
        }
        for i in (0..n).rev() {
            let mut s = self.z[i];
            for k in i + 1..n {
                s -= self.m[k * n + i] * self.z[k];
            }
            self.z[i] = s / self.m[i * n + i];
        }
        let eff = 1.0 / self.z[a];
        let r = self.range.get_or_insert(MassRange {
            qm: [qm, qm],
            effective: [eff, eff],
        });
        r.qm = [r.qm[0].min(qm), r.qm[1].max(qm)];
        r.effective = [r.effective[0].min(eff), r.effective[1].max(eff)];
    }
}

/// A stop flag that is never set, for runs nobody interrupts.
pub static NEVER_STOP: AtomicBool = AtomicBool::new(false);

/// The closed loop over a MuJoCo model. Keeps its `MjData` between runs.
#[derive(Debug)]
pub struct AxisLoop<'g> {
    /// The compiled model (or variant) the loop steps.
    pub gantry: &'g Gantry,
    data: MjData<Arc<MjModel>>,
}

impl<'g> AxisLoop<'g> {
    /// A loop over `gantry`, with data of its own.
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
        let mut drive = PlantPeriod::new(g, spec)?;
        let mut xs = self.start(spec, ctrl, ctrl_x)?;
        let mut poses = PoseTaker::new(sink.pose_every(), g);
        let mut updates = 0usize;
        let mut mass = MassWatch::new(g);
        let (iq, idof) = (g.y.qpos, g.y.dof);
        for k in 0..n {
            let t = k as f64 * spec.ts;
            let r = spec.trajectory.at(t);
            let x = self.data.qpos()[iq];
            let xdot = self.data.qvel()[idof];
            let y = core.tick(t, r, fx.encoder_reading(x), ctrl);
            if !y.out.v.is_finite() {
                return Err(controller_failed(k, t, "", ctrl, y.out.v));
            }
            let w = drive.apply(&mut self.data, spec, t, y.w);
            let mut x_tick = XTick::default();
            if let Some(xl) = xs.as_mut() {
                x_tick = xl.tick(&mut self.data, k, t)?;
                sink.x_tick(k, &x_tick)?;
            }
            poses.take(&mut self.data, g, k, xs.is_none(), sink)?;
            let f_u = drive.period(g, spec, &mut self.data, t, w);
            if let Some(m) = mass.as_mut() {
                m.sample(&self.data);
            }
            check(&self.data, k, t + spec.ts, iq, drive.range)?;
            if let Some(xl) = &xs {
                check_travel(&self.data, k, t + spec.ts, "x", xl.axis.qpos, xl.range)?;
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
            updates += usize::from(tick.breakdown.update != Update::None);
            keeper.push(k, tick, x_tick);
            if stop.load(Ordering::Relaxed) {
                return Err(HarnessError::Interrupted {
                    step: k,
                    t: t + spec.ts,
                });
            }
        }
        Ok(keeper.finish(
            n_metric,
            extent,
            drive.saturation,
            updates,
            mass.and_then(|m| m.range),
            xs.map(|xl| (xl.ctrl.name().to_string(), xl.last)),
        ))
    }

    /// The state a run starts from: the plant at t = 0, MuJoCo's and the controllers' state
    /// reset, each axis at rest where it starts ([`LoopSpec::place_at_start`]), and in a
    /// two-axis run the X loop, allocated up front like the trace.
    fn start<'s, 'c>(
        &mut self,
        spec: &'s LoopSpec,
        ctrl: &mut dyn Controller,
        ctrl_x: Option<&'c mut dyn Controller>,
    ) -> Result<Option<XLoop<'s, 'c>>, HarnessError> {
        let g = self.gantry;
        if !g.changes.is_empty() {
            // A run with a plant change starts on the plant at t = 0 (a previous run on
            // this data may have ended on another).
            self.data.swap_model(g.model.clone());
        }
        self.data.reset();
        spec.place_at_start(g, &mut self.data);
        ctrl.reset();
        let (Some(xl), Some(ctrl)) = (&spec.x_axis, ctrl_x) else {
            return Ok(None);
        };
        ctrl.reset();
        // The X axis's indices (a two-axis spec was checked against a model that has one).
        let gx = g.x.unwrap_or(g.y);
        let site = g.tool_site.ok_or_else(|| {
            SettingError::new(
                "x_axis",
                "a two-axis run",
                format!("needs a site named '{}'", mjcf::TOOL_SITE),
            )
        })?;
        Ok(Some(XLoop {
            spec: xl,
            ctrl,
            core: spec.x_core()?,
            site,
            axis: gx,
            range: gx.range.unwrap_or([f64::NEG_INFINITY, f64::INFINITY]),
            last: Breakdown::default(),
        }))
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
