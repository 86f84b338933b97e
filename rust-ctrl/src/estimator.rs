//! Filtered least squares with forgetting, covariance limiting and online condition
//! monitoring: the indirect part of the DIARC, eqs. (26)-(34) with (30)-(31).
//!
//! ## The estimation model, and how it is built from quantized positions
//! The plant (1) in its linear regions reads `ẍ = φᵀθ` with
//!
//! ```text
//! C3 (N = 6): φ = [−ẋ, −S_f(ẋ), v·χ_r, −χ_r, v·χ_l, −χ_l],   θ = [B, A, m_r, m_r b_r, m_l, m_l b_l]
//! C1/2/4 (N = 4): φ = [−ẋ, −S_f(ẋ), u, 1],                    θ = [B, A, E, f_N]
//! ```
//!
//! where `χ_r = 1` when the sample's `v` is on the right side (`v ≥ 0`), `χ_l = 1 − χ_r`:
//! the θ_r regression (27) and the θ_l regression (33) zero-padded into one 6-vector, so
//! that one least squares serves both cases and the filter may mix samples of both sides.
//!
//! **How ẍ is obtained** ([`Differences`]): from three consecutive encoder positions,
//! `ẍ(t_{k−1}) ≈ (q_k − 2q_{k−1} + q_{k−2})/Ts²`, paired with the *central* velocity
//! `(q_k − q_{k−2})/(2Ts)` of the same instant and with the mean of the two inputs
//! `v_{k−1}, v_{k−2}` that act across it (each half in its own side). The central velocity is
//! uncorrelated with the quantization noise of the second difference (their noise weights
//! `[1, 0, −1]` and `[1, −2, 1]` are orthogonal), which is what keeps the estimates unbiased
//! at 0.5 µm resolution; the backward velocity the controller uses would bias them.
//!
//! **The filter** `H_f(s) = 1/(τ_f s + 1)` (relative degree one, as (29) asks), discretised
//! exactly for a piecewise-constant input, is applied to every entry of φ and to `ẍ`. It is
//! applied to the *raw* regression, not to `χ·(1)` as a literal reading of (26)-(29) would:
//! multiplying by χ before filtering ties the data selection to the noisy measurements and
//! biases the estimates into the projection bounds.
//!
//! **Condition monitoring** (Lemma 2): a sample is *sure* when `|w_d| ≥ H` at both inputs
//! it involves. The monitor gates only the *update*: the filter also filters the unsure
//! indicator, which equals the weight that unsure samples carry in the filtered data, and
//! the estimator updates only when the current sample is sure and that weight is below
//! `unsure_tol` (0.1: see its documentation for why, and how much the results depend on
//! it). Otherwise θ̂ and Γ are held ("the parameter estimation would stop
//! updating until v(t) changes back to these regions").
//!
//! ## The least-squares law, discretised
//! (30)-(31) with `ς = φ_fᵀθ̂ − y_f`, `n = 1 + ν·φ_fᵀΓφ_f`, are integrated over one period in
//! the information form `Γ⁻¹ ← (1 − αTs)·Γ⁻¹ + (Ts/n)·φ_fφ_fᵀ` (forgetting `α`), which by the
//! matrix-inversion lemma is
//!
//! ```text
//! Γ ← Γ/(1 − αTs);   g = Γφ_f;   Γ ← Γ − c·g gᵀ/(1 + c·φ_fᵀg);   c = Ts/n
//! θ̂ ← Proj_Ω(θ̂ − c·Γφ_f·ς)           (the updated Γ: the exact recursive LS step)
//! ```
//!
//! This keeps Γ symmetric (re-symmetrised each step) and positive definite for every step
//! size, where an explicit Euler step of (31) would not. **Covariance limiting**: (31) sets
//! `Γ̇ = 0` once `λ_max(Γ) > ρ_M`; here the forgetting factor (the only term that can grow
//! Γ) is suspended while the Gershgorin bound of Γ (≥ λ_max, cheap and conservative)
//! exceeds ρ_M. The information term only shrinks Γ, so keeping it cannot break the bound.
//! `ρ_M` must lie well above Γ(0): with `ρ_M = Γ(0)` the covariance freezes at once and
//! the law degrades to a high-gain gradient law that does not converge.
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

