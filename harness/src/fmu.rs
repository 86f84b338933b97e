//! Controllers exported as FMUs (FMI 2.0 or 3.0 co-simulation): `kind = "fmu"` in a scenario.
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
//! measurement), calls `doStep(t, Ts)` and reads the output: the command `v` (V). The FMU is
//! checked when the scenario is loaded: the file is an FMU (a zip with a
//! modelDescription.xml), of FMI 2.0 or 3.0 with co-simulation, with every mapped variable a
//! scalar Real (FMI 2.0) or Float64 (FMI 3.0) of the right causality (`input`, `output`,
//! `parameter`), and it instantiates and initialises. Every run gets its own instance,
//! initialised at t = 0 (so a run's state never leaks into the next); a `doStep` that returns
//! an error or asks to terminate, or a NaN output, stops the run at that tick with the FMU's
//! status and message.
//!
//! An FMI 3.0 FMU is instantiated without event mode, early return or intermediate update
//! (`fmi3InstantiateCoSimulation(.., eventModeUsed = false, earlyReturnAllowed = false, ..)`):
//! after initialisation it is in Step Mode, and a tick is `fmi3SetFloat64`, `fmi3DoStep`,
//! `fmi3GetFloat64`, the same sequence as FMI 2.0's `fmi2SetReal`, `fmi2DoStep`,
//! `fmi2GetReal`. A controller that needs events or clocks is out of reach of this kind.
//!
//! The FMU is imported with the `fmi` crate (0.8; its `fmi-sys` with the bindgen output
//! committed, `vendor/fmi-sys`). FMI 1.0 FMUs are refused by name.
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation as _, Common as _};
use fmi::fmi3::import::Fmi3Import;
use fmi::fmi3::{CoSimulation as _, Fmi3Model as _, GetSet as _};
use fmi::schema::MajorVersion;
use fmi::schema::fmi3::{AbstractVariableTrait as _, ArrayableVariableTrait as _, VariableType};
use fmi::schema::traits::{FmiInterfaceType as _, FmiModelDescription};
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
    fmu: Arc<Fmu>,
    /// Value references: the five inputs (x_d, v_d, a_d, x, v) and the output.
    inputs: [u32; 5],
    output: u32,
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
        let import = Import::open(&path, &shown)?;
        let variables = import.variables();
        let find = |var: &str, want: &str, role: &str| -> Result<u32, BuildError> {
            let v = variables.iter().find(|v| v.name == var).ok_or_else(|| {
                let names: Vec<&str> = variables
                    .iter()
                    .filter(|v| v.causality == want)
                    .map(|v| v.name.as_str())
                    .collect();
                other(format!(
                    "{shown}: no variable named '{var}' for the {role} (its {want} variables: {names:?})"
                ))
            })?;
            if v.causality != want {
                return Err(other(format!(
                    "{shown}: variable '{var}' ({role}) has causality {}, not {want}",
                    v.causality
                )));
            }
            if !v.scalar_real {
                return Err(other(format!(
                    "{shown}: variable '{var}' ({role}) is not a scalar {}",
                    import.real_type()
                )));
            }
            Ok(v.vr)
        };
        let i = &s.inputs;
        let inputs = [
            find(&i.x_d, "input", "input x_d")?,
            find(&i.v_d, "input", "input v_d")?,
            find(&i.a_d, "input", "input a_d")?,
            find(&i.x, "input", "input x")?,
            find(&i.v, "input", "input v")?,
        ];
        let output = find(&s.output, "output", "output")?;
        let mut parameters = vec![];
        for (k, v) in &s.parameters {
            if !v.is_finite() {
                return Err(other(format!("parameters.{k} = {v}: must be a finite number")));
            }
            parameters.push((find(k, "parameter", &format!("parameter {k}"))?, *v));
        }
        let fmu = Fmu {
            import,
            path,
            name: a.name.to_string(),
            parameters,
        };
        // Instantiated and initialised once here, so that a broken FMU stops the load.
        fmu.instance().map_err(other)?;
        Ok(Self {
            fmu: Arc::new(fmu),
            inputs,
            output,
            ts: a.ts,
        })
    }
}

