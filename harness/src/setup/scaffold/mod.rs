//! `init`: a scenario and a spec for a model of one's own, from what the model says, that
//! run as they are.
//!
//! The model is introspected ([`candidates`]): every slide joint driven by one plain motor
//! with a positive gear and no spring is an axis the harness can drive; every other slide is
//! named with why not and the fix ([`Refusal`]). The chosen axes are resolved like any
//! scenario's ([`Gantry::configure`]), and their truth θ for the dead-zone is read from the
//! compiled model (and from the variant with the largest payload, when a payload range is
//! given). A joint nobody drives that rides on or carries the axis stops `init` (the plant
//! (1) is one rigid mass), naming it and `--lock`, which welds it. The scenario then gets:
//!
//! - **the physics step, the friction's stiffness, the dead-zone, the tool site and the
//!   payload body** from the stage ([`stage`]): a step that divides Ts, a dry-friction
//!   constraint as stiff as MuJoCo allows where the model's is soft, (36)'s break points in
//!   proportion to the actuator's command range;
//! - for C3, C2 and C1, **Ω** from the truths over the payload range, widened by [`MARGIN`]
//!   on each side (the paper's (38) holds its truth (37) with 12–45 % of margin), the signs
//!   Assumption 2 needs (`m_r·b_r > 0`, `m_l·b_l < 0`) kept; **θ(0)** off the truth as the
//!   paper's θ_N is off (37): the ratios [`NOMINAL_RATIOS`] (1, 1, 1.147, 1.075, 1.161,
//!   0.903), taken at the payload range's middle, so the scenario tests learning, not a
//!   lucky start (C1 and C2 start from the identified `[B, A, E, f_N]` of the unloaded axis,
//!   as the paper's do, and C2's fixed inverse is θ(0)'s dead-zone); **H** the bound of
//!   Lemma 2 for that Ω and dead-zone ([`Lemma2`](crate::measure::truth::Lemma2)), plus 5 %;
//!   the paper's gains (λ = k_s = 200, γ = 1000, d_cM = 2) and Γ(0), left at the defaults;
//! - **the reference and the start** ([`mod@reference`]): (35) as it is where it fits and
//!   excites C3, else its shape scaled into the travel and sped up until C3 can update on a
//!   quarter of the ticks within what the actuator delivers; the carriage starts at rest
//!   where the reference starts.
//!
//! The spec asks for the paper's findings on that scenario: C3's estimates within 3 % of
//! the truth (those the reference can identify), inside Ω, the ordering C3 < C2 < C1 in
//! ‖e‖₂, Lemma 2, and C3 learning on at least [`crate::measure::metrics::LEARNING_FLOOR`] of the
//! ticks.
use std::path::{Path, PathBuf};

use mujoco_rs::prelude::*;
use rust_ctrl::DeadZone;

mod candidates;
mod design;
pub mod reference;
pub mod stage;
mod write;
pub(crate) use write::relative;

pub use candidates::{Candidate, Refusal, candidates};
use design::Design;

use crate::error::HarnessError;
use crate::plant::model::{self, AxisNames, AxisTruth, Gantry, OtherJoint, PlantMap};
use crate::plant::variant::{PayloadSpec, Variant};

/// Ω's margin on each side of the truths' range, as a fraction of each truth's magnitude.
pub const MARGIN: f64 = 0.25;

/// θ(0)/θ of the paper: θ_N = [0.8, 0.23, 1.6, 1.8, 1.8, −1.4] against (37).
pub const NOMINAL_RATIOS: [f64; 6] = [1.0, 1.0, 1.6 / 1.395, 1.8 / 1.674, 1.8 / 1.55, 1.4 / 1.55];

/// What `init` was asked for.
#[derive(Clone, Debug)]
pub struct Request {
    /// The model file.
    pub model: PathBuf,
    /// Y's joint and motor (none: the only candidate, or the joint `y`).
    pub y: Option<AxisNames>,
    /// X's (none: `x` if the model has it, as a scenario's default).
    pub x: Option<AxisNames>,
    /// The dead-zone the scenario simulates (volts, E not folded in); none: (36), its break
    /// points in proportion to the actuator's command range ([`stage::scaled_dead_zone`]).
    pub dead_zone: Option<DeadZone>,
    /// Joints nobody drives to weld where qpos0 puts them (the scenario's `plant.lock`).
    pub lock: Vec<String>,
    /// The largest payload (kg) on Y's carriage that Ω must hold (0: the model as it is).
    pub payload_max: f64,
    /// The scenario's name (file names).
    pub name: String,
    /// Where the scenario will be written (its `model` path is relative to it).
    pub out_dir: PathBuf,
}

