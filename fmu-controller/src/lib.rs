//! # fmu-controller: an FMU into the suite, as a controller
//!
//! Controllers exported as FMUs (FMI 2.0 or 3.0 co-simulation) run in the suite as
//! `kind = "fmu"` in a scenario: [`register`] adds the kind to a [`Registry`]. (The other
//! way, the suite's plant out as an FMU for another tool, is the `gantry-fmu` crate in
//! `fmu-export/`.)
//!
//! ```toml
//! [[controllers]]
//! kind = "fmu"
//! name = "PD-FMU"
//! path = "pd.fmu"                          # relative to the scenario file
//! inputs = { x = "x_meas", v = "v_meas" }  # the FMU's input variables (default: the names below;
//!                                          # "" for one the FMU does not take)
//! output = "u"                             # its output variable (default "u")
//! parameters = { k_p = 1.0e4 }             # set before initialisation
//! ```
//!
//! Each control tick sets the five inputs `x_d`, `v_d`, `a_d` (the reference), `x`, `v` (the
//! measurement), calls `doStep(t, Ts)` and reads the output: the command `v` (V). An input
//! mapped to `""` is not given to the FMU (a law with no feed-forward needs no `a_d`); two
//! inputs mapped to one variable are refused. The FMU is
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
#![warn(missing_docs)]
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

/// Why an `fmu` entry cannot be planned: each names the file, the variable or the key.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FmuError {
    /// The entry sets `params`, which an FMU does not take.
    #[error("'{name}' is an FMU: its parameters go in `parameters = {{ name = value }}`, not `params`")]
    Params {
        /// The entry's name.
        name: String,
    },
    /// The entry's settings do not fit (`key`: their path; empty for the whole table).
    #[error("{}{message}", if key.is_empty() { String::new() } else { format!("{key}: ") })]
    Settings {
        /// The key.
        key: String,
        /// The underlying message.
        message: String,
    },
    /// `path` names no file.
    #[error("path = \"{written}\": {shown}: no such file")]
    NoSuchFile {
        /// `path` as written.
        written: String,
        /// The FMU's path, as messages show it.
        shown: String,
    },
    /// The file is not a zip with a modelDescription.xml.
    #[error("{shown}: not an FMU (a zip with a modelDescription.xml): {message}")]
    NotAnFmu {
        /// The FMU's path, as messages show it.
        shown: String,
        /// The underlying message.
        message: String,
    },
    /// The fmi crate could not import it.
    #[error("{shown}: {message}")]
    Import {
        /// The FMU's path, as messages show it.
        shown: String,
        /// The underlying message.
        message: String,
    },
    /// Neither FMI 2.0 nor 3.0.
    #[error("{shown}: FMI {version} FMUs are not supported; export it as FMI 2.0 or 3.0 co-simulation")]
    Version {
        /// The FMU's path, as messages show it.
        shown: String,
        /// Its FMI version.
        version: String,
    },
    /// Model exchange only.
    #[error("{shown}: the FMU has no co-simulation interface (model exchange only); export it for co-simulation")]
    NoCoSimulation {
        /// The FMU's path, as messages show it.
        shown: String,
    },
    /// No binary for this platform (`found`: the platforms it has).
    #[error(
        "{shown}: the FMU has no binary for this platform: {lib} is missing (binaries for: {found:?}); export it with a binary for this platform (the suite does not compile source FMUs)"
    )]
    NoBinary {
        /// The FMU's path, as messages show it.
        shown: String,
        /// The binary it lacks.
        lib: String,
        /// The platforms it has binaries for.
        found: Vec<String>,
    },
    /// A mapped variable the model description lacks (`candidates`: its variables of the
    /// causality wanted).
    #[error("{shown}: no variable named '{var}' for the {role} (its {want} variables: {candidates:?})")]
    NoVariable {
        /// The FMU's path, as messages show it.
        shown: String,
        /// The variable's name.
        var: String,
        /// What it is mapped to.
        role: String,
        /// The causality it must have.
        want: &'static str,
        /// The FMU's variables of that causality.
        candidates: Vec<String>,
    },
    /// Two inputs mapped to one variable.
    #[error(
        "{shown}: inputs {first} and {second} are both mapped to variable '{var}'; map each to a variable of its own, or leave one out with {second} = \"\""
    )]
    SameVariable {
        /// The FMU's path, as messages show it.
        shown: String,
        /// The variable's name.
        var: String,
        /// The first input mapped to it.
        first: &'static str,
        /// The second.
        second: &'static str,
    },
    /// A mapped variable of another causality.
    #[error("{shown}: variable '{var}' ({role}) has causality {causality}, not {want}")]
    Causality {
        /// The FMU's path, as messages show it.
        shown: String,
        /// The variable's name.
        var: String,
        /// What it is mapped to.
        role: String,
        /// The causality it has.
        causality: String,
        /// The causality it must have.
        want: &'static str,
    },
    /// A mapped variable that is not a scalar Real (Float64).
    #[error("{shown}: variable '{var}' ({role}) is not a scalar {real}")]
    NotScalarReal {
        /// The FMU's path, as messages show it.
        shown: String,
        /// The variable's name.
        var: String,
        /// What it is mapped to.
        role: String,
        /// The type it must have (Real or Float64).
        real: &'static str,
    },
    /// A parameter value that is not a number.
    #[error("parameters.{key} = {value}: must be a finite number")]
    NotFinite {
        /// The key.
        key: String,
        /// The value given.
        value: f64,
    },
    /// Instantiating or initialising failed when the scenario loaded.
    #[error("{shown}: {source}")]
    Start {
        /// The FMU's path, as messages show it.
        shown: String,
        /// Why.
        source: CallError,
    },
}

