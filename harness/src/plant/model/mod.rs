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
use crate::error::Warning;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Once};

use mujoco_rs::mujoco_c::mjtDisableBit;
use mujoco_rs::prelude::*;

use crate::error::{HarnessError, LoadError, SettingError};
use crate::plant::mjcf;
use crate::plant::variant::Variant;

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

mod joints;
mod resolve;
mod truth;

pub use crate::plant::mjcf::{AxisNames, PlantMap};
pub use joints::{OtherJoint, Relation, other_joints};
use resolve::resolve;
pub use truth::AxisTruth;
use truth::truth;

/// Indices of one axis, resolved once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisIndex {
    /// The joint's index in `qpos`.
    pub qpos: usize,
    /// Its dof's index (`qvel`, `qfrc_applied`).
    pub dof: usize,
    /// Its motor's index in `ctrl`.
    pub actuator: usize,
    /// Joint range (m), if limited.
    pub range: Option<[f64; 2]>,
    /// The voltages the actuator passes: its `ctrlrange`, and its `forcerange` and the
    /// joint's `actuatorfrcrange` divided by the gear (MuJoCo clips to the narrowest); none
    /// where nothing clips. A run counts the ticks whose command lies outside.
    pub ctrl_limit: Option<[f64; 2]>,
}

/// A compiled gantry model, configured for a control period and substep count.
#[derive(Debug)]
pub struct Gantry {
    /// The model file.
    pub path: PathBuf,
    /// The compiled model, configured (timestep, autoreset off).
    pub model: Arc<MjModel>,
    /// The names it was resolved by (X filled in where the model has one).
    pub plant: PlantMap,
    /// The Y axis, behind the dead-zone.
    pub y: AxisIndex,
    /// The X axis, if the model has one (a single-axis stage has none).
    pub x: Option<AxisIndex>,
    /// Y's truth at t = 0.
    pub truth_y: AxisTruth,
    /// X's truth, if the model has an X axis.
    pub truth_x: Option<AxisTruth>,
    /// Physics substeps per control period; timestep = Ts/substeps.
    pub substeps: usize,
    /// The tool-point site (`plant.tool_site`), if the model has one.
    pub tool_site: Option<usize>,
    /// What the model does that a user should know about and that does not stop a run
    /// (an actuator that clips, for example), each naming the element.
    pub warnings: Vec<Warning>,
    /// The plant changing mid-run (a payload picked up or put down), in time order; empty:
    /// `model` throughout. See [`PlantChange`].
    pub changes: Vec<PlantChange>,
    /// The joints no axis drives, and how each relates to Y (see [`OtherJoint`]).
    pub other_joints: Vec<OtherJoint>,
}

/// The model a run switches to at time `at` (s): the same layout as the gantry's own (a
/// payload that does not ride keeps its body with no mass), so the loop swaps it into its
/// `MjData` (`MjData::swap_model`) between two control ticks and the state carries on.
/// Its truth is what the estimates must re-converge to.
#[derive(Clone, Debug)]
pub struct PlantChange {
    /// When (s).
    pub at: f64,
    /// The model from then on.
    pub model: Arc<MjModel>,
    /// Y's truth from then on.
    pub truth_y: AxisTruth,
    /// X's truth from then on.
    pub truth_x: Option<AxisTruth>,
}

/// How many physics steps a control period gets: given directly, or from a timestep that
/// must divide Ts exactly, or from the model's own timestep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Substeps {
    /// This many physics steps.
    Count(usize),
    /// Physics steps of this timestep (s), which must divide Ts.
    Timestep(f64),
    /// The model's own `<option timestep>`, which must divide Ts.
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
            Substeps::FromModel => from_dt(model_dt, "the model's <option timestep>").map_err(|e| {
                let fit = (ts / model_dt).round().max(1.0);
                SettingError::new(
                    "physics.timestep (not given, so the model's <option timestep>)",
                    model_dt,
                    format!(
                        "{}; set [physics] timestep = {} (or substeps = {fit}) in the scenario, or pass --timestep / --substeps",
                        e.why.must(),
                        crate::error::sig(ts / fit)
                    ),
                )
            }),
        }
    }
}

