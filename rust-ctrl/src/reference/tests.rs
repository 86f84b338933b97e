use super::*;
use approx::assert_relative_eq;

#[test]
fn paper_trajectory_starts_at_rest_at_zero_and_has_period_10s() {
    let tr = Sinusoids::paper();
    let r0 = tr.at(0.0);
    assert_relative_eq!(r0.x, 0.0, epsilon = 1e-15);
    assert_relative_eq!(r0.v, 0.0, epsilon = 1e-15);
    for t in [0.3, 1.7, 4.2] {
        let (a, b) = (tr.at(t), tr.at(t + 10.0));
        assert_relative_eq!(a.x, b.x, epsilon = 1e-12);
        assert_relative_eq!(a.v, b.v, epsilon = 1e-12);
    }
}

#[test]
fn a_long_run_samples_one_period_or_takes_the_bound() {
    let paper = Trajectory::Sinusoids(Sinusoids::paper());
    let Trajectory::Sinusoids(s) = &paper else {
        unreachable!()
    };
    assert!((s.period().unwrap() - 10.0).abs() < 1e-12);
    let ts = 2e-4;
    // 20 s (sampled tick by tick) and 4e5 s (one period: 50 000 samples) agree.
    let short = paper.sampled_range(ts, 100_000);
    let long = paper.sampled_range(ts, 2_000_000_000);
    assert_relative_eq!(short.0, long.0, epsilon = 1e-12);
    assert_relative_eq!(short.1, long.1, epsilon = 1e-12);
    assert!(short.0 > paper.range().0 - 1e-12 && short.1 < paper.range().1 + 1e-12);
    let odd = Trajectory::Sinusoids(Sinusoids {
        offset: 0.1,
        terms: vec![
            Sine {
                amplitude: 0.05,
                omega: 1.0,
                phase: 0.0,
            },
            Sine {
                amplitude: 0.03,
                omega: std::f64::consts::SQRT_2,
                phase: 0.0,
            },
        ],
    });
    let Trajectory::Sinusoids(o) = &odd else { unreachable!() };
    assert_eq!(o.period(), None);
    assert_eq!(odd.sampled_range(ts, 2_000_000_000), odd.range());
    // Within the sampled ticks the range is the samples', inside the bound.
    let r = odd.sampled_range(ts, 10_000);
    assert!(r.1 < odd.range().1 && r.0 > odd.range().0);
    assert_eq!(
        Sinusoids {
            offset: 1.0,
            terms: vec![]
        }
        .period(),
        None
    );
}

fn pair(omega2: f64, phase2: f64) -> Sinusoids {
    Sinusoids {
        offset: 0.0,
        terms: vec![
            Sine {
                amplitude: 1.0,
                omega: 1.0,
                phase: 0.0,
            },
            Sine {
                amplitude: 1.0,
                omega: omega2,
                phase: phase2,
            },
        ],
    }
}

/// The common period is a multiple of the first term's period 2π/ω₁ (not of ω₁ itself),
/// every term a whole number of cycles in it to 1e-9 of those cycles.
#[test]
fn the_common_period_is_whole_cycles_of_every_term_to_1e9() {
    use std::f64::consts::TAU;
    // ω = 1 and 2: 2π. ω = 1 and 4/3 written to ten digits: 3 cycles of the first, the
    // second's 3.999999999 cycles whole to 1e-9 × 4.
    assert_relative_eq!(pair(2.0, 0.0).period().unwrap(), TAU, epsilon = 1e-12);
    assert_relative_eq!(pair(1.333_333_333, 0.0).period().unwrap(), 3.0 * TAU, epsilon = 1e-9);
    // ω₂ = 1 + 1/(2π) makes 1.159… cycles in 2π: a remainder of 1 rad, not a whole cycle.
    assert_eq!(pair(1.0 + 1.0 / TAU, 0.0).period(), None);
}

