//! Controllers exported as FMUs (FMI 2.0 co-simulation): `kind = "fmu"` in a scenario.
//!
//! ```toml
//! [[controllers]]
//! kind = "fmu"
//! name = "PD-FMU"
//! path = "pd.fmu"                          # relative to the scenario file
//! inputs = { x = "x_meas", v = "v_meas" }  # the FMU's input variables (default: the names below)
//! output = "u"                             # its output variable (default "u")
//! parameters = { k_p = 1.0e4 }             # set before initialisation
//! ```
//!
//! Each control tick sets the five inputs `x_d`, `v_d`, `a_d` (the reference), `x`, `v` (the
//! measurement), calls `fmi2DoStep(t, Ts)` and reads the output: the command `v` (V). The
//! FMU is checked when the scenario is loaded: the file is an FMU (a zip with a
//! modelDescription.xml), of FMI 2.0 with co-simulation, with every mapped variable a Real of
//! the right causality (`input`, `output`, `parameter`), and it instantiates and initialises.
//! Every run gets its own instance, initialised at t = 0 (so a run's state never leaks into
//! the next); a `doStep` that returns an error, or a NaN output, stops the run at that tick
//! with the FMU's status and message.
//!
//! The FMU is imported with the `fmi` crate (0.8; its `fmi-sys` with the bindgen output
//! committed, `vendor/fmi-sys`). FMI 3.0 FMUs are refused by name for now, although the
//! crate imports them: their co-simulation step has another signature, and no FMU of the
//! suite's tests exercises it yet.
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::schema::MajorVersion;
use fmi::schema::fmi2::Causality;
use fmi::schema::traits::FmiModelDescription;
use fmi::traits::{FmiImport, FmiInstance};
use rust_ctrl::interface::{Breakdown, Controller, Input, Output};
use rust_ctrl::registry::{BuildArgs, BuildError, Plan, Registry};
use serde::Deserialize;

/// The kind name.
pub const KIND: &str = "fmu";

/// The keys of an `fmu` entry besides `kind`, `name` and `params`.
pub const SETTINGS: [&str; 4] = ["path", "inputs", "output", "parameters"];

/// An `fmu` entry's settings.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct Settings {
    path: String,
    #[serde(default)]
    inputs: Inputs,
    #[serde(default = "default_output")]
    output: String,
    #[serde(default)]
    parameters: BTreeMap<String, f64>,
}

/// The output's default name: `u`, the command (`v` is the measured velocity's input).
fn default_output() -> String {
    "u".into()
}

/// The FMU's variable for each input of a tick.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct Inputs {
    x_d: String,
    v_d: String,
    a_d: String,
    x: String,
    v: String,
}

impl Default for Inputs {
    fn default() -> Self {
        Self {
            x_d: "x_d".into(),
            v_d: "v_d".into(),
            a_d: "a_d".into(),
            x: "x".into(),
            v: "v".into(),
        }
    }
}

/// Registers the `fmu` kind (display name "FMU") in `registry`.
pub fn register(registry: &mut Registry) {
    registry
        .register_plan_with_settings(KIND, "FMU", &SETTINGS, |a| {
            Ok(Box::new(FmuPlan::new(a)?) as Box<dyn Plan>)
        })
        .expect("the fmu kind is registered once");
}

fn other(msg: impl Into<String>) -> BuildError {
    BuildError::Other(msg.into())
}

/// An FMU checked and unpacked: every run instantiates it afresh.
#[derive(Debug)]
pub struct FmuPlan {
    name: String,
    path: PathBuf,
    import: Arc<Fmi2Import>,
    /// Value references: the five inputs (x_d, v_d, a_d, x, v) and the output.
    inputs: [u32; 5],
    output: u32,
    parameters: Vec<(u32, f64)>,
    ts: f64,
}

