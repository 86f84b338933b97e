//! A Python object as a controller of the suite.
//!
//! A Python controller is any object with `step(t, x_d, v_d, a_d, x, v) -> float`, and
//! optionally `reset()` (called at the start of every run) and `estimates() -> dict` (its
//! estimates by name, the same names every tick; named in the suite's vocabulary — `B`, `A`,
//! `E`, `m_r`, … — they are checked against the model's truth like C3's). It enters the
//! registry under a kind name as a [`PyPlan`]; every run gets a [`PyController`] around the
//! same object, so the runs go one after another on the calling thread, which holds the GIL
//! (`RunOptions::in_place`).
//!
//! A Python exception in `step`, or a return value that is not a finite float, stops the
//! run at that tick (the loop sees a non-finite command and reports the step and time, the
//! log is finished), and the caller gets a Python exception naming the step, the time and
//! the controller, with the original as its cause; the run's log records the exception's
//! type and message (`Controller::error`). Ctrl-C is looked at every 1000 ticks.
//!
use pyo3::exceptions::PyValueError;
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rust_ctrl::interface::{Breakdown, Controller, Input, MAX_THETA, Output, Update};
use rust_ctrl::registry::{BuildError, Plan};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

/// What stopped a Python controller's run: the tick's time and the Python error.
pub(crate) struct Failure {
    pub(crate) t: f64,
    pub(crate) err: PyErr,
}

pub(crate) type FailureSlot = Arc<Mutex<Option<Failure>>>;

/// A Python object as a registry entry (see the module comment).
pub struct PyPlan {
    obj: Py<PyAny>,
    name: String,
    theta_names: &'static [&'static str],
    failure: FailureSlot,
    stop: Arc<AtomicBool>,
}

impl PyPlan {
    pub(crate) fn new(
        py: Python<'_>,
        obj: Py<PyAny>,
        name: &str,
        failure: FailureSlot,
        stop: Arc<AtomicBool>,
    ) -> Result<Self, BuildError> {
        let theta_names = estimate_names(obj.bind(py), name)?;
        Ok(Self {
            obj,
            name: name.into(),
            theta_names,
            failure,
            stop,
        })
    }
}

/// Checks that `b` has `step`, and reads its estimates' names from `estimates()` (none
/// without one): what the suite needs of a Python controller before its runs.
pub(crate) fn estimate_names(b: &Bound<'_, PyAny>, name: &str) -> Result<&'static [&'static str], BuildError> {
    if !b.getattr("step").is_ok_and(|s| s.is_callable()) {
        return Err(BuildError::Other(format!(
            "the Python controller '{name}' has no method step(t, x_d, v_d, a_d, x, v)"
        )));
    }
    let mut names: Vec<&'static str> = vec![];
    if let Ok(est) = b.getattr("estimates") {
        let d = est
            .call0()
            .map_err(|e| BuildError::Other(format!("{name}.estimates(): {e}")))?;
        let d = d
            .downcast::<PyDict>()
            .map_err(|_| BuildError::Other(format!("{name}.estimates() must return a dict of name → float")))?;
        for k in d.keys() {
            let k: String = k
                .extract()
                .map_err(|_| BuildError::Other(format!("{name}.estimates(): its keys must be names (str)")))?;
            // The Controller trait names its estimates for the whole run ('static): the
            // names of a controller plan live as long as the process, a few bytes each.
            names.push(Box::leak(k.into_boxed_str()));
        }
        if names.len() > MAX_THETA {
            return Err(BuildError::Other(format!(
                "{name}.estimates(): {} estimates, at most {MAX_THETA}",
                names.len()
            )));
        }
    }
    Ok(Box::leak(names.into_boxed_slice()))
}

impl Plan for PyPlan {
    fn build(&self) -> Box<dyn Controller> {
        let obj = Python::with_gil(|py| self.obj.clone_ref(py));
        Box::new(PyController {
            obj,
            name: self.name.clone(),
            theta_names: self.theta_names,
            failure: self.failure.clone(),
            stop: self.stop.clone(),
            ticks: 0,
        })
    }
}

/// One run's view of a Python controller.
pub struct PyController {
    obj: Py<PyAny>,
    name: String,
    theta_names: &'static [&'static str],
    failure: FailureSlot,
    stop: Arc<AtomicBool>,
    ticks: usize,
}

