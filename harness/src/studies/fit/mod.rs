//! Fitting the twin to a stage: `gantry-suite fit FIT.toml` identifies the plant of a base
//! scenario from recorded runs (the command a controller put out and the encoder's
//! position) and checks the result on recordings it did not fit.
//!
//! ```toml
//! name = "my_stage"
//! base = "stage.toml"                       # model, [plant], dead_zone, effects, control.ts
//! [[recordings]]                            # fitted
//! file = "train.csv"                        # CSV with a header, or an MCAP log of the suite
//! columns = { t = "t", command = "v", position = "x" }
//! units = { t = "s", command = "V", position = "m" }
//! [[validate]]                              # held out: replayed and scored, never fitted
//! file = "heldout.csv"
//! [params]                                  # "key" = [min, max]; the start is the base's value
//! "model.joint.y.damping" = [8.0, 24.0]     # model.<element>.<name>.<attribute>
//! "dead_zone.b_l" = [-1.5, -0.5]            # any scenario key, as sweeps name them
//! "effects.delay" = [0, 2]                  # an integer key: each value tried
//! [replay]
//! segment = 0.5                             # s
//! ```
//!
//! **The method: multiple shooting.** A recording is cut into segments (0.5 s); each is
//! replayed open loop through the very plant path of a run (dead-zone, delay, effects,
//! MuJoCo: [`crate::plant::replay`]) from the state estimated from the recording at its
//! start, after a short pre-roll that settles what cannot be measured. Short segments keep
//! an open-loop replay near the recording whatever the parameters (an unstable or drifting
//! double integrator replayed for 30 s is not), so the least-squares problem stays smooth
//! and nearly quadratic; the shooting nodes (each segment's start state, corrected by the
//! fit) absorb the estimate's error, so that it does not bias the parameters.
//!
//! The residual is the replayed encoder reading minus the recorded one, every period. The
//! parameters minimise its sum of squares by bounded Levenberg-Marquardt ([`lm`]) with
//! forward-difference Jacobians: one replay per parameter and two per segment's start per
//! pass, all independent and run in parallel. The segments' start corrections are
//! eliminated by the Schur complement, so the solve is over the parameters only. Integer
//! keys (`effects.delay`) are tried value by value: each gets a few iterations, the best
//! goes on to convergence.
//!
//! Why not a generic toolbox: a dead-zone, a Stribeck curve, cogging and a computation delay
//! are exactly what MuJoCo's own model cannot express, and what this suite simulates; the
//! fit runs the suite's plant, so every one of them is a parameter like damping.
//!
//! **What it reports.** Each parameter's start, value, standard error and 95 % interval
//! from the Jacobian at the optimum (the shooting nodes marginalised), with the
//! Gauss-Newton step the optimiser left there counted in (`solve::ParamResult`), the correlation
//! matrix, each recording's segment-replay RMS before and after (every segment from its
//! estimated state, no correction), the same after with each segment's start fitted to it
//! and the parameters held (the plant's own error, without the start estimate's: the
//! held-out recordings' parameters are never fitted), the same after with each segment
//! started from the state observed over the recording before it (a prediction from the
//! past alone), and warnings where a parameter cannot be identified. Deterministic: the same inputs give the same fit, bit
//! for bit, on any number of threads.
//!
//! | module | job |
//! |--------|-----|
//! | [`file`](mod@file) | the fit file's schema |
//! | [`recording`] | recordings read (CSV, MCAP) and checked |
//! | [`setup`] | the fit loaded: parameters, segments and their states, the plant of a vector |
//! | [`lm`] | bounded Levenberg-Marquardt with the shooting nodes eliminated |
//! | `jacobian` | the Jacobian's blocks per segment: forward differences, Broyden's updates |
//! | [`solve`] | the fit run: integer keys, intervals, identifiability |
//! | `score` | each recording scored: from the estimates, with the starts fitted, observed |
//! | [`write`](mod@write) | fit.json, fitted.toml and fitted.xml, the replays' CSVs |
//! | [`page`] | fit.html |
//! | [`excite`] | an excitation reference to record on the hardware (`gantry-suite excite`) |
pub mod excite;
pub mod file;
mod jacobian;
pub mod lm;
pub mod page;
pub mod recording;
mod score;
pub mod setup;
pub mod solve;
pub mod stop;
mod warn;
pub mod write;

pub use setup::Fit;
pub use solve::{FitOptions, FitOutcome};
pub use stop::Stop;

/// `; did you mean `a` or `b`?`, or nothing without names.
fn did_you_mean(names: &[String]) -> String {
    match names {
        [] => String::new(),
        [one] => format!("; did you mean `{one}`?"),
        [first @ .., last] => format!(
            "; did you mean {} or `{last}`?",
            first.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
        ),
    }
}

/// A rule of a fit file beyond [`crate::error::Rule`]'s shapes; each names the way out.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FitRule {
    /// The base scenario is not a file.
    #[error("no scenario at {0}")]
    Base(std::path::PathBuf),
    /// Nothing to fit.
    #[error("nothing to fit: give at least one \"key\" = [min, max]")]
    NoParams,
    /// Nothing to fit to.
    #[error("at least one [[recordings]] entry is needed")]
    NoRecordings,
    /// Bounds not ordered.
    #[error("[{lo}, {hi}] is not a finite [min, max] with min < max")]
    Bounds {
        /// Lower.
        lo: f64,
        /// Upper.
        hi: f64,
    },
    /// An integer key's bounds.
    #[error("an integer key's bounds must be whole numbers at most 64 apart, not [{lo}, {hi}]")]
    IntegerBounds {
        /// Lower.
        lo: f64,
        /// Upper.
        hi: f64,
    },
    /// The base has no value for the key.
    #[error("the base scenario has no value here: set it there, it is where the fit starts")]
    NoStart,
    /// A key no scenario has: a typo, with the names the scenario takes there.
    #[error(
        "unknown key '{given}': a scenario has none by that name here{}",
        did_you_mean(nearest)
    )]
    UnknownKey {
        /// The key's last name, as given.
        given: String,
        /// The nearest names the scenario takes at that place.
        nearest: Vec<String>,
    },
    /// The base's value is not a number.
    #[error("the base's value {found} is not a number")]
    NotANumber {
        /// What it is.
        found: String,
    },
    /// The start is outside the bounds.
    #[error("the base's value {start} is outside [{lo}, {hi}]: the fit starts there")]
    StartOutside {
        /// The start.
        start: f64,
        /// Lower.
        lo: f64,
        /// Upper.
        hi: f64,
    },
    /// An MJCF key that names no attribute an edit sets.
    #[error("{0}")]
    Attribute(crate::plant::attribute::AttributeKeyError),
    /// The model cannot be read for a start value.
    #[error("{0}")]
    Model(String),
    /// A duration too short.
    #[error("{value} s: must be at least {min} s")]
    Duration {
        /// The value.
        value: f64,
        /// Its least.
        min: f64,
    },
    /// A bound that must be positive.
    #[error("{0}: must be a number above 0 (m for the position, m/s for the velocity)")]
    Positive(f64),
}
