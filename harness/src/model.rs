//! Loading the gantry MJCF, resolving names to indices once, and reading the ground truth.
//!
//! Each axis is a slide joint of effective mass `M` (MuJoCo's `dof_M0`: the diagonal of the
//! mass matrix at `qpos0`, i.e. every body the joint moves, plus armature), with
//! `damping`, `frictionloss` and a motor of `gear` (force = gear·ctrl). Dividing by M:
//!
//! ```text
//! B = damping/M   (1/s),    A = frictionloss/M   (m/s²),    E = gear·gain/M   (m/s²/V)
//! θ = [B, A, E·m_r, E·m_r·b_r, E·m_l, E·m_l·b_l]     (the dead-zone's slopes carry E, eq. (37))
//! ```
//!
//! This is the suite's ground truth: read from the compiled model, never typed in. The
//! load variants of later scenarios change `M` and so the truth, computed the same way.
//!
//! Every model comes through [`compile`] (a file, or a variant of it by MjSpec editing) and
//! [`Gantry::configure`] (timestep, autoreset off, names resolved), which also installs the
//! handler that routes MuJoCo's messages to stderr before the first model exists.
use std::path::{Path, PathBuf};
use std::sync::{Arc, Once};

use mujoco_rs::mujoco_c::{mjtBias, mjtDisableBit, mjtDyn, mjtGain, mjtJoint, mjtTrn};
use mujoco_rs::prelude::*;
use rust_ctrl::DeadZone;

use crate::error::{HarnessError, LoadError, SettingError};
use crate::mjcf;
use crate::variant::Variant;

static LOG_HANDLER: Once = Once::new();

/// Leaves MuJoCo's message handlers as they are (they are process-wide): for a program in
/// which another user of the same MuJoCo library has its own, such as the official `mujoco`
/// Python package, which turns MuJoCo's errors into Python exceptions. Call it before the
/// first model is loaded.
pub fn leave_mujoco_logging_alone() {
    LOG_HANDLER.call_once(|| {});
}

/// Routes MuJoCo's messages to the `log` facade, target `mujoco` (instead of stdout and a
/// MUJOCO_LOG.TXT file in the working directory), where the program's logger shows them;
/// the library prints nothing itself. Installed once, before the first model is loaded
/// (unless [`leave_mujoco_logging_alone`] came first).
fn install_mujoco_log_handler() {
    let once = &LOG_HANDLER;
    fn handler(msg: &MjLogMessage) {
        // Warnings and errors only: MuJoCo 3.17 also logs compile timings at INFO level.
        if (msg.level() as u32) >= (mujoco_rs::mujoco_c::mjtLogLevel::mjLOG_WARNING as u32) {
            log::warn!(target: "mujoco", "{:?}: {}", msg.level(), msg.body().unwrap_or(""));
        }
    }
    once.call_once(|| {
        // SAFETY: called once, before any model exists, so no other thread uses MuJoCo yet
        // (every model of the harness comes through `compile` or `from_xml_str`, which call
        // this first).
        #[allow(unsafe_code)]
        unsafe {
            set_log_handler(handler)
        };
    });
}

/// Names of one axis in the MJCF.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AxisNames {
    pub joint: String,
    pub actuator: String,
}

impl AxisNames {
    pub fn x() -> Self {
        Self {
            joint: mjcf::X_JOINT.into(),
            actuator: mjcf::X_MOTOR.into(),
        }
    }
    pub fn y() -> Self {
        Self {
            joint: mjcf::Y_JOINT.into(),
            actuator: mjcf::Y_MOTOR.into(),
        }
    }
}

/// Indices of one axis, resolved once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisIndex {
    pub qpos: usize,
    pub dof: usize,
    pub actuator: usize,
    /// Joint range (m), if limited.
    pub range: Option<[f64; 2]>,
}

/// The physical parameters of one axis, from the compiled model.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AxisTruth {
    /// Effective mass M (kg).
    pub mass: f64,
    /// B = damping/M (1/s).
    pub b: f64,
    /// A = frictionloss/M (m/s²).
    pub a: f64,
    /// E = gear·gain/M (m/s²/V).
    pub e: f64,
}

impl AxisTruth {
    /// The paper's θ for a dead-zone `dz` (in volts, without E) in front of this axis.
    pub fn theta(&self, dz: &DeadZone) -> [f64; 6] {
        let p = dz.scaled(self.e).products();
        [self.b, self.a, p[0], p[1], p[2], p[3]]
    }

    /// The lumped θ = [B, A, E, f_N = 0] of C1/C2/C4.
    pub fn theta_lumped(&self) -> [f64; 4] {
        [self.b, self.a, self.e, 0.0]
    }
}

/// A compiled gantry model, configured for a control period and substep count.
#[derive(Debug)]
pub struct Gantry {
    pub path: PathBuf,
    pub model: Arc<MjModel>,
    pub y: AxisIndex,
    pub x: AxisIndex,
    pub truth_y: AxisTruth,
    pub truth_x: AxisTruth,
    /// Physics substeps per control period; timestep = Ts/substeps.
    pub substeps: usize,
    /// The tool-point site (`tool`), if the model has one.
    pub tool_site: Option<usize>,
}