impl PyController {
    /// `obj` under `name`, its estimates named `theta_names` (as [`estimate_names`] read
    /// them); what stops its run goes into `failure`.
    pub(crate) fn new(
        obj: Py<PyAny>,
        name: String,
        theta_names: &'static [&'static str],
        failure: FailureSlot,
        stop: Arc<AtomicBool>,
    ) -> Self {
        Self {
            obj,
            name,
            theta_names,
            failure,
            stop,
            ticks: 0,
        }
    }

    pub(crate) fn fail(&self, t: f64, err: PyErr) -> Output {
        let mut slot = self.failure.lock().unwrap_or_else(|p| p.into_inner());
        if slot.is_none() {
            *slot = Some(Failure { t, err });
        }
        Output {
            v: f64::NAN,
            breakdown: Breakdown::default(),
        }
    }
}

impl Controller for PyController {
    fn name(&self) -> &str {
        &self.name
    }

    fn error(&self) -> Option<String> {
        let slot = self.failure.lock().unwrap_or_else(|p| p.into_inner());
        let f = slot.as_ref()?;
        Some(Python::with_gil(|py| {
            let ty = f
                .err
                .get_type(py)
                .name()
                .map(|n| n.to_string())
                .unwrap_or_else(|_| "Exception".into());
            format!("(the Python controller raised {ty}: {})", f.err.value(py))
        }))
    }

    fn theta_names(&self) -> &'static [&'static str] {
        self.theta_names
    }

    fn step(&mut self, input: &Input) -> Output {
        let t = input.t;
        Python::with_gil(|py| {
            self.ticks += 1;
            if self.ticks.is_multiple_of(1000)
                && let Err(e) = py.check_signals()
            {
                self.stop.store(true, Ordering::Relaxed);
                let _ = self.fail(t, e);
                return Output::default();
            }
            let (r, m) = (&input.reference, &input.measured);
            let v = match self
                .obj
                .call_method1(py, intern!(py, "step"), (t, r.x, r.v, r.a, m.x, m.v))
            {
                Err(e) => return self.fail(t, e),
                Ok(v) => v,
            };
            let v = match v.extract::<f64>(py) {
                Ok(v) if v.is_finite() => v,
                Ok(v) => {
                    return self.fail(
                        t,
                        PyValueError::new_err(format!("step returned {v}, not a finite number")),
                    );
                }
                Err(_) => {
                    let ty = v
                        .bind(py)
                        .get_type()
                        .name()
                        .map(|n| n.to_string())
                        .unwrap_or_else(|_| "?".into());
                    return self.fail(t, PyValueError::new_err(format!("step returned a {ty}, not a float")));
                }
            };
            let mut b = Breakdown {
                w_d: v,
                n_theta: self.theta_names.len() as u8,
                update: Update::None,
                ..Breakdown::default()
            };
            if !self.theta_names.is_empty() {
                let est = match self.obj.call_method0(py, intern!(py, "estimates")) {
                    Err(e) => return self.fail(t, e),
                    Ok(d) => d,
                };
                let est = est.bind(py);
                for (i, n) in self.theta_names.iter().enumerate() {
                    match est.get_item(*n).and_then(|x| x.extract::<f64>()) {
                        Ok(x) => b.theta[i] = x,
                        Err(_) => {
                            return self.fail(
                                t,
                                PyValueError::new_err(format!("estimates() lacks '{n}' or its value is not a float")),
                            );
                        }
                    }
                }
            }
            Output { v, breakdown: b }
        })
    }

    fn reset(&mut self) {
        self.ticks = 0;
        Python::with_gil(|py| {
            let b = self.obj.bind(py);
            if let Ok(reset) = b.getattr(intern!(py, "reset"))
                && let Err(e) = reset.call0()
            {
                let _ = self.fail(0.0, e);
            }
        });
    }
}