impl FmuPlan {
    fn new(a: &BuildArgs) -> Result<Self, BuildError> {
        if a.params.is_some_and(|p| !p.is_empty()) {
            return Err(other(format!(
                "'{}' is an FMU: its parameters go in `parameters = {{ name = value }}`, not `params`",
                a.name
            )));
        }
        let table = a.settings.cloned().unwrap_or_default();
        let s: Settings = serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
            let key = e.path().to_string();
            let msg = e.into_inner().message().to_string();
            if key == "." {
                other(msg)
            } else {
                other(format!("{key}: {msg}"))
            }
        })?;
        let path = a.base_dir.unwrap_or(Path::new(".")).join(&s.path);
        let shown = path.display().to_string();
        if !path.is_file() {
            return Err(other(format!("path = \"{}\": {shown}: no such file", s.path)));
        }
        let peek = fmi::import::peek_descr_path(&path)
            .map_err(|e| other(format!("{shown}: not an FMU (a zip with a modelDescription.xml): {e}")))?;
        match peek.major_version() {
            Ok(MajorVersion::FMI2) => {}
            Ok(v) => {
                return Err(other(format!(
                    "{shown}: FMI {} FMUs are not supported yet; export it as FMI 2.0 co-simulation",
                    match v {
                        MajorVersion::FMI1 => "1.0",
                        MajorVersion::FMI3 => "3.0",
                        _ => "?",
                    }
                )));
            }
            Err(e) => return Err(other(format!("{shown}: {e}"))),
        }
        let import: Fmi2Import = fmi::import::from_path(&path).map_err(|e| other(format!("{shown}: {e}")))?;
        let md = import.model_description();
        if md.co_simulation.is_none() {
            return Err(other(format!(
                "{shown}: the FMU has no co-simulation interface (model exchange only); export it for co-simulation"
            )));
        }
        let find = |var: &str, want: Causality, role: &str| -> Result<u32, BuildError> {
            let v = md.get_model_variables().find(|v| v.name == var).ok_or_else(|| {
                let names: Vec<&str> = md
                    .get_model_variables()
                    .filter(|v| v.causality == want)
                    .map(|v| v.name.as_str())
                    .collect();
                other(format!(
                    "{shown}: no variable named '{var}' for the {role} (its {want:?} variables: {names:?})"
                ))
            })?;
            if v.causality != want {
                return Err(other(format!(
                    "{shown}: variable '{var}' ({role}) has causality {:?}, not {want:?}",
                    v.causality
                )));
            }
            if !matches!(v.elem, fmi::schema::fmi2::ScalarVariableElement::Real(_)) {
                return Err(other(format!("{shown}: variable '{var}' ({role}) is not a Real")));
            }
            Ok(v.value_reference)
        };
        let i = &s.inputs;
        let inputs = [
            find(&i.x_d, Causality::Input, "input x_d")?,
            find(&i.v_d, Causality::Input, "input v_d")?,
            find(&i.a_d, Causality::Input, "input a_d")?,
            find(&i.x, Causality::Input, "input x")?,
            find(&i.v, Causality::Input, "input v")?,
        ];
        let output = find(&s.output, Causality::Output, "output")?;
        let mut parameters = vec![];
        for (k, v) in &s.parameters {
            if !v.is_finite() {
                return Err(other(format!("parameters.{k} = {v}: must be a finite number")));
            }
            parameters.push((find(k, Causality::Parameter, &format!("parameter {k}"))?, *v));
        }
        let plan = Self {
            name: a.name.to_string(),
            path,
            import: Arc::new(import),
            inputs,
            output,
            parameters,
            ts: a.ts,
        };
        // Instantiated and initialised once here, so that a broken FMU stops the load.
        plan.instance().map_err(other)?;
        Ok(plan)
    }

    /// A fresh instance, its parameters set and initialised at t = 0.
    fn instance(&self) -> Result<Instance, String> {
        FmuPlanRef {
            import: &self.import,
            path: &self.path,
            name: &self.name,
            parameters: &self.parameters,
        }
        .instance()
    }
}

impl Plan for FmuPlan {
    fn build(&self) -> Box<dyn Controller> {
        Box::new(FmuController {
            name: self.name.clone(),
            plan: FmuHandle {
                import: self.import.clone(),
                path: self.path.clone(),
                name: self.name.clone(),
                parameters: self.parameters.clone(),
            },
            inputs: self.inputs,
            output: self.output,
            ts: self.ts,
            instance: None,
            error: Arc::new(Mutex::new(None)),
        })
    }
}

/// An FMI 2.0 instance that may move to another thread. The FMI 2.0 standard lets an
/// importer call an instance from any thread as long as the calls to one instance are not
/// concurrent (section 2.1.5); `FmuController` has it alone and calls it through `&mut`.
struct Instance(InstanceCS);

