//! An excitation reference for a stage (`gantry-suite excite SCENARIO --out ref.csv`): what a
//! lab runs on its hardware with its own controller, records, and fits.
//!
//! ```text
//! 40 %  slow reversals   passes at 1, 3, 10, 30, 100 mm/s, each one way then back,
//!                        raised-cosine speed changes of 0.1 s       friction, Stribeck, dead-zone
//! 60 %  multisine        8 sines, 0.5 … 20 Hz (log-spaced), Schroeder phases, equal
//!                        acceleration amplitudes, 1 s fades in and out   inertia, damping, delay
//! ```
//!
//! Both parts stay inside 80 % of Y's travel about its middle, and the multisine's peak
//! acceleration below half of what the command range gives through the scenario's truth and
//! dead-zone (`E·m_r·(V − b_r) − A`, V the actuator's limit or 10 V). Each pass returns to
//! where it began, so the reference starts and ends at rest in the middle of the travel. A
//! slow pass is shortened so that it fits the travel.
use crate::setup::experiment::Experiment;

/// The reference's samples (t, x_d) at the scenario's Ts over `duration` s, and a line
/// describing it.
pub fn excitation(e: &Experiment, duration: f64) -> (Vec<(f64, f64)>, String) {
    let ts = e.loop_spec.ts;
    let [lo, hi] = e.gantry.y.range.unwrap_or([-0.25, 0.25]);
    let (c, h) = (0.5 * (lo + hi), 0.4 * (hi - lo));
    let n = (duration / ts).round() as usize + 1;
    let n_a = (0.4 * n as f64) as usize;
    // Part A: the velocity of the passes, integrated.
    let speeds = [1e-3, 3e-3, 1e-2, 3e-2, 1e-1];
    let ramp = 0.1;
    let mut v = vec![0.0; n];
    let mut k = 0;
    'passes: for s in speeds.iter().cycle() {
        let plateau = (h / s - ramp).clamp(0.05, 1.0);
        for dir in [1.0, -1.0] {
            let len = ((2.0 * ramp + plateau) / ts) as usize;
            for i in 0..len {
                if k + i >= n_a {
                    break 'passes;
                }
                let t = i as f64 * ts;
                let shape = if t < ramp {
                    0.5 * (1.0 - (std::f64::consts::PI * t / ramp).cos())
                } else if t > ramp + plateau {
                    0.5 * (1.0 + (std::f64::consts::PI * (t - ramp - plateau) / ramp).cos())
                } else {
                    1.0
                };
                v[k + i] = dir * s * shape;
            }
            k += len;
        }
    }
    let mut x = vec![c; n];
    for i in 1..n_a {
        x[i] = x[i - 1] + 0.5 * (v[i - 1] + v[i]) * ts;
    }
    // A pass cut at the part's end leaves the carriage off the middle: the multisine
    // starts from where it is, and the last second glides back.
    let end_a = x[n_a.saturating_sub(1)];
    // Part B: the multisine.
    let truth = &e.gantry.truth_y;
    let dz = e.loop_spec.dead_zone;
    let v_lim = e.gantry.y.ctrl_limit.map_or(10.0, |l| l[1].min(-l[0]));
    let a_avail = (truth.e * dz.m_r * (v_lim - dz.b_r) - truth.a).max(0.1);
    let freqs: Vec<f64> = (0..8).map(|k| 0.5 * 40f64.powf(k as f64 / 7.0)).collect();
    let omega2: f64 = freqs.iter().map(|f| 1.0 / (std::f64::consts::TAU * f).powi(2)).sum();
    let alpha = (0.5 * a_avail / 8.0).min(0.8 * (h - (end_a - c).abs()) / omega2);
    let t_b = (n - n_a) as f64 * ts;
    let mut peak_a: f64 = 0.0;
    for i in n_a..n {
        let t = (i - n_a) as f64 * ts;
        let fade = (t / 1.0).min((t_b - t) / 1.0).clamp(0.0, 1.0);
        let w = 0.5 * (1.0 - (std::f64::consts::PI * fade).cos());
        let mut y = 0.0;
        for (k, f) in freqs.iter().enumerate() {
            let om = std::f64::consts::TAU * f;
            let phase = -std::f64::consts::PI * (k * (k + 1)) as f64 / 8.0;
            y += alpha / (om * om) * (om * t + phase).sin();
        }
        x[i] = end_a + (c - end_a) * (t / t_b).min(1.0).powi(2) * (3.0 - 2.0 * (t / t_b).min(1.0)) + w * y;
        if i >= n_a + 2 {
            peak_a = peak_a.max(((x[i] - 2.0 * x[i - 1] + x[i - 2]) / (ts * ts)).abs());
        }
    }
    let (mn, mx) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    let rows: Vec<(f64, f64)> = x.iter().enumerate().map(|(i, &x)| (i as f64 * ts, x)).collect();
    let line = format!(
        "{duration} s at Ts = {ts} s: reversals at 1-100 mm/s for {:.1} s, then 8 sines 0.5-20 Hz (peak acceleration {peak_a:.2} m/s², {:.0} % of the {a_avail:.1} m/s² the command range gives); x_d in [{mn:.4}, {mx:.4}] m of the travel [{lo}, {hi}]",
        n_a as f64 * ts,
        100.0 * peak_a / a_avail
    );
    (rows, line)
}
