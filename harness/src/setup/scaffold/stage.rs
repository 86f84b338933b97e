//! What `init` reads of a stage besides its axes' truth, and what it sets from it:
//!
//! - **the physics step**: a timestep that divides Ts, the one closest to the model's own
//!   (the finer on a tie), where the model's does not divide it ([`physics_step`]);
//! - **the friction's stiffness**: MuJoCo's dry friction (`frictionloss`) is a soft
//!   constraint; with a time constant of more than [`SOFT_FRICTION`] physics steps (MuJoCo's
//!   default is 20 ms) the carriage creeps below breakaway and the friction acts like a
//!   velocity-dependent force at low speed, so the Coulomb level A the truth reads from
//!   `frictionloss` is not what the plant does. The scenario then sets the stiffest
//!   constraint MuJoCo allows, twice the physics step ([`friction_timeconst`]);
//! - **the dead-zone**: the paper's (36) is of an input range of ±10 V (the DS1103's); on an
//!   actuator with another command range its break points keep their proportion to the
//!   range (12 % and 10 % of it), the slopes as they are ([`scaled_dead_zone`]);
//! - **the tool site and the payload body**: the defaults where the model has them, else a
//!   site and a body rigidly on Y's carriage, never one that a joint nobody drives moves
//!   ([`rigid_on`]).
use mujoco_rs::prelude::*;
use rust_ctrl::DeadZone;

/// The command range the paper's dead-zone (36) belongs to (V): the DS1103's ±10 V.
pub const PAPER_RANGE: f64 = 10.0;

/// A dry-friction constraint slower than this many physics steps is soft (see the module
/// comment); MuJoCo allows no stiffer one than 2.
pub const SOFT_FRICTION: f64 = 2.5;

/// The physics step for control period `ts` and the model's timestep `dt`: `None` where
/// `dt` divides `ts`, else the divisor `ts/n` closest to `dt` (the finer on a tie).
pub fn physics_step(ts: f64, dt: f64) -> Option<f64> {
    let n = (ts / dt).round();
    if n >= 1.0 && ((n * dt - ts) / ts).abs() <= 1e-9 {
        return None;
    }
    let lo = (ts / dt).floor().max(1.0);
    let (a, b) = (ts / lo, ts / (lo + 1.0));
    Some(if (a - dt).abs() < (b - dt).abs() { a } else { b })
}

/// The friction constraint's time constant to set for physics step `h` where the model's
/// (`timeconst`, none for a direct stiffness) is soft and the axis has dry friction
/// (`frictionloss` > 0); none where it is stiff enough as it is.
pub fn friction_timeconst(timeconst: Option<f64>, h: f64, frictionloss: f64) -> Option<f64> {
    let soft = timeconst.is_some_and(|tc| tc > SOFT_FRICTION * h * (1.0 + 1e-9));
    (frictionloss > 0.0 && soft).then_some(2.0 * h)
}

/// The paper's dead-zone (36) for an actuator whose commands are clipped to `limit` (V): its
/// break points in the same proportion to the range as (36)'s to ±10 V; (36) itself where
/// nothing clips or the range is ±10 V.
pub fn scaled_dead_zone(limit: Option<[f64; 2]>) -> Option<DeadZone> {
    let [lo, hi] = limit?;
    if lo == -PAPER_RANGE && hi == PAPER_RANGE {
        return None;
    }
    let dz = DeadZone::EXP1;
    let (up, down) = (hi.max(0.0) / PAPER_RANGE, (-lo).max(0.0) / PAPER_RANGE);
    if !(up > 0.0 && down > 0.0 && up.is_finite() && down.is_finite()) {
        return None;
    }
    Some(DeadZone {
        b_r: dz.b_r * up,
        b_l: dz.b_l * down,
        ..dz
    })
}

/// The bodies rigidly on body `carriage` (it included): those whose path up to it crosses no
/// joint, in body order.
pub fn rigid_on(model: &MjModel, carriage: usize) -> Vec<usize> {
    let parent = model.body_parentid();
    let joints = model.body_jntnum();
    (0..parent.len())
        .filter(|&b| {
            let mut c = b;
            loop {
                if c == carriage {
                    return true;
                }
                if c == 0 || joints[c] > 0 {
                    return false;
                }
                c = parent[c] as usize;
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_physics_step_divides_ts_and_is_the_closest_to_the_models() {
        let ts = 2e-4;
        assert_eq!(physics_step(ts, 2e-4), None);
        assert_eq!(physics_step(ts, 1e-4), None);
        assert_eq!(physics_step(ts, 1e-3), Some(2e-4));
        assert_eq!(physics_step(ts, 0.02), Some(2e-4));
        // 0.15 ms lies halfway between 0.2 and 0.1: the finer.
        assert!((physics_step(ts, 1.5e-4).unwrap() - 1e-4).abs() < 1e-15);
        assert!((physics_step(ts, 1.6e-4).unwrap() - 2e-4).abs() < 1e-15);
        assert!((physics_step(ts, 0.7e-4).unwrap() - 0.6667e-4).abs() < 1e-8);
    }

    #[test]
    fn soft_friction_is_stiffened_to_twice_the_step() {
        assert_eq!(friction_timeconst(Some(0.02), 2e-4, 3.0), Some(4e-4));
        assert_eq!(friction_timeconst(Some(4e-4), 2e-4, 3.0), None);
        assert_eq!(friction_timeconst(Some(0.02), 2e-4, 0.0), None);
        assert_eq!(friction_timeconst(None, 2e-4, 3.0), None);
    }

    #[test]
    fn the_dead_zone_keeps_its_proportion_to_the_command_range() {
        assert_eq!(scaled_dead_zone(None), None);
        assert_eq!(scaled_dead_zone(Some([-10.0, 10.0])), None);
        let dz = scaled_dead_zone(Some([-1.0, 1.0])).unwrap();
        assert!((dz.b_r - 0.12).abs() < 1e-12 && (dz.b_l + 0.1).abs() < 1e-12);
        assert_eq!((dz.m_r, dz.m_l), (0.9, 1.0));
    }
}
