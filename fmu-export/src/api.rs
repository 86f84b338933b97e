//! The FMI 2.0 C API (co-simulation) over [`crate::instance::Instance`].
//!
//! Every function converts its arguments, calls the instance, and turns a refusal into
//! `fmi2Error` (or `fmi2Fatal`) with its message through the host's logger callback. A
//! panic is caught at this boundary and reported as `fmi2Fatal`; nothing here aborts the
//! host. A null or foreign pointer cannot be told from a good one in C; these functions
//! check for null and otherwise trust the host to pass what `fmi2Instantiate` returned.
//!
//! The functions FMI 2.0 requires of every FMU but that a co-simulation gantry has no use
//! for (FMU states, directional derivatives, input derivatives, asynchronous steps) are
//! exported and return `fmi2Error` saying so, as `modelDescription.xml` declares them
//! unsupported.
#![allow(
    unsafe_code,
    non_snake_case,
    clippy::missing_safety_doc,
    clippy::not_unsafe_ptr_arg_deref
)]

use std::ffi::{CStr, CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;

use fmi_sys::fmi2::*;

use crate::instance::{Instance, Refusal, Resources};

/// What `fmi2Instantiate` returns: the instance and the host's logger.
struct Component {
    inst: Instance,
    logger: fmi2CallbackLogger,
    env: fmi2ComponentEnvironment,
    name: CString,
    logging: bool,
}

impl Component {
    fn log(&self, status: fmi2Status, category: &str, message: &str) {
        if status == fmi2Status_fmi2OK && !self.logging {
            return;
        }
        log_to(self.logger, self.env, &self.name, status, category, message);
    }
}

/// Calls the host's logger with `message` as the format (a `%` written as `%%`, so a
/// host that formats prints it as it is and one that does not shows the text).
fn log_to(
    logger: fmi2CallbackLogger,
    env: fmi2ComponentEnvironment,
    name: &CStr,
    status: fmi2Status,
    category: &str,
    message: &str,
) {
    let Some(f) = logger else { return };
    let cat = CString::new(category).unwrap_or_default();
    let msg = CString::new(message.replace('%', "%%").replace('\0', " ")).unwrap_or_default();
    // SAFETY: the host gave this logger for this instance; the strings live over the call.
    unsafe { f(env, name.as_ptr(), status, cat.as_ptr(), msg.as_ptr()) };
}

const CATEGORY_ERROR: &str = "logStatusError";

/// Runs `f` on the instance `c`, catching a panic; a refusal goes to the logger.
fn with(c: fmi2Component, call: &str, f: impl FnOnce(&mut Component) -> Result<fmi2Status, Refusal>) -> fmi2Status {
    if c.is_null() {
        return fmi2Status_fmi2Error;
    }
    // SAFETY: a non-null component is what fmi2Instantiate returned (see the module comment).
    let comp = unsafe { &mut *(c as *mut Component) };
    match catch_unwind(AssertUnwindSafe(|| f(comp))) {
        Ok(Ok(s)) => s,
        Ok(Err(r)) => {
            let status = if r.fatal {
                fmi2Status_fmi2Fatal
            } else {
                fmi2Status_fmi2Error
            };
            comp.log(status, CATEGORY_ERROR, &format!("{call}: {}", r.message));
            status
        }
        Err(p) => {
            let what = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            comp.log(
                fmi2Status_fmi2Fatal,
                CATEGORY_ERROR,
                &format!("{call}: internal error (a bug in the FMU, please report it): {what}"),
            );
            fmi2Status_fmi2Fatal
        }
    }
}

fn ok(r: Result<(), Refusal>) -> Result<fmi2Status, Refusal> {
    r.map(|()| fmi2Status_fmi2OK)
}

fn unsupported(c: fmi2Component, call: &str) -> fmi2Status {
    with(c, call, |_| {
        Err(Refusal::error(
            "not supported by the gantry FMU (see its modelDescription.xml capabilities)",
        ))
    })
}

fn cstr(s: fmi2String) -> Option<String> {
    if s.is_null() {
        return None;
    }
    // SAFETY: the host passes a NUL-terminated string.
    Some(unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned())
}

/// `file:///path/to/resources/` (or `file:/...`, or a plain path) → the folder.
fn resource_dir(uri: &str) -> PathBuf {
    let rest = uri
        .strip_prefix("file://localhost")
        .or_else(|| uri.strip_prefix("file://"))
        .or_else(|| uri.strip_prefix("file:"))
        .unwrap_or(uri);
    PathBuf::from(percent_decode(rest))
}

fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%'
            && i + 2 < b.len()
            && let Ok(v) = u8::from_str_radix(&s[i + 1..i + 3], 16)
        {
            out.push(v);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    fmi2TypesPlatform.as_ptr() as *const c_char
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    fmi2Version.as_ptr() as *const c_char
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    let (logger, env) = if functions.is_null() {
        (None, std::ptr::null_mut())
    } else {
        // SAFETY: the host's callbacks, read once.
        let f = unsafe { &*functions };
        (f.logger, f.componentEnvironment)
    };
    let name = cstr(instanceName).unwrap_or_default();
    let cname = CString::new(name.clone()).unwrap_or_default();
    let fail = |msg: String| {
        log_to(
            logger,
            env,
            &cname,
            fmi2Status_fmi2Error,
            CATEGORY_ERROR,
            &format!("fmi2Instantiate: {msg}"),
        );
        std::ptr::null_mut()
    };
    let made = catch_unwind(AssertUnwindSafe(|| -> Result<Component, String> {
        // MuJoCo's message handlers are process-wide, and the host may share this MuJoCo
        // library (a suite of its own, the official `mujoco` package): a handler in this
        // binary would dangle once the host unloads the FMU. So the FMU keeps off them.
        harness::plant::model::leave_mujoco_logging_alone();
        if fmuType != fmi2Type_fmi2CoSimulation {
            return Err("the gantry FMU is co-simulation only (fmuType must be fmi2CoSimulation)".into());
        }
        let uri = cstr(fmuResourceLocation).ok_or("no fmuResourceLocation given")?;
        let res = Resources::load(&resource_dir(&uri)).map_err(|r| r.message)?;
        let guid = crate::guid(&res.text);
        if let Some(g) = cstr(fmuGUID)
            && g != guid
        {
            return Err(format!(
                "GUID {g} is not this FMU's ({guid}): modelDescription.xml and resources/ come from different exports"
            ));
        }
        Ok(Component {
            inst: Instance::new(res),
            logger,
            env,
            name: cname.clone(),
            logging: loggingOn != 0,
        })
    }));
    match made {
        Ok(Ok(c)) => Box::into_raw(Box::new(c)) as fmi2Component,
        Ok(Err(msg)) => fail(msg),
        Err(_) => fail("internal error (a bug in the FMU, please report it)".into()),
    }
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if !c.is_null() {
        // SAFETY: what fmi2Instantiate returned, freed once (FMI: the host calls it once).
        let _ = catch_unwind(AssertUnwindSafe(|| drop(unsafe { Box::from_raw(c as *mut Component) })));
    }
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    _n: usize,
    _categories: *const fmi2String,
) -> fmi2Status {
    with(c, "fmi2SetDebugLogging", |comp| {
        comp.logging = loggingOn != 0;
        Ok(fmi2Status_fmi2OK)
    })
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    _toleranceDefined: fmi2Boolean,
    _tolerance: fmi2Real,
    startTime: fmi2Real,
    _stopTimeDefined: fmi2Boolean,
    _stopTime: fmi2Real,
) -> fmi2Status {
    with(c, "fmi2SetupExperiment", |comp| ok(comp.inst.setup(startTime)))
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    with(c, "fmi2EnterInitializationMode", |comp| {
        ok(comp.inst.enter_initialisation())
    })
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    with(c, "fmi2ExitInitializationMode", |comp| {
        comp.inst.exit_initialisation()?;
        comp.log(fmi2Status_fmi2OK, "logEvents", "initialised");
        Ok(fmi2Status_fmi2OK)
    })
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    with(c, "fmi2Terminate", |comp| ok(comp.inst.terminate()))
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    with(c, "fmi2Reset", |comp| {
        comp.inst.reset();
        Ok(fmi2Status_fmi2OK)
    })
}

/// `n` value references and a buffer of `n` values, as slices (empty when `n` is 0).
fn slices<'a, T>(vr: *const fmi2ValueReference, n: usize, v: *const T) -> Result<(&'a [u32], *const T), Refusal> {
    if n == 0 {
        return Ok((&[], v));
    }
    if vr.is_null() || v.is_null() {
        return Err(Refusal::error("a null value-reference or value array"));
    }
    // SAFETY: the host passes n value references (FMI 2.0, 2.1.7).
    Ok((unsafe { std::slice::from_raw_parts(vr, n) }, v))
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    with(c, "fmi2GetReal", |comp| {
        let (vrs, out) = slices(vr, n, value as *const f64)?;
        for (i, &r) in vrs.iter().enumerate() {
            let v = comp.inst.get_real(r)?;
            // SAFETY: the host's buffer of n values.
            unsafe { *(out as *mut f64).add(i) = v };
        }
        Ok(fmi2Status_fmi2OK)
    })
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    with(c, "fmi2GetInteger", |comp| {
        let (vrs, out) = slices(vr, n, value as *const i32)?;
        for (i, &r) in vrs.iter().enumerate() {
            let v = comp.inst.get_integer(r)?;
            // SAFETY: the host's buffer of n values.
            unsafe { *(out as *mut i32).add(i) = v };
        }
        Ok(fmi2Status_fmi2OK)
    })
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    n: usize,
    _value: *mut fmi2Boolean,
) -> fmi2Status {
    with(c, "fmi2GetBoolean", |_| {
        if n == 0 {
            Ok(fmi2Status_fmi2OK)
        } else {
            Err(Refusal::error("the gantry FMU has no Boolean variables"))
        }
    })
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetString(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    n: usize,
    _value: *mut fmi2String,
) -> fmi2Status {
    with(c, "fmi2GetString", |_| {
        if n == 0 {
            Ok(fmi2Status_fmi2OK)
        } else {
            Err(Refusal::error("the gantry FMU has no String variables"))
        }
    })
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    with(c, "fmi2SetReal", |comp| {
        let (vrs, vals) = slices(vr, n, value)?;
        for (i, &r) in vrs.iter().enumerate() {
            // SAFETY: the host's n values.
            comp.inst.set_real(r, unsafe { *vals.add(i) })?;
        }
        Ok(fmi2Status_fmi2OK)
    })
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    with(c, "fmi2SetInteger", |comp| {
        let (vrs, vals) = slices(vr, n, value)?;
        for (i, &r) in vrs.iter().enumerate() {
            // SAFETY: the host's n values.
            comp.inst.set_integer(r, unsafe { *vals.add(i) })?;
        }
        Ok(fmi2Status_fmi2OK)
    })
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    n: usize,
    _value: *const fmi2Boolean,
) -> fmi2Status {
    with(c, "fmi2SetBoolean", |_| {
        if n == 0 {
            Ok(fmi2Status_fmi2OK)
        } else {
            Err(Refusal::error("the gantry FMU has no Boolean variables"))
        }
    })
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetString(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    n: usize,
    _value: *const fmi2String,
) -> fmi2Status {
    with(c, "fmi2SetString", |_| {
        if n == 0 {
            Ok(fmi2Status_fmi2OK)
        } else {
            Err(Refusal::error("the gantry FMU has no String variables"))
        }
    })
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetFMUstate(c: fmi2Component, _s: *mut fmi2FMUstate) -> fmi2Status {
    unsupported(c, "fmi2GetFMUstate")
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetFMUstate(c: fmi2Component, _s: fmi2FMUstate) -> fmi2Status {
    unsupported(c, "fmi2SetFMUstate")
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2FreeFMUstate(c: fmi2Component, _s: *mut fmi2FMUstate) -> fmi2Status {
    unsupported(c, "fmi2FreeFMUstate")
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2SerializedFMUstateSize(c: fmi2Component, _s: fmi2FMUstate, _size: *mut usize) -> fmi2Status {
    unsupported(c, "fmi2SerializedFMUstateSize")
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    _s: fmi2FMUstate,
    _b: *mut fmi2Byte,
    _size: usize,
) -> fmi2Status {
    unsupported(c, "fmi2SerializeFMUstate")
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    _b: *const fmi2Byte,
    _size: usize,
    _s: *mut fmi2FMUstate,
) -> fmi2Status {
    unsupported(c, "fmi2DeSerializeFMUstate")
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _u: *const fmi2ValueReference,
    _nu: usize,
    _z: *const fmi2ValueReference,
    _nz: usize,
    _dv: *const fmi2Real,
    _dz: *mut fmi2Real,
) -> fmi2Status {
    unsupported(c, "fmi2GetDirectionalDerivative")
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _n: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    unsupported(c, "fmi2SetRealInputDerivatives")
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _n: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    unsupported(c, "fmi2GetRealOutputDerivatives")
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    with(c, "fmi2DoStep", |comp| {
        ok(comp.inst.do_step(currentCommunicationPoint, communicationStepSize))
    })
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    unsupported(c, "fmi2CancelStep")
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetStatus(c: fmi2Component, _s: fmi2StatusKind, _value: *mut fmi2Status) -> fmi2Status {
    unsupported(c, "fmi2GetStatus")
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    with(c, "fmi2GetRealStatus", |comp| {
        if s != fmi2StatusKind_fmi2LastSuccessfulTime || value.is_null() {
            return Err(Refusal::error("only fmi2LastSuccessfulTime is a Real status"));
        }
        // SAFETY: the host's one value.
        unsafe { *value = comp.inst.time() };
        Ok(fmi2Status_fmi2OK)
    })
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetIntegerStatus(c: fmi2Component, _s: fmi2StatusKind, _value: *mut fmi2Integer) -> fmi2Status {
    unsupported(c, "fmi2GetIntegerStatus")
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetBooleanStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Boolean) -> fmi2Status {
    with(c, "fmi2GetBooleanStatus", |comp| {
        if s != fmi2StatusKind_fmi2Terminated || value.is_null() {
            return Err(Refusal::error("only fmi2Terminated is a Boolean status"));
        }
        let failed = comp.inst.state() == crate::instance::State::Failed;
        // SAFETY: the host's one value.
        unsafe { *value = fmi2Boolean::from(failed) };
        Ok(fmi2Status_fmi2OK)
    })
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetStringStatus(c: fmi2Component, _s: fmi2StatusKind, _value: *mut fmi2String) -> fmi2Status {
    unsupported(c, "fmi2GetStringStatus")
}
