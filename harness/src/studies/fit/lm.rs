//! Bounded Levenberg-Marquardt for multiple shooting: global parameters `p` (bounded) shared
//! by every segment, and each segment's own start-state correction `d_j = (Δx, Δẋ)` (the
//! shooting nodes), which only its own segment sees. It knows nothing of MuJoCo: a caller's
//! `eval` replays (parameter vector, segment, d) tasks and returns their residuals.
//!
//! The normal equations have an arrow shape, so the segments' corrections are eliminated
//! exactly by the Schur complement and the dense solve is only over `p`:
//!
//! ```text
//! A = Σ G_jᵀG_j    B_j = G_jᵀL_j    C_j = L_jᵀL_j    g = Σ G_jᵀr_j    h_j = L_jᵀr_j
//! S = A + λ·diag A − Σ B_j M_j⁻¹ B_jᵀ,    M_j = C_j + λ·diag C_j
//! S·δp = −(g − Σ B_j M_j⁻¹ h_j),          δd_j = −M_j⁻¹ (h_j + B_jᵀ δp)
//! ```
//!
//! G_j and L_j are forward differences: one replay per parameter and two per segment's
//! correction, at steps of `1e-5` of each bound interval and of fixed sizes (0.1 µm,
//! 10 µm/s), all independent, so the caller runs them in parallel. A parameter on a bound
//! whose gradient pushes out of it is held there for the step (projected LM); a step that
//! does not lower the cost raises λ fourfold, an accepted one lowers it threefold.
//!
//! Between fresh differences, Broyden's rank-one updates keep the Jacobian (see
//! [`Problem::solve`]), so most iterations cost one replay per segment.
//!
//! At the optimum `S` at λ = 0 is the information of `p` with the corrections marginalised.
//! A replay's error drifts, so the residuals of one segment are strongly correlated and
//! `σ²·S⁻¹` would be far too confident; the covariance is the cluster-robust (sandwich) one
//! with each segment a cluster, `S⁻¹ (Σ s_j s_jᵀ) S⁻¹ · J/(J − n)`, `s_j` segment j's
//! reduced score (J segments, n parameters): what the spread of the segments says. Where it
//! stops, [`Solution::remaining`] is the Gauss-Newton step still left, the caller's to count.
//!
//! The Jacobian's blocks, by differences and by Broyden's updates, are the `jacobian` module's.
//!
//! Determinism: the tasks' results come back in task order and every sum runs in segment
//! order, so the fit is the same bit for bit on any number of threads.
use nalgebra::{DMatrix, DVector, Matrix2, Vector2};

use super::jacobian::Blocks;
use super::stop::Stop;

/// The shooting nodes' corrections (m, m/s) and each segment's residuals there.
pub(super) type Nodes = (Vec<[f64; 2]>, Vec<Vec<f64>>);

/// One replay: (parameter vector's index, segment, the segment's start correction).
pub type Task = (usize, usize, [f64; 2]);

/// The replays of a list of tasks for a list of parameter vectors: each task's residuals,
/// in task order.
pub type Eval<'a, E> = dyn Fn(&[Vec<f64>], &[Task]) -> Result<Vec<Vec<f64>>, E> + Sync + 'a;