impl Plan for FmuPlan {
    fn build(&self) -> Box<dyn Controller> {
        Box::new(FmuController {
            fmu: self.fmu.clone(),
            inputs: self.inputs,
            output: self.output,
            ts: self.ts,
            instance: None,
            error: Mutex::new(None),
        })
    }
}

/// An FMU's import, of either FMI version.
#[derive(Debug)]
enum Import {
    Fmi2(Fmi2Import),
    Fmi3(Fmi3Import),
}

/// A variable of a model description, as the mapping needs it: its causality as the XML
/// spells it (`input`, `output`, `parameter`, `calculatedParameter`, ...).
struct Var {
    name: String,
    vr: u32,
    causality: String,
    /// A scalar FMI 2.0 Real or FMI 3.0 Float64 (not an array).
    scalar_real: bool,
}

/// `Input` → `input`, `CalculatedParameter` → `calculatedParameter`: the XML's spelling of
/// the schema crates' enum variants.
fn xml_name(debug: String) -> String {
    let mut c = debug.chars();
    c.next()
        .map(|f| f.to_lowercase().chain(c).collect())
        .unwrap_or_default()
}

impl Import {
    /// Unpacks the FMU at `path` (shown as `shown` in errors): FMI 2.0 or 3.0, with
    /// co-simulation.
    fn open(path: &Path, shown: &str) -> Result<Self, BuildError> {
        let peek = fmi::import::peek_descr_path(path)
            .map_err(|e| other(format!("{shown}: not an FMU (a zip with a modelDescription.xml): {e}")))?;
        let import = match peek.major_version() {
            Ok(MajorVersion::FMI2) => {
                Self::Fmi2(fmi::import::from_path(path).map_err(|e| other(format!("{shown}: {e}")))?)
            }
            Ok(MajorVersion::FMI3) => {
                Self::Fmi3(fmi::import::from_path(path).map_err(|e| other(format!("{shown}: {e}")))?)
            }
            Ok(v) => {
                return Err(other(format!(
                    "{shown}: FMI {v} FMUs are not supported; export it as FMI 2.0 or 3.0 co-simulation"
                )));
            }
            Err(e) => return Err(other(format!("{shown}: {e}"))),
        };
        let identifier = match &import {
            Self::Fmi2(i) => i
                .model_description()
                .co_simulation
                .as_ref()
                .map(|c| c.model_identifier.clone()),
            Self::Fmi3(i) => i
                .model_description()
                .co_simulation
                .as_ref()
                .map(|c| c.model_identifier().to_string()),
        };
        let Some(identifier) = identifier else {
            return Err(other(format!(
                "{shown}: the FMU has no co-simulation interface (model exchange only); export it for co-simulation"
            )));
        };
        // The binary for this platform, checked here to name it (instantiating would only
        // report that a file in a temporary folder cannot be opened).
        let (archive, lib) = match &import {
            Self::Fmi2(i) => (i.archive_path(), i.shared_lib_path(&identifier)),
            Self::Fmi3(i) => (i.archive_path(), i.shared_lib_path(&identifier)),
        };
        let lib = lib.map_err(|e| other(format!("{shown}: {e}")))?;
        if !archive.join(&lib).is_file() {
            let mut found: Vec<String> = std::fs::read_dir(archive.join("binaries"))
                .into_iter()
                .flatten()
                .flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect();
            found.sort();
            return Err(other(format!(
                "{shown}: the FMU has no binary for this platform: {} is missing (binaries for: {found:?}); \
                 export it with a binary for this platform (the suite does not compile source FMUs)",
                lib.display()
            )));
        }
        Ok(import)
    }

