//! `init`: a scenario and a spec for a model of one's own, from what the model says.
//!
//! The model is introspected ([`candidates`]): every slide joint with exactly one plain
//! motor is an axis the harness can drive. The chosen axes are resolved like any scenario's
//! ([`Gantry::configure`]), and their truth θ for the dead-zone given is read from the
//! compiled model (and from the variant with the largest payload, when a payload range is
//! given). The scenario then gets, for C3, C2 and C1:
//!
//! - **Ω** from the truths over the payload range, widened by [`MARGIN`] on each side (the
//!   paper's (38) holds its truth (37) with 12–45 % of margin); the signs Assumption 2 needs
//!   (`m_r·b_r > 0`, `m_l·b_l < 0`) are kept.
//! - **θ(0)** off the truth as the paper's θ_N is off (37): the ratios [`NOMINAL_RATIOS`]
//!   (1, 1, 1.147, 1.075, 1.161, 0.903), taken at the payload range's middle, so the
//!   scenario tests learning, not a lucky start. C1 and C2 start from the identified
//!   `[B, A, E, f_N]` of the unloaded axis, as the paper's do (Section IV), and C2's fixed
//!   inverse is θ(0)'s dead-zone: what C3 starts from and never leaves.
//! - **H** the bound of Lemma 2 for that Ω and dead-zone ([`Lemma2`]), plus 5 %.
//! - the paper's gains (λ = k_s = 200, γ = 1000, d_cM = 2) and Γ(0), left at the defaults.
//!
//! The spec asks for the paper's findings on that scenario: C3's estimates within 3 % of
//! the truth, inside Ω, the ordering C3 < C2 < C1 in ‖e‖₂ and Lemma 2.
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use mujoco_rs::mujoco_c::{mjtBias, mjtDyn, mjtGain, mjtJoint, mjtTrn};
use mujoco_rs::prelude::*;
use rust_ctrl::DeadZone;

use crate::error::HarnessError;
use crate::experiment::Lemma2;
use crate::model::{self, AxisNames, AxisTruth, Gantry, PlantMap};
use crate::variant::{PayloadSpec, Variant};

/// Ω's margin on each side of the truths' range, as a fraction of each truth's magnitude.
pub const MARGIN: f64 = 0.25;

/// θ(0)/θ of the paper: θ_N = [0.8, 0.23, 1.6, 1.8, 1.8, −1.4] against (37).
pub const NOMINAL_RATIOS: [f64; 6] = [1.0, 1.0, 1.6 / 1.395, 1.8 / 1.674, 1.8 / 1.55, 1.4 / 1.55];

/// A slide joint the harness can drive, and what it found about it.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    pub names: AxisNames,
    /// The body the joint moves (where payloads go).
    pub body: String,
}

/// Every slide joint of `model` driven by exactly one plain motor (fixed gain, no bias, no
/// dynamics), with that motor; and, for the others, why not.
pub fn candidates(model: &MjModel) -> (Vec<Candidate>, Vec<String>) {
    let name = |t, i| model.id_to_name(t, i).map_or_else(|| format!("#{i}"), String::from);
    let nu = model.actuator_trntype().len();
    let (mut ok, mut not) = (vec![], vec![]);
    for j in 0..model.jnt_type().len() {
        let jn = name(MjtObjBase::mjOBJ_JOINT, j);
        let acts: Vec<usize> = (0..nu)
            .filter(|&a| {
                model.actuator_trntype()[a] == mjtTrn::mjTRN_JOINT && model.actuator_trnid()[a][0] as usize == j
            })
            .collect();
        if model.jnt_type()[j] != mjtJoint::mjJNT_SLIDE {
            if !acts.is_empty() {
                not.push(format!(
                    "joint '{jn}' is not a slide joint (the plant (1) is linear motion)"
                ));
            }
            continue;
        }
        match acts.as_slice() {
            [] => not.push(format!("slide joint '{jn}' has no actuator")),
            [a] => {
                let a = *a;
                if model.actuator_gaintype()[a] != mjtGain::mjGAIN_FIXED
                    || model.actuator_biastype()[a] != mjtBias::mjBIAS_NONE
                    || model.actuator_dyntype()[a] != mjtDyn::mjDYN_NONE
                {
                    not.push(format!(
                        "slide joint '{jn}': actuator '{}' is not a plain motor",
                        name(MjtObjBase::mjOBJ_ACTUATOR, a)
                    ));
                } else {
                    ok.push(Candidate {
                        names: AxisNames {
                            joint: jn,
                            actuator: name(MjtObjBase::mjOBJ_ACTUATOR, a),
                        },
                        body: name(MjtObjBase::mjOBJ_BODY, model.jnt_bodyid()[j] as usize),
                    });
                }
            }
            _ => not.push(format!("slide joint '{jn}' has {} actuators", acts.len())),
        }
    }
    (ok, not)
}