/// Compiles the model file at `path`, as it is or as the variant `v` of it (see
/// [`crate::plant::variant`]): MuJoCo's own errors, and the elements a variant needs, name the file.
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
        MjModel::from_xml(path).map_err(|e| err(LoadError::Mujoco(whole_message(path, e))))
    } else {
        crate::plant::variant::edit(path, v).map_err(err)
    }
}

/// MuJoCo's load error whole: mujoco-rs reads it into a buffer of 100 bytes, which cuts a
/// long message (and its end is often the fix: "set integrator='discrete'"). The file is
/// loaded once more, into a buffer of 4 kB, only when loading has already failed.
fn whole_message(path: &Path, e: mujoco_rs::error::MjModelError) -> mujoco_rs::error::MjModelError {
    use std::ffi::{CStr, CString};
    let mujoco_rs::error::MjModelError::LoadFailed(short) = &e else {
        return e;
    };
    let Some(c_path) = path.to_str().and_then(|p| CString::new(p).ok()) else {
        return e;
    };
    let mut buf = vec![0 as std::ffi::c_char; 4096];
    // SAFETY: the path is a NUL-terminated string, the buffer is writable for its length,
    // which MuJoCo is told and NUL-terminates within; a model that loads after all is freed.
    #[allow(unsafe_code)]
    let whole = unsafe {
        let m = mujoco_rs::mujoco_c::mj_loadXML(c_path.as_ptr(), std::ptr::null(), buf.as_mut_ptr(), buf.len() as i32);
        if !m.is_null() {
            mujoco_rs::mujoco_c::mj_deleteModel(m);
        }
        CStr::from_ptr(buf.as_ptr()).to_string_lossy().into_owned()
    };
    let mut whole = if whole.len() > short.len() {
        whole
    } else {
        short.clone()
    };
    whole.truncate(whole.trim_end().len());
    if whole.contains("plugin") && whole.contains("not found") {
        whole.push_str(
            "\n(the harness loads none of MuJoCo's engine plugins: drive the axis with a <motor> on its joint instead of the plugin's actuator)",
        );
    }
    mujoco_rs::error::MjModelError::LoadFailed(whole)
}

/// The carriages of a model: the bodies that hold Y's and X's joints, where payloads ride.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Carriages {
    /// The body holding Y's joint.
    pub y: String,
    /// The body holding X's joint, if the model has an X axis.
    pub x: Option<String>,
}

impl Default for Carriages {
    /// `models/gantry.xml`'s.
    fn default() -> Self {
        Self {
            y: mjcf::Y_CARRIAGE.into(),
            x: Some(mjcf::X_CARRIAGE.into()),
        }
    }
}

/// The carriages of the model file at `path` under the names of `plant`, read from the
/// plain compiled file; a missing joint is named as in [`Gantry::configure`].
pub fn carriages(path: &Path, plant: &PlantMap) -> Result<Carriages, HarnessError> {
    let model = compile(path, &Variant::default())?;
    let body_of = |joint: &str| -> Result<String, HarnessError> {
        let j = (!joint.contains('\0'))
            .then(|| model.name_to_id(MjtObjBase::mjOBJ_JOINT, joint))
            .flatten()
            .ok_or_else(|| HarnessError::MissingJoint {
                path: path.into(),
                name: joint.into(),
            })?;
        let b = model.jnt_bodyid()[j] as usize;
        Ok(model
            .id_to_name(MjtObjBase::mjOBJ_BODY, b)
            .map_or_else(|| format!("#{b}"), String::from))
    };
    Ok(Carriages {
        y: body_of(&plant.y.joint)?,
        x: plant.x_in(&model).map(|x| body_of(&x.joint)).transpose()?,
    })
}

