//! # C3 as the paper writes it: a literal second implementation, for tests only
//!
//! The paper's equations written out as directly as they read, one line per equation, with
//! plain `Vec`s and loops: clarity over speed. It shares no code with `diarc.rs`,
//! `estimator.rs`, `deadzone.rs`, `law.rs` or `projection.rs`; only the interface types
//! (`Input`, `Update`) and the parameter struct `DiarcParams` (data: the gains, Ω, Γ(0))
//! come from the crate. `tests/differential.rs` feeds it and the fast `Diarc` the same
//! inputs and requires every tick's command, estimates, d̂_c and the monitor's decision to
//! agree.
//!
//! Where the paper leaves a choice open, this version takes the one `diarc.rs` and
//! `estimator.rs` document, named here where it is made:
//! - **order within a tick** (diarc.rs): (1) the new position completes the regression
//!   sample at t_{k−1}, which updates θ̂ if the monitor allows; (2) the law (12)-(14) and the
//!   inverse (4)-(6) use that θ̂; (3) d̂_c integrates (18) by explicit Euler, for the next tick;
//! - **the sample** (estimator.rs): ẍ(t_{k−1}) by the second difference, ẋ(t_{k−1}) by the
//!   central difference, the two inputs acting across t_{k−1} each half in its own side;
//! - **the filter** H_f(s) = 1/(τ_f s + 1) of (26)-(29), discretised exactly for a
//!   piecewise-constant input, on the raw regression (not on χ·(1));
//! - **the LS step** (30)-(31) over one period in the information form, written with the
//!   matrix-inversion lemma as the estimator's documentation writes it; covariance limiting
//!   by the Gershgorin bound against ρ_M; forgetting suspended past it;
//! - **Lemma 2's monitor**: an input is sure when |w_d| ≥ H; a sample is sure when both
//!   its inputs are (and |ẋ| ≥ v_min); it updates when it is sure and the filtered weight of
//!   unsure samples is at most `unsure_tol`;
//! - **(5)'s tie rule** at w_d = 0: κ₊ when v_prev is at least as near b̂_r as b̂_l.
//!
//! Not taken over: the fast estimator flushes filtered regressor entries below 1e-150 to
//! zero (a speed measure against subnormal numbers); here they decay as they are, which
//! moves θ̂ by less than 1e-150·|Γ|, far below the comparison's tolerance.
// Index loops on purpose: each reads as the sum or product over i, j that the paper writes.
#![allow(clippy::needless_range_loop)]

use rust_ctrl::diarc::DiarcParams;
use rust_ctrl::interface::{Input, Update};

/// What the literal C3 gives at one tick (what the differential test compares).
#[derive(Clone, Debug, PartialEq)]
pub struct TickOut {
    /// The command v (V).
    pub v: f64,
    /// θ̂ used by this tick's law.
    pub theta: Vec<f64>,
    /// d̂_c used by this tick's law.
    pub d_c: f64,
    /// Lemma 2's monitor: which regression updated θ̂ at this tick (None: no update).
    pub update: Update,
    /// w_d of this tick.
    pub w_d: f64,
}

/// C3, literally.
#[derive(Clone, Debug)]
pub struct LiteralC3 {
    p: DiarcParams,
    /// θ̂ = [B, A, m_r, m_r b_r, m_l, m_l b_l].
    theta: Vec<f64>,
    /// Γ, 6 × 6.
    gamma: Vec<Vec<f64>>,
    /// The filtered regressor φ_f and output y_f of (26)-(29).
    phi_f: Vec<f64>,
    y_f: f64,
    /// The filtered weight of unsure samples (starts at 1: nothing sure yet).
    unsure_f: f64,
    /// d̂_c of (18).
    d_c: f64,
    /// Encoder positions q_{k−1}, q_{k−2}, as many as have come (at most 2 kept).
    q: Vec<f64>,
    /// Inputs v_{k−1}, v_{k−2} and whether each was sure.
    u: Vec<(f64, bool)>,
    /// The previous command, for (5)'s tie rule.
    v_prev: f64,
}

