//! The settings of one closed-loop run besides the model and the controller ([`LoopSpec`]),
//! checked once when a scenario loads ([`LoopSpec::validate`], [`LoopSpec::check_model`]):
//! the control period, the run's length and metric window, the encoder, the simulated
//! dead-zone, the references, the disturbance and the hardware effects, and the X axis's
//! own loop in a two-axis run. The loop itself only `debug_assert!`s them.
use std::sync::Arc;

use mujoco_rs::prelude::*;
use rust_ctrl::DeadZone;
use rust_ctrl::reference::Trajectory;
use rust_ctrl::sensor::Sensor;
use rust_ctrl::tick::TickCore;

use crate::error::SettingError;
use crate::plant::effects::{Disturbance, Effects, FrictionForce};
use crate::plant::model::Gantry;
use crate::plant::trace::TRACE_CAP;

/// Everything about one closed-loop run besides the model and the controller.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopSpec {
    /// Control period Ts (s).
    pub ts: f64,
    /// Simulated time (s).
    pub duration: f64,
    /// The metrics are taken over the last `metric_period` seconds (trajectory (35): 10 s).
    pub metric_period: f64,
    /// Encoder resolution (m).
    pub resolution: f64,
    /// Measurement noise before the rounding (m, standard deviation).
    pub noise_std: f64,
    /// The noise stream's seed.
    pub seed: u64,
    /// The simulated dead-zone in front of the motor (volts, without E).
    pub dead_zone: DeadZone,
    /// Y's reference.
    pub trajectory: Trajectory,
    /// The scenario's `[disturbance]`.
    pub disturbance: Disturbance,
    /// The hardware effects on the Y axis (none by default; see [`crate::plant::effects`]).
    pub effects: Effects,
    /// The X axis's own closed loop (a two-axis run), or none: X is left alone.
    pub x_axis: Option<XLoopSpec>,
    /// Where the axes start (the scenario's `[initial]`).
    pub initial: Initial,
    /// The most ticks kept for figures ([`TRACE_CAP`]; see [`RunResult`](crate::plant::RunResult)); not a scenario
    /// key: a test of the loop's memory sets it smaller.
    pub trace_cap: usize,
}

/// The X axis in a two-axis run: its reference. X has no dead-zone; its encoder has Y's
/// resolution and noise level, with its own noise stream (seed `seed ^ X_SEED_SALT`).
#[derive(Clone, Debug, PartialEq)]
pub struct XLoopSpec {
    /// X's reference.
    pub trajectory: Trajectory,
}

/// Where the axes start, at rest (m, in joint coordinates): the scenario's `[initial]`.
///
/// Without it a Y-only run starts at the model's qpos0 (the paper's X(0) = [0, 0], where
/// trajectory (35) starts), and a two-axis run starts each axis where its reference starts
/// (a path such as a circle does not start at qpos0). `init` writes `y` where a stage's
/// reference does not start at qpos0, so that C3 does not begin with an error of
/// centimetres, a command far beyond its range.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Initial {
    /// Y's position at t = 0 (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub y: Option<f64>,
    /// X's position at t = 0 (m), in a two-axis run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub x: Option<f64>,
}

impl Initial {
    /// Whether it sets nothing (each axis starts as the loop's default says).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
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
            initial: Initial::default(),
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
        for (key, v) in [("initial.y", self.initial.y), ("initial.x", self.initial.x)] {
            if let Some(v) = v
                && !v.is_finite()
            {
                return Err(SettingError::new(key, v, "must be a position (m)"));
            }
        }
        if self.initial.x.is_some() && self.x_axis.is_none() {
            return Err(SettingError::new(
                "initial.x",
                self.initial.x.unwrap_or_default(),
                "needs a two-axis run (an [x_axis] table): X is left alone otherwise",
            ));
        }
        Ok(())
    }

    /// Puts the axes where a run starts (see [`Initial`]), at rest; `data` freshly reset.
    pub(crate) fn place_at_start(&self, g: &Gantry, data: &mut MjData<Arc<MjModel>>) {
        if let Some(xl) = &self.x_axis {
            // A two-axis spec was checked against a model that has an X axis.
            let gx = g.x.unwrap_or(g.y);
            data.qpos_mut()[gx.qpos] = self.initial.x.unwrap_or_else(|| xl.trajectory.at(0.0).x);
            data.qpos_mut()[g.y.qpos] = self.initial.y.unwrap_or_else(|| self.trajectory.at(0.0).x);
        } else if let Some(y) = self.initial.y {
            data.qpos_mut()[g.y.qpos] = y;
        } else if let Trajectory::Table(_) = &self.trajectory {
            // A recorded reference starts where the recording did, not at the model's 0.
            data.qpos_mut()[g.y.qpos] = self.trajectory.at(0.0).x;
        }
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
        let inside = |key: &str, axis: &str, v: Option<f64>, range: Option<[f64; 2]>| {
            if let (Some(v), Some([lo, hi])) = (v, range)
                && !(lo..=hi).contains(&v)
            {
                return Err(SettingError::new(
                    key,
                    v,
                    format!("lies outside the {axis} travel [{lo}, {hi}] m of {}", g.path.display()),
                ));
            }
            Ok(())
        };
        inside("initial.y", "Y", self.initial.y, g.y.range)?;
        inside("initial.x", "X", self.initial.x, g.x.and_then(|x| x.range))?;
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

/// The most control ticks a run may have (2e9: 4.6 days at Ts = 0.2 ms, roughly an hour of
/// computing for one run on a 2-core machine). A longer duration is a typo, not a run.
pub const MAX_STEPS: f64 = 2e9;

/// The most ticks a metric window may hold (2^20: 210 s at Ts = 0.2 ms, about 200 MB): the
/// window is kept in full (see [`RunResult`](crate::plant::RunResult)), so its length bounds a run's memory.
pub const MAX_WINDOW: usize = 1 << 20;
