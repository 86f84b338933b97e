//! An `fmu` entry planned: the FMU checked and unpacked, its variables mapped; every run
//! builds its controller from it.
use std::path::Path;
use std::sync::{Arc, Mutex};

use crate::controller::FmuController;
use crate::error::FmuError;
use crate::import::{Fmu, Import};
use crate::settings::{Inputs5, Settings};
use rust_ctrl::interface::Controller;
use rust_ctrl::registry::{BuildArgs, BuildError, Plan};

/// An FMU checked and unpacked: every run instantiates it afresh.
#[derive(Debug)]
pub struct FmuPlan {
    pub(crate) fmu: Arc<Fmu>,
    /// The inputs given to the FMU, and the output's value reference.
    pub(crate) inputs: Inputs5,
    pub(crate) output: u32,
    pub(crate) ts: f64,
}

impl FmuPlan {
    pub(crate) fn new(a: &BuildArgs) -> Result<Self, BuildError> {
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