impl Gantry {
    /// Takes the Y joint's dry friction out of MuJoCo (its `frictionloss` set to 0) for an
    /// effect that applies it in another shape ([`crate::plant::effects::Friction`]); the truth keeps
    /// A = frictionloss/M as read before.
    pub fn take_friction(&mut self) {
        let dof = self.y.dof;
        let without = |m: &Arc<MjModel>| {
            let mut model = (**m).clone();
            model.dof_frictionloss_mut()[dof] = 0.0;
            Arc::new(model)
        };
        self.model = without(&self.model);
        for c in &mut self.changes {
            c.model = without(&c.model);
        }
    }

    /// The time constant (s) of the driven axes' dry-friction constraint (`dof_solref`, with
    /// damping ratio 1), for every plant of the run: MuJoCo's frictionloss is a soft
    /// constraint, and with its default (20 ms) a carriage creeps below breakaway and the
    /// friction acts as a velocity-like force at low speed, not as the Coulomb level A that
    /// the truth reads from `frictionloss`. `models/gantry.xml` sets 0.4 ms in the MJCF.
    pub fn stiffen_friction(&mut self, timeconst: f64) {
        let dofs: Vec<usize> = std::iter::once(self.y.dof).chain(self.x.map(|x| x.dof)).collect();
        let stiff = |m: &Arc<MjModel>| {
            let mut model = (**m).clone();
            for &d in &dofs {
                model.dof_solref_mut()[d] = [timeconst, 1.0];
            }
            Arc::new(model)
        };
        self.model = stiff(&self.model);
        for c in &mut self.changes {
            c.model = stiff(&c.model);
        }
    }

    /// The time constant (s) of Y's dry-friction constraint, where the model has one
    /// (`dof_solref[0]` of Y's dof; none for a direct stiffness, a negative value).
    pub fn friction_timeconst(&self) -> Option<f64> {
        let tc = self.model.dof_solref()[self.y.dof][0];
        (tc > 0.0).then_some(tc)
    }

    /// The model's bodies by id (`body<i>` where unnamed; 0 is the world) and the tool site's
    /// name if the model has it: the frames of a log's `/tf`.
    pub fn frame_names(&self) -> (Vec<String>, Option<String>) {
        let m = &self.model;
        let bodies = (0..m.ffi().nbody as usize)
            .map(|b| {
                m.id_to_name(MjtObjBase::mjOBJ_BODY, b)
                    .map_or_else(|| format!("body{b}"), String::from)
            })
            .collect();
        (bodies, self.tool_site.map(|_| self.plant.tool_site.clone()))
    }

    /// Loads `path` for a control period `ts` (s) and `substeps` (see [`Gantry::configure`]).
    pub fn load(path: &Path, ts: f64, substeps: Substeps) -> Result<Self, HarnessError> {
        Self::load_variant(path, &Variant::default(), ts, substeps)
    }

    /// The variant `v` of the model at `path` (payloads, cross-axis mechanisms, a resonant
    /// mount: see [`crate::plant::variant`]), built by model editing; the plain file when `v`
    /// changes nothing.
    pub fn load_variant(path: &Path, v: &Variant, ts: f64, substeps: Substeps) -> Result<Self, HarnessError> {
        let model = compile(path, v)?;
        let n = substeps.resolve(ts, model.opt().timestep)?;
        Self::configure(model, path, ts, n, &v.plant)
    }

    /// As [`Gantry::load`], from MJCF text (labelled `label` in errors).
    pub fn from_xml_str(text: &str, label: &Path, ts: f64, substeps: Substeps) -> Result<Self, HarnessError> {
        install_mujoco_log_handler();
        let model = MjModel::from_xml_string(text).map_err(|e| HarnessError::ModelLoad {
            path: label.to_path_buf(),
            err: LoadError::Mujoco(e),
        })?;
        let n = substeps.resolve(ts, model.opt().timestep)?;
        Self::configure(model, label, ts, n, &PlantMap::default())
    }