impl From<FmuError> for BuildError {
    fn from(e: FmuError) -> Self {
        BuildError::Other(e.to_string())
    }
}

/// A call into an FMU instance that failed (`call`: the FMI function; `status`: what it
/// returned, as the fmi crate shows it).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CallError {
    /// Instantiation failed.
    #[error("{call} failed: {message}")]
    Instantiate {
        /// The FMI function.
        call: &'static str,
        /// The underlying message.
        message: String,
    },
    /// Setting a parameter before initialisation.
    #[error("setting parameter (value reference {vr}): {source}")]
    Parameter {
        /// The value reference.
        vr: u32,
        /// Why.
        source: Box<CallError>,
    },
    /// A call returned a status other than OK.
    #[error("{call} returned {status}")]
    Returned {
        /// The FMI function.
        call: &'static str,
        /// What it returned, as the fmi crate shows it.
        status: String,
    },
    /// Initialisation failed.
    #[error("{call} failed: {status}")]
    Failed {
        /// The FMI function.
        call: &'static str,
        /// What it returned, as the fmi crate shows it.
        status: String,
    },
    /// fmi3DoStep asked to terminate.
    #[error("fmi3DoStep asked to terminate the simulation")]
    Terminate,
    /// fmi3DoStep returned before the step's end.
    #[error("fmi3DoStep returned early, at t = {at:.6} s")]
    Early {
        /// Where it stopped (s).
        at: f64,
    },
    /// The run's instance is missing (its reset failed).
    #[error("no instance")]
    NoInstance,
}

/// The inputs given to the FMU: value references, which of the tick's five signals (x_d,
/// v_d, a_d, x, v) each takes, and how many there are (an input mapped to `""` is left out).
#[derive(Clone, Copy, Debug, Default)]
struct Inputs5 {
    vrs: [u32; 5],
    signal: [usize; 5],
    n: usize,
}

/// An FMU checked and unpacked: every run instantiates it afresh.
#[derive(Debug)]
pub struct FmuPlan {
    fmu: Arc<Fmu>,
    /// The inputs given to the FMU, and the output's value reference.
    inputs: Inputs5,
    output: u32,
    ts: f64,
}