/// A common period longer than the sampled ticks is not sampled: the range is the bound,
/// the sum of the amplitudes, though the sum sin θ + cos 2θ never reaches it (its maximum
/// is 1.125 at sin θ = 1/4).
#[test]
fn a_period_beyond_the_sampled_ticks_takes_the_bound() {
    let ts = 2e-4;
    let slow = pair(2.0, std::f64::consts::FRAC_PI_2);
    let mut s = slow.clone();
    for t in &mut s.terms {
        t.omega *= std::f64::consts::TAU / 1000.0; // a 1000 s period: 5·10⁶ ticks
    }
    let tr = Trajectory::Sinusoids(s);
    assert_eq!(tr.sampled_range(ts, 10_000_000), tr.range());
    assert_eq!(tr.range().1, 2.0);
}

/// The minimum-jerk profile at known instants, the segment bookkeeping (which move, the
/// move back with `repeat`, the wrap, the end), and the period.
#[test]
fn point_to_point_follows_the_minimum_jerk_formula_segment_by_segment() {
    let p = PointToPoint {
        start: 0.1,
        points: vec![0.3, 0.2],
        move_time: 0.5,
        dwell: 0.25,
        repeat: true,
    };
    assert_eq!(p.period(), 3.0 * 0.75);
    assert_eq!(
        PointToPoint {
            repeat: false,
            ..p.clone()
        }
        .period(),
        2.0 * 0.75
    );
    // Second move (0.3 → 0.2) at u = 0.25 of its 0.5 s: s(u) = 10u³ − 15u⁴ + 6u⁵.
    let (u, d, tm) = (0.25f64, -0.1, 0.5);
    let r = p.at(0.75 + u * tm);
    assert_relative_eq!(
        r.x,
        0.3 + d * (10.0 * u.powi(3) - 15.0 * u.powi(4) + 6.0 * u.powi(5)),
        epsilon = 1e-15
    );
    assert_relative_eq!(
        r.v,
        d / tm * (30.0 * u * u - 60.0 * u.powi(3) + 30.0 * u.powi(4)),
        epsilon = 1e-14
    );
    assert_relative_eq!(
        r.a,
        d / (tm * tm) * (60.0 * u - 180.0 * u * u + 120.0 * u.powi(3)),
        epsilon = 1e-12
    );
    // Mid-move: half-way, peak speed 1.875·d/tm, no acceleration.
    let mid = p.at(0.25);
    assert_relative_eq!(mid.x, 0.2, epsilon = 1e-15);
    assert_relative_eq!(mid.v, 1.875 * 0.2 / 0.5, epsilon = 1e-14);
    assert_relative_eq!(mid.a, 0.0, epsilon = 1e-12);
    // The move back to `start`, its dwell, and the wrap into the next pass.
    assert_relative_eq!(p.at(1.5 + 0.25).x, 0.15, epsilon = 1e-15);
    assert_eq!(p.at(1.5 + 0.6).x, 0.1);
    let (a, b) = (p.at(0.4), p.at(0.4 + 2.25));
    assert_relative_eq!(a.x, b.x, epsilon = 1e-14);
    assert_relative_eq!(a.v, b.v, epsilon = 1e-12);
    assert_eq!(p.at(0.5).x, 0.3, "at the end of a move it rests at the point");
    assert_eq!(p.at(-1.0).x, 0.1);
    let once = PointToPoint {
        repeat: false,
        ..p.clone()
    };
    assert_eq!(once.at(10.0), Reference { x: 0.2, v: 0.0, a: 0.0 });
    assert_eq!(
        PointToPoint {
            points: vec![],
            ..p.clone()
        }
        .at(1.0)
        .x,
        0.1
    );
    // Through the enum, and its range.
    let t = Trajectory::PointToPoint(p.clone());
    assert_eq!(t.at(0.9), p.at(0.9));
    assert_eq!(t.range(), (0.1, 0.3));
    assert_eq!(t.sampled_range(2e-4, 10), (0.1, 0.3));
    // Bad settings are named.
    let bad = |q: PointToPoint| Trajectory::PointToPoint(q).validate("tr").unwrap_err().to_string();
    assert!(
        bad(PointToPoint {
            move_time: 0.0,
            ..p.clone()
        })
        .contains("tr.move_time")
    );
    assert!(
        bad(PointToPoint {
            dwell: -1.0,
            ..p.clone()
        })
        .contains("tr.dwell")
    );
    assert!(
        bad(PointToPoint {
            points: vec![0.1, f64::NAN],
            ..p.clone()
        })
        .contains("tr.points[1]")
    );
    assert!(
        bad(PointToPoint {
            start: f64::INFINITY,
            ..p
        })
        .contains("tr.start")
    );
}

