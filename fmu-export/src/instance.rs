//! One FMU instance, in safe Rust: FMI 2.0's co-simulation state machine over a
//! [`SteppedPlant`]. The C API (`api.rs`) only converts arguments and reports what this returns.
//!
//! ```text
//! instantiated ──enterInitializationMode──▶ initialisation ──exitInitializationMode──▶ stepping
//!      ▲  parameters, inputs set              (the plant is built on                 │ doStep × n
//!      │                                       first read or at exit)                ▼
//!      └──────────────── reset ◀──────────── terminated ◀──terminate── (or failed: a divergence)
//! ```
//!
//! The plant is built from the scenario of `resources/` with the parameters applied as key
//! paths, by the same loader as every scenario ([`Experiment::parse`]): an error names the
//! parameter (the key), its value and the rule, and returns `fmi2Error`; the instance stays
//! in its state, so the host may set a better value and try again.
use std::path::{Path, PathBuf};
use std::sync::Arc;

use harness::Experiment;
use harness::plant::LoopSpec;
use harness::plant::SteppedPlant;
use harness::plant::model::Gantry;
use harness::rust_ctrl::Registry;
use harness::setup::experiment::{Context, Overrides};

use crate::variables::{Layout, Role, Signal, Value};

/// An instance's lifecycle state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    Instantiated,
    Initialisation,
    Stepping,
    /// A step failed (a divergence): the plant stays where it stopped; reset or free.
    Failed,
    Terminated,
}

/// What a refused call says: the FMI status and the message for the logger.
#[derive(Clone, Debug, PartialEq)]
pub struct Refusal {
    pub fatal: bool,
    pub message: String,
}

impl Refusal {
    pub fn error(message: impl Into<String>) -> Self {
        Self {
            fatal: false,
            message: message.into(),
        }
    }
}

pub type Result<T> = std::result::Result<T, Refusal>;

/// The scenario of an FMU's `resources/`: its text, its table and its variables.
#[derive(Debug)]
pub struct Resources {
    pub scenario_path: PathBuf,
    pub text: String,
    pub table: toml::Table,
    pub layout: Layout,
    /// The plant as the file has it (loaded to number the variables): an instance whose
    /// parameters are all at their start values builds on it instead of loading again.
    as_written: (Arc<Gantry>, LoopSpec),
}

/// The file in `resources/` the FMU's plant comes from.
pub const SCENARIO_FILE: &str = "scenario.toml";

impl Resources {
    /// Reads and loads `dir/scenario.toml` (a loading error names the file and the key).
    pub fn load(dir: &Path) -> Result<Self> {
        let scenario_path = dir.join(SCENARIO_FILE);
        let text = std::fs::read_to_string(&scenario_path)
            .map_err(|e| Refusal::error(format!("{}: {e}", scenario_path.display())))?;
        let table: toml::Table =
            toml::from_str(&text).map_err(|e| Refusal::error(format!("{}: {e}", scenario_path.display())))?;
        let exp = load(&text, &scenario_path)?;
        let layout = Layout::of(&table, &exp);
        Ok(Self {
            scenario_path,
            text,
            table,
            layout,
            as_written: (exp.gantry.clone(), exp.loop_spec.clone()),
        })
    }
}

/// The scenario `text` (labelled `path`) loaded with the built-in registry (the FMU's
/// scenario has a placeholder controller; the plant needs none).
pub fn load(text: &str, path: &Path) -> Result<Experiment> {
    let ctx = Context::new(
        Registry::builtin(),
        path.parent().unwrap_or(Path::new(".")).join("model"),
    );
    Experiment::parse(text.to_string(), path, &ctx, &Overrides::default()).map_err(|e| Refusal::error(e.to_string()))
}

/// One instance (see the module comment).
#[derive(Debug)]
pub struct Instance {
    res: Resources,
    state: State,
    /// Each parameter's current value (inputs and outputs: unused, see `inputs` and the plant).
    values: Vec<Value>,
    /// The commands of Y and X, as last set (held over each doStep).
    inputs: [f64; 2],
    plant: Option<SteppedPlant>,
    /// The communication step the plant was built with (s).
    step: f64,
}

impl Instance {
    pub fn new(res: Resources) -> Self {
        let values = res.layout.vars.iter().map(|v| v.start).collect();
        Self {
            state: State::Instantiated,
            values,
            inputs: [0.0; 2],
            plant: None,
            step: res.layout.ts,
            res,
        }
    }

    pub fn state(&self) -> State {
        self.state
    }

    /// The plant's time (s): the instant of its outputs, 0 before it is built.
    pub fn time(&self) -> f64 {
        self.plant.as_ref().map_or(0.0, |p| p.outputs().t)
    }