impl std::fmt::Debug for Instance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Instance")
    }
}

// SAFETY: see the type's comment: the instance is used by one owner at a time, never
// concurrently; the fmi crate's raw component pointer is what keeps it from being Send.
#[allow(unsafe_code)]
unsafe impl Send for Instance {}

/// What a controller needs to make its instances.
#[derive(Debug)]
struct FmuHandle {
    import: Arc<Fmi2Import>,
    path: PathBuf,
    name: String,
    parameters: Vec<(u32, f64)>,
}

/// One run's FMU.
#[derive(Debug)]
pub struct FmuController {
    name: String,
    plan: FmuHandle,
    inputs: [u32; 5],
    output: u32,
    ts: f64,
    instance: Option<Instance>,
    error: Arc<Mutex<Option<String>>>,
}

impl FmuController {
    fn fail(&self, msg: String) -> Output {
        let mut e = self.error.lock().unwrap_or_else(|p| p.into_inner());
        if e.is_none() {
            *e = Some(msg);
        }
        Output {
            v: f64::NAN,
            breakdown: Breakdown::default(),
        }
    }
}

impl Controller for FmuController {
    fn name(&self) -> &str {
        &self.name
    }

    fn theta_names(&self) -> &'static [&'static str] {
        &[]
    }

    fn step(&mut self, input: &Input) -> Output {
        let Some(inst) = self.instance.as_mut() else {
            return self.fail(format!("{}: no instance", self.plan.path.display()));
        };
        let (r, m) = (&input.reference, &input.measured);
        let values = [r.x, r.v, r.a, m.x, m.v];
        let shown = self.plan.path.display();
        if let Err(e) = inst.0.set_real(&self.inputs, &values) {
            let msg = format!("{shown}: fmi2SetReal at t = {:.6} s returned {e:?}", input.t);
            return self.fail(msg);
        }
        if let Err(e) = inst.0.do_step(input.t, self.ts, true) {
            let msg = format!("{shown}: fmi2DoStep at t = {:.6} s returned {e:?}", input.t);
            return self.fail(msg);
        }
        let mut v = [0.0];
        if let Err(e) = inst.0.get_real(&[self.output], &mut v) {
            let msg = format!("{shown}: fmi2GetReal at t = {:.6} s returned {e:?}", input.t);
            return self.fail(msg);
        }
        if !v[0].is_finite() {
            return self.fail(format!("{shown}: the output is {} at t = {:.6} s", v[0], input.t));
        }
        Output {
            v: v[0],
            breakdown: Breakdown {
                w_d: v[0],
                ..Breakdown::default()
            },
        }
    }

    /// A fresh instance for the run (the previous one, if any, is freed).
    fn reset(&mut self) {
        self.instance = None;
        let h = &self.plan;
        let plan = FmuPlanRef {
            import: &h.import,
            path: &h.path,
            name: &h.name,
            parameters: &h.parameters,
        };
        match plan.instance() {
            Ok(i) => self.instance = Some(i),
            Err(e) => {
                let _ = self.fail(e);
            }
        }
    }

    fn error(&self) -> Option<String> {
        self.error.lock().unwrap_or_else(|p| p.into_inner()).clone()
    }
}

/// The parts of a plan an instance is made from.
struct FmuPlanRef<'a> {
    import: &'a Fmi2Import,
    path: &'a Path,
    name: &'a str,
    parameters: &'a [(u32, f64)],
}

impl FmuPlanRef<'_> {
    fn instance(&self) -> Result<Instance, String> {
        let shown = self.path.display();
        let mut inst = self
            .import
            .instantiate_cs(self.name, false, false)
            .map_err(|e| format!("{shown}: fmi2Instantiate failed: {e}"))?;
        for (vr, v) in self.parameters {
            inst.set_real(&[*vr], &[*v])
                .map_err(|e| format!("{shown}: setting parameter (value reference {vr}) failed: {e:?}"))?;
        }
        FmiInstance::enter_initialization_mode(&mut inst, None, 0.0, None)
            .map_err(|e| format!("{shown}: fmi2SetupExperiment/fmi2EnterInitializationMode failed: {e:?}"))?;
        FmiInstance::exit_initialization_mode(&mut inst)
            .map_err(|e| format!("{shown}: fmi2ExitInitializationMode failed: {e:?}"))?;
        Ok(Instance(inst))
    }
}