/// A sum of sinusoids: its bound, range and sampled range, its period from the moving
/// terms only, and its settings named when bad.
#[test]
fn sinusoids_bound_range_period_and_validation() {
    let sine = |amplitude, omega| Sine {
        amplitude,
        omega,
        phase: 0.0,
    };
    let s = Sinusoids {
        offset: 0.5,
        terms: vec![sine(0.1, std::f64::consts::TAU / 3.0), sine(-0.05, 0.0), sine(0.0, 1.0)],
    };
    assert_relative_eq!(s.amplitude_bound(), 0.15, epsilon = 1e-15);
    assert_relative_eq!(Sinusoids::paper().amplitude_bound(), 0.21, epsilon = 1e-15);
    // A 3 s period: the zero-amplitude term at ω = 1 and the still term do not count.
    assert_relative_eq!(s.period().unwrap(), 3.0, epsilon = 1e-12);
    let t = Trajectory::Sinusoids(s.clone());
    assert_eq!(t.range(), (0.35, 0.65));
    // 3 s at 0.25 s per sample: x = 0.5 + 0.1·sin(2πk/12), extremes at k = 3 and 9.
    let (lo, hi) = t.sampled_range(0.25, 12);
    assert_relative_eq!(hi, 0.6, epsilon = 1e-12);
    assert_relative_eq!(lo, 0.4, epsilon = 1e-12);
    assert_eq!(t.at(0.7), s.at(0.7));
    let bad = |s: Sinusoids| Trajectory::Sinusoids(s).validate("tr").unwrap_err().to_string();
    assert!(
        bad(Sinusoids {
            offset: f64::NAN,
            ..s.clone()
        })
        .contains("tr.offset")
    );
    for (i, key) in ["amplitude", "omega", "phase"].iter().enumerate() {
        let mut q = s.clone();
        let term = &mut q.terms[1];
        match i {
            0 => term.amplitude = f64::NAN,
            1 => term.omega = f64::NAN,
            _ => term.phase = f64::NAN,
        }
        assert!(bad(q).contains(&format!("tr.terms[1].{key}")), "{key}");
    }
}

#[test]
fn point_to_point_rests_at_its_points_and_has_consistent_derivatives() {
    let p = PointToPoint {
        start: 0.0,
        points: vec![0.2, 0.05],
        move_time: 1.0,
        dwell: 0.5,
        repeat: false,
    };
    assert_eq!(p.at(1.2).x, 0.2);
    assert_eq!(p.at(1.2).v, 0.0);
    assert_relative_eq!(p.at(2.5).x, 0.05, epsilon = 1e-15);
    assert_relative_eq!(p.at(0.5).x, 0.1, epsilon = 1e-12);
    let h = 1e-6;
    for t in [0.3, 1.7, 2.1] {
        let r = p.at(t);
        assert_relative_eq!(r.v, (p.at(t + h).x - p.at(t - h).x) / (2.0 * h), epsilon = 1e-6);
        assert_relative_eq!(r.a, (p.at(t + h).v - p.at(t - h).v) / (2.0 * h), epsilon = 1e-5);
    }
    assert_eq!(p.range(), (0.0, 0.2));
}

#[test]
fn derivatives_match_finite_differences() {
    let tr = Sinusoids::paper();
    let h = 1e-6;
    for t in [0.1, 2.5, 7.3] {
        let r = tr.at(t);
        assert_relative_eq!(r.v, (tr.at(t + h).x - tr.at(t - h).x) / (2.0 * h), epsilon = 1e-6);
        assert_relative_eq!(r.a, (tr.at(t + h).v - tr.at(t - h).v) / (2.0 * h), epsilon = 1e-6);
    }
}