use crate::error::{ParamError, check};
use crate::projection::BoxSet;

/// Settings of the filtered least squares (30)-(31) that the paper leaves open.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LsParams {
    /// Forgetting factor `α` (1/s), Section IV: 0.1.
    pub alpha: f64,
    /// Covariance limit `ρ_M` on the Gershgorin bound of Γ. Open in the paper; 1e4 sits an
    /// order above Γ(0) = 1000 so that forgetting acts for ~23 s of idle data before it stops.
    pub rho_m: f64,
    /// Normalisation `ν` of (30)-(31); `0` is the unnormalised law. Open in the paper;
    /// 0 because the information-form update above is stable without it, and ν = 1 slows
    /// convergence several-fold (φᵀΓφ ≈ 6000 at Γ(0)).
    pub nu: f64,
    /// Time constant `τ_f` (s) of `H_f(s) = 1/(τ_f s + 1)`. Open in the paper; 10 ms
    /// averages the second difference's quantization noise (≈ 9 m/s² raw) over 50 samples
    /// while keeping the regression responsive; 2 ms leaves estimates 2-18 % off.
    pub tau_f: f64,
    /// Largest weight that unsure samples may hold in the filtered data for an update.
    ///
    /// Open in the paper (which gates single samples). 0.1, because of what the encoder
    /// does to `w_d`: one count of velocity (0.0025 m/s) moves `w_d` by `k_s·0.0025 = 0.5`,
    /// so near `|w_d| ≈ H` the sure flag flickers tick by tick (in Exp. I the median run of
    /// sure ticks is one tick). A strict gate then starves the estimator (only ~10 % of
    /// ticks update at 1e-3), while most unsure samples are still valid (v outside the true
    /// band); a loose one lets dead-band samples bias it. Worst final C3 estimate error
    /// against MuJoCo's ground truth, Exp. I / Exp. II (`compare`, 1 substep), by value:
    /// 1e-3: 2.6 / 5.2 %, 1e-2: 2.0 / 3.9 %, 0.03: 2.0 / 2.9 %, **0.1: 1.5 / 2.2 %**,
    /// 0.2: 1.3 / 1.7 %, 0.4: 4.4 / 3.6 %, 1 (only the current samples gated): 7.1 / 7.1 %.
    pub unsure_tol: f64,
    /// Samples with |ẋ| below this speed (m/s) count as unsure too: near zero velocity any
    /// real friction (MuJoCo's constraint, stiction, Stribeck) differs from the assumed
    /// `S_f`, so the regression (1) does not hold there. 0 disables the gate.
    pub v_min: f64,
}

impl Default for LsParams {
    fn default() -> Self {
        Self {
            alpha: 0.1,
            rho_m: 1e4,
            nu: 0.0,
            tau_f: 0.01,
            unsure_tol: 0.1,
            v_min: 0.0,
        }
    }
}

impl LsParams {
    /// Every setting in range, naming `<prefix>.<field>`.
    pub fn validate(&self, prefix: &str) -> Result<(), ParamError> {
        check::non_negative(&format!("{prefix}.alpha"), self.alpha)?;
        check::positive(&format!("{prefix}.rho_m"), self.rho_m)?;
        check::non_negative(&format!("{prefix}.nu"), self.nu)?;
        check::positive(&format!("{prefix}.tau_f"), self.tau_f)?;
        check::positive(&format!("{prefix}.unsure_tol"), self.unsure_tol)?;
        check::non_negative(&format!("{prefix}.v_min"), self.v_min)?;
        Ok(())
    }
}

/// The sample that three encoder positions and two inputs give for instant `t_{k−1}`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// Central-difference velocity at `t_{k−1}`.
    pub xdot: f64,
    /// Second-difference acceleration at `t_{k−1}`.
    pub xddot: f64,
    /// The inputs acting before and after `t_{k−1}`: `u_{k−1}` and `u_{k−2}`.
    pub u: [f64; 2],
    /// Whether each of those inputs was sure (`|w_d| ≥ H`).
    pub sure: [bool; 2],
}