/// A scenario and a spec that run as they are, with a line of explanation per value.
#[derive(Clone, Debug)]
pub struct Scaffold {
    /// The scenario file's text.
    pub scenario: String,
    /// The spec file's text.
    pub spec: String,
    /// A line per value, saying where it comes from.
    pub explanation: Vec<String>,
    /// The truth of the unloaded axis.
    pub truth: AxisTruth,
    /// The truth θ of the unloaded axis for the dead-zone.
    pub theta: [f64; 6],
    /// The axes `init` can drive.
    pub candidates: Vec<Candidate>,
    /// The joints it cannot drive, each with why.
    pub refusals: Vec<Refusal>,
    /// The joints nobody drives (after `lock`), each with how it relates to Y.
    pub other_joints: Vec<OtherJoint>,
}

/// The scaffold for `req` (errors name the model and element, or the option): the axes
/// chosen, the stage's facts, the truth over the payload range, the numbers of the module
/// comment (`Design`, [`reference::fit`]), and the texts.
pub fn scaffold(req: &Request) -> Result<Scaffold, HarnessError> {
    let path = &req.model;
    let locked = PlantMap {
        lock: req.lock.clone(),
        ..PlantMap::default()
    };
    let plain = model::compile(
        path,
        &Variant {
            plant: locked,
            ..Variant::default()
        },
    )?;
    let (cands, not) = candidates(&plain);
    let y = choose_y(req, &cands, &not)?;
    let plant = plant_map(&plain, path, y, req.x.clone(), &req.lock)?;
    let ts = rust_ctrl::TS_PAPER;
    let model_dt = plain.opt().timestep;
    let step = stage::physics_step(ts, model_dt);
    let n = match step {
        Some(h) => (ts / h).round() as usize,
        None => model::Substeps::FromModel
            .resolve(ts, plain.opt().timestep)
            .unwrap_or(1),
    };
    let qpos0 = plain.qpos0().to_vec();
    // The plain model read above is the one configured: compiled once.
    let g0 = Gantry::configure(plain, path, ts, n, &plant)?;
    refuse_coupled(&g0, path)?;
    let truth_at = |kg: f64| truth_with_payload(&g0, path, &plant, ts, n, kg);
    let (t0, t1, mid) = (g0.truth_y, truth_at(req.payload_max)?, truth_at(req.payload_max / 2.0)?);
    let scaled = if req.dead_zone.is_none() {
        stage::scaled_dead_zone(g0.y.ctrl_limit)
    } else {
        None
    };
    let dz = req.dead_zone.or(scaled).unwrap_or(DeadZone::EXP1);
    let mut design = Design::new(&dz, &t0, &t1, &mid);
    let fitted = reference::fit(g0.y.range, &t0, &dz, design.h, g0.y.ctrl_limit, ts, write::DURATION);
    let period = 10.0 / fitted.speed;
    let [b_ok, a_ok] = reference::identifiable(&fitted.trajectory, &t0, period, ts);
    design.widen([!b_ok, !a_ok], reference::room(&fitted.trajectory, &t0, period, ts));
    let h = ts / n as f64;
    let stage = write::Stage {
        step,
        friction_timeconst: stage::friction_timeconst(g0.friction_timeconst(), h, t0.a * t0.mass),
        scaled_dead_zone: scaled,
        start: ((fitted.start - qpos0[g0.y.qpos]).abs() > 1e-12).then_some(fitted.start),
        model_dt,
    };
    let w = write::Texts {
        req,
        plant: &plant,
        gantry: &g0,
        design: &design,
        dead_zone: dz,
        reference: &fitted,
        stage: &stage,
        t0: &t0,
        t1: &t1,
    };
    Ok(Scaffold {
        scenario: w.scenario(),
        spec: w.spec(),
        explanation: w.explanation(),
        truth: t0,
        theta: t0.theta(&dz),
        candidates: cands,
        refusals: not,
        other_joints: g0.other_joints.clone(),
    })
}

