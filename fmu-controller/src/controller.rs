//! One run's FMU as a [`Controller`]: a tick sets the inputs, steps, reads the output.
use crate::error::CallError;
use crate::import::Fmu;
use crate::instance::Instance;
use crate::settings::Inputs5;
use rust_ctrl::interface::{Breakdown, Controller, Input, Output};
use std::sync::{Arc, Mutex};

/// One run's FMU.
#[derive(Debug)]
pub struct FmuController {
    pub(crate) fmu: Arc<Fmu>,
    pub(crate) inputs: Inputs5,
    pub(crate) output: u32,
    pub(crate) ts: f64,
    pub(crate) instance: Option<Instance>,
    /// The first failure of the run, reported by [`Controller::error`].
    pub(crate) error: Mutex<Option<String>>,
}

impl FmuController {
    pub(crate) fn fail(&self, msg: String) -> Output {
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
    pub(crate) fn call(&mut self, input: &Input) -> Result<f64, CallError> {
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
