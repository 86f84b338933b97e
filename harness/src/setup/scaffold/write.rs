//! The texts `init` writes: the scenario, the spec, and the explanation of every value.
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::design::Design;
use super::{MARGIN, Request};
use crate::plant::model::{AxisTruth, Gantry, PlantMap};

/// What the texts are made from.
pub(super) struct Texts<'a> {
    pub req: &'a Request,
    pub plant: &'a PlantMap,
    pub gantry: &'a Gantry,
    pub design: &'a Design,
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
            "# Truth read from the model (M = {:.6} kg, B = {:.6} /s, A = {:.6} m/s^2, E = {:.6} m/s^2/V,",
            self.t0.mass, self.t0.b, self.t0.a, self.t0.e
        );
        let _ = writeln!(
            sc,
            "# gravity along the axis {:.6} m/s^2) with the dead-zone below: theta = {}.",
            self.t0.gravity,
            fmt_arr(&self.t0.theta(&self.req.dead_zone))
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
        let _ = writeln!(sc, "duration = 40.0");
        let _ = writeln!(sc, "metric_period = 10.0\n");
        let _ = writeln!(sc, "[plant]");
        let _ = writeln!(
            sc,
            "y = {{ joint = \"{}\", actuator = \"{}\" }}",
            self.plant.y.joint, self.plant.y.actuator
        );
        if let Some(x) = self.gantry.plant.x.as_ref() {
            let _ = writeln!(sc, "x = {{ joint = \"{}\", actuator = \"{}\" }}", x.joint, x.actuator);
        }
        let _ = writeln!(sc, "tool_site = \"{}\"", self.plant.tool_site);
        let _ = writeln!(sc, "payload_body = \"{}\"\n", self.plant.payload_body);
        let _ = writeln!(
            sc,
            "[dead_zone]\nm_r = {}\nb_r = {}\nm_l = {}\nb_l = {}\n",
            self.req.dead_zone.m_r, self.req.dead_zone.b_r, self.req.dead_zone.m_l, self.req.dead_zone.b_l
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
                "M = {:.6} kg: MuJoCo's dof_M0, every body the joint moves plus armature",
                self.t0.mass
            ),
            format!(
                "B = damping/M = {:.6} /s, A = frictionloss/M = {:.6} m/s^2, E = gear/M = {:.6} m/s^2/V",
                self.t0.b, self.t0.a, self.t0.e
            ),
            format!(
                "gravity along the axis g_a = {:.6} m/s^2 (0 on a horizontal axis; it shifts the intercepts m_r*b_r and m_l*b_l)",
                self.t0.gravity
            ),
            format!(
                "truth theta = {} for the dead-zone m_r = {}, b_r = {}, m_l = {}, b_l = {} V",
                fmt_arr(&self.t0.theta(&self.req.dead_zone)),
                self.req.dead_zone.m_r,
                self.req.dead_zone.b_r,
                self.req.dead_zone.m_l,
                self.req.dead_zone.b_l
            ),
        ];
        if self.req.payload_max > 0.0 {
            ex.push(format!(
                "with +{} kg on the carriage the truth is {}",
                self.req.payload_max,
                fmt_arr(&self.t1.theta(&self.req.dead_zone))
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
        ex.push(
        "gains: the paper's (lambda = k_s = 200, gamma = 1000, d_cM = 2); duration 40 s, metrics over the last 10 s"
            .into(),
    );
        ex.extend(self.notes());
        ex.extend(self.gantry.warnings.iter().cloned());
        ex
    }

    /// What the user must know before running it.
    fn notes(&self) -> Vec<String> {
        let traj = rust_ctrl::reference::Trajectory::paper();
        let (tmin, tmax) = traj.range();
        let mut notes = vec![];
        if let Some([a, b]) = self.gantry.y.range
            && (tmin < a || tmax > b)
        {
            notes.push(format!(
            "the travel [{a}, {b}] m is shorter than trajectory (35)'s [{tmin:.3}, {tmax:.3}] m: give the scenario a [trajectory] that fits before running it"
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