    /// The name of the floating-point type the mapped variables must have.
    fn real_type(&self) -> &'static str {
        match self {
            Self::Fmi2(_) => "Real",
            Self::Fmi3(_) => "Float64",
        }
    }

    fn variables(&self) -> Vec<Var> {
        match self {
            Self::Fmi2(i) => i
                .model_description()
                .get_model_variables()
                .map(|v| Var {
                    name: v.name.clone(),
                    vr: v.value_reference,
                    causality: xml_name(format!("{:?}", v.causality)),
                    scalar_real: matches!(v.elem, fmi::schema::fmi2::ScalarVariableElement::Real(_)),
                })
                .collect(),
            Self::Fmi3(i) => {
                let vars = &i.model_description().model_variables;
                let scalar: Vec<u32> = vars
                    .float64()
                    .into_iter()
                    .filter(|v| v.dimensions().is_empty())
                    .map(|v| v.value_reference())
                    .collect();
                vars.iter_abstract()
                    .map(|v| Var {
                        name: v.name().to_string(),
                        vr: v.value_reference(),
                        causality: xml_name(format!("{:?}", v.causality())),
                        scalar_real: v.data_type() == VariableType::FmiFloat64 && scalar.contains(&v.value_reference()),
                    })
                    .collect()
            }
        }
    }
}

/// An FMU and what each of its instances is made with.
#[derive(Debug)]
struct Fmu {
    import: Import,
    path: PathBuf,
    /// The controller's name, the instances' name.
    name: String,
    parameters: Vec<(u32, f64)>,
}

impl Fmu {
    /// A fresh instance, its parameters set and initialised at t = 0.
    fn instance(&self) -> Result<Instance, String> {
        let shown = self.path.display();
        let mut inst = match &self.import {
            Import::Fmi2(i) => Instance::Fmi2(
                i.instantiate_cs(&self.name, false, false)
                    .map_err(|e| format!("{shown}: fmi2Instantiate failed: {e}"))?,
            ),
            Import::Fmi3(i) => Instance::Fmi3(
                i.instantiate_cs(&self.name, false, false, false, false, &[])
                    .map_err(|e| format!("{shown}: fmi3InstantiateCoSimulation failed: {e}"))?,
            ),
        };
        for (vr, value) in &self.parameters {
            inst.set(&[*vr], &[*value])
                .map_err(|e| format!("{shown}: setting parameter (value reference {vr}): {e}"))?;
        }
        inst.initialise().map_err(|e| format!("{shown}: {e}"))?;
        Ok(inst)
    }
}

/// An FMU instance that may move to another thread. FMI lets an importer call an instance
/// from any thread as long as the calls to one instance are not concurrent (FMI 2.0 section
/// 2.1.5, FMI 3.0 section 2.2.1); `FmuController` has it alone and calls it through `&mut`.
// The variants are the crate's bindings tables, kilobytes each; one instance lives per run and
// never moves in the loop, so their sizes do not matter.
#[allow(clippy::large_enum_variant)]
enum Instance {
    Fmi2(fmi::fmi2::instance::InstanceCS),
    Fmi3(fmi::fmi3::instance::InstanceCS),
}

impl std::fmt::Debug for Instance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Fmi2(_) => "Instance(FMI 2.0)",
            Self::Fmi3(_) => "Instance(FMI 3.0)",
        })
    }
}

// SAFETY: see the type's comment: the instance is used by one owner at a time, never
// concurrently; the fmi crate's raw instance pointer is what keeps it from being Send.
#[allow(unsafe_code)]
unsafe impl Send for Instance {}

impl Instance {
    /// Initialisation at t = 0, with neither a tolerance nor a stop time: into Step Mode.
    fn initialise(&mut self) -> Result<(), String> {
        match self {
            Self::Fmi2(i) => {
                FmiInstance::enter_initialization_mode(i, None, 0.0, None)
                    .map_err(|e| format!("fmi2SetupExperiment/fmi2EnterInitializationMode failed: {e:?}"))?;
                FmiInstance::exit_initialization_mode(i)
                    .map_err(|e| format!("fmi2ExitInitializationMode failed: {e:?}"))?;
            }
            Self::Fmi3(i) => {
                FmiInstance::enter_initialization_mode(i, None, 0.0, None)
                    .map_err(|e| format!("fmi3EnterInitializationMode failed: {e:?}"))?;
                FmiInstance::exit_initialization_mode(i)
                    .map_err(|e| format!("fmi3ExitInitializationMode failed: {e:?}"))?;
            }
        }
        Ok(())
    }

