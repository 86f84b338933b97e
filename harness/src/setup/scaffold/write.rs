//! The texts `init` writes: the scenario, the spec, and the explanation of every value.
//!
//! A key the paper's Experiment I does not need is written only where the stage needs it
//! (a physics step, a friction constraint, a start, a reference), so that on a model made
//! for the suite (`models/gantry.xml`, `models/stage_1axis.xml`) the texts are the paper's
//! experiment as they always were. Where `init` adapted the experiment to the stage in any
//! of these ways, the spec also asks that C3 learns (`update_fraction`).
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use rust_ctrl::DeadZone;

use super::design::Design;
use super::reference::{self, Fitted};
use super::{MARGIN, Request};
use crate::error::{sig, six};
use crate::measure::metrics::LEARNING_FLOOR;
use crate::plant::model::{AxisTruth, Gantry, PlantMap};

/// The scenario's duration (s): four periods of (35).
pub(super) const DURATION: f64 = 40.0;

/// What `init` set from the stage (see [`super::stage`]).
pub(super) struct Stage {
    /// The physics step, where the model's does not divide Ts.
    pub step: Option<f64>,
    /// The friction constraint's time constant, where the model's is soft.
    pub friction_timeconst: Option<f64>,
    /// The dead-zone scaled to the command range, where it was.
    pub scaled_dead_zone: Option<DeadZone>,
    /// Y's start, where it is not qpos0.
    pub start: Option<f64>,
    /// The model's own timestep (s).
    pub model_dt: f64,
}

/// What the texts are made from.
pub(super) struct Texts<'a> {
    pub req: &'a Request,
    pub plant: &'a PlantMap,
    pub gantry: &'a Gantry,
    pub design: &'a Design,
    /// The dead-zone the scenario simulates.
    pub dead_zone: DeadZone,
    pub reference: &'a Fitted,
    pub stage: &'a Stage,
    /// Y's truth bare and with the largest payload.
    pub t0: &'a AxisTruth,
    pub t1: &'a AxisTruth,
}