/// Rolling history of positions and inputs that yields one [`Sample`] per tick.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Differences {
    /// `q_{k−1}`, `q_{k−2}`.
    q: [f64; 2],
    /// `u_{k−1}`, `u_{k−2}` and their sure flags.
    u: [f64; 2],
    sure: [bool; 2],
    /// Number of positions pushed (saturating at 3).
    n: u8,
    inv_ts: f64,
}

impl Differences {
    /// An empty history for period `ts` (s).
    pub fn new(ts: f64) -> Self {
        Self {
            inv_ts: 1.0 / ts,
            ..Default::default()
        }
    }

    /// Forgets the history.
    pub fn reset(&mut self) {
        *self = Self::new(1.0 / self.inv_ts);
    }

    /// Takes `q_k`; returns the sample at `t_{k−1}` once two earlier positions and inputs exist.
    #[inline]
    pub fn push_position(&mut self, q_k: f64) -> Option<Sample> {
        let out = (self.n >= 2).then(|| Sample {
            xdot: 0.5 * (q_k - self.q[1]) * self.inv_ts,
            xddot: (q_k - 2.0 * self.q[0] + self.q[1]) * self.inv_ts * self.inv_ts,
            u: self.u,
            sure: self.sure,
        });
        self.q = [q_k, self.q[0]];
        self.n = (self.n + 1).min(3);
        out
    }

    /// Records the input `u_k` chosen at this tick and whether it was sure.
    #[inline]
    pub fn push_input(&mut self, u_k: f64, sure: bool) {
        self.u = [u_k, self.u[0]];
        self.sure = [sure, self.sure[0]];
    }
}

/// Filtered least squares over `N` parameters, with projection onto a box Ω.
#[derive(Clone, Debug, PartialEq)]
pub struct FilteredLs<const N: usize> {
    ts: f64,
    /// Filter pole `a = exp(−Ts/τ_f)`.
    a: f64,
    ls: LsParams,
    omega: BoxSet<N>,
    theta0: SVector<f64, N>,
    gamma0: SMatrix<f64, N, N>,
    // state
    theta: SVector<f64, N>,
    gamma: SMatrix<f64, N, N>,
    phi_f: SVector<f64, N>,
    y_f: f64,
    unsure_f: f64,
    /// Gershgorin bound of Γ, kept up to date by every change of Γ.
    cov_bound: f64,
    /// Projection onto Ω (always on, except to demonstrate a broken controller).
    project: bool,
}

impl<const N: usize> FilteredLs<N> {
    /// `theta0` must lie in `omega` and `gamma0_diag` be positive (Γ(0) positive definite).
    pub fn new(ts: f64, ls: LsParams, omega: BoxSet<N>, theta0: SVector<f64, N>, gamma0_diag: SVector<f64, N>) -> Self {
        let gamma0 = SMatrix::from_diagonal(&gamma0_diag);
        let mut s = Self {
            ts,
            a: (-ts / ls.tau_f).exp(),
            ls,
            omega,
            theta0,
            gamma0,
            theta: theta0,
            gamma: gamma0,
            phi_f: SVector::zeros(),
            y_f: 0.0,
            unsure_f: 1.0,
            cov_bound: 0.0,
            project: true,
        };
        s.reset();
        s
    }

    /// Estimates back to θ(0), Γ back to Γ(0); the filter memory starts empty (all unsure).
    pub fn reset(&mut self) {
        self.theta = self.theta0;
        self.gamma = self.gamma0;
        self.phi_f = SVector::zeros();
        self.y_f = 0.0;
        self.unsure_f = 1.0;
        self.cov_bound = gershgorin(&self.gamma);
    }

    /// Turns the projection off (a deliberate defect; see `Diarc::with_faults`).
    #[cfg(any(test, feature = "faults"))]
    pub(crate) fn disable_projection(&mut self) {
        self.project = false;
    }

    /// Turns covariance limiting off, ρ_M = ∞ (a deliberate defect; see `Diarc::with_faults`).
    #[cfg(any(test, feature = "faults"))]
    pub(crate) fn disable_covariance_limit(&mut self) {
        self.ls.rho_m = f64::INFINITY;
    }

