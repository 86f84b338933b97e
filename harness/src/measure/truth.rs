//! The truth a run is judged against, by the names of the estimates: the suite's
//! vocabulary for the plant of eq. (1) read from the compiled model ([`truth_of`]), the set
//! Ω the estimates must stay in ([`Bounds`], the paper's (38) as [`PAPER_OMEGA`]), the
//! truths outside it ([`outside`]: Assumption 2 violated), and Lemma 2's bound on the
//! threshold H ([`Lemma2`]).
//!
//! **The vocabulary.** `B`, `A`, `E`, `f_N` (gravity along the axis: 0 on a horizontal
//! one), the dead-zone's E-folded `m_r`, `m_r*b_r`, `m_l`, `m_l*b_l` (shifted by gravity
//! along the axis, see [`AxisTruth::theta`]), and C5's inverse slope `e` = 1/(E·m_r). A
//! controller of one's own that names its estimates so is checked like the paper's; any
//! other name has no truth (`null`).
use rust_ctrl::DeadZone;

use crate::plant::model::AxisTruth;

/// The paper's Ω (38), by the names of C3's estimates: the default set the check keeps a
/// controller's estimates of these names in (Section IV).
pub const PAPER_OMEGA: [(&str, f64, f64); 6] = [
    ("B", 0.7, 1.0),
    ("A", 0.1, 0.4),
    ("m_r", 1.2, 1.7),
    ("m_r*b_r", 1.4, 1.9),
    ("m_l", 1.2, 1.9),
    ("m_l*b_l", -1.8, -1.2),
];

/// The names of the E-folded dead-zone estimates, θ's last four in (37).
pub const DEAD_ZONE_NAMES: [&str; 4] = ["m_r", "m_r*b_r", "m_l", "m_l*b_l"];

/// Whether estimates named `names` include the whole dead-zone (C3's, or a controller of
/// one's own that estimates it): the runs whose estimates the figures show against the truth.
pub fn estimates_dead_zone(names: &[String]) -> bool {
    DEAD_ZONE_NAMES.iter().all(|d| names.iter().any(|n| n == d))
}

/// A box `(min, max)`, one interval per estimate.
pub type Bounds = (Vec<f64>, Vec<f64>);

/// Lemma 2 checked for one controller: its threshold H against the bound for its Ω and the
/// scenario's dead-zone (recorded in summary.json; metric `lemma2_margin` = H − bound).
///
/// The paper's Lemma 2 takes `H = max{Δ(m_r b_r), Δ(m_l b_l)}`, the widths of Ω in the
/// products. Its proof (Appendix C) also needs `(m_r b_r)_max / m̂_r ≥ b_r` for every m̂_r
/// in Ω, which the widths alone do not give. What the inverse (4) needs for `v ≥ b_r`
/// whenever `w_d ≥ H`, with any estimates in Ω, is `w_d ≥ m̂_r·b_r − (m_r b_r)^`, i.e.
/// `H ≥ m_r,max·b_r − (m_r b_r)_min`, and on the left `H ≥ (m_l b_l)_max − m_l,max·b_l`,
/// with the true break points `b_r`, `b_l` of the scenario's dead-zone (volts: where the
/// branches begin, which gravity along the axis does not move). The suite requires both, the paper's and this one: `bound`
/// is the larger. The default Ω (38) and dead-zone (36) give 0.6 and 0.7, and the paper's
/// H = 0.7 meets both.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Lemma2 {
    /// The controller's H.
    pub h: f64,
    /// The paper's bound: the larger width of Ω in m_r·b_r and m_l·b_l.
    pub h_paper: f64,
    /// The bound from the true break points and Ω's slopes (see the type's comment).
    pub h_break_points: f64,
    /// max(h_paper, h_break_points).
    pub bound: f64,
    /// H ≥ bound (to 1e-9, relative).
    pub holds: bool,
}

impl Lemma2 {
    /// Lemma 2 for estimates named `names` with truth `truth`, Ω `bounds` and threshold
    /// `h`; none where the controller does not estimate the four dead-zone parameters.
    pub fn of(names: &[String], dz: &DeadZone, bounds: &Option<Bounds>, h: Option<f64>) -> Option<Self> {
        let h = h?;
        let (lo, hi) = bounds.as_ref()?;
        let at = |n: &str| {
            names
                .iter()
                .position(|x| x == n)
                .filter(|&i| i < lo.len() && i < hi.len())
        };
        let (mr, mrbr, ml, mlbl) = (at("m_r")?, at("m_r*b_r")?, at("m_l")?, at("m_l*b_l")?);
        let h_paper = (hi[mrbr] - lo[mrbr]).max(hi[mlbl] - lo[mlbl]);
        let (b_r, b_l) = (dz.b_r, dz.b_l);
        let h_break_points = (hi[mr] * b_r - lo[mrbr]).max(hi[mlbl] - hi[ml] * b_l);
        let bound = h_paper.max(h_break_points);
        Some(Self {
            h,
            h_paper,
            h_break_points,
            bound,
            holds: h >= bound * (1.0 - 1e-9),
        })
    }
}

/// The model's truth of an estimate named `name` (the module comment's vocabulary), for an axis
/// `truth` behind the dead-zone `dz` (none: the X axis, whose dead-zone names have no truth).
pub fn truth_of(name: &str, truth: &AxisTruth, dz: Option<&DeadZone>) -> Option<f64> {
    match name {
        "B" => return Some(truth.b),
        "A" => return Some(truth.a),
        "E" => return Some(truth.e),
        // The nominal f_u: gravity along the axis, 0 on a horizontal one (see AxisTruth::theta).
        "f_N" => return Some(truth.gravity),
        _ => {}
    }
    let dz = dz?;
    let th = truth.theta(dz);
    match name {
        "m_r" => Some(th[2]),
        "m_r*b_r" => Some(th[3]),
        "m_l" => Some(th[4]),
        "m_l*b_l" => Some(th[5]),
        // C5's ê estimates the inverse slope 1/(E·m) of the (symmetric) dead-zone.
        "e" => Some(1.0 / (truth.e * dz.m_r)),
        _ => None,
    }
}

/// Descriptions of the estimates whose truth lies outside `(min, max)`.
pub fn outside(names: &[String], truth: &[Option<f64>], bounds: &Option<Bounds>) -> Vec<String> {
    let Some((lo, hi)) = bounds else { return vec![] };
    names
        .iter()
        .zip(truth)
        .enumerate()
        .filter_map(|(i, (n, t))| {
            t.filter(|t| i < lo.len() && (*t < lo[i] || *t > hi[i]))
                .map(|t| format!("{n} = {t:.4} not in [{}, {}]", lo[i], hi[i]))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The suite's Ω (38) is the paper's, as C3's defaults also have it.
    #[test]
    fn the_papers_omega_is_c3s_default() {
        let d = rust_ctrl::DiarcParams::default();
        for (i, (name, lo, hi)) in PAPER_OMEGA.iter().enumerate() {
            assert_eq!(*name, rust_ctrl::diarc::THETA_NAMES[i]);
            assert_eq!((*lo, *hi), (d.theta_min[i], d.theta_max[i]));
        }
    }
}