    fn var(&self, vr: u32) -> Result<usize> {
        let i = vr as usize;
        if i < self.res.layout.vars.len() {
            Ok(i)
        } else {
            Err(Refusal::error(format!(
                "no variable has value reference {vr} (this FMU has {}, 0 to {})",
                self.res.layout.vars.len(),
                self.res.layout.vars.len() - 1
            )))
        }
    }

    /// `fmi2SetupExperiment`: the plant's time starts at 0 (its disturbance and payload
    /// times are the scenario's), so another start time is refused.
    pub fn setup(&mut self, start: f64) -> Result<()> {
        self.expect(&[State::Instantiated], "fmi2SetupExperiment")?;
        if start != 0.0 {
            return Err(Refusal::error(format!(
                "startTime = {start}: the gantry's time starts at 0 (the scenario's f_u and payload times count from there)"
            )));
        }
        Ok(())
    }

    pub fn enter_initialisation(&mut self) -> Result<()> {
        self.expect(&[State::Instantiated], "fmi2EnterInitializationMode")?;
        self.state = State::Initialisation;
        Ok(())
    }

    pub fn exit_initialisation(&mut self) -> Result<()> {
        self.expect(&[State::Initialisation], "fmi2ExitInitializationMode")?;
        if self.plant.is_none() {
            self.build()?;
        }
        self.state = State::Stepping;
        Ok(())
    }

    pub fn terminate(&mut self) -> Result<()> {
        self.expect(&[State::Stepping, State::Failed], "fmi2Terminate")?;
        self.state = State::Terminated;
        Ok(())
    }

    /// `fmi2Reset`: back to just instantiated, every variable at its start value; the plant
    /// (its MuJoCo data, the models) is dropped.
    pub fn reset(&mut self) {
        self.values = self.res.layout.vars.iter().map(|v| v.start).collect();
        self.inputs = [0.0; 2];
        self.plant = None;
        self.state = State::Instantiated;
        self.step = self.res.layout.ts;
    }

    fn expect(&self, states: &[State], call: &str) -> Result<()> {
        if states.contains(&self.state) {
            Ok(())
        } else {
            Err(Refusal::error(format!(
                "{call} is not allowed in state {:?}",
                self.state
            )))
        }
    }

    /// The scenario with the parameters applied, loaded, and its plant.
    fn build(&mut self) -> Result<()> {
        let layout = &self.res.layout;
        let mut table = self.res.table.clone();
        let mut step = layout.ts;
        let mut changed = false;
        for (v, value) in layout.vars.iter().zip(&self.values) {
            match (&v.role, value) {
                (Role::CommunicationStep, Value::Real(c)) => step = *c,
                (Role::Parameter(key), value) if *value != v.start => {
                    changed = true;
                    let tv = match value {
                        Value::Real(r) => toml::Value::Float(*r),
                        Value::Integer(i) => toml::Value::Integer(i64::from(*i)),
                    };
                    harness::studies::sweep::keypath::set_path(&mut table, key, tv)
                        .map_err(|e| Refusal::error(format!("parameter {key}: {e}")))?;
                }
                _ => {}
            }
        }
        let n = (step / layout.h).round();
        if !(step.is_finite() && step > 0.0 && n >= 1.0 && ((n * layout.h - step) / step).abs() <= 1e-9) {
            return Err(Refusal::error(format!(
                "communication_step = {step} s: must be a whole multiple of the physics step {} s (the scenario's Ts = {} s is {} of them)",
                layout.h,
                layout.ts,
                (layout.ts / layout.h).round()
            )));
        }
        if !changed && step == layout.ts {
            let (gantry, spec) = &self.res.as_written;
            return self.start(SteppedPlant::new(gantry.clone(), spec.clone()), step);
        }
        if step != layout.ts {
            let control = table
                .entry("control")
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            if let Some(c) = control.as_table_mut() {
                c.insert("ts".into(), toml::Value::Float(step));
            }
            let mut physics = toml::Table::new();
            physics.insert("timestep".into(), toml::Value::Float(step / n));
            table.insert("physics".into(), toml::Value::Table(physics));
        }
        let text = toml::to_string(&table).map_err(|e| Refusal::error(e.to_string()))?;
        let exp = load(&text, &self.res.scenario_path)
            .map_err(|e| Refusal::error(format!("{} (with this instance's parameters)", e.message)))?;
        self.start(SteppedPlant::new(exp.gantry.clone(), exp.loop_spec.clone()), step)
    }

    /// The instance runs on `plant` from t = 0 with communication step `step`.
    fn start(&mut self, plant: std::result::Result<SteppedPlant, harness::HarnessError>, step: f64) -> Result<()> {
        self.plant = Some(plant.map_err(|e| Refusal::error(e.to_string()))?);
        self.step = step;
        Ok(())
    }