    /// The estimates θ̂.
    #[inline]
    pub fn theta(&self) -> &SVector<f64, N> {
        &self.theta
    }

    /// The covariance Γ.
    #[inline]
    pub fn gamma(&self) -> &SMatrix<f64, N, N> {
        &self.gamma
    }

    /// Gershgorin bound of Γ: `max_i Σ_j |Γ_ij|` ≥ `λ_max(Γ)`.
    #[inline]
    pub fn cov_bound(&self) -> f64 {
        self.cov_bound
    }

    /// Whether a sample at speed `xdot` is usable by the friction model (`|ẋ| ≥ v_min`).
    #[inline]
    pub fn speed_ok(&self, xdot: f64) -> bool {
        xdot.abs() >= self.ls.v_min
    }

    /// Advances the filter by one sample without an update (the `filter_twice` defect; see
    /// `Diarc::with_faults`).
    #[cfg(any(test, feature = "faults"))]
    pub(crate) fn filter_only(&mut self, phi: &SVector<f64, N>, y: f64, sure: bool) {
        let b = 1.0 - self.a;
        self.phi_f = self.phi_f * self.a + phi * b;
        self.y_f = self.y_f * self.a + y * b;
        self.unsure_f = self.unsure_f * self.a + if sure { 0.0 } else { b };
    }

    /// Filters one raw regression sample `y = φᵀθ` and updates if the monitor allows.
    /// `sure` says whether this sample is surely in a linear region. Returns whether it updated.
    #[inline]
    pub fn push(&mut self, phi: &SVector<f64, N>, y: f64, sure: bool) -> bool {
        let b = 1.0 - self.a;
        self.phi_f = self.phi_f * self.a + phi * b;
        // A regressor column that stays zero (one dead-zone side unused for seconds) decays
        // geometrically into subnormal numbers, which cost ~100× per operation; flush them.
        for v in self.phi_f.iter_mut() {
            if v.abs() < 1e-150 {
                *v = 0.0;
            }
        }
        self.y_f = self.y_f * self.a + y * b;
        self.unsure_f = self.unsure_f * self.a + if sure { 0.0 } else { b };
        if !sure || self.unsure_f > self.ls.unsure_tol {
            return false;
        }
        self.update();
        true
    }

    /// One least-squares step (see the module documentation), written out over the upper
    /// triangle so that Γ stays exactly symmetric and the Gershgorin bound comes for free:
    /// `Γ ← f·Γ − (c·f²/(1 + c·f·φᵀΓφ))·(Γφ)(Γφ)ᵀ` with `f = 1/(1 − αTs)` (or 1 while the
    /// bound exceeds ρ_M), which is forgetting followed by the rank-one information update.
    #[inline]
    fn update(&mut self) {
        let phi = self.phi_f;
        let f = if self.cov_bound <= self.ls.rho_m {
            1.0 / (1.0 - self.ls.alpha * self.ts)
        } else {
            1.0
        };
        let g0 = self.gamma * phi; // Γφ before forgetting
        let phig0 = phi.dot(&g0);
        let c = self.ts / (1.0 + self.ls.nu * f * phig0);
        let denom = 1.0 + c * f * phig0;
        // θ̂ step uses the updated Γ: Γ_new·φ = f·g0/denom.
        let err = self.y_f - phi.dot(&self.theta);
        self.theta += g0 * (c * f * err / denom);
        if self.project {
            self.omega.project(&mut self.theta);
        }
        let k = c * f * f / denom;
        let mut rows = [0.0f64; N];
        for i in 0..N {
            for j in i..N {
                let v = f * self.gamma[(i, j)] - k * g0[i] * g0[j];
                self.gamma[(i, j)] = v;
                self.gamma[(j, i)] = v;
                rows[i] += v.abs();
                if j != i {
                    rows[j] += v.abs();
                }
            }
        }
        self.cov_bound = rows.iter().fold(0.0f64, |m, &r| m.max(r));
    }
}