impl Texts<'_> {
    /// The scenario: the paper's Experiment I on this model.
    pub(super) fn scenario(&self) -> String {
        let d = self.design;
        let mut sc = String::new();
        let _ = writeln!(
            sc,
            "# Written by `gantry-suite init {}`: the paper's Experiment I on this model.",
            self.req.model.display()
        );
        let _ = writeln!(
            sc,
            "# Truth read from the model (M = {} kg, B = {} /s, A = {} m/s^2, E = {} m/s^2/V,",
            six(self.t0.mass),
            six(self.t0.b),
            six(self.t0.a),
            six(self.t0.e)
        );
        let _ = writeln!(
            sc,
            "# gravity along the axis {} m/s^2) with the dead-zone below: theta = {}.",
            six(self.t0.gravity),
            fmt_arr(&self.t0.theta(&self.dead_zone))
        );
        let _ = writeln!(sc, "name = \"{}\"", self.req.name);
        let _ = writeln!(
            sc,
            "title = \"Experiment I on {}\"",
            self.req
                .model
                .file_name()
                .map(|f| f.to_string_lossy().to_string())
                .unwrap_or_default()
        );
        let _ = writeln!(
            sc,
            "model = \"{}\"",
            relative(&self.req.out_dir, &self.req.model).replace('\\', "/")
        );
        let _ = writeln!(sc, "duration = {DURATION:?}");
        let _ = writeln!(sc, "metric_period = {:?}\n", self.period());
        self.stage_sections(&mut sc);
        let _ = writeln!(sc, "[plant]");
        let _ = writeln!(
            sc,
            "y = {{ joint = \"{}\", actuator = \"{}\" }}",
            self.plant.y.joint, self.plant.y.actuator
        );
        if let Some(x) = self.gantry.plant.x.as_ref() {
            let _ = writeln!(sc, "x = {{ joint = \"{}\", actuator = \"{}\" }}", x.joint, x.actuator);
        }
        if self.gantry.tool_site.is_some() {
            let _ = writeln!(sc, "tool_site = \"{}\"", self.plant.tool_site);
        }
        if !self.plant.lock.is_empty() {
            let quoted: Vec<String> = self.plant.lock.iter().map(|j| format!("\"{j}\"")).collect();
            let _ = writeln!(sc, "lock = [{}]", quoted.join(", "));
        }
        let _ = writeln!(sc, "payload_body = \"{}\"\n", self.plant.payload_body);
        let _ = writeln!(
            sc,
            "[dead_zone]\nm_r = {}\nb_r = {}\nm_l = {}\nb_l = {}\n",
            self.dead_zone.m_r, self.dead_zone.b_r, self.dead_zone.m_l, self.dead_zone.b_l
        );
        let _ = writeln!(sc, "[[controllers]]\nkind = \"c3\"");
        let _ = writeln!(
            sc,
            "params = {{ h = {}, theta0 = {}, theta_min = {}, theta_max = {} }}\n",
            d.h,
            fmt_arr(&d.theta0),
            fmt_arr(&d.lo),
            fmt_arr(&d.hi)
        );
        let _ = writeln!(sc, "[[controllers]]\nkind = \"c2\"");
        let _ = writeln!(
            sc,
            "params = {{ theta0 = {}, theta_min = {}, theta_max = {}, inverse = {{ kind = \"fixed\", dead_zone = {{ m_r = {}, b_r = {}, m_l = {}, b_l = {} }} }} }}\n",
            fmt_arr(&d.l0),
            fmt_arr(&d.l_lo),
            fmt_arr(&d.l_hi),
            round(d.nominal.m_r),
            round(d.nominal.b_r),
            round(d.nominal.m_l),
            round(d.nominal.b_l)
        );
        let _ = writeln!(sc, "[[controllers]]\nkind = \"c1\"");
        let _ = writeln!(
            sc,
            "params = {{ theta0 = {}, theta_min = {}, theta_max = {} }}",
            fmt_arr(&d.l0),
            fmt_arr(&d.l_lo),
            fmt_arr(&d.l_hi)
        );
        sc
    }

    /// The reference's period, the metric window (s).
    fn period(&self) -> f64 {
        10.0 / self.reference.speed
    }

    /// Whether `init` adapted the paper's experiment to the stage.
    fn adapted(&self) -> bool {
        let st = self.stage;
        st.step.is_some()
            || st.friction_timeconst.is_some()
            || st.scaled_dead_zone.is_some()
            || st.start.is_some()
            || self.reference.written.is_some()
    }

    /// `[physics]`, `[initial]` and `[trajectory]`, where the stage needs them.
    fn stage_sections(&self, sc: &mut String) {
        let st = self.stage;
        if st.step.is_some() || st.friction_timeconst.is_some() {
            let _ = writeln!(sc, "[physics]");
            if let Some(h) = st.step {
                let _ = writeln!(sc, "timestep = {h:?}");
            }
            if let Some(tc) = st.friction_timeconst {
                let _ = writeln!(sc, "friction_timeconst = {tc:?}");
            }
            let _ = writeln!(sc);
        }
        if let Some(y) = st.start {
            let _ = writeln!(sc, "[initial]\ny = {:?}\n", round(y));
        }
        if let Some(s) = &self.reference.written {
            let terms: Vec<String> = s
                .terms
                .iter()
                .map(|t| {
                    format!(
                        "{{ amplitude = {:?}, omega = {:?}, phase = {:?} }}",
                        round(t.amplitude),
                        t.omega,
                        t.phase
                    )
                })
                .collect();
            let _ = writeln!(
                sc,
                "[trajectory]\nkind = \"sinusoids\"\noffset = {:?}\nterms = [\n  {},\n]\n",
                round(s.offset),
                terms.join(",\n  ")
            );
        }
    }

    /// The spec: the paper's findings on the scenario.
    pub(super) fn spec(&self) -> String {
        let file = format!("{}.toml", self.req.name);
        let bar = |name: &str, body: &str| {
            format!(
                "[[bars]]\nname = \"{name}\"\nscenario = \"{}\"\n{body}\n",
                self.req.name
            )
        };
        let mut spec = String::new();
        let _ = writeln!(
            spec,
            "# Written by `gantry-suite init`: the paper's findings on {}.",
            self.req.model.display()
        );
        let _ = writeln!(
            spec,
            "name = \"{}-findings\"\ntitle = \"The paper's findings on {}\"\n",
            self.req.name, self.req.name
        );
        let _ = writeln!(spec, "[[scenarios]]\nfile = \"{file}\"\n");
        let [b, a] = reference::identifiable(&self.reference.trajectory, self.t0, self.period(), rust_ctrl::TS_PAPER);
        if b && a {
            spec.push_str(&bar(
                "C3's estimates within 3 % of the model's truth",
                "controller = \"C3\"\nmetric = \"estimate_error_pct\"\nmax = 3.0",
            ));
        } else {
            let mut names: Vec<&str> = vec![];
            names.extend(b.then_some("B"));
            names.extend(a.then_some("A"));
            names.extend(["m_r", "m_r*b_r", "m_l", "m_l*b_l"]);
            let quoted: Vec<String> = names.iter().map(|n| format!("\"{n}\"")).collect();
            spec.push_str(&bar(
                "C3's identifiable estimates within 3 % of the model's truth",
                &format!(
                    "controller = \"C3\"\nmetric = \"estimate_error_pct\"\nestimates = [{}]\nmax = 3.0",
                    quoted.join(", ")
                ),
            ));
        }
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
        if self.adapted() {
            spec.push_str(&bar(
                "C3 learns: its estimator updates on enough of the ticks",
                &format!("controller = \"C3\"\nmetric = \"update_fraction\"\nmin = {LEARNING_FLOOR:?}"),
            ));
        }
        spec
    }

    /// A line per value, saying where it comes from.
    pub(super) fn explanation(&self) -> Vec<String> {
        let d = self.design;
        let mut ex = vec![
            format!(
                "axis Y: joint '{}', motor '{}' (payloads ride on its body; tool site '{}', payload body '{}')",
                self.plant.y.joint, self.plant.y.actuator, self.plant.tool_site, self.plant.payload_body
            ),
            format!(
                "M = {} kg: MuJoCo's dof_M0, every body the joint moves plus armature",
                six(self.t0.mass)
            ),
            format!(
                "B = damping/M = {} /s, A = frictionloss/M = {} m/s^2, E = gear/M = {} m/s^2/V",
                six(self.t0.b),
                six(self.t0.a),
                six(self.t0.e)
            ),
            format!(
                "gravity along the axis g_a = {} m/s^2 (0 on a horizontal axis; it shifts the intercepts m_r*b_r and m_l*b_l)",
                six(self.t0.gravity)
            ),
            format!(
                "truth theta = {} for the dead-zone m_r = {}, b_r = {}, m_l = {}, b_l = {} V",
                fmt_arr(&self.t0.theta(&self.dead_zone)),
                self.dead_zone.m_r,
                self.dead_zone.b_r,
                self.dead_zone.m_l,
                self.dead_zone.b_l
            ),
        ];
        if self.req.payload_max > 0.0 {
            ex.push(format!(
                "with +{} kg on the carriage the truth is {}",
                self.req.payload_max,
                fmt_arr(&self.t1.theta(&self.dead_zone))
            ));
        }
        ex.push(format!(
            "Omega = {} .. {}: the truths widened by {} % each side (Assumption 2's signs kept)",
            fmt_arr(&d.lo),
            fmt_arr(&d.hi),
            MARGIN * 100.0
        ));
        ex.push(format!(
            "theta(0) = {}: off the truth as the paper's theta_N is off (37)",
            fmt_arr(&d.theta0)
        ));
        ex.push(format!(
            "H = {}: Lemma 2's bound {:.4} for this Omega and dead-zone (widths {:.4}, break points {:.4}), plus 5 %",
            d.h, d.lemma.bound, d.lemma.h_paper, d.lemma.h_break_points
        ));
        ex.push(format!(
            "C1/C2 start at the identified [B, A, E, f_N] = {}; C2's fixed inverse is theta(0)'s dead-zone",
            fmt_arr(&d.l0)
        ));
        ex.push(format!(
            "gains: the paper's (lambda = k_s = 200, gamma = 1000, d_cM = 2); duration {DURATION} s, metrics over the last {} s",
            self.period()
        ));
        ex.extend(self.stage_notes());
        ex.extend(self.gantry.warnings.iter().map(|w| w.message.clone()));
        ex
    }

    /// Why each key the stage needed is set as it is.
    fn stage_notes(&self) -> Vec<String> {
        let (st, f) = (self.stage, self.reference);
        let mut notes = vec![];
        if let Some(h) = st.step {
            notes.push(format!(
                "physics step {} s: the model's {} s does not divide the control period Ts = {} s; this is the step that does, closest to the model's ([physics] timestep)",
                sig(h),
                sig(st.model_dt),
                sig(rust_ctrl::TS_PAPER)
            ));
        }
        if let Some(tc) = st.friction_timeconst {
            notes.push(format!(
                "friction: the model leaves MuJoCo's dry-friction constraint soft (time constant {} s), under which frictionloss acts like a velocity-dependent force at low speed and the carriage creeps; the truth A = frictionloss/M holds for a stiff one: [physics] friction_timeconst = {} s, the stiffest MuJoCo allows at this step",
                sig(self.gantry.friction_timeconst().unwrap_or(0.0)),
                sig(tc)
            ));
        }
        if let Some(dz) = st.scaled_dead_zone {
            let [lo, hi] = self.gantry.y.ctrl_limit.unwrap_or([-10.0, 10.0]);
            notes.push(format!(
                "dead-zone: (36)'s break points scaled to the actuator's command range [{}, {}] V (the paper's 1.2 V and -1.0 V are 12 % and 10 % of its ±10 V): b_r = {}, b_l = {} V, the slopes as in (36)",
                sig(lo),
                sig(hi),
                sig(dz.b_r),
                sig(dz.b_l)
            ));
        }
        if f.written.is_some() {
            let travel = self.gantry.y.range.map_or("an unlimited travel".to_string(), |[a, b]| {
                format!("the travel [{}, {}] m", sig(a), sig(b))
            });
            let pace = format!("{}x its pace (period {} s)", sig(f.speed), sig(self.period()));
            notes.push(if f.scale == 1.0 {
                format!("trajectory: (35) at {pace}")
            } else {
                format!(
                    "trajectory: (35)'s shape at {} of its amplitude and {pace}, inside {travel} with {} % free at each end",
                    sig(f.scale),
                    reference::MARGIN * 100.0
                )
            });
        }
        if self.adapted() || f.share < reference::TARGET_SHARE || f.reach < reference::REACH {
            notes.push(format!(
                "excitation: C3's estimator counts samples where |w_d| >= H = {} m/s^2, surely so where it exceeds H by the encoder's velocity quantum ({} m/s^2); the reference asks for that on {:.0} % of the ticks (a healthy share is {:.0} %, the paper's gantry has 22 %), with commands in [{}, {}] V, w_d reaching {} times H on its nearer side (C3 tells a side's slope from its break point where it reaches {} times)",
                sig(self.design.h),
                sig(reference::quantum(rust_ctrl::TS_PAPER)),
                100.0 * f.share,
                100.0 * reference::TARGET_SHARE,
                sig(f.command[0]),
                sig(f.command[1]),
                sig(f.reach),
                reference::REACH
            ));
        }
        let [b, a] = reference::identifiable(&f.trajectory, self.t0, self.period(), rust_ctrl::TS_PAPER);
        for (ok, name, i) in [(b, "B", 0), (a, "A", 1)] {
            if !ok {
                notes.push(format!(
                    "{name}: its term carries less than {:.0} % of w_d along this reference, too little to be identified: the estimates bar leaves it out, and Omega gives it [0, {}] (up to where its term would carry 10 %), so that it floats instead of pinning the dead-zone's estimates",
                    100.0 * reference::IDENTIFIABLE,
                    sig(self.design.hi[i])
                ));
            }
        }
        if let Some(y) = st.start {
            notes.push(format!(
                "start: the carriage starts at rest at y = {} m, where the reference starts ([initial] y), not at the model's qpos0",
                sig(y)
            ));
        }
        if !self.plant.lock.is_empty() {
            notes.push(format!(
                "locked: {} welded where qpos0 puts them (plant.lock)",
                self.plant.lock.join(", ")
            ));
        }
        notes
    }
}

fn fmt_arr(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{}", round(*x))).collect();
    format!("[{}]", items.join(", "))
}

/// Six significant digits: readable in a file, and what a person would type.
pub(super) fn round(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let d = 6 - x.abs().log10().ceil() as i32;
    let f = 10f64.powi(d);
    (x * f).round() / f
}

/// The relative path from folder `from` to `to` where both resolve, else `to` made absolute.
pub(crate) fn relative(from: &Path, to: &Path) -> String {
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