/// How many physics steps a control period gets: given directly, or from a timestep that
/// must divide Ts exactly, or from the model's own timestep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Substeps {
    Count(usize),
    Timestep(f64),
    FromModel,
}

impl Substeps {
    /// The substep count for a control period `ts` (s, > 0) and a model timestep `model_dt`.
    pub fn resolve(self, ts: f64, model_dt: f64) -> Result<usize, SettingError> {
        debug_assert!(ts.is_finite() && ts > 0.0, "control.ts is checked with the scenario");
        let from_dt = |dt: f64, key: &str| -> Result<usize, SettingError> {
            if !(dt.is_finite() && dt > 0.0) {
                return Err(SettingError::new(key, dt, "must be a positive timestep (s)"));
            }
            let n = (ts / dt).round();
            if n < 1.0 || ((n * dt - ts) / ts).abs() > 1e-9 {
                return Err(SettingError::new(
                    key,
                    dt,
                    format!(
                        "the physics timestep must divide the control period Ts = {ts} s exactly (Ts/dt = {})",
                        ts / dt
                    ),
                ));
            }
            Ok(n as usize)
        };
        match self {
            Substeps::Count(0) => Err(SettingError::new("physics.substeps", 0usize, "must be at least 1")),
            Substeps::Count(n) if n > 10_000 => Err(SettingError::new("physics.substeps", n, "at most 10000")),
            Substeps::Count(n) => Ok(n),
            Substeps::Timestep(dt) => from_dt(dt, "physics.timestep"),
            Substeps::FromModel => from_dt(model_dt, "the model's <option timestep>"),
        }
    }
}

/// Compiles the model file at `path`, as it is or as the variant `v` of it (see
/// [`crate::variant`]): MuJoCo's own errors, and the elements a variant needs, name the file.
pub fn compile(path: &Path, v: &Variant) -> Result<MjModel, HarnessError> {
    install_mujoco_log_handler();
    let err = |err: LoadError| HarnessError::ModelLoad {
        path: path.to_path_buf(),
        err,
    };
    if !path.is_file() {
        return Err(err(LoadError::NoSuchFile));
    }
    if v.is_none() {
        // MuJoCo's loader reads the file itself; check readability first for a clear message.
        std::fs::File::open(path).map_err(|e| err(LoadError::Unreadable(e)))?;
        MjModel::from_xml(path).map_err(|e| err(LoadError::Mujoco(e)))
    } else {
        crate::variant::edit(path, v).map_err(err)
    }
}

fn resolve(model: &MjModel, path: &Path, names: &AxisNames) -> Result<AxisIndex, HarnessError> {
    let missing_joint = || HarnessError::MissingJoint {
        path: path.into(),
        name: names.joint.clone(),
    };
    if names.joint.contains('\0') {
        return Err(missing_joint());
    }
    let j = model
        .name_to_id(MjtObjBase::mjOBJ_JOINT, &names.joint)
        .ok_or_else(missing_joint)?;
    if model.jnt_type()[j] != mjtJoint::mjJNT_SLIDE {
        return Err(HarnessError::NotSlide {
            path: path.into(),
            name: names.joint.clone(),
        });
    }
    let missing_act = || HarnessError::MissingActuator {
        path: path.into(),
        name: names.actuator.clone(),
    };
    if names.actuator.contains('\0') {
        return Err(missing_act());
    }
    let a = model
        .name_to_id(MjtObjBase::mjOBJ_ACTUATOR, &names.actuator)
        .ok_or_else(missing_act)?;
    if model.actuator_trntype()[a] != mjtTrn::mjTRN_JOINT || model.actuator_trnid()[a][0] as usize != j {
        return Err(HarnessError::ActuatorTransmission {
            path: path.into(),
            name: names.actuator.clone(),
            joint: names.joint.clone(),
        });
    }
    if model.actuator_gaintype()[a] != mjtGain::mjGAIN_FIXED
        || model.actuator_biastype()[a] != mjtBias::mjBIAS_NONE
        || model.actuator_dyntype()[a] != mjtDyn::mjDYN_NONE
    {
        return Err(HarnessError::NotMotor {
            path: path.into(),
            name: names.actuator.clone(),
        });
    }
    let range = model.jnt_limited()[j].then(|| model.jnt_range()[j]);
    Ok(AxisIndex {
        qpos: model.jnt_qposadr()[j] as usize,
        dof: model.jnt_dofadr()[j] as usize,
        actuator: a,
        range,
    })
}

