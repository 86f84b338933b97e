//! Cross-axis metrics of a two-axis run, and the first-order estimates they are checked
//! against (derived in [`crate::plant::variant`]'s module comment).
//!
//! Over the metric window (the last period), with `p(t)` the tool point (MuJoCo's `tool`
//! site), `x, y` the true slide positions (what ideal encoders read) and `x_r, y_r` the
//! references, all relative to the run's first tick (`p₀, x₀, y₀`):
//!
//! ```text
//! tool-point error    e(t) = p(t) − p₀ − (x_r(t) − x₀, y_r(t) − y₀)          (X, Y components)
//! induced error       i(t) = p(t) − p₀ − (x(t) − x₀, y(t) − y₀)
//! contour error       ε(t) = e(t)·n(t),  n = (−ẏ_r, ẋ_r)/|(ẋ_r, ẏ_r)|     (|e| where the path rests)
//! ```
//!
//! The induced error is the part of the tool's motion the two encoders cannot see: what a
//! mechanism (squareness, yaw, an Abbe offset) adds beyond each axis's own tracking error,
//! so `e = (x − x_r, y − y_r) + i`. On the ideal orthogonal rigid model `i ≡ 0`. The contour
//! error is the tool's distance from the path to first order (Koren's normal projection;
//! exact to `O(|e|²/R)` on a path of curvature radius R), the index of two-axis machining.
//!
//! "The error Y's motion induces at the X axis" is X's tracking error while X holds and Y
//! moves (the `x` norms), and "at the tool point" the X component of `e` (`tool_x`); the
//! reverse run (X moves, Y holds) reads `y` and `tool_y`.
use mujoco_rs::prelude::*;
use serde::Serialize;

use crate::plant::model::Gantry;
use crate::plant::variant::Mechanisms;
use crate::plant::{LoopSpec, RunResult, Tick, XTick};
use rust_ctrl::norms::Norms;

/// The cross-axis figures of one two-axis run (µm).
#[derive(Clone, Debug, Serialize, serde::Deserialize, PartialEq)]
pub struct CrossAxis {
    /// The X loop's controller.
    pub x_controller: String,
    /// X's own tracking error (true position).
    pub x: Norms,
    /// Y's own tracking error.
    pub y: Norms,
    /// The tool-point error along x.
    pub tool_x: Norms,
    /// Along y.
    pub tool_y: Norms,
    /// The part of the tool's motion the encoders do not see, along x.
    pub induced_x: Norms,
    /// Along y.
    pub induced_y: Norms,
    /// Contour error of the tool point.
    pub contour: Norms,
    /// The names of X's estimates.
    pub x_theta_names: Vec<String>,
    /// X's final estimates.
    pub x_estimates: Vec<f64>,
    /// X's ground truth of each.
    pub x_true_theta: Vec<f64>,
    /// The first-order estimate of the induced error (see [`estimate`]).
    pub estimate: Estimate,
}

/// First-order estimates of the induced error (µm).
#[derive(Clone, Copy, Debug, Default, Serialize, serde::Deserialize, PartialEq)]
pub struct Estimate {
    /// Along x: the error Y's motion induces at the tool (µm).
    pub induced_x: Norms,
    /// Along y: the error X's motion induces (µm).
    pub induced_y: Norms,
}

/// The tool point's errors at one tick (m), see the module comment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToolError {
    /// The tool-point error `e` (X, Y).
    pub e: [f64; 2],
    /// Its induced part `i` (X, Y).
    pub induced: [f64; 2],
    /// The contour error: the error across the path's direction (m).
    pub contour: f64,
}

/// The tool point's errors at one tick, relative to the run's first tick (`first`: its Y
/// and X ticks).
#[inline]
pub fn tool_errors(y: &Tick, x: &XTick, first: (&Tick, &XTick)) -> ToolError {
    let (p0, x0, y0) = (first.1.tool, first.1.x, first.0.x);
    let d = [x.tool[0] - p0[0], x.tool[1] - p0[1]];
    let e = [d[0] - (x.reference.x - x0), d[1] - (y.reference.x - y0)];
    let i = [d[0] - (x.x - x0), d[1] - (y.x - y0)];
    let (vx, vy) = (x.reference.v, y.reference.v);
    let speed = vx.hypot(vy);
    let contour = if speed > 1e-12 {
        (-vy * e[0] + vx * e[1]) / speed
    } else {
        e[0].hypot(e[1])
    };
    ToolError { e, induced: i, contour }
}

/// The tool point's figures over the last `n_metric` ticks of a two-axis trace (µm).
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq)]
pub struct ToolNorms {
    /// The tool-point error along x.
    pub tool_x: Norms,
    /// Along y.
    pub tool_y: Norms,
    /// Its induced part along x.
    pub induced_x: Norms,
    /// Along y.
    pub induced_y: Norms,
    /// The contour error.
    pub contour: Norms,
}

