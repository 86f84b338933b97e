//! The Jacobian's blocks of [`super::lm`], per segment: by forward differences (every
//! replay of a pass at once, in parallel through the caller's `eval`) and by Broyden's
//! rank-one updates between them.
use nalgebra::DMatrix;

use super::lm::{FD_STATE, Problem};

/// The residuals and the Jacobian's blocks per segment, at one point.
pub(super) struct Blocks {
    pub(super) r: Vec<Vec<f64>>,
    pub(super) g: Vec<DMatrix<f64>>,
    pub(super) l: Vec<DMatrix<f64>>,
}

impl<E> Problem<'_, E> {
    /// Residuals and the Jacobian's blocks at (p, d) by forward differences: every replay
    /// of the pass at once. `known`: the residuals at (p, d) where the caller has them (a
    /// replay is deterministic, so they are what replaying again would give), else replayed.
    pub(super) fn differenced(
        &self,
        p: &[f64],
        d: &[[f64; 2]],
        known: Option<Vec<Vec<f64>>>,
        rollouts: &mut usize,
    ) -> Result<Blocks, E> {
        let n = p.len();
        let mut vectors = vec![p.to_vec()];
        let steps: Vec<f64> = (0..n).map(|i| self.fd_step(p, i)).collect();
        for (i, h) in steps.iter().enumerate() {
            let mut q = p.to_vec();
            q[i] += h;
            vectors.push(q);
        }
        let locals = self.locals();
        let mut tasks = Vec::with_capacity(self.segments * (1 + n + locals));
        for (j, dj) in d.iter().enumerate() {
            if known.is_none() {
                tasks.push((0, j, *dj));
            }
            for i in 0..n {
                tasks.push((i + 1, j, *dj));
            }
            for (l, step) in FD_STATE.iter().enumerate().take(locals) {
                let mut dl = *dj;
                dl[l] += step;
                tasks.push((0, j, dl));
            }
        }
        let out = (self.eval)(&vectors, &tasks)?;
        *rollouts += tasks.len();
        let mut b = Blocks {
            r: Vec::with_capacity(self.segments),
            g: Vec::with_capacity(self.segments),
            l: Vec::with_capacity(self.segments),
        };
        let mut out = out.into_iter();
        let mut known = known.map(Vec::into_iter);
        for _ in 0..self.segments {
            let r0 = match known.as_mut() {
                Some(k) => k.next().expect("one residual vector per segment"),
                None => out.next().expect("one result per task"),
            };
            let m = r0.len();
            let mut gj = DMatrix::zeros(m, n);
            for (i, h) in steps.iter().enumerate() {
                let ri = out.next().expect("one result per task");
                for k in 0..m {
                    gj[(k, i)] = (ri[k] - r0[k]) / h;
                }
            }
            let mut lj = DMatrix::zeros(m, 2);
            for (l, step) in FD_STATE.iter().enumerate().take(locals) {
                let rl = out.next().expect("one result per task");
                for k in 0..m {
                    lj[(k, l)] = (rl[k] - r0[k]) / step;
                }
            }
            b.r.push(r0);
            b.g.push(gj);
            b.l.push(lj);
        }
        Ok(b)
    }

    /// Broyden's update of each segment's blocks after the step (dp, dd) to residuals `r1`,
    /// in the variables scaled by the bound intervals (p) and `d_bound` (d).
    pub(super) fn broyden(&self, b: &mut Blocks, dp: &[f64], dd: &[[f64; 2]], r1: Vec<Vec<f64>>) {
        let n = dp.len();
        let sp: Vec<f64> = (0..n).map(|i| (self.hi[i] - self.lo[i]).powi(2)).collect();
        let sd = [self.d_bound[0].powi(2), self.d_bound[1].powi(2)];
        let locals = self.locals();
        for (j, r1j) in r1.into_iter().enumerate() {
            let mut denom: f64 = (0..n).map(|i| dp[i] * dp[i] / sp[i]).sum();
            for l in 0..locals {
                denom += dd[j][l] * dd[j][l] / sd[l];
            }
            if denom <= 0.0 {
                b.r[j] = r1j;
                continue;
            }
            let (g, l) = (&mut b.g[j], &mut b.l[j]);
            for (k, r1k) in r1j.iter().enumerate() {
                let mut pred = b.r[j][k];
                for i in 0..n {
                    pred += g[(k, i)] * dp[i];
                }
                for q in 0..locals {
                    pred += l[(k, q)] * dd[j][q];
                }
                let u = (r1k - pred) / denom;
                for i in 0..n {
                    g[(k, i)] += u * dp[i] / sp[i];
                }
                for q in 0..locals {
                    l[(k, q)] += u * dd[j][q] / sd[q];
                }
            }
            b.r[j] = r1j;
        }
    }
}
