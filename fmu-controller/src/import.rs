//! An FMU's import, FMI 2.0 or 3.0: its model description's variables, and a fresh
//! instance per run with the parameters set, initialised at t = 0.
use crate::error::{CallError, FmuError};
use crate::instance::Instance;
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi3::Fmi3Model as _;
use fmi::fmi3::import::Fmi3Import;
use fmi::schema::MajorVersion;
use fmi::schema::fmi3::{AbstractVariableTrait as _, ArrayableVariableTrait as _, VariableType};
use fmi::schema::traits::{FmiInterfaceType as _, FmiModelDescription};
use fmi::traits::FmiImport;
use std::path::{Path, PathBuf};

/// An FMU's import, of either FMI version.
#[derive(Debug)]
pub(crate) enum Import {
    Fmi2(Fmi2Import),
    Fmi3(Fmi3Import),
}

/// A variable of a model description, as the mapping needs it: its causality as the XML
/// spells it (`input`, `output`, `parameter`, `calculatedParameter`, ...).
pub(crate) struct Var {
    pub(crate) name: String,
    pub(crate) vr: u32,
    pub(crate) causality: String,
    /// A scalar FMI 2.0 Real or FMI 3.0 Float64 (not an array).
    pub(crate) scalar_real: bool,
}

/// `Input` → `input`, `CalculatedParameter` → `calculatedParameter`: the XML's spelling of
/// the schema crates' enum variants.
pub(crate) fn xml_name(debug: String) -> String {
    let mut c = debug.chars();
    c.next()
        .map(|f| f.to_lowercase().chain(c).collect())
        .unwrap_or_default()
}

impl Import {
    /// Unpacks the FMU at `path` (shown as `shown` in errors): FMI 2.0 or 3.0, with
    /// co-simulation.
    pub(crate) fn open(path: &Path, shown: &str) -> Result<Self, FmuError> {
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
    pub(crate) fn real_type(&self) -> &'static str {
        match self {
            Self::Fmi2(_) => "Real",
            Self::Fmi3(_) => "Float64",
        }
    }

    pub(crate) fn variables(&self) -> Vec<Var> {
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
pub(crate) struct Fmu {
    pub(crate) import: Import,
    pub(crate) path: PathBuf,
    /// The controller's name, the instances' name.
    pub(crate) name: String,
    pub(crate) parameters: Vec<(u32, f64)>,
}

impl Fmu {
    /// A fresh instance, its parameters set and initialised at t = 0.
    pub(crate) fn instance(&self) -> Result<Instance, CallError> {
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