/// Refuses a model in which a joint nobody drives rides on or carries Y: the plant (1) is
/// one rigid mass, so the truth would hold only while that joint kept still. `--lock`
/// welds it.
fn refuse_coupled(g: &Gantry, path: &Path) -> Result<(), HarnessError> {
    let coupled: Vec<&OtherJoint> = g.other_joints.iter().filter(|o| o.couples()).collect();
    if coupled.is_empty() {
        return Ok(());
    }
    let list: Vec<String> = coupled
        .iter()
        .map(|o| {
            format!(
                "'{}' ({}, body '{}', {})",
                o.name,
                o.kind,
                o.body,
                match o.relation {
                    model::Relation::RidesOn => "rides on the axis",
                    _ => "carries the axis",
                }
            )
        })
        .collect();
    let locks: Vec<String> = coupled.iter().map(|o| format!("--lock {}", o.name)).collect();
    Err(HarnessError::AxisRule {
        path: path.to_path_buf(),
        element: format!("axis '{}'", g.plant.y.joint),
        rule: format!(
            "moves with joints nobody drives: {}. The plant (1) is one rigid mass, whose truth (MuJoCo's dof_M0 at qpos0) holds only while they keep still; weld them where qpos0 puts them with {} (the scenario's plant.lock), or remove them from the model",
            list.join(", "),
            locks.join(" ")
        ),
    })
}

/// Y's joint and motor: the request's, else the candidate named as the suite's own Y axis,
/// else the only candidate; several (or none) is an error listing them (and why the other
/// joints are not).
fn choose_y(req: &Request, cands: &[Candidate], not: &[Refusal]) -> Result<AxisNames, HarnessError> {
    if let Some(y) = &req.y {
        return Ok(y.clone());
    }
    if let Some(c) = cands.iter().find(|c| c.names == AxisNames::y()) {
        return Ok(c.names.clone());
    }
    if cands.len() == 1 {
        return Ok(cands[0].names.clone());
    }
    let list: Vec<String> = cands
        .iter()
        .map(|c| format!("{}:{}", c.names.joint, c.names.actuator))
        .collect();
    Err(HarnessError::AxisRule {
        path: req.model.clone(),
        element: "its axes".into(),
        rule: if list.is_empty() {
            format!(
                "include no slide joint the harness can drive: {}",
                not.iter().map(|r| r.to_string()).collect::<Vec<_>>().join("; ")
            )
        } else {
            format!("are {}: choose Y with --axis y=JOINT:ACTUATOR", list.join(", "))
        },
    })
}

/// The scenario's `[plant]`: Y and X as chosen, the joints locked, the tool site and
/// payload body the defaults where the model has them, else the first site and the first
/// child body rigidly on Y's carriage (or the carriage itself): never on a joint nobody
/// drives ([`stage::rigid_on`]).
fn plant_map(
    plain: &MjModel,
    path: &Path,
    y: AxisNames,
    x: Option<AxisNames>,
    lock: &[String],
) -> Result<PlantMap, HarnessError> {
    let mut plant = PlantMap {
        y,
        x,
        lock: lock.to_vec(),
        ..PlantMap::default()
    };
    let y_joint = plain
        .name_to_id(MjtObjBase::mjOBJ_JOINT, &plant.y.joint)
        .ok_or_else(|| HarnessError::MissingJoint {
            path: path.to_path_buf(),
            name: plant.y.joint.clone(),
        })?;
    let carriage = plain.jnt_bodyid()[y_joint] as usize;
    let rigid = stage::rigid_on(plain, carriage);
    let body_name = |b: usize| plain.id_to_name(MjtObjBase::mjOBJ_BODY, b).map(String::from);
    if plain.name_to_id(MjtObjBase::mjOBJ_BODY, &plant.payload_body).is_none() {
        let child = rigid
            .iter()
            .copied()
            .find(|&b| b != carriage && plain.body_parentid()[b] as usize == carriage);
        if let Some(n) = child.or(Some(carriage)).and_then(body_name) {
            plant.payload_body = n;
        }
    }
    if plain.name_to_id(MjtObjBase::mjOBJ_SITE, &plant.tool_site).is_none()
        && let Some(n) = (0..plain.site_bodyid().len())
            .find(|&s| rigid.contains(&(plain.site_bodyid()[s] as usize)))
            .and_then(|s| plain.id_to_name(MjtObjBase::mjOBJ_SITE, s))
    {
        plant.tool_site = n.to_string();
    }
    Ok(plant)
}

/// Y's truth with `kg` on its carriage (`g0`'s own for 0).
fn truth_with_payload(
    g0: &Gantry,
    path: &Path,
    plant: &PlantMap,
    ts: f64,
    n: usize,
    kg: f64,
) -> Result<AxisTruth, HarnessError> {
    if kg == 0.0 {
        return Ok(g0.truth_y);
    }
    let carriages = model::carriages(path, plant)?;
    let v = Variant {
        plant: plant.clone(),
        payloads: vec![PayloadSpec {
            body: carriages.y,
            mass: kg,
            offset: [0.0; 3],
        }],
        ..Variant::default()
    };
    Ok(Gantry::configure(model::compile(path, &v)?, path, ts, n, plant)?.truth_y)
}