    /// Configures a compiled model (`path` labels errors): the timestep `ts/substeps`,
    /// MuJoCo's automatic reset disabled (a diverging run must stop with an error, not
    /// restart silently), the axes of `plant` resolved and their ground truth read.
    pub fn configure(
        mut model: MjModel,
        path: &Path,
        ts: f64,
        substeps: usize,
        plant: &PlantMap,
    ) -> Result<Self, HarnessError> {
        debug_assert!(substeps >= 1 && ts.is_finite() && ts > 0.0);
        {
            let opt = model.opt_mut();
            opt.timestep = ts / substeps as f64;
            opt.disableflags |= mjtDisableBit::mjDSBL_AUTORESET as i32;
        }
        let mut warnings = vec![];
        let y = resolve(&model, path, &plant.y, &mut warnings)?;
        let truth_y = truth(&model, path, &plant.y, &y)?;
        let xn = plant.x_in(&model);
        let (x, truth_x) = match &xn {
            Some(xn) => {
                if xn.joint == plant.y.joint {
                    return Err(HarnessError::AxisRule {
                        path: path.into(),
                        element: format!("joint '{}'", xn.joint),
                        rule: "is named for both axes, X and Y".into(),
                    });
                }
                let x = resolve(&model, path, xn, &mut warnings)?;
                (Some(x), Some(truth(&model, path, xn, &x)?))
            }
            None => (None, None),
        };
        let tool_site = model.name_to_id(MjtObjBase::mjOBJ_SITE, &plant.tool_site);
        let joint_of = |ix: &AxisIndex| model.dof_jntid()[ix.dof] as usize;
        let driven: Vec<usize> = std::iter::once(joint_of(&y)).chain(x.as_ref().map(joint_of)).collect();
        let others = other_joints(&model, &driven, y.dof);
        warnings.extend(others.iter().map(|o| Warning::model(o.describe(path, &plant.y.joint))));
        let resolved = PlantMap { x: xn, ..plant.clone() };
        Ok(Self {
            path: path.to_path_buf(),
            model: Arc::new(model),
            plant: resolved,
            y,
            x,
            truth_y,
            truth_x,
            substeps,
            tool_site,
            warnings,
            changes: vec![],
            other_joints: others,
        })
    }

    /// Y's truth at the end of a run (after the last [`PlantChange`]): what the estimates
    /// are checked against.
    pub fn final_truth_y(&self) -> AxisTruth {
        self.changes.last().map_or(self.truth_y, |c| c.truth_y)
    }

    /// X's truth at the end of a run.
    pub fn final_truth_x(&self) -> Option<AxisTruth> {
        self.changes.last().map_or(self.truth_x, |c| c.truth_x)
    }

    /// Appends the plant of `other` (the same model file's variant, configured alike) as
    /// the change at `at`. Its layout must equal this gantry's, which MuJoCo checks.
    pub fn push_change(&mut self, at: f64, other: Gantry) -> Result<(), HarnessError> {
        if !self.model.is_compatible_with_model(&other.model) {
            return Err(HarnessError::AxisRule {
                path: self.path.clone(),
                element: format!("the plant at t = {at} s"),
                rule: "does not have the layout of the plant at the start (MuJoCo cannot swap it in)".into(),
            });
        }
        self.changes.push(PlantChange {
            at,
            model: other.model,
            truth_y: other.truth_y,
            truth_x: other.truth_x,
        });
        Ok(())
    }

    /// Physics timestep (s).
    pub fn timestep(&self) -> f64 {
        self.model.opt().timestep
    }

    /// The X axis, or the error of a setting `key` that needs one.
    pub fn x_or(&self, key: &str) -> Result<(AxisIndex, AxisTruth), SettingError> {
        match (self.x, self.truth_x) {
            (Some(x), Some(t)) => Ok((x, t)),
            _ => Err(SettingError::new(
                key,
                "a two-axis setting",
                format!(
                    "needs an X axis, and {} has none (no joint 'x'; name one in [plant] x = {{ joint = \"...\", actuator = \"...\" }})",
                    self.path.display()
                ),
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use rust_ctrl::DeadZone;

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