/// S_f(ẋ) = (2/π)·atan(900·ẋ), the smooth friction shape of the paper's model (1).
pub fn s_f(xdot: f64) -> f64 {
    2.0 / std::f64::consts::PI * (900.0 * xdot).atan()
}

/// Gershgorin's bound of a square matrix: max over rows of Σ_j |M_ij|.
fn gershgorin(m: &[Vec<f64>]) -> f64 {
    let mut best = 0.0f64;
    for row in m {
        let mut sum = 0.0;
        for x in row {
            sum += x.abs();
        }
        best = best.max(sum);
    }
    best
}

impl LiteralC3 {
    /// C3 with `p` (Section IV's values by default), in its state at t = 0.
    pub fn new(p: DiarcParams) -> Self {
        let mut gamma = vec![vec![0.0; 6]; 6];
        for i in 0..6 {
            gamma[i][i] = p.gamma0[i];
        }
        Self {
            theta: p.theta0.to_vec(),
            gamma,
            phi_f: vec![0.0; 6],
            y_f: 0.0,
            unsure_f: 1.0,
            d_c: 0.0,
            q: vec![],
            u: vec![],
            v_prev: 0.0,
            p,
        }
    }

    /// One control tick.
    pub fn step(&mut self, input: &Input) -> TickOut {
        let p = self.p.clone();
        let ts = p.ts;

        // (1) Estimation: the position q_k completes the sample at t_{k−1}.
        let q_k = input.measured.x;
        let mut update = Update::None;
        if self.q.len() == 2 && self.u.len() == 2 {
            let (q1, q2) = (self.q[0], self.q[1]);
            // The sample at t_{k−1}: central velocity, second-difference acceleration.
            let xdot = (q_k - q2) / (2.0 * ts);
            let xddot = (q_k - 2.0 * q1 + q2) / (ts * ts);
            // (27) right and (33) left, zero-padded into one regression:
            // ẍ = −B ẋ − A S_f(ẋ) + m_r v − m_r b_r   (v ≥ 0)
            // ẍ = −B ẋ − A S_f(ẋ) + m_l v − m_l b_l   (v < 0)
            // with the two inputs acting across t_{k−1}, each half in its own side.
            let mut phi = [-xdot, -s_f(xdot), 0.0, 0.0, 0.0, 0.0];
            let (mut right, mut left) = (false, false);
            for &(v, _) in &self.u {
                if v >= 0.0 {
                    phi[2] += v / 2.0;
                    phi[3] -= 1.0 / 2.0;
                    right = true;
                } else {
                    phi[4] += v / 2.0;
                    phi[5] -= 1.0 / 2.0;
                    left = true;
                }
            }
            // Lemma 2: the sample is sure when both its inputs were (|w_d| ≥ H).
            let sure = self.u[0].1 && self.u[1].1 && xdot.abs() >= p.ls.v_min;
            // (26)-(29): H_f(s) = 1/(τ_f s + 1), exact for a piecewise-constant input.
            let a = (-ts / p.ls.tau_f).exp();
            for i in 0..6 {
                self.phi_f[i] = a * self.phi_f[i] + (1.0 - a) * phi[i];
            }
            self.y_f = a * self.y_f + (1.0 - a) * xddot;
            self.unsure_f = a * self.unsure_f + (1.0 - a) * if sure { 0.0 } else { 1.0 };
            if sure && self.unsure_f <= p.ls.unsure_tol {
                self.least_squares_step();
                update = match (right, left) {
                    (true, false) => Update::Right,
                    (false, true) => Update::Left,
                    _ => Update::Both,
                };
            }
        }
        let th = self.theta.clone();

        // (2) The control law (12), (14) with the desired compensation.
        let r = &input.reference;
        let x_tilde = input.measured.x - r.x; //                      (12)
        let x_tilde_dot = input.measured.v - r.v;
        let s = x_tilde_dot + p.lambda * x_tilde; //                  (12)
        let phi_d = [-r.v, -s_f(r.v)]; //                             (14): φ_d = [−ẋ_d, −S_f(ẋ_d)]
        let theta_p = [th[0], th[1]]; //                              θ̂_p = [B̂, Â]
        let w_da1 = -(p.lambda * x_tilde_dot - r.a) - (phi_d[0] * theta_p[0] + phi_d[1] * theta_p[1]); // (14)
        let w_da2 = -self.d_c; //                                     (18)
        let w_ds = -p.k_s * s; //                                     w_ds = −k_s s
        let w_d = w_da1 + w_da2 + w_ds; //                            (13)

        // The dead-zone inverse (4) with (5)-(6): b̂_r = (m_r b_r)^/m̂_r, b̂_l = (m_l b_l)^/m̂_l.
        let (b_r, b_l) = (th[3] / th[2], th[5] / th[4]);
        let kappa_plus = if w_d > 0.0 {
            true //                                                   (5): κ₊ = 1 for w_d > 0
        } else if w_d < 0.0 {
            false //                                                  (6): κ₋ = 1 for w_d < 0
        } else {
            (self.v_prev - b_l).abs() >= (self.v_prev - b_r).abs() // (5)'s tie at w_d = 0
        };
        let v = if kappa_plus {
            (w_d + th[3]) / th[2] //                                  (4), right branch
        } else {
            (w_d + th[5]) / th[4] //                                  (4), left branch
        };

        // (3) Fast adaptation (18): d̂̇_c = Proj(γ s), explicit Euler, |d̂_c| ≤ d_cM.
        let d_c_used = self.d_c;
        let next = self.d_c + ts * p.gamma * s;
        self.d_c = next.max(-p.d_cm).min(p.d_cm);

        // The history the next sample needs (Lemma 2's flag with each input).
        self.q.insert(0, q_k);
        self.q.truncate(2);
        self.u.insert(0, (v, w_d.abs() >= p.h));
        self.u.truncate(2);
        self.v_prev = v;
        TickOut {
            v,
            theta: th,
            d_c: d_c_used,
            update,
            w_d,
        }
    }