/// `max_i Σ_j |M_ij|`, an upper bound of the largest eigenvalue of a symmetric matrix.
pub fn gershgorin<const N: usize>(m: &SMatrix<f64, N, N>) -> f64 {
    (0..N)
        .map(|i| (0..N).map(|j| m[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// A synthetic regression `y = φᵀθ + noise` with a rich φ: the estimator must find θ.
    #[test]
    fn recovers_known_theta_from_noisy_regression() {
        let names = ["a", "b", "c", "d"];
        let omega = BoxSet::new([-5.0; 4], [5.0; 4], &names, "t").unwrap();
        let truth = SVector::<f64, 4>::new(0.8, 0.23, 1.55, -0.3);
        let mut ls = FilteredLs::new(
            1e-3,
            LsParams {
                tau_f: 0.005,
                ..LsParams::default()
            },
            omega,
            SVector::from([0.0; 4]),
            SVector::from([1000.0; 4]),
        );
        // A deterministic pseudo-random noise (LCG), uniform in ±0.5.
        let mut state: u64 = 12345;
        let mut noise = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        for k in 0..200_000 {
            let t = k as f64 * 1e-3;
            let phi = SVector::<f64, 4>::new((1.3 * t).sin(), (0.7 * t).cos().signum(), 2.0 * (0.37 * t).sin(), 1.0);
            let y = phi.dot(&truth) + 0.2 * noise();
            ls.push(&phi, y, true);
        }
        for i in 0..4 {
            assert_relative_eq!(ls.theta()[i], truth[i], epsilon = 0.01);
        }
        // Γ stays symmetric positive definite, and the cached bound is the Gershgorin bound.
        let g = *ls.gamma();
        assert_relative_eq!(ls.cov_bound(), gershgorin(&g), max_relative = 1e-12);
        assert!(ls.cov_bound() >= g.symmetric_eigenvalues().max());
        assert_relative_eq!(g, g.transpose(), epsilon = 1e-12);
        assert!(g.symmetric_eigenvalues().iter().all(|&l| l > 0.0));
    }

    fn two_d(ls: LsParams, gamma0: [f64; 2]) -> FilteredLs<2> {
        let omega = BoxSet::new([-50.0; 2], [50.0; 2], &["a", "b"], "t").unwrap();
        FilteredLs::new(1e-3, ls, omega, SVector::from([0.5, -0.25]), SVector::from(gamma0))
    }

    /// One update is the closed form of the module documentation, checked against the
    /// information form it stands for: forgetting `Γ⁻¹ ← (1 − αTs)·Γ⁻¹`, then the rank-one
    /// information `+ c·φφᵀ` with the normalisation `c = Ts/(1 + ν·φᵀ(fΓ)φ)`, and
    /// `θ̂ ← θ̂ − c·Γ_new·φ·(φᵀθ̂ − y)`. α and ν are exaggerated (f = 1/(1 − αTs) = 1.25,
    /// ν = 0.5) so that every factor shows, where Section IV's α = 0.1, ν = 0 would hide them.
    #[test]
    fn one_update_is_the_recursive_least_squares_step() {
        let ls = LsParams {
            alpha: 200.0,
            nu: 0.5,
            ..LsParams::default()
        };
        // Γ's second row dominates, so its Gershgorin sum needs the off-diagonal term too.
        let mut est = two_d(ls, [2.0, 3.0]);
        est.gamma[(0, 1)] = 0.5;
        est.gamma[(1, 0)] = 0.5;
        est.cov_bound = gershgorin(&est.gamma);
        est.phi_f = SVector::from([1.5, -0.7]);
        est.y_f = 2.0;
        let (g0, th0, phi) = (est.gamma, est.theta, est.phi_f);
        est.update();
        let f = 1.0 / (1.0 - 200.0 * 1e-3);
        let c = 1e-3 / (1.0 + 0.5 * phi.dot(&(g0 * f * phi)));
        let info = (g0 * f).try_inverse().unwrap() + phi * phi.transpose() * c;
        let gamma = info.try_inverse().unwrap();
        let theta = th0 - gamma * phi * (c * (phi.dot(&th0) - 2.0));
        assert_relative_eq!(est.gamma, gamma, max_relative = 1e-12);
        assert_relative_eq!(est.theta, theta, max_relative = 1e-12);
        assert_relative_eq!(est.cov_bound(), gershgorin(&gamma), max_relative = 1e-12);
    }

    /// Covariance limiting: data that excite one direction only (φ = [1, 0], every sample
    /// sure) let forgetting grow Γ's other direction by f = 1/(1 − αTs) per update until its
    /// Gershgorin bound passes ρ_M; then forgetting stops and Γ no longer grows. With the
    /// limit off, the same data grow it on.
    #[test]
    fn forgetting_grows_the_unexcited_covariance_until_rho_m() {
        let ls = LsParams {
            alpha: 10.0,
            rho_m: 50.0,
            ..LsParams::default()
        };
        let mut est = two_d(ls, [1.0, 1.0]);
        let phi = SVector::from([1.0, 0.0]);
        let mut last = 0.0;
        let mut n = 0;
        for k in 0..5000 {
            let updated = est.push(&phi, 0.5, true);
            let g11 = est.gamma()[(1, 1)];
            if updated {
                n += 1;
                if est.cov_bound() <= 50.0 {
                    // Still below the limit: Γ₁₁ grew by exactly f at this update.
                    assert!(g11 > last, "tick {k}");
                }
            }
            last = g11;
        }
        let f: f64 = 1.0 / (1.0 - 10.0 * 1e-3);
        // Γ₁₁ (untouched by the information) is f^m for the m updates that forgot; it stops
        // at the first power of f past ρ_M, the only direction that can pass it.
        assert!(n > 1000);
        let g11 = est.gamma()[(1, 1)];
        assert!(g11 > 50.0 && g11 <= 50.0 * f * (1.0 + 1e-12), "Γ₁₁ = {g11}");
        let m = g11.ln() / f.ln();
        assert_relative_eq!(m, m.round(), epsilon = 1e-6);
        // Without the limit the same data take it past 1e10.
        let mut free = two_d(
            LsParams {
                rho_m: f64::INFINITY,
                ..ls
            },
            [1.0, 1.0],
        );
        for _ in 0..5000 {
            free.push(&phi, 0.5, true);
        }
        assert!(free.gamma()[(1, 1)] > 1e10, "{}", free.gamma()[(1, 1)]);
        // The excited direction still learns: θ̂_0 → 0.5.
        assert_relative_eq!(est.theta()[0], 0.5, epsilon = 1e-6);
    }

    /// The speed gate: |ẋ| ≥ v_min is usable, below is not; v_min = 0 takes every sample.
    #[test]
    fn the_speed_gate_refuses_samples_below_v_min() {
        let gated = two_d(
            LsParams {
                v_min: 1e-3,
                ..LsParams::default()
            },
            [1.0; 2],
        );
        assert!(gated.speed_ok(1e-3) && gated.speed_ok(-2e-3));
        assert!(!gated.speed_ok(0.999e-3) && !gated.speed_ok(0.0));
        assert!(two_d(LsParams::default(), [1.0; 2]).speed_ok(0.0));
    }

    #[test]
    fn unsure_samples_hold_the_estimate() {
        let names = ["a", "b"];
        let omega = BoxSet::new([-5.0; 2], [5.0; 2], &names, "t").unwrap();
        let mut ls = FilteredLs::new(
            1e-3,
            LsParams::default(),
            omega,
            SVector::from([0.5, 0.5]),
            SVector::from([1000.0; 2]),
        );
        for _ in 0..1000 {
            assert!(!ls.push(&SVector::from([1.0, 2.0]), 7.0, false));
        }
        assert_eq!(ls.theta(), &SVector::from([0.5, 0.5]));
    }

    #[test]
    fn differences_give_central_velocity_and_second_difference() {
        let ts = 0.5;
        let mut d = Differences::new(ts);
        // q = t²: velocity 2t, acceleration 2.
        assert!(d.push_position(0.0).is_none());
        d.push_input(1.0, true);
        assert!(d.push_position(0.25).is_none());
        d.push_input(2.0, false);
        let s = d.push_position(1.0).unwrap();
        assert_relative_eq!(s.xdot, 1.0);
        assert_relative_eq!(s.xddot, 2.0);
        assert_eq!(s.u, [2.0, 1.0]);
        assert_eq!(s.sure, [false, true]);
    }
}