/// What the optimiser is given.
pub struct Problem<'a, E> {
    /// Bounds of each parameter.
    pub lo: Vec<f64>,
    /// Upper bounds.
    pub hi: Vec<f64>,
    /// The segments' count.
    pub segments: usize,
    /// Residuals of each task, in task order, for the given parameter vectors.
    pub eval: &'a Eval<'a, E>,
    /// Whether segments' start corrections are fitted (else they stay 0).
    pub shoot: bool,
    /// The largest start correction (m, m/s): the estimate's own uncertainty, a few
    /// times over. A carriage held by static friction hardly sees a velocity error, and
    /// the linearised problem would otherwise answer a model error with a velocity of
    /// m/s that breaks it loose.
    pub d_bound: [f64; 2],
    /// Most iterations.
    pub max_iterations: usize,
    /// Converged when the Gauss-Newton step at a freshly differenced Jacobian would lower
    /// the cost by less than this many times the residuals' variance (the parameters are
    /// then within about √(2·tolerance) standard errors of the optimum), or when two
    /// accepted steps in a row gained less than that (a stall at the finite differences'
    /// noise floor), or when that prediction is no lower by this than at the previous fresh
    /// Jacobian: a model whose minimum the steps no longer approach, which
    /// [`Solution::remaining`] then measures. The test is on σ², not on the cost's relative
    /// decrease, which is blind to N (one standard error is a relative change of 1/N).
    /// Measurements: docs/src/design/fit.md, "When the fit stops".
    pub tolerance: f64,
    /// Converged, too, when an accepted step lowers the cost by less than this fraction of
    /// it: for a phase that only has to find the basin (0: never).
    pub rel_tolerance: f64,
    /// Called after each iteration.
    pub on_iteration: &'a (dyn Fn(&TracePoint) + Sync),
}

impl<E> std::fmt::Debug for Problem<'_, E> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Problem")
            .field("lo", &self.lo)
            .field("hi", &self.hi)
            .field("segments", &self.segments)
            .field("shoot", &self.shoot)
            .finish_non_exhaustive()
    }
}

/// One iteration of the trace.
#[derive(Clone, Debug, serde::Serialize)]
pub struct TracePoint {
    /// Its number (0: the start).
    pub iteration: usize,
    /// The sum of squared residuals (m²).
    pub cost: f64,
    /// λ after it.
    pub lambda: f64,
    /// The parameters after it.
    pub params: Vec<f64>,
    /// Replays so far.
    pub rollouts: usize,
}

/// What the optimiser found.
#[derive(Clone, Debug)]
pub struct Solution {
    /// The parameters.
    pub p: Vec<f64>,
    /// Each segment's start correction.
    pub d: Vec<[f64; 2]>,
    /// The sum of squared residuals.
    pub cost: f64,
    /// Residuals counted.
    pub residuals: usize,
    /// `S` at the optimum, λ = 0 (the information of p, corrections marginalised).
    pub information: DMatrix<f64>,
    /// Σ s_j s_jᵀ of the segments' reduced scores at the optimum (see [`Problem::solve`]).
    pub meat: DMatrix<f64>,
    /// The Gauss-Newton step (λ = 0, the corrections marginalised) at the end's fresh
    /// Jacobian: how far the quadratic model of the cost puts its minimum from `p` (0 for a
    /// parameter held on its bound). A converged fit on a smooth cost has it well inside a
    /// standard error; on a replay's cost, rough at that scale, the optimiser can stall
    /// short of it.
    pub remaining: Vec<f64>,
    /// Iterations taken.
    pub iterations: usize,
    /// Replays made.
    pub rollouts: usize,
    /// Why it stopped: [`Stop::Stalled`] where it converged on a stalled model (see
    /// [`Problem::tolerance`]: a fresh Jacobian's prediction no lower than the one before,
    /// [`Solution::remaining`] left).
    pub stop: Stop,
    /// The trace.
    pub trace: Vec<TracePoint>,
}

/// Fixed finite-difference steps of a segment's start correction (m, m/s).
pub(super) const FD_STATE: [f64; 2] = [1e-7, 1e-5];

/// Accepted steps on Broyden's updates before the Jacobian is differenced afresh.
const REFRESH: usize = 8;

/// The arrow-shaped normal equations at one point.
struct Normal {
    a: DMatrix<f64>,
    g: DVector<f64>,
    b: Vec<DMatrix<f64>>,
    c: Vec<Matrix2<f64>>,
    h: Vec<Vector2<f64>>,
    cost: f64,
}