    /// The filtered least squares (30)-(31) over one period, with forgetting α, covariance
    /// limiting at ρ_M and projection onto Ω (38):
    /// Γ ← Γ/(1 − αTs) (while the Gershgorin bound of Γ is at most ρ_M);
    /// g = Γφ_f; Γ ← Γ − c g gᵀ/(1 + c φ_fᵀg), c = Ts/(1 + ν φ_fᵀΓφ_f);
    /// θ̂ ← Proj_Ω(θ̂ − c Γ φ_f ς), ς = φ_fᵀθ̂ − y_f, with the updated Γ.
    fn least_squares_step(&mut self) {
        let p = &self.p;
        let phi = self.phi_f.clone();
        // Forgetting, suspended while λ_max(Γ) may exceed ρ_M (31).
        if gershgorin(&self.gamma) <= p.ls.rho_m {
            for row in self.gamma.iter_mut() {
                for x in row.iter_mut() {
                    *x /= 1.0 - p.ls.alpha * p.ts;
                }
            }
        }
        let g: Vec<f64> = (0..6)
            .map(|i| (0..6).map(|j| self.gamma[i][j] * phi[j]).sum())
            .collect();
        let phi_g: f64 = (0..6).map(|i| phi[i] * g[i]).sum();
        let c = p.ts / (1.0 + p.ls.nu * phi_g); //                    the normalisation n of (30)
        for i in 0..6 {
            for j in 0..6 {
                self.gamma[i][j] -= c * g[i] * g[j] / (1.0 + c * phi_g);
            }
        }
        let varsigma: f64 = (0..6).map(|i| phi[i] * self.theta[i]).sum::<f64>() - self.y_f; // ς
        let gamma_phi: Vec<f64> = (0..6)
            .map(|i| (0..6).map(|j| self.gamma[i][j] * phi[j]).sum())
            .collect();
        for i in 0..6 {
            self.theta[i] -= c * gamma_phi[i] * varsigma; //          (30)
            self.theta[i] = self.theta[i].max(p.theta_min[i]).min(p.theta_max[i]); // Proj_Ω (38)
        }
    }
}