/// What `init` was asked for.
#[derive(Clone, Debug)]
pub struct Request {
    pub model: PathBuf,
    /// Y's joint and motor (none: the only candidate, or the joint `y`).
    pub y: Option<AxisNames>,
    /// X's (none: `x` if the model has it, as a scenario's default).
    pub x: Option<AxisNames>,
    pub dead_zone: DeadZone,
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
    pub scenario: String,
    pub spec: String,
    pub explanation: Vec<String>,
    /// The truth of the unloaded axis.
    pub truth: AxisTruth,
    pub theta: [f64; 6],
    pub candidates: Vec<Candidate>,
}

fn fmt_arr(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{}", round(*x))).collect();
    format!("[{}]", items.join(", "))
}

/// Six significant digits: readable in a file, and what a person would type.
fn round(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let d = 6 - x.abs().log10().ceil() as i32;
    let f = 10f64.powi(d);
    (x * f).round() / f
}

/// The relative path from folder `from` to `to` where both resolve, else `to` made absolute.
fn relative(from: &Path, to: &Path) -> String {
    let (Ok(a), Ok(b)) = (std::fs::canonicalize(from), std::fs::canonicalize(to)) else {
        return to.display().to_string();
    };
    let (ac, bc): (Vec<_>, Vec<_>) = (a.components().collect(), b.components().collect());
    let common = ac.iter().zip(&bc).take_while(|(x, y)| x == y).count();
    if common <= 1 {
        // Nothing shared but the root: the absolute path says more.
        return b.display().to_string();
    }
    let mut p = PathBuf::new();
    for _ in common..ac.len() {
        p.push("..");
    }
    for c in &bc[common..] {
        p.push(c);
    }
    p.display().to_string()
}