fn truth(model: &MjModel, path: &Path, names: &AxisNames, ix: &AxisIndex) -> Result<AxisTruth, HarnessError> {
    let bad = |what, value: f64, must| HarnessError::BadJointParameter {
        path: path.into(),
        name: names.joint.clone(),
        what,
        value,
        must,
    };
    let mass = model.dof_m0()[ix.dof];
    if !(mass.is_finite() && mass > 1e-9) {
        return Err(bad("effective mass", mass, "> 0 kg"));
    }
    let damping = model.dof_damping()[ix.dof];
    let friction = model.dof_frictionloss()[ix.dof];
    let gear = model.actuator_gear()[ix.actuator][0] * model.actuator_gainprm()[ix.actuator][0];
    if !(damping.is_finite() && damping >= 0.0) {
        return Err(bad("damping", damping, ">= 0"));
    }
    if !(friction.is_finite() && friction >= 0.0) {
        return Err(bad("frictionloss", friction, ">= 0"));
    }
    if !(gear.is_finite() && gear > 0.0) {
        return Err(bad("actuator gear", gear, "> 0"));
    }
    Ok(AxisTruth {
        mass,
        b: damping / mass,
        a: friction / mass,
        e: gear / mass,
    })
}

impl Gantry {
    /// Loads `path` for a control period `ts` (s) and `substeps` (see [`Gantry::configure`]).
    pub fn load(path: &Path, ts: f64, substeps: Substeps) -> Result<Self, HarnessError> {
        Self::load_variant(path, &Variant::default(), ts, substeps)
    }

    /// The variant `v` of the model at `path` (payloads, cross-axis mechanisms, a resonant
    /// mount: see [`crate::variant`]), built by model editing; the plain file when `v`
    /// changes nothing.
    pub fn load_variant(path: &Path, v: &Variant, ts: f64, substeps: Substeps) -> Result<Self, HarnessError> {
        Self::from_model(compile(path, v)?, path, ts, substeps)
    }

    /// As [`Gantry::load`], from MJCF text (labelled `label` in errors).
    pub fn from_xml_str(text: &str, label: &Path, ts: f64, substeps: Substeps) -> Result<Self, HarnessError> {
        install_mujoco_log_handler();
        let model = MjModel::from_xml_string(text).map_err(|e| HarnessError::ModelLoad {
            path: label.to_path_buf(),
            err: LoadError::Mujoco(e),
        })?;
        Self::from_model(model, label, ts, substeps)
    }

    /// A compiled model for `ts` and `substeps` (their errors as [`HarnessError::Setting`]).
    pub fn from_model(model: MjModel, path: &Path, ts: f64, substeps: Substeps) -> Result<Self, HarnessError> {
        let n = substeps.resolve(ts, model.opt().timestep)?;
        Self::configure(model, path, ts, n)
    }

    /// Configures a compiled model (`path` labels errors): the timestep `ts/substeps`,
    /// MuJoCo's automatic reset disabled (a diverging run must stop with an error, not
    /// restart silently), the X and Y axes resolved and their ground truth read.
    pub fn configure(mut model: MjModel, path: &Path, ts: f64, substeps: usize) -> Result<Self, HarnessError> {
        debug_assert!(substeps >= 1 && ts.is_finite() && ts > 0.0);
        {
            let opt = model.opt_mut();
            opt.timestep = ts / substeps as f64;
            opt.disableflags |= mjtDisableBit::mjDSBL_AUTORESET as i32;
        }
        let (yn, xn) = (AxisNames::y(), AxisNames::x());
        let y = resolve(&model, path, &yn)?;
        let x = resolve(&model, path, &xn)?;
        let truth_y = truth(&model, path, &yn, &y)?;
        let truth_x = truth(&model, path, &xn, &x)?;
        let tool_site = model.name_to_id(MjtObjBase::mjOBJ_SITE, mjcf::TOOL_SITE);
        Ok(Self {
            path: path.to_path_buf(),
            model: Arc::new(model),
            y,
            x,
            truth_y,
            truth_x,
            substeps,
            tool_site,
        })
    }

    /// Physics timestep (s).
    pub fn timestep(&self) -> f64 {
        self.model.opt().timestep
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn ground_truth_of_the_default_model_is_eq_37() {
        let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/gantry.xml");
        let g = Gantry::load(&model, 2e-4, Substeps::FromModel).unwrap();
        let th = g.truth_y.theta(&DeadZone::EXP1);
        let want = [0.8, 0.23, 1.395, 1.674, 1.55, -1.55];
        for i in 0..6 {
            assert_relative_eq!(th[i], want[i], max_relative = 1e-12);
        }
        assert_eq!(g.substeps, 1);
        assert_relative_eq!(g.truth_y.mass, 20.0, max_relative = 1e-12);
    }

    #[test]
    fn substeps_must_divide_ts() {
        assert_eq!(Substeps::Count(4).resolve(2e-4, 2e-4).unwrap(), 4);
        assert_eq!(Substeps::Timestep(5e-5).resolve(2e-4, 2e-4).unwrap(), 4);
        let e = Substeps::Timestep(3e-5).resolve(2e-4, 2e-4).unwrap_err();
        assert!(
            e.to_string().contains("physics.timestep") && e.to_string().contains("divide"),
            "{e}"
        );
        let e = Substeps::FromModel.resolve(2e-4, 1.5e-4).unwrap_err();
        assert!(e.to_string().contains("timestep"), "{e}");
        assert!(Substeps::Count(0).resolve(2e-4, 2e-4).is_err());
    }
}
