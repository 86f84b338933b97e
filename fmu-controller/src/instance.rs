//! One instance of either FMI version behind one set of calls (initialise, set, step, get):
//! the dispatch between FMI 2.0 and 3.0.
use crate::error::CallError;
use fmi::fmi2::instance::{CoSimulation as _, Common as _};
use fmi::fmi3::{CoSimulation as _, GetSet as _};
use fmi::traits::FmiInstance;

/// An FMU instance that may move to another thread. FMI lets an importer call an instance
/// from any thread as long as the calls to one instance are not concurrent (FMI 2.0 section
/// 2.1.5, FMI 3.0 section 2.2.1); `FmuController` has it alone and calls it through `&mut`.
// The variants are the crate's bindings tables, kilobytes each; one instance lives per run and
// never moves in the loop, so their sizes do not matter.
#[allow(clippy::large_enum_variant)]
pub(crate) enum Instance {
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
    pub(crate) fn initialise(&mut self) -> Result<(), CallError> {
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
    pub(crate) fn set(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), CallError> {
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
    pub(crate) fn do_step(&mut self, t: f64, h: f64) -> Result<(), CallError> {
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
    pub(crate) fn get(&mut self, vr: u32) -> Result<f64, CallError> {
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
pub(crate) fn returned(call: &'static str, status: &dyn std::fmt::Debug) -> CallError {
    CallError::Returned {
        call,
        status: format!("{status:?}"),
    }
}
