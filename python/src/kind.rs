//! `kind = "python"` where Python is at hand: the class is imported in this process and
//! every run gets a fresh instance, `class(**params)`, run through [`PyController`] (the
//! protocol of the Python API). This is the kind of the wheel's worker processes, of its
//! `__describe` child, of its command line under `--in-process`, and of the Python API;
//! the entry's keys and where the code is found are `gantry_suite::python_kind`'s.
//!
//! A `path` file is loaded as a module of its own (`gantry_user_<stem>_<hash of the path>`,
//! once per process), with its folder first on `sys.path` so that it imports its
//! neighbours; a `module` is imported with the scenario's folder first on `sys.path`. The
//! `params` table becomes the keyword arguments (TOML → JSON → Python: tables are dicts,
//! arrays lists).
use std::sync::Arc;
use std::sync::Mutex;
use std::sync::atomic::AtomicBool;

use gantry_suite::python_kind::{KIND, SETTINGS, Settings};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rust_ctrl::interface::Controller;
use rust_ctrl::registry::{BuildArgs, BuildError, Plan, Registry};

use crate::object::{Failure, PyController, estimate_names};

/// Registers the kind in `registry` (where it has none yet).
pub fn register(registry: &mut Registry) {
    if registry.contains(KIND) {
        return;
    }
    registry
        .register_plan_with_settings(KIND, "Python", &SETTINGS, |a| {
            let s = Settings::of(a)?;
            Python::with_gil(|py| ClassPlan::new(py, &s, a).map(|p| Box::new(p) as Box<dyn Plan>))
        })
        .expect("the python kind is registered once");
}

/// A validated Python class and its keyword arguments.
struct ClassPlan {
    class: Py<PyAny>,
    kwargs: Py<PyDict>,
    name: String,
    theta_names: &'static [&'static str],
}

/// A Python error as a build error naming the entry.
fn py_err(py: Python<'_>, name: &str, what: &str, e: PyErr) -> BuildError {
    let ty = e
        .get_type(py)
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "Exception".into());
    BuildError::Other(format!("'{name}': {what}: {ty}: {}", e.value(py)))
}

impl ClassPlan {
    fn new(py: Python<'_>, s: &Settings, a: &BuildArgs) -> Result<Self, BuildError> {
        let name = a.name;
        let module = import(py, s, a).map_err(|e| py_err(py, name, "cannot import its code", e))?;
        let class = module.getattr(s.class.as_str()).map_err(|_| {
            let classes: Vec<String> = module
                .dict()
                .iter()
                .filter(|(_, v)| v.is_instance_of::<pyo3::types::PyType>())
                .filter_map(|(k, _)| k.extract::<String>().ok())
                .filter(|k| !k.starts_with('_'))
                .collect();
            let code = s.path.clone().or_else(|| s.module.clone()).unwrap_or_default();
            BuildError::Other(format!(
                "'{name}': class = \"{}\": {code} has no such class (it has: {})",
                s.class,
                if classes.is_empty() {
                    "none".to_string()
                } else {
                    classes.join(", ")
                }
            ))
        })?;
        let json = serde_json::to_string(&a.params.cloned().unwrap_or_default())
            .map_err(|e| BuildError::Other(format!("'{name}': params: {e}")))?;
        let kwargs = py
            .import("json")
            .and_then(|j| j.call_method1("loads", (json,)))
            .and_then(|d| d.downcast_into::<PyDict>().map_err(PyErr::from))
            .map_err(|e| py_err(py, name, "params", e))?;
        let probe = class
            .call((), Some(&kwargs))
            .map_err(|e| py_err(py, name, &format!("{}(**params)", s.class), e))?;
        let theta_names = estimate_names(&probe, name)?;
        Ok(Self {
            class: class.unbind(),
            kwargs: kwargs.unbind(),
            name: name.to_string(),
            theta_names,
        })
    }
}

/// The module of a `path` or `module` entry.
fn import<'py>(py: Python<'py>, s: &Settings, a: &BuildArgs) -> PyResult<Bound<'py, PyModule>> {
    let sys_path = py.import("sys")?.getattr("path")?;
    let first = |dir: &std::path::Path| -> PyResult<()> {
        let d = dir.display().to_string();
        if !sys_path.contains(&d)? {
            sys_path.call_method1("insert", (0, d))?;
        }
        Ok(())
    };
    if let Some(file) = s.file(a.base_dir) {
        let file = file.canonicalize().unwrap_or(file);
        if let Some(dir) = file.parent() {
            first(dir)?;
        }
        use std::hash::{Hash as _, Hasher as _};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        file.hash(&mut h);
        let stem: String = file
            .file_stem()
            .map(|s| {
                s.to_string_lossy()
                    .chars()
                    .map(|c| if c.is_alphanumeric() { c } else { '_' })
                    .collect()
            })
            .unwrap_or_default();
        let modname = format!("gantry_user_{stem}_{:016x}", h.finish());
        let modules = py.import("sys")?.getattr("modules")?;
        if let Ok(m) = modules.get_item(&modname) {
            return Ok(m.downcast_into::<PyModule>()?);
        }
        let util = py.import("importlib.util")?;
        let spec = util.call_method1("spec_from_file_location", (&modname, file.display().to_string()))?;
        let m = util.call_method1("module_from_spec", (&spec,))?;
        modules.set_item(&modname, &m)?;
        if let Err(e) = spec.getattr("loader")?.call_method1("exec_module", (&m,)) {
            let _ = modules.del_item(&modname);
            return Err(e);
        }
        Ok(m.downcast_into::<PyModule>()?)
    } else {
        if let Some(d) = a.base_dir {
            first(d)?;
        }
        py.import(s.module.as_deref().unwrap_or_default())
    }
}

impl Plan for ClassPlan {
    fn build(&self) -> Box<dyn Controller> {
        let failure = Arc::new(Mutex::new(None));
        Python::with_gil(|py| {
            let obj = match self.class.bind(py).call((), Some(self.kwargs.bind(py))) {
                Ok(o) => o.unbind(),
                Err(err) => {
                    // Built once already when planned: a class that fails the second time
                    // fails its run at the first tick, with this error.
                    *failure.lock().unwrap_or_else(|p| p.into_inner()) = Some(Failure { t: 0.0, err });
                    py.None()
                }
            };
            Box::new(PyController::new(
                obj,
                self.name.clone(),
                self.theta_names,
                failure,
                Arc::new(AtomicBool::new(false)),
            )) as Box<dyn Controller>
        })
    }
}