fn cost_of(r: &[Vec<f64>]) -> f64 {
    r.iter().flat_map(|s| s.iter()).map(|e| e * e).sum()
}

impl<E> Problem<'_, E> {
    /// Minimises from `p0` (inside the bounds) and the corrections `d0` (none: all 0).
    ///
    /// The Jacobian is differenced afresh at the start, every `REFRESH` (8) accepted steps,
    /// after a step it failed to predict, and at the end (for the covariance); between,
    /// each accepted step updates it by Broyden's rank-one formula, per segment (a
    /// segment's residuals depend on p and its own correction only), in the parameters
    /// scaled by their bound intervals. So most iterations cost one replay per segment
    /// instead of one per parameter and segment.
    pub fn solve(&self, p0: &[f64], d0: Option<&[[f64; 2]]>) -> Result<Solution, E> {
        let mut p = p0.to_vec();
        let mut rollouts = 0;
        let (mut d, known) = match d0 {
            Some(d) => (d.to_vec(), None),
            None if self.shoot => {
                let (d, r) = self.nodes(&p, 4, &mut rollouts)?;
                (d, Some(r))
            }
            None => (vec![[0.0; 2]; self.segments], None),
        };
        let mut lambda = 1e-3;
        let mut trace = vec![];
        let mut blocks = self.differenced(&p, &d, known, &mut rollouts)?;
        let mut fresh = 0;
        let mut nq = self.normal(&blocks);
        trace.push(self.point(0, nq.cost, lambda, &p, rollouts));
        let mut stop = Stop::MaxIterations;
        let mut iterations = 0;
        let mut small = 0;
        let mut prediction: Option<f64> = None;
        let mut stalled = false;
        'outer: while iterations < self.max_iterations {
            iterations += 1;
            let mut tries = 0;
            let (p1, d1, r1, c1) = loop {
                let (p1, d1) = self.step(&nq, &p, &d, lambda);
                let tasks: Vec<Task> = (0..self.segments).map(|j| (0, j, d1[j])).collect();
                let r1 = (self.eval)(std::slice::from_ref(&p1), &tasks);
                rollouts += self.segments;
                // A replay that diverges is a step too far.
                let c1 = r1.as_ref().map_or(f64::INFINITY, |r| cost_of(r));
                if c1 < nq.cost {
                    lambda = (lambda / 3.0).max(1e-12);
                    break (p1, d1, r1.ok().expect("finite cost"), c1);
                }
                lambda *= 4.0;
                tries += 1;
                if fresh > 0 && tries >= 2 {
                    // Broyden's Jacobian mispredicts twice: difference it afresh.
                    blocks = self.differenced(&p, &d, Some(std::mem::take(&mut blocks.r)), &mut rollouts)?;
                    fresh = 0;
                    tries = 0;
                    nq = self.normal(&blocks);
                    continue;
                }
                if tries == 10 {
                    stop = Stop::Converged;
                    break 'outer;
                }
            };
            let decrease = (nq.cost - c1) / nq.cost.max(f64::MIN_POSITIVE);
            let cost_before = nq.cost;
            let dp: Vec<f64> = p1.iter().zip(&p).map(|(a, b)| a - b).collect();
            let dd: Vec<[f64; 2]> = d1.iter().zip(&d).map(|(a, b)| [a[0] - b[0], a[1] - b[1]]).collect();
            p = p1;
            d = d1;
            fresh += 1;
            if fresh >= REFRESH || decrease < 1e-4 {
                blocks = self.differenced(&p, &d, Some(r1), &mut rollouts)?;
                fresh = 0;
            } else {
                self.broyden(&mut blocks, &dp, &dd, r1);
            }
            nq = self.normal(&blocks);
            trace.push(self.point(iterations, nq.cost, lambda, &p, rollouts));
            (self.on_iteration)(trace.last().expect("pushed"));
            // In units of the residuals' variance: what the step gained, what a Gauss-Newton
            // step at a fresh Jacobian would. Two gains below the tolerance in a row are a
            // stall at the Jacobian's noise floor, where the prediction never gets there.
            let n_res: usize = blocks.r.iter().map(Vec::len).sum();
            let sigma2 = nq.cost / n_res.max(1) as f64;
            let gained = (cost_before - nq.cost) / sigma2.max(f64::MIN_POSITIVE);
            small = if gained < self.tolerance { small + 1 } else { 0 };
            // At a fresh Jacobian, the Gauss-Newton prediction: under the tolerance, the
            // optimum; no lower by the tolerance than at the last fresh one, a model whose
            // minimum the steps no longer approach (they gain from the cost's roughness at
            // the scale of a standard error), where [`Solution::remaining`] says how far it is.
            let at_model_minimum = fresh == 0 && {
                let now = self.predicted(&nq, &p, n_res);
                stalled = now >= self.tolerance
                    && self.tolerance > 0.0
                    && prediction.is_some_and(|before| now > before - self.tolerance);
                prediction = Some(now);
                now < self.tolerance || stalled
            };
            if small >= 2 || decrease < self.rel_tolerance || at_model_minimum {
                stop = if stalled { Stop::Stalled } else { Stop::Converged };
                break;
            }
        }
        if fresh > 0 {
            blocks = self.differenced(&p, &d, Some(std::mem::take(&mut blocks.r)), &mut rollouts)?;
            nq = self.normal(&blocks);
        }
        let (information, _, minv) = self.schur(&nq, 0.0, &[]);
        let meat = self.meat(&blocks, &nq, &minv);
        let remaining = self
            .gauss_newton(&nq, &p)
            .map_or_else(|| vec![0.0; p.len()], |(dp, _)| dp.iter().copied().collect());
        Ok(Solution {
            p,
            d,
            cost: nq.cost,
            residuals: blocks.r.iter().map(Vec::len).sum(),
            information,
            meat,
            remaining,
            iterations,
            rollouts,
            stop,
            trace,
        })
    }

    /// The cost decrease the Gauss-Newton step (λ = 0) predicts, over the residuals'
    /// variance.
    fn predicted(&self, nq: &Normal, p: &[f64], residuals: usize) -> f64 {
        let Some((dp, rhs)) = self.gauss_newton(nq, p) else {
            return f64::INFINITY;
        };
        let sigma2 = nq.cost / residuals.max(1) as f64;
        0.5 * rhs.dot(&dp) / sigma2.max(f64::MIN_POSITIVE)
    }

    /// The Gauss-Newton step in p (λ = 0, the parameters on a bound held) and the reduced
    /// right-hand side it solves for; none where `S` is singular.
    fn gauss_newton(&self, nq: &Normal, p: &[f64]) -> Option<(DVector<f64>, DVector<f64>)> {
        let held = self.held(nq, p);
        let (s, rhs, _) = self.schur(nq, 0.0, &held);
        let dp = s
            .clone()
            .cholesky()
            .map(|c| c.solve(&rhs))
            .or_else(|| s.lu().solve(&rhs))?;
        Some((dp, rhs))
    }

    /// The parameters held for a step: on a bound with the descent direction (−g) pointing
    /// out of it.
    fn held(&self, nq: &Normal, p: &[f64]) -> Vec<bool> {
        (0..p.len())
            .map(|i| (p[i] <= self.lo[i] && nq.g[i] > 0.0) || (p[i] >= self.hi[i] && nq.g[i] < 0.0))
            .collect()
    }

    /// Each segment's start correction for the parameters `p`, alone: a damped
    /// Gauss-Newton of two unknowns per segment, each segment with its own damping,
    /// `iterations` of them. Where the joint problem then starts, its step is a step in p; and with p
    /// fitted, they are how a held-out segment is replayed from starts the plant explains.
    /// Returns the corrections and each segment's residuals there.
    pub(super) fn nodes(&self, p: &[f64], iterations: usize, rollouts: &mut usize) -> Result<Nodes, E> {
        let n = self.segments;
        let mut d = vec![[0.0; 2]; n];
        let mut mu = vec![1e-3; n];
        let vectors = [p.to_vec()];
        let at = |d: &[[f64; 2]]| -> Vec<Task> { d.iter().enumerate().map(|(j, dj)| (0, j, *dj)).collect() };
        // Each segment's residuals at its correction, and its Gauss-Newton pieces there
        // (none: to be differenced). A replay is deterministic, so a segment whose trial
        // failed keeps both for its next, more damped trial, and one whose trial succeeded
        // keeps the trial's residuals: three replays an iteration where there were four, and
        // one where the trial failed.
        let mut r0 = (self.eval)(&vectors, &at(&d))?;
        *rollouts += n;
        let mut pieces: Vec<Option<(Matrix2<f64>, Vector2<f64>)>> = vec![None; n];
        for _ in 0..iterations {
            let stale: Vec<usize> = (0..n).filter(|&j| pieces[j].is_none()).collect();
            let tasks: Vec<Task> = stale
                .iter()
                .flat_map(|&j| {
                    let dj = d[j];
                    [
                        (0, j, [dj[0] + FD_STATE[0], dj[1]]),
                        (0, j, [dj[0], dj[1] + FD_STATE[1]]),
                    ]
                })
                .collect();
            let out = (self.eval)(&vectors, &tasks)?;
            *rollouts += tasks.len();
            for (k, &j) in stale.iter().enumerate() {
                let (r, rx, rv) = (&r0[j], &out[2 * k], &out[2 * k + 1]);
                let (mut c, mut h) = (Matrix2::zeros(), Vector2::zeros());
                for k in 0..r.len() {
                    let l = Vector2::new((rx[k] - r[k]) / FD_STATE[0], (rv[k] - r[k]) / FD_STATE[1]);
                    c += l * l.transpose();
                    h += l * r[k];
                }
                pieces[j] = Some((c, h));
            }
            let b = self.d_bound;
            let trial: Vec<[f64; 2]> = (0..n)
                .map(|j| {
                    let (mut c, h) = pieces[j].expect("differenced above");
                    c[(0, 0)] *= 1.0 + mu[j];
                    c[(1, 1)] *= 1.0 + mu[j];
                    let step = c.try_inverse().map_or(Vector2::zeros(), |ci| -(ci * h));
                    [
                        (d[j][0] + step[0]).clamp(-b[0], b[0]),
                        (d[j][1] + step[1]).clamp(-b[1], b[1]),
                    ]
                })
                .collect();
            let r1 = (self.eval)(&vectors, &at(&trial))?;
            *rollouts += n;
            for (j, r1j) in r1.into_iter().enumerate() {
                let before: f64 = r0[j].iter().map(|e| e * e).sum();
                let after: f64 = r1j.iter().map(|e| e * e).sum();
                if after < before {
                    d[j] = trial[j];
                    r0[j] = r1j;
                    pieces[j] = None;
                    mu[j] = (mu[j] / 3.0).max(1e-9);
                } else {
                    mu[j] *= 10.0;
                }
            }
        }
        Ok((d, r0))
    }

    fn point(&self, iteration: usize, cost: f64, lambda: f64, p: &[f64], rollouts: usize) -> TracePoint {
        TracePoint {
            iteration,
            cost,
            lambda,
            params: p.to_vec(),
            rollouts,
        }
    }

    /// Forward-difference step of parameter `i` at `p`: into the interval.
    pub(super) fn fd_step(&self, p: &[f64], i: usize) -> f64 {
        let h = 1e-5 * (self.hi[i] - self.lo[i]);
        if p[i] + h > self.hi[i] { -h } else { h }
    }

    pub(super) fn locals(&self) -> usize {
        if self.shoot { 2 } else { 0 }
    }

    /// The normal equations' blocks from the Jacobian's.
    fn normal(&self, bl: &Blocks) -> Normal {
        let n = self.lo.len();
        let mut nq = Normal {
            a: DMatrix::zeros(n, n),
            g: DVector::zeros(n),
            b: Vec::with_capacity(self.segments),
            c: Vec::with_capacity(self.segments),
            h: Vec::with_capacity(self.segments),
            cost: 0.0,
        };
        for j in 0..self.segments {
            let rv = DVector::from_column_slice(&bl.r[j]);
            let (gj, lj) = (&bl.g[j], &bl.l[j]);
            nq.a += gj.tr_mul(gj);
            nq.g += gj.tr_mul(&rv);
            let c = lj.tr_mul(lj);
            let h = lj.tr_mul(&rv);
            nq.b.push(gj.tr_mul(lj));
            nq.c.push(Matrix2::new(c[(0, 0)], c[(0, 1)], c[(1, 0)], c[(1, 1)]));
            nq.h.push(Vector2::new(h[0], h[1]));
            nq.cost += rv.norm_squared();
        }
        nq
    }

    /// Σ s_j s_jᵀ of the segments' reduced scores `s_j = G_jᵀr_j − B_j C_j⁻¹ h_j`: the
    /// middle of the covariance that takes each segment's residuals as one correlated
    /// cluster (a replay's error drifts, so its residuals are anything but independent).
    fn meat(&self, bl: &Blocks, nq: &Normal, minv: &[Matrix2<f64>]) -> DMatrix<f64> {
        let n = self.lo.len();
        let mut m = DMatrix::zeros(n, n);
        for (j, mj) in minv.iter().enumerate() {
            let rv = DVector::from_column_slice(&bl.r[j]);
            let mut s = bl.g[j].tr_mul(&rv);
            let ch = mj * nq.h[j];
            s -= &nq.b[j] * DVector::from_column_slice(ch.as_slice());
            m += &s * s.transpose();
        }
        m
    }

    /// `S` and the reduced right-hand side at λ, parameters `held` out (their rows and
    /// columns replaced by the identity, their right-hand side 0), and each segment's M⁻¹.
    fn schur(&self, nq: &Normal, lambda: f64, held: &[bool]) -> (DMatrix<f64>, DVector<f64>, Vec<Matrix2<f64>>) {
        let n = nq.g.len();
        let mut s = nq.a.clone();
        for i in 0..n {
            s[(i, i)] += lambda * nq.a[(i, i)].max(1e-30);
        }
        let mut rhs = -nq.g.clone();
        let mut minv = Vec::with_capacity(self.segments);
        for j in 0..self.segments {
            let c = nq.c[j];
            let m = if self.shoot {
                Matrix2::new(
                    c[(0, 0)] * (1.0 + lambda) + 1e-30,
                    c[(0, 1)],
                    c[(1, 0)],
                    c[(1, 1)] * (1.0 + lambda) + 1e-30,
                )
                .try_inverse()
                .unwrap_or_else(Matrix2::zeros)
            } else {
                Matrix2::zeros()
            };
            let bj = &nq.b[j];
            let bm = bj * DMatrix::from_column_slice(2, 2, m.as_slice());
            s -= &bm * bj.transpose();
            rhs += &bm * DVector::from_column_slice(nq.h[j].as_slice());
            minv.push(m);
        }
        for (i, &hold) in held.iter().enumerate() {
            if hold {
                for k in 0..n {
                    s[(i, k)] = 0.0;
                    s[(k, i)] = 0.0;
                }
                s[(i, i)] = 1.0;
                rhs[i] = 0.0;
            }
        }
        (s, rhs, minv)
    }

    /// The damped step from (p, d), projected into the bounds.
    fn step(&self, nq: &Normal, p: &[f64], d: &[[f64; 2]], lambda: f64) -> (Vec<f64>, Vec<[f64; 2]>) {
        let n = p.len();
        let held = self.held(nq, p);
        let (s, rhs, minv) = self.schur(nq, lambda, &held);
        let dp = s
            .clone()
            .cholesky()
            .map(|c| c.solve(&rhs))
            .or_else(|| s.lu().solve(&rhs))
            .unwrap_or_else(|| DVector::zeros(n));
        let p1: Vec<f64> = (0..n).map(|i| (p[i] + dp[i]).clamp(self.lo[i], self.hi[i])).collect();
        // The corrections follow the step actually taken.
        let taken = DVector::from_iterator(n, (0..n).map(|i| p1[i] - p[i]));
        let d1 = (0..self.segments)
            .map(|j| {
                if !self.shoot {
                    return d[j];
                }
                let bt = nq.b[j].tr_mul(&taken);
                let v = -(minv[j] * (nq.h[j] + Vector2::new(bt[0], bt[1])));
                let b = self.d_bound;
                [(d[j][0] + v[0]).clamp(-b[0], b[0]), (d[j][1] + v[1]).clamp(-b[1], b[1])]
            })
            .collect();
        (p1, d1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Segments of `y = a·exp(−b·t) + x0_j + v0_j·t` with unknown a, b and per-segment
    /// offsets: the fit finds a and b and the offsets, and the covariance is sensible.
    #[test]
    fn finds_shared_parameters_under_per_segment_offsets() {
        let truth = [2.0, 3.0];
        let offsets: Vec<[f64; 2]> = (0..5).map(|j| [1e-7 * j as f64, -2e-5 * j as f64]).collect();
        let ts: Vec<f64> = (0..50).map(|k| k as f64 * 0.02).collect();
        let model = |p: &[f64], j: usize, d: [f64; 2]| -> Vec<f64> {
            ts.iter()
                .map(|&t| {
                    let y = p[0] * (-p[1] * t).exp() + d[0] + d[1] * t;
                    let m = truth[0] * (-truth[1] * t).exp() + offsets[j][0] + offsets[j][1] * t;
                    y - m
                })
                .collect()
        };
        let eval = |v: &[Vec<f64>], tasks: &[Task]| -> Result<Vec<Vec<f64>>, ()> {
            Ok(tasks.iter().map(|&(i, j, d)| model(&v[i], j, d)).collect())
        };
        let problem = Problem {
            lo: vec![0.0, 0.5],
            hi: vec![5.0, 6.0],
            segments: 5,
            eval: &eval,
            shoot: true,
            d_bound: [1.0, 1.0],
            max_iterations: 50,
            tolerance: 1e-6,
            rel_tolerance: 0.0,
            on_iteration: &|_| {},
        };
        let s = problem.solve(&[1.0, 1.0], None).unwrap();
        assert!((s.p[0] - 2.0).abs() < 1e-6 && (s.p[1] - 3.0).abs() < 1e-6, "{:?}", s.p);
        for (j, d) in s.d.iter().enumerate() {
            assert!((d[0] - offsets[j][0]).abs() < 1e-9 && (d[1] - offsets[j][1]).abs() < 1e-7);
        }
        assert!(s.cost < 1e-16, "{}", s.cost);
        // At the optimum of an exact model no Gauss-Newton step is left.
        assert!(s.remaining.iter().all(|r| r.abs() < 1e-6), "{:?}", s.remaining);
        assert!(
            s.stop == Stop::Converged,
            "at the model's minimum, not stalled short of it"
        );
        // Bounded: with a ≤ 1.5 the fit ends on that bound.
        let bounded = Problem {
            hi: vec![1.5, 6.0],
            ..problem
        };
        let s = bounded.solve(&[1.0, 1.0], None).unwrap();
        assert_eq!(s.p[0], 1.5);
        // None left for the parameter held on its bound, though its free optimum is far.
        assert_eq!(s.remaining[0], 0.0);
    }
}
