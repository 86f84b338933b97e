//! Recorded commands replayed open loop through the scenario's plant, one segment at a time:
//! what `fit` compares with a recording. The command `v_k` a controller put out at `t_k`
//! goes the way a run's does ([`TickCore::command`]: the dead-zone, the delay; then the
//! loop's `PlantPeriod`: the converter, the motor, f_u, the effects between the physics
//! steps), so a replay of a run's own commands from its own states is that run.
//!
//! ```text
//! segment from tick s, pre-roll from tick p ≤ s:
//!   reset; (x, ẋ) ← state at p; commands v_p … v_{s−1}      the delay line, a friction shape's
//!                                                           bristles, the amplifier settle
//!   (x, ẋ) ← state at s                                     the internal states are kept
//!   commands v_s … v_{s+n−1} → x̂_{s+1} … x̂_{s+n}            read as the encoder would
//!                                                           (its sub-division error), unrounded
//! ```
//!
//! Why a pre-roll: a segment's state is more than (x, ẋ). The LuGre bristles' deflection, the
//! amplifier's current and the commands still in the delay line cannot be measured; they
//! follow from the last few milliseconds of commands, which the recording has. So they are
//! simulated over those commands from the state estimated there, and only then are the
//! position and velocity set to the estimate at the segment's start. The bristles settle in
//! about `presliding/|ẋ|` (a few ms while sliding); at rest they keep the deflection the
//! pre-roll left, which is the best the recording can say.
//!
//! The replay's position is unrounded: the encoder's 0.5 µm steps would make the residual a
//! staircase in every parameter, and its finite differences zero or a jump.
use std::sync::Arc;

use mujoco_rs::prelude::*;
use rust_ctrl::tick::TickCore;

use crate::error::HarnessError;
use crate::plant::model::Gantry;
use crate::plant::period::{PlantPeriod, check};
use crate::plant::settings::LoopSpec;

/// One segment of a recording to replay (see the module comment). Indices are ticks of
/// the recording; `commands[i]` is the command at tick `warm_from + i`.
#[derive(Clone, Copy, Debug)]
pub struct Segment<'a> {
    /// Where the pre-roll starts (≤ `start`).
    pub warm_from: usize,
    /// The state (m, m/s) the pre-roll starts from.
    pub warm_state: [f64; 2],
    /// The segment's first tick.
    pub start: usize,
    /// The state (m, m/s) at `start`.
    pub state: [f64; 2],
    /// The commands (V) from `warm_from` to the segment's end.
    pub commands: &'a [f64],
}

/// The scenario's plant, replaying segments (see the module comment). One per thread: it
/// holds MuJoCo's data.
#[derive(Debug)]
pub struct Replay {
    gantry: Arc<Gantry>,
    spec: LoopSpec,
    core: TickCore,
    data: MjData<Arc<MjModel>>,
}

impl Replay {
    /// The plant of `gantry` under `spec` (valid for it, as an [`crate::Experiment`]'s is).
    pub fn new(gantry: Arc<Gantry>, spec: LoopSpec) -> Result<Self, HarnessError> {
        let core = spec.y_core()?;
        let data = MjData::new(gantry.model.clone());
        Ok(Self {
            gantry,
            spec,
            core,
            data,
        })
    }

    /// Replays `seg`, writing the encoder's unrounded reading after each of the segment's
    /// periods into `out` (`out[i]` at tick `start + i + 1`; as many as the commands after
    /// the pre-roll). A replay that diverges is [`HarnessError::Diverged`] with the tick.
    pub fn run(&mut self, seg: &Segment, out: &mut [f64]) -> Result<(), HarnessError> {
        let g = &*self.gantry;
        let warm = seg.start - seg.warm_from;
        debug_assert_eq!(out.len(), seg.commands.len() - warm);
        let mut core = self.core.clone();
        let mut drive = PlantPeriod::new(g, &self.spec)?;
        let data = &mut self.data;
        if !std::ptr::eq(data.model(), &*g.model) {
            // A payload change of the last segment left its plant in.
            data.swap_model(g.model.clone());
        }
        data.reset();
        self.spec.place_at_start(g, data);
        let (iq, idof) = (g.y.qpos, g.y.dof);
        let set = |data: &mut MjData<Arc<MjModel>>, s: [f64; 2]| {
            data.qpos_mut()[iq] = s[0];
            data.qvel_mut()[idof] = s[1];
        };
        set(data, seg.warm_state);
        for (i, &v) in seg.commands.iter().enumerate() {
            let k = seg.warm_from + i;
            if k == seg.start {
                set(data, seg.state);
            }
            let t = k as f64 * self.spec.ts;
            let w = core.command(v);
            let w = drive.apply(data, &self.spec, t, w);
            drive.period(g, &self.spec, data, t, w);
            // MuJoCo's own warnings only: the joint's limit stops a replay that runs off
            // (its residual says so), where a run would end.
            check(data, k, t + self.spec.ts, iq, [f64::NEG_INFINITY, f64::INFINITY])?;
            if k >= seg.start {
                out[k - seg.start] = self.spec.effects.encoder_reading(data.qpos()[iq]);
            }
        }
        Ok(())
    }
}