/// [`ToolNorms`] over the metric window's Y ticks `ty` and X ticks `tx` (same ticks),
/// relative to the run's first ticks `first`; `None` if the window is empty.
pub fn tool_norms(first: (&Tick, &XTick), ty: &[Tick], tx: &[XTick]) -> Option<ToolNorms> {
    let n = ty.len().min(tx.len());
    if n == 0 {
        return None;
    }
    let um = 1e6;
    let mut cols: [Vec<f64>; 5] = Default::default();
    for k in 0..n {
        let te = tool_errors(&ty[k], &tx[k], first);
        for (c, v) in cols
            .iter_mut()
            .zip([te.e[0], te.e[1], te.induced[0], te.induced[1], te.contour])
        {
            c.push(v * um);
        }
    }
    let nm = |c: &Vec<f64>| Norms::of(c.iter().copied());
    Some(ToolNorms {
        tool_x: nm(&cols[0]),
        tool_y: nm(&cols[1]),
        induced_x: nm(&cols[2]),
        induced_y: nm(&cols[3]),
        contour: nm(&cols[4]),
    })
}

/// The cross-axis figures of `r` (which must be a two-axis run), in µm.
pub fn measure(
    g: &Gantry,
    mech: &Mechanisms,
    spec: &LoopSpec,
    r: &RunResult,
    x_theta_names: &[&str],
) -> Option<CrossAxis> {
    let xr = r.x_axis.as_ref()?;
    let t = tool_norms((r.trace.first()?, xr.trace.first()?), r.window(), xr.window(r.n_metric))?;
    let b = xr.last;
    Some(CrossAxis {
        x_controller: xr.controller.clone(),
        x: xr.truth.scaled(1e6),
        y: r.truth.scaled(1e6),
        tool_x: t.tool_x,
        tool_y: t.tool_y,
        induced_x: t.induced_x,
        induced_y: t.induced_y,
        contour: t.contour,
        x_theta_names: x_theta_names.iter().map(|s| s.to_string()).collect(),
        x_estimates: b.theta().to_vec(),
        x_true_theta: g.truth_x.map(|t| t.theta_lumped().to_vec()).unwrap_or_default(),
        estimate: estimate(g, mech, spec, r.n_metric),
    })
}

