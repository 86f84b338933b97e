//! What the fit warns of, each warning naming the parameter and the excitation that would
//! separate it: two parameters the recordings cannot tell apart (a correlation above
//! 0.99), an interval wider than the bounds, a value on a bound, and a stop more than two
//! standard errors short of the optimiser's model's minimum.
use super::solve::ParamResult;

/// The excitation that separates a parameter of `key`'s kind.
pub(super) fn excitation_for(key: &str) -> &'static str {
    let k = key.to_ascii_lowercase();
    if k.contains("dead_zone") {
        "commands that pass slowly through the dead-zone both ways while the carriage moves (slow reversals with braking)"
    } else if k.contains("friction") || k.contains("stribeck") || k.contains("static_ratio") {
        "slow reversals across the travel, with velocities below and around the Stribeck velocity"
    } else if k.contains("damping") {
        "long passes at several constant velocities"
    } else if k.contains("mass") || k.contains("armature") || k.contains("gear") {
        "accelerations: a multisine of a few hertz"
    } else if k.contains("cogging") || k.contains("ripple") {
        "slow constant-velocity passes over several magnet pitches"
    } else if k.contains("delay") {
        "fast command changes: the multisine's higher frequencies"
    } else {
        "a richer excitation (gantry-suite excite)"
    }
}

/// A warning where the optimiser stopped more than two statistical standard errors short of
/// its last quadratic model's minimum in some parameter (the worst named): its values are
/// not yet an optimum's, though the intervals count the step left.
pub(super) fn short_of_the_minimum(params: &[ParamResult]) -> Option<String> {
    let ratio = |p: &ParamResult| (p.remaining / p.std_error_statistical).abs();
    let worst = params
        .iter()
        .filter(|p| ratio(p) > 2.0)
        .max_by(|a, b| ratio(a).total_cmp(&ratio(b)))?;
    Some(format!(
        "the optimiser stopped {:.1} standard errors short of its model's minimum in {} (remaining {:.3e}): \
         the intervals count the step left, but the values are not an optimum's; add {}, or start the fit nearer the stage's values",
        ratio(worst),
        worst.key,
        worst.remaining,
        excitation_for(&worst.key)
    ))
}

/// The warnings: correlations above 0.99, intervals wider than the bounds, ends on a bound.
pub(super) fn identifiability(params: &[ParamResult], cont: &[usize], corr: &[Vec<f64>]) -> Vec<String> {
    let mut out = vec![];
    for (a, &i) in cont.iter().enumerate() {
        for (b, &j) in cont.iter().enumerate().skip(a + 1) {
            let r = corr[a][b];
            if r.abs() > 0.99 || r.is_nan() {
                out.push(format!(
                    "{} and {} cannot be told apart (correlation {r:.4}): fix one, or add {}",
                    params[i].key,
                    params[j].key,
                    excitation_for(&params[j].key)
                ));
            }
        }
    }
    for p in params.iter().filter(|p| !p.integer) {
        let width = p.interval_95[1] - p.interval_95[0];
        if p.on_bound {
            out.push(format!(
                "{} ended on a bound ({}): widen [{}, {}] if the stage can be there, or add {}",
                p.key,
                p.value,
                p.bounds[0],
                p.bounds[1],
                excitation_for(&p.key)
            ));
        } else if width.is_nan() || width > p.bounds[1] - p.bounds[0] {
            out.push(format!(
                "{}: its 95 % interval ({width:.3e}) is wider than its bounds: the recordings hardly see it; add {}",
                p.key,
                excitation_for(&p.key)
            ));
        }
    }
    out
}