impl FmuPlan {
    fn new(a: &BuildArgs) -> Result<Self, BuildError> {
        if a.params.is_some_and(|p| !p.is_empty()) {
            return Err(FmuError::Params { name: a.name.into() }.into());
        }
        let table = a.settings.cloned().unwrap_or_default();
        let s: Settings = serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
            let key = e.path().to_string();
            FmuError::Settings {
                key: if key == "." { String::new() } else { key },
                message: e.into_inner().message().to_string(),
            }
        })?;
        let path = a.base_dir.unwrap_or(Path::new(".")).join(&s.path);
        let shown = path.display().to_string();
        if !path.is_file() {
            return Err(FmuError::NoSuchFile { written: s.path, shown }.into());
        }
        let import = Import::open(&path, &shown)?;
        let variables = import.variables();
        let find = |var: &str, want: &'static str, role: &str| -> Result<u32, FmuError> {
            let v = variables
                .iter()
                .find(|v| v.name == var)
                .ok_or_else(|| FmuError::NoVariable {
                    shown: shown.clone(),
                    var: var.into(),
                    role: role.into(),
                    want,
                    candidates: variables
                        .iter()
                        .filter(|v| v.causality == want && v.scalar_real)
                        .map(|v| v.name.clone())
                        .collect(),
                })?;
            if v.causality != want {
                return Err(FmuError::Causality {
                    shown: shown.clone(),
                    var: var.into(),
                    role: role.into(),
                    causality: v.causality.clone(),
                    want,
                });
            }
            if !v.scalar_real {
                return Err(FmuError::NotScalarReal {
                    shown: shown.clone(),
                    var: var.into(),
                    role: role.into(),
                    real: import.real_type(),
                });
            }
            Ok(v.vr)
        };
        let i = &s.inputs;
        let mapped = [
            ("x_d", &i.x_d),
            ("v_d", &i.v_d),
            ("a_d", &i.a_d),
            ("x", &i.x),
            ("v", &i.v),
        ];
        let mut inputs = Inputs5::default();
        for (k, (signal, var)) in mapped.iter().enumerate() {
            if var.is_empty() {
                continue;
            }
            if let Some((first, _)) = mapped[..k].iter().find(|(_, other)| other == var) {
                return Err(FmuError::SameVariable {
                    shown: shown.clone(),
                    var: var.to_string(),
                    first,
                    second: signal,
                }
                .into());
            }
            let vr = find(var, "input", &format!("input {signal}"))?;
            inputs.vrs[inputs.n] = vr;
            inputs.signal[inputs.n] = k;
            inputs.n += 1;
        }
        let output = find(&s.output, "output", "output")?;
        let mut parameters = vec![];
        for (k, v) in &s.parameters {
            if !v.is_finite() {
                return Err(FmuError::NotFinite {
                    key: k.clone(),
                    value: *v,
                }
                .into());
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
        fmu.instance().map_err(|source| FmuError::Start {
            shown: fmu.path.display().to_string(),
            source,
        })?;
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
    fn open(path: &Path, shown: &str) -> Result<Self, FmuError> {
        let import_err = |e: &dyn std::fmt::Display| FmuError::Import {
            shown: shown.into(),
            message: e.to_string(),
        };
        let peek = fmi::import::peek_descr_path(path).map_err(|e| FmuError::NotAnFmu {
            shown: shown.into(),
            message: e.to_string(),
        })?;
        let import = match peek.major_version() {
            Ok(MajorVersion::FMI2) => Self::Fmi2(fmi::import::from_path(path).map_err(|e| import_err(&e))?),
            Ok(MajorVersion::FMI3) => Self::Fmi3(fmi::import::from_path(path).map_err(|e| import_err(&e))?),
            Ok(v) => {
                return Err(FmuError::Version {
                    shown: shown.into(),
                    version: v.to_string(),
                });
            }
            Err(e) => return Err(import_err(&e)),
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
            return Err(FmuError::NoCoSimulation { shown: shown.into() });
        };
        // The binary for this platform, checked here to name it (instantiating would only
        // report that a file in a temporary folder cannot be opened).
        let (archive, lib) = match &import {
            Self::Fmi2(i) => (i.archive_path(), i.shared_lib_path(&identifier)),
            Self::Fmi3(i) => (i.archive_path(), i.shared_lib_path(&identifier)),
        };
        let lib = lib.map_err(|e| import_err(&e))?;
        if !archive.join(&lib).is_file() {
            let mut found: Vec<String> = std::fs::read_dir(archive.join("binaries"))
                .into_iter()
                .flatten()
                .flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect();
            found.sort();
            return Err(FmuError::NoBinary {
                shown: shown.into(),
                lib: lib.display().to_string(),
                found,
            });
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
    fn instance(&self) -> Result<Instance, CallError> {
        let failed = |call: &'static str, e: &dyn std::fmt::Display| CallError::Instantiate {
            call,
            message: e.to_string(),
        };
        let mut inst = match &self.import {
            Import::Fmi2(i) => Instance::Fmi2(
                i.instantiate_cs(&self.name, false, false)
                    .map_err(|e| failed("fmi2Instantiate", &e))?,
            ),
            Import::Fmi3(i) => Instance::Fmi3(
                i.instantiate_cs(&self.name, false, false, false, false, &[])
                    .map_err(|e| failed("fmi3InstantiateCoSimulation", &e))?,
            ),
        };
        for (vr, value) in &self.parameters {
            inst.set(&[*vr], &[*value]).map_err(|e| CallError::Parameter {
                vr: *vr,
                source: Box::new(e),
            })?;
        }
        inst.initialise()?;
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
    fn initialise(&mut self) -> Result<(), CallError> {
        let failed = |call: &'static str, e: &dyn std::fmt::Debug| CallError::Failed {
            call,
            status: format!("{e:?}"),
        };
        match self {
            Self::Fmi2(i) => {
                FmiInstance::enter_initialization_mode(i, None, 0.0, None)
                    .map_err(|e| failed("fmi2SetupExperiment/fmi2EnterInitializationMode", &e))?;
                FmiInstance::exit_initialization_mode(i).map_err(|e| failed("fmi2ExitInitializationMode", &e))?;
            }
            Self::Fmi3(i) => {
                FmiInstance::enter_initialization_mode(i, None, 0.0, None)
                    .map_err(|e| failed("fmi3EnterInitializationMode", &e))?;
                FmiInstance::exit_initialization_mode(i).map_err(|e| failed("fmi3ExitInitializationMode", &e))?;
            }
        }
        Ok(())
    }

    /// Sets real variables: `fmi2SetReal` or `fmi3SetFloat64`.
    fn set(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), CallError> {
        match self {
            Self::Fmi2(i) => i
                .set_real(vrs, values)
                .map(drop)
                .map_err(|e| returned("fmi2SetReal", &e)),
            Self::Fmi3(i) => i
                .set_float64(vrs, values)
                .map(drop)
                .map_err(|e| returned("fmi3SetFloat64", &e)),
        }
    }

    /// One communication step from `t` to `t + h`: `fmi2DoStep` or `fmi3DoStep` (which must
    /// neither ask for termination nor return early).
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), CallError> {
        match self {
            Self::Fmi2(i) => i.do_step(t, h, true).map(drop).map_err(|e| returned("fmi2DoStep", &e)),
            Self::Fmi3(i) => {
                let (mut event, mut terminate, mut early, mut last) = (false, false, false, t);
                i.do_step(t, h, true, &mut event, &mut terminate, &mut early, &mut last)
                    .map_err(|e| returned("fmi3DoStep", &e))?;
                if terminate {
                    return Err(CallError::Terminate);
                }
                if early {
                    return Err(CallError::Early { at: last });
                }
                Ok(())
            }
        }
    }

    /// Reads one real variable: `fmi2GetReal` or `fmi3GetFloat64`.
    fn get(&mut self, vr: u32) -> Result<f64, CallError> {
        let mut v = [0.0];
        match self {
            Self::Fmi2(i) => i
                .get_real(&[vr], &mut v)
                .map(drop)
                .map_err(|e| returned("fmi2GetReal", &e)),
            Self::Fmi3(i) => i
                .get_float64(&[vr], &mut v)
                .map(drop)
                .map_err(|e| returned("fmi3GetFloat64", &e)),
        }?;
        Ok(v[0])
    }
}

/// A call's status other than OK, as the fmi crate shows it.
fn returned(call: &'static str, status: &dyn std::fmt::Debug) -> CallError {
    CallError::Returned {
        call,
        status: format!("{status:?}"),
    }
}

/// One run's FMU.
#[derive(Debug)]
pub struct FmuController {
    fmu: Arc<Fmu>,
    inputs: Inputs5,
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
    fn call(&mut self, input: &Input) -> Result<f64, CallError> {
        let inst = self.instance.as_mut().ok_or(CallError::NoInstance)?;
        let (r, m) = (&input.reference, &input.measured);
        let all = [r.x, r.v, r.a, m.x, m.v];
        let i = &self.inputs;
        let mut values = [0.0; 5];
        for (v, &k) in values.iter_mut().zip(&i.signal[..i.n]) {
            *v = all[k];
        }
        if i.n > 0 {
            inst.set(&i.vrs[..i.n], &values[..i.n])?;
        }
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
            Err(CallError::Returned { call, status }) => {
                self.fail(format!("{}: {call} at t = {:.6} s returned {status}", shown(), input.t))
            }
            Err(CallError::Terminate) => self.fail(format!(
                "{}: fmi3DoStep at t = {:.6} s asked to terminate the simulation",
                shown(),
                input.t
            )),
            Err(CallError::Early { at }) => self.fail(format!(
                "{}: fmi3DoStep at t = {:.6} s returned early, at t = {at:.6} s",
                shown(),
                input.t
            )),
            Err(e) => self.fail(format!("{}: {e} (t = {:.6} s)", shown(), input.t)),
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
                let _ = self.fail(format!("{}: {e}", self.fmu.path.display()));
            }
        }
    }

    fn error(&self) -> Option<String> {
        self.error.lock().unwrap_or_else(|p| p.into_inner()).clone()
    }
}