/// The scaffold for `req` (errors name the model and element, or the option).
pub fn scaffold(req: &Request) -> Result<Scaffold, HarnessError> {
    let path = &req.model;
    let plain = model::compile(path, &Variant::default())?;
    let (cands, not) = candidates(&plain);
    let y = match &req.y {
        Some(y) => y.clone(),
        None => {
            if let Some(c) = cands.iter().find(|c| c.names == AxisNames::y()) {
                c.names.clone()
            } else if cands.len() == 1 {
                cands[0].names.clone()
            } else {
                let list: Vec<String> = cands
                    .iter()
                    .map(|c| format!("{}:{}", c.names.joint, c.names.actuator))
                    .collect();
                return Err(HarnessError::AxisRule {
                    path: path.clone(),
                    element: "its axes".into(),
                    rule: if list.is_empty() {
                        format!("include no slide joint driven by one plain motor ({})", not.join("; "))
                    } else {
                        format!("are {}: choose Y with --axis y=JOINT:ACTUATOR", list.join(", "))
                    },
                });
            }
        }
    };
    let mut plant = PlantMap {
        y,
        x: req.x.clone(),
        ..PlantMap::default()
    };
    // The tool site and payload body: the defaults where the model has them, else the
    // first site and the first child body on Y's carriage (or the carriage itself).
    let y_joint = plain
        .name_to_id(MjtObjBase::mjOBJ_JOINT, &plant.y.joint)
        .ok_or_else(|| HarnessError::MissingJoint {
            path: path.clone(),
            name: plant.y.joint.clone(),
        })?;
    let carriage = plain.jnt_bodyid()[y_joint] as usize;
    let body_name = |b: usize| plain.id_to_name(MjtObjBase::mjOBJ_BODY, b).map(String::from);
    if plain.name_to_id(MjtObjBase::mjOBJ_BODY, &plant.payload_body).is_none() {
        let child =
            (0..plain.body_parentid().len()).find(|&b| b != carriage && plain.body_parentid()[b] as usize == carriage);
        if let Some(n) = child.or(Some(carriage)).and_then(body_name) {
            plant.payload_body = n;
        }
    }
    if plain.name_to_id(MjtObjBase::mjOBJ_SITE, &plant.tool_site).is_none()
        && let Some(n) = (0..plain.site_bodyid().len())
            .find(|&s| plain.site_bodyid()[s] as usize != 0)
            .and_then(|s| plain.id_to_name(MjtObjBase::mjOBJ_SITE, s))
    {
        plant.tool_site = n.to_string();
    }
    let ts = rust_ctrl::TS_PAPER;
    let dt = plain.opt().timestep;
    let n = model::Substeps::FromModel.resolve(ts, dt).unwrap_or(1);
    // The plain model read above is the one configured: compiled once.
    let g0 = Gantry::configure(plain, path, ts, n, &plant)?;
    let truth_at = |kg: f64| -> Result<AxisTruth, HarnessError> {
        if kg == 0.0 {
            return Ok(g0.truth_y);
        }
        let carriages = model::carriages(path, &plant)?;
        let v = Variant {
            plant: plant.clone(),
            payloads: vec![PayloadSpec {
                body: carriages.y,
                mass: kg,
                offset: [0.0; 3],
            }],
            ..Variant::default()
        };
        Ok(Gantry::configure(model::compile(path, &v)?, path, ts, n, &plant)?.truth_y)
    };
    let dz = req.dead_zone;
    let t0 = g0.truth_y;
    let t1 = truth_at(req.payload_max)?;
    let th0 = t0.theta(&dz);
    let th1 = t1.theta(&dz);
    let mid = truth_at(req.payload_max / 2.0)?.theta(&dz);
    let mut lo = [0.0; 6];
    let mut hi = [0.0; 6];
    for i in 0..6 {
        let (a, b) = (th0[i].min(th1[i]), th0[i].max(th1[i]));
        let m = MARGIN * th0[i].abs().max(th1[i].abs());
        lo[i] = round(a - m);
        hi[i] = round(b + m);
    }
    // Assumption 2's signs, and B, A ≥ 0.
    lo[0] = lo[0].max(0.0);
    lo[1] = lo[1].max(0.0);
    for i in [2, 3, 4] {
        lo[i] = lo[i].max(round(0.5 * th0[i].min(th1[i])));
    }
    hi[5] = hi[5].min(round(0.5 * th0[5].max(th1[5])));
    let mut theta0 = [0.0; 6];
    for i in 0..6 {
        theta0[i] = round((mid[i] * NOMINAL_RATIOS[i]).clamp(lo[i], hi[i]));
    }
    let names: Vec<String> = rust_ctrl::diarc::THETA_NAMES.iter().map(|s| s.to_string()).collect();
    let bounds = Some((lo.to_vec(), hi.to_vec()));
    let lemma = Lemma2::of(&names, &dz, &bounds, Some(1.0)).expect("C3's names and bounds");
    let h = (lemma.bound * 1.05 * 100.0).ceil() / 100.0;
    // C1/C2: [B, A, E, f_N] identified on the unloaded axis; Ω as C3's for B and A, E over
    // the payload range with the paper's ±30 %, f_N around gravity's ±d_cM.
    let l0 = [round(t0.b), round(t0.a), round(t0.e), round(t0.gravity)];
    let e_lo = round(0.7 * t0.e.min(t1.e));
    let e_hi = round(1.3 * t0.e.max(t1.e));
    let l_lo = [lo[0], lo[1], e_lo, round(t0.gravity.min(t1.gravity) - 2.0)];
    let l_hi = [hi[0], hi[1], e_hi, round(t0.gravity.max(t1.gravity) + 2.0)];
    let nominal = DeadZone::from_products([theta0[2], theta0[3] + t0.gravity, theta0[4], theta0[5] + t0.gravity])
        .scaled(1.0 / t0.e);
    let rel_model = relative(&req.out_dir, path);
    let traj = rust_ctrl::reference::Trajectory::paper();
    let (tmin, tmax) = traj.range();
    let mut notes = vec![];
    if let Some([a, b]) = g0.y.range
        && (tmin < a || tmax > b)
    {
        notes.push(format!(
            "the travel [{a}, {b}] m is shorter than trajectory (35)'s [{tmin:.3}, {tmax:.3}] m: give the scenario a [trajectory] that fits before running it"
        ));
    }

    let mut sc = String::new();
    let _ = writeln!(
        sc,
        "# Written by `gantry-suite init {}`: the paper's Experiment I on this model.",
        path.display()
    );
    let _ = writeln!(
        sc,
        "# Truth read from the model (M = {:.6} kg, B = {:.6} /s, A = {:.6} m/s^2, E = {:.6} m/s^2/V,",
        t0.mass, t0.b, t0.a, t0.e
    );
    let _ = writeln!(
        sc,
        "# gravity along the axis {:.6} m/s^2) with the dead-zone below: theta = {}.",
        t0.gravity,
        fmt_arr(&th0)
    );
    let _ = writeln!(sc, "name = \"{}\"", req.name);
    let _ = writeln!(
        sc,
        "title = \"Experiment I on {}\"",
        path.file_name()
            .map(|f| f.to_string_lossy().to_string())
            .unwrap_or_default()
    );
    let _ = writeln!(sc, "model = \"{}\"", rel_model.replace('\\', "/"));
    let _ = writeln!(sc, "duration = 40.0");
    let _ = writeln!(sc, "metric_period = 10.0\n");
    let _ = writeln!(sc, "[plant]");
    let _ = writeln!(
        sc,
        "y = {{ joint = \"{}\", actuator = \"{}\" }}",
        plant.y.joint, plant.y.actuator
    );
    if let Some(x) = g0.plant.x.as_ref() {
        let _ = writeln!(sc, "x = {{ joint = \"{}\", actuator = \"{}\" }}", x.joint, x.actuator);
    }
    let _ = writeln!(sc, "tool_site = \"{}\"", plant.tool_site);
    let _ = writeln!(sc, "payload_body = \"{}\"\n", plant.payload_body);
    let _ = writeln!(
        sc,
        "[dead_zone]\nm_r = {}\nb_r = {}\nm_l = {}\nb_l = {}\n",
        dz.m_r, dz.b_r, dz.m_l, dz.b_l
    );
    let _ = writeln!(sc, "[[controllers]]\nkind = \"c3\"");
    let _ = writeln!(
        sc,
        "params = {{ h = {h}, theta0 = {}, theta_min = {}, theta_max = {} }}\n",
        fmt_arr(&theta0),
        fmt_arr(&lo),
        fmt_arr(&hi)
    );
    let _ = writeln!(sc, "[[controllers]]\nkind = \"c2\"");
    let _ = writeln!(
        sc,
        "params = {{ theta0 = {}, theta_min = {}, theta_max = {}, inverse = {{ kind = \"fixed\", dead_zone = {{ m_r = {}, b_r = {}, m_l = {}, b_l = {} }} }} }}\n",
        fmt_arr(&l0),
        fmt_arr(&l_lo),
        fmt_arr(&l_hi),
        round(nominal.m_r),
        round(nominal.b_r),
        round(nominal.m_l),
        round(nominal.b_l)
    );
    let _ = writeln!(sc, "[[controllers]]\nkind = \"c1\"");
    let _ = writeln!(
        sc,
        "params = {{ theta0 = {}, theta_min = {}, theta_max = {} }}",
        fmt_arr(&l0),
        fmt_arr(&l_lo),
        fmt_arr(&l_hi)
    );

    let file = format!("{}.toml", req.name);
    let bar = |name: &str, body: &str| format!("[[bars]]\nname = \"{name}\"\nscenario = \"{}\"\n{body}\n", req.name);
    let mut spec = String::new();
    let _ = writeln!(
        spec,
        "# Written by `gantry-suite init`: the paper's findings on {}.",
        path.display()
    );
    let _ = writeln!(
        spec,
        "name = \"{}-findings\"\ntitle = \"The paper's findings on {}\"\n",
        req.name, req.name
    );
    let _ = writeln!(spec, "[[scenarios]]\nfile = \"{file}\"\n");
    spec.push_str(&bar(
        "C3's estimates within 3 % of the model's truth",
        "controller = \"C3\"\nmetric = \"estimate_error_pct\"\nmax = 3.0",
    ));
    spec.push_str(&bar(
        "C3's estimates stay inside Ω",
        "controller = \"C3\"\nmetric = \"estimates_outside_bounds\"\nmax = 0.0",
    ));
    spec.push_str(&bar(
        "C3's H meets Lemma 2",
        "controller = \"C3\"\nmetric = \"lemma2_margin\"\nmin = 0.0",
    ));
    spec.push_str(&bar(
        "C2 above C3 in ‖e‖₂",
        "controller = \"C2\"\nmetric = \"rms_ratio\"\nover = \"C3\"\nmin = 1.0",
    ));
    spec.push_str(&bar(
        "C1 above C2 in ‖e‖₂",
        "controller = \"C1\"\nmetric = \"rms_ratio\"\nover = \"C2\"\nmin = 1.0",
    ));

    let mut ex = vec![
        format!(
            "axis Y: joint '{}', motor '{}' (payloads ride on its body; tool site '{}', payload body '{}')",
            plant.y.joint, plant.y.actuator, plant.tool_site, plant.payload_body
        ),
        format!(
            "M = {:.6} kg: MuJoCo's dof_M0, every body the joint moves plus armature",
            t0.mass
        ),
        format!(
            "B = damping/M = {:.6} /s, A = frictionloss/M = {:.6} m/s^2, E = gear/M = {:.6} m/s^2/V",
            t0.b, t0.a, t0.e
        ),
        format!(
            "gravity along the axis g_a = {:.6} m/s^2 (0 on a horizontal axis; it shifts the intercepts m_r*b_r and m_l*b_l)",
            t0.gravity
        ),
        format!(
            "truth theta = {} for the dead-zone m_r = {}, b_r = {}, m_l = {}, b_l = {} V",
            fmt_arr(&th0),
            dz.m_r,
            dz.b_r,
            dz.m_l,
            dz.b_l
        ),
    ];
    if req.payload_max > 0.0 {
        ex.push(format!(
            "with +{} kg on the carriage the truth is {}",
            req.payload_max,
            fmt_arr(&th1)
        ));
    }
    ex.push(format!(
        "Omega = {} .. {}: the truths widened by {} % each side (Assumption 2's signs kept)",
        fmt_arr(&lo),
        fmt_arr(&hi),
        MARGIN * 100.0
    ));
    ex.push(format!(
        "theta(0) = {}: off the truth as the paper's theta_N is off (37)",
        fmt_arr(&theta0)
    ));
    ex.push(format!(
        "H = {h}: Lemma 2's bound {:.4} for this Omega and dead-zone (widths {:.4}, break points {:.4}), plus 5 %",
        lemma.bound, lemma.h_paper, lemma.h_break_points
    ));
    ex.push(format!(
        "C1/C2 start at the identified [B, A, E, f_N] = {}; C2's fixed inverse is theta(0)'s dead-zone",
        fmt_arr(&l0)
    ));
    ex.push(
        "gains: the paper's (lambda = k_s = 200, gamma = 1000, d_cM = 2); duration 40 s, metrics over the last 10 s"
            .into(),
    );
    ex.extend(notes);
    ex.extend(g0.warnings.iter().cloned());
    Ok(Scaffold {
        scenario: sc,
        spec,
        explanation: ex,
        truth: t0,
        theta: th0,
        candidates: cands,
    })
}