/// The first-order estimates of [`crate::plant::variant`]'s module comment, evaluated over the last
/// `n_metric` ticks of `spec`'s references (the axes are taken to track them exactly):
///
/// - squareness α: `i_x = −sin α·(y_r − y_r(0))`, `i_y = (cos α − 1)·(y_r − y_r(0))`;
/// - yaw compliance k: `ψ = (S_y·ẍ_r − S_x·ÿ_r)/k`, `i += ψ·(−(y_t − y_p), x_t − x_p)`, with
///   the first moments `S_y`, `S_x` and the lever arms from MuJoCo's kinematics of the
///   compiled variant at each tick's reference configuration (yaw at 0);
/// - a tool offset enters through the lever arm `(x_t − x_p, y_t − y_p)` only.
pub fn estimate(g: &Gantry, mech: &Mechanisms, spec: &LoopSpec, n_metric: usize) -> Estimate {
    let Some(xl) = &spec.x_axis else {
        return Estimate::default();
    };
    let m = &g.model;
    let n = spec.steps();
    let w0 = n - n_metric.min(n);
    let y_r0 = spec.trajectory.at(0.0).x;
    let (sa, ca) = (mech.squareness.sin(), mech.squareness.cos());
    // Bodies that yaw (the subtree of the hinge's body) and those Y carries.
    let subtree = |root: usize| -> Vec<bool> {
        (0..m.ffi().nbody as usize)
            .map(|mut b| {
                loop {
                    if b == root {
                        break true;
                    }
                    if b == 0 {
                        break false;
                    }
                    b = m.body_parentid()[b] as usize;
                }
            })
            .collect()
    };
    // With a yaw hinge: its stiffness, joint, the bodies it turns, and MuJoCo data for the
    // kinematics at each reference configuration (nothing to compute without one).
    let mut yaw = mech.yaw.and_then(|y| {
        let j = m.name_to_id(MjtObjBase::mjOBJ_JOINT, crate::plant::mjcf::YAW_JOINT)?;
        Some((
            y.stiffness,
            j,
            subtree(m.jnt_bodyid()[j] as usize),
            MjData::new(m.clone()),
        ))
    });
    let y_joint = m.name_to_id(MjtObjBase::mjOBJ_JOINT, &g.plant.y.joint);
    let y_carried = y_joint.map(|j| subtree(m.jnt_bodyid()[j] as usize)).unwrap_or_default();
    let site = g.tool_site;
    let (mut ix, mut iy) = (Vec::with_capacity(n_metric), Vec::with_capacity(n_metric));
    for k in w0..n {
        let t = k as f64 * spec.ts;
        let (rx, ry) = (xl.trajectory.at(t), spec.trajectory.at(t));
        let dy = ry.x - y_r0;
        let (mut i_x, mut i_y) = (-sa * dy, (ca - 1.0) * dy);
        if let (Some((k_yaw, j, yawing, data)), Some(site), Some(gx)) = (yaw.as_mut(), site, g.x) {
            data.qpos_mut()[gx.qpos] = rx.x;
            data.qpos_mut()[g.y.qpos] = ry.x;
            data.qpos_mut()[m.jnt_qposadr()[*j] as usize] = 0.0;
            data.kinematics();
            let p = data.xanchor()[*j];
            let (mut s_y, mut s_x) = (0.0, 0.0);
            for (b, &in_yaw) in yawing.iter().enumerate() {
                if in_yaw {
                    let (mass, c) = (m.body_mass()[b], data.xipos()[b]);
                    s_y += mass * (c[1] - p[1]);
                    if y_carried.get(b).copied().unwrap_or(false) {
                        s_x += mass * (c[0] - p[0]);
                    }
                }
            }
            let psi = (s_y * rx.a - s_x * ry.a) / *k_yaw;
            let tp = data.site_xpos()[site];
            i_x += -psi * (tp[1] - p[1]);
            i_y += psi * (tp[0] - p[0]);
        }
        ix.push(i_x * 1e6);
        iy.push(i_y * 1e6);
    }
    Estimate {
        induced_x: Norms::of(ix),
        induced_y: Norms::of(iy),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rust_ctrl::interface::Reference;

    fn ticks(y: f64, y_r: f64, v_y: f64, x: f64, x_r: f64, v_x: f64, tool: [f64; 3]) -> (Tick, XTick) {
        (
            Tick {
                x: y,
                reference: Reference { x: y_r, v: v_y, a: 0.0 },
                ..Tick::default()
            },
            XTick {
                x,
                reference: Reference { x: x_r, v: v_x, a: 0.0 },
                tool,
                ..XTick::default()
            },
        )
    }

    #[test]
    fn a_rigid_orthogonal_tool_point_has_no_induced_error() {
        // The tool moves exactly with the slides: the induced part is 0, the tool-point error
        // is each slide's own tracking error.
        let first = ticks(0.2, 0.2, 0.0, 0.1, 0.1, 0.0, [0.3, 0.4, 0.08]);
        let now = ticks(
            0.25 + 2e-6,
            0.25,
            0.1,
            0.1 - 1e-6,
            0.1,
            0.0,
            [0.3 - 1e-6, 0.45 + 2e-6, 0.08],
        );
        let te = tool_errors(&now.0, &now.1, (&first.0, &first.1));
        approx::assert_abs_diff_eq!(te.induced[0], 0.0, epsilon = 1e-15);
        approx::assert_abs_diff_eq!(te.induced[1], 0.0, epsilon = 1e-15);
        approx::assert_abs_diff_eq!(te.e[0], -1e-6, epsilon = 1e-15);
        approx::assert_abs_diff_eq!(te.e[1], 2e-6, epsilon = 1e-15);
        // Moving along y only, the contour error is the X component, with n = (−1, 0).
        approx::assert_abs_diff_eq!(te.contour, 1e-6, epsilon = 1e-15);
    }

    #[test]
    fn what_the_encoders_cannot_see_is_the_induced_error() {
        // Both slides on their references, the tool 3 µm off in x (a squareness, say).
        let first = ticks(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, [0.0, 0.0, 0.0]);
        let now = ticks(0.1, 0.1, 0.0, 0.0, 0.0, 0.0, [3e-6, 0.1, 0.0]);
        let te = tool_errors(&now.0, &now.1, (&first.0, &first.1));
        approx::assert_abs_diff_eq!(te.induced[0], 3e-6, epsilon = 1e-15);
        approx::assert_abs_diff_eq!(te.e[0], 3e-6, epsilon = 1e-15);
        // At rest the contour error is the distance |e|.
        approx::assert_abs_diff_eq!(te.contour, 3e-6, epsilon = 1e-15);
        let n = tool_norms((&first.0, &first.1), &[now.0], &[now.1]).unwrap();
        approx::assert_abs_diff_eq!(n.induced_x.rms, 3.0, epsilon = 1e-9);
        assert_eq!(tool_norms((&first.0, &first.1), &[], &[]), None);
    }
}