    pub fn get_real(&mut self, vr: u32) -> Result<f64> {
        let i = self.var(vr)?;
        let name = |me: &Self| me.res.layout.vars[i].name.clone();
        let signal = match self.res.layout.vars[i].role {
            Role::Output(s) => Some(s),
            Role::Input(a) => return Ok(self.inputs[a]),
            _ => None,
        };
        match (signal, self.values[i]) {
            (Some(s), _) => {
                if self.plant.is_none() {
                    if self.state == State::Instantiated {
                        return Err(Refusal::error(format!(
                            "output {} is known from initialisation mode on (fmi2EnterInitializationMode)",
                            name(self)
                        )));
                    }
                    self.build()?;
                }
                let o = self.plant.as_ref().map(|p| *p.outputs()).unwrap_or_default();
                let axis = |i: usize| if i == 0 { Some(o.y) } else { o.x };
                Ok(match s {
                    Signal::Q(a) => axis(a).map_or(f64::NAN, |s| s.q),
                    Signal::Qv(a) => axis(a).map_or(f64::NAN, |s| s.qv),
                    Signal::X(a) => axis(a).map_or(f64::NAN, |s| s.x),
                    Signal::Xdot(a) => axis(a).map_or(f64::NAN, |s| s.xdot),
                    Signal::W => o.w,
                    Signal::Tool(c) => o.tool.map_or(f64::NAN, |p| p[c]),
                })
            }
            (None, Value::Real(r)) => Ok(r),
            (None, Value::Integer(_)) => Err(Refusal::error(format!("{} is an Integer (fmi2GetInteger)", name(self)))),
        }
    }

    pub fn get_integer(&self, vr: u32) -> Result<i32> {
        let i = self.var(vr)?;
        match self.values[i] {
            Value::Integer(n) => Ok(n),
            Value::Real(_) => Err(Refusal::error(format!(
                "{} is a Real (fmi2GetReal)",
                self.res.layout.vars[i].name
            ))),
        }
    }

    pub fn set_real(&mut self, vr: u32, value: f64) -> Result<()> {
        let i = self.var(vr)?;
        let name = |me: &Self| me.res.layout.vars[i].name.clone();
        let input = match self.res.layout.vars[i].role {
            Role::Output(_) => return Err(Refusal::error(format!("{} is an output: it cannot be set", name(self)))),
            Role::Input(a) => Some(a),
            _ => None,
        };
        match (input, self.values[i]) {
            (Some(a), _) => {
                self.inputs[a] = value;
                Ok(())
            }
            (None, Value::Integer(_)) => Err(Refusal::error(format!("{} is an Integer (fmi2SetInteger)", name(self)))),
            (None, Value::Real(_)) => {
                self.set_parameter(i)?;
                if !value.is_finite() {
                    return Err(Refusal::error(format!(
                        "parameter {} = {value}: must be a finite number",
                        name(self)
                    )));
                }
                self.values[i] = Value::Real(value);
                Ok(())
            }
        }
    }

    pub fn set_integer(&mut self, vr: u32, value: i32) -> Result<()> {
        let i = self.var(vr)?;
        match self.values[i] {
            Value::Integer(_) => {
                self.set_parameter(i)?;
                self.values[i] = Value::Integer(value);
                Ok(())
            }
            Value::Real(_) => Err(Refusal::error(format!(
                "{} is a Real (fmi2SetReal)",
                self.res.layout.vars[i].name
            ))),
        }
    }

    /// A parameter may change until initialisation ends; a plant built to answer a read
    /// in initialisation mode is built again.
    fn set_parameter(&mut self, i: usize) -> Result<()> {
        match self.state {
            State::Instantiated | State::Initialisation => {
                self.plant = None;
                Ok(())
            }
            s => Err(Refusal::error(format!(
                "parameter {} is fixed after initialisation (state {s:?})",
                self.res.layout.vars[i].name
            ))),
        }
    }

    /// `fmi2DoStep` from `t` over `h`: a whole number of communication steps with the
    /// inputs held. A divergence fails the instance with its time.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<()> {
        self.expect(&[State::Stepping], "fmi2DoStep")?;
        let step = self.step;
        let tol = 1e-9 * step;
        let now = self.time();
        if (t - now).abs() > tol {
            return Err(Refusal::error(format!(
                "fmi2DoStep from t = {t} s, but the gantry is at t = {} s",
                now
            )));
        }
        let n = (h / step).round();
        if !(h.is_finite() && n >= 1.0 && (n * step - h).abs() <= tol * n) {
            return Err(Refusal::error(format!(
                "communicationStepSize = {h} s: must be a whole multiple of communication_step = {step} s"
            )));
        }
        let [vy, vx] = self.inputs;
        let plant = self
            .plant
            .as_mut()
            .ok_or_else(|| Refusal::error("no plant (initialisation did not finish)"))?;
        for _ in 0..n as usize {
            if let Err(e) = plant.step(vy, vx) {
                self.state = State::Failed;
                return Err(Refusal::error(e.to_string()));
            }
        }
        Ok(())
    }
}