    /// Sets real variables: `fmi2SetReal` or `fmi3SetFloat64`.
    fn set(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String> {
        match self {
            Self::Fmi2(i) => i
                .set_real(vrs, values)
                .map(drop)
                .map_err(|e| format!("fmi2SetReal returned {e:?}")),
            Self::Fmi3(i) => i
                .set_float64(vrs, values)
                .map(drop)
                .map_err(|e| format!("fmi3SetFloat64 returned {e:?}")),
        }
    }

    /// One communication step from `t` to `t + h`: `fmi2DoStep` or `fmi3DoStep` (which must
    /// neither ask for termination nor return early).
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        match self {
            Self::Fmi2(i) => i
                .do_step(t, h, true)
                .map(drop)
                .map_err(|e| format!("fmi2DoStep returned {e:?}")),
            Self::Fmi3(i) => {
                let (mut event, mut terminate, mut early, mut last) = (false, false, false, t);
                i.do_step(t, h, true, &mut event, &mut terminate, &mut early, &mut last)
                    .map_err(|e| format!("fmi3DoStep returned {e:?}"))?;
                if terminate {
                    return Err("fmi3DoStep asked to terminate the simulation".into());
                }
                if early {
                    return Err(format!("fmi3DoStep returned early, at t = {last:.6} s"));
                }
                Ok(())
            }
        }
    }

    /// Reads one real variable: `fmi2GetReal` or `fmi3GetFloat64`.
    fn get(&mut self, vr: u32) -> Result<f64, String> {
        let mut v = [0.0];
        match self {
            Self::Fmi2(i) => i
                .get_real(&[vr], &mut v)
                .map(drop)
                .map_err(|e| format!("fmi2GetReal returned {e:?}")),
            Self::Fmi3(i) => i
                .get_float64(&[vr], &mut v)
                .map(drop)
                .map_err(|e| format!("fmi3GetFloat64 returned {e:?}")),
        }?;
        Ok(v[0])
    }
}

/// One run's FMU.
#[derive(Debug)]
pub struct FmuController {
    fmu: Arc<Fmu>,
    inputs: [u32; 5],
    output: u32,
    ts: f64,
    instance: Option<Instance>,
    /// The first failure of the run, reported by [`Controller::error`].
    error: Mutex<Option<String>>,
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

    /// One tick's calls: the inputs set, a step, the output read.
    fn call(&mut self, input: &Input) -> Result<f64, String> {
        let inst = self.instance.as_mut().ok_or("no instance")?;
        let (r, m) = (&input.reference, &input.measured);
        inst.set(&self.inputs, &[r.x, r.v, r.a, m.x, m.v])?;
        inst.do_step(input.t, self.ts)?;
        inst.get(self.output)
    }
}

impl Controller for FmuController {
    fn name(&self) -> &str {
        &self.fmu.name
    }

    fn theta_names(&self) -> &'static [&'static str] {
        &[]
    }

    fn step(&mut self, input: &Input) -> Output {
        let result = self.call(input);
        let shown = || self.fmu.path.display();
        match result {
            Err(e) => {
                // "fmi2DoStep returned Error" → "fmi2DoStep at t = 0.500000 s returned Error".
                let msg = match e.split_once(' ') {
                    Some((call, rest)) if call.starts_with("fmi") => {
                        format!("{}: {call} at t = {:.6} s {rest}", shown(), input.t)
                    }
                    _ => format!("{}: {e} (t = {:.6} s)", shown(), input.t),
                };
                self.fail(msg)
            }
            Ok(v) if !v.is_finite() => self.fail(format!("{}: the output is {v} at t = {:.6} s", shown(), input.t)),
            Ok(v) => Output {
                v,
                breakdown: Breakdown {
                    w_d: v,
                    ..Breakdown::default()
                },
            },
        }
    }

    /// A fresh instance for the run (the previous one, if any, is freed).
    fn reset(&mut self) {
        self.instance = None;
        match self.fmu.instance() {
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
