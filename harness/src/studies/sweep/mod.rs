//! Parameter sweeps: one base scenario, varied over a grid or a seeded random sample, each
//! variant run with each controller of a set; one row per (variant, controller).
//!
//! ```toml
//! name = "squareness"
//! base = "../cross_squareness.toml"     # the scenario every row starts from
//! metric = "induced_x_rms_um"           # plotted against `plot_x` (default: the first parameter)
//! controllers = ["C3"]                  # a subset of the base's controllers (default: all)
//! [grid]                                # every combination, the last key varying fastest
//! "mechanisms.squareness" = [0.0, 25e-6, 50e-6, 100e-6]
//! "sensor.seed" = [0, 1]
//! # or, instead of [grid]:
//! [random]
//! samples = 20
//! seed = 7
//! params = { "payloads[0].mass" = { min = 0.0, max = 5.0 }, "sensor.seed" = { integers = [0, 99] },
//!            "trajectory.kind" = { choice = ["sinusoids"] } }
//! ```
//!
//! A parameter is any key of the scenario file, written as a path: `dead_zone.m_r`,
//! `mechanisms.yaw.stiffness`, `payloads[0].mass`, `controllers[0].params.k_s` (tables and array entries the base lacks
//! are created; the base's defaults are filled in first). Each row's scenario is the base with its values set, parsed and checked
//! like any scenario file before anything runs: a bad value stops the sweep with an error
//! naming the sweep file, the row and the key (exit 2). A row whose run diverges is
//! recorded with its status and the sweep goes on.
//!
//! **Determinism.** The rows (and every random value) are fixed before any run starts, from
//! the file alone; each run is deterministic by itself. So a row comes out the same on one
//! core, two, or in any shard: `--shard I/N` runs rows `I−1, I−1+N, …` (round robin, which
//! spreads a sweep's slow corner over the shards) and `merge` joins the shards' tables into
//! the table of the unsplit sweep, byte for byte. Wall-clock times are not in the table.
//!
//! | module      | job |
//! |-------------|-----|
//! | [`file`](mod@file)    | the sweep file's schema: `[grid]`, `[random]` and its distributions |
//! | [`keypath`] | scenario keys as paths (`payloads[0].mass`), set in a scenario's table |
//! | [`expand`]  | the rows: every value fixed from the file, each row's experiment checked |
//! | [`run`]     | the rows run in parallel, one table row each, shards |
//! | [`table`]   | the table (sweep.json), its CSV, its plot, the text view |
//! | [`merge`](mod@merge)   | the shards' tables joined into the unsplit sweep's |
//! | [`checkpoint`] | finished rows kept on disk as they finish, for `sweep --resume` |
pub mod checkpoint;
pub mod expand;
pub mod file;
pub mod keypath;
pub mod merge;
pub mod run;
pub mod table;

pub use expand::Plan;
pub use merge::merge;
pub use run::Shard;
pub use table::{Row, Status, Table};

/// A rule of a sweep file (or of the files a sweep keeps) beyond the shapes of
/// [`crate::error::Rule`]; each names the value and the way out.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SweepRule {
    /// `metric` is not a column of the table.
    #[error("'{name}' is not one of {}", columns.join(", "))]
    NotAColumn {
        /// The name given.
        name: String,
        /// The table's columns.
        columns: Vec<String>,
    },
    /// `base` cannot be read.
    #[error("{}: {message}", path.display())]
    Base {
        /// Where it was looked for.
        path: std::path::PathBuf,
        /// The system's message.
        message: String,
    },
    /// `controllers = []`.
    #[error("an empty list runs nothing")]
    NoControllers,
    /// A controller the base does not have.
    #[error("'{name}' is not a controller of {} ({})", base.display(), known.join(", "))]
    NotInBase {
        /// The name given.
        name: String,
        /// The base scenario.
        base: std::path::PathBuf,
        /// Its controllers.
        known: Vec<String>,
    },
    /// Neither `[grid]` nor `[random]`.
    #[error("a sweep needs a [grid] or a [random] table")]
    NoTable,
    /// An empty `[grid]`.
    #[error("no parameters")]
    NoParameters,
    /// A grid key with no values.
    #[error("an empty list of values")]
    NoValues,
    /// `[random]` without samples or params.
    #[error("needs samples >= 1 and at least one entry in params")]
    EmptyRandom,
    /// `plot_x` is not swept.
    #[error("'{name}' is not a swept parameter ({})", params.join(", "))]
    NotSwept {
        /// The key given.
        name: String,
        /// The swept keys.
        params: Vec<String>,
    },
    /// A row's values cannot be set in the base.
    #[error(transparent)]
    KeyPath(#[from] keypath::KeyPathError),
    /// A row's values removed the controllers.
    #[error("the row's values removed the base's [[controllers]] entries")]
    NoEntries,
    /// A row's table does not serialise back (TOML's message).
    #[error("{0}")]
    Serialise(String),
    /// A distribution with no form or several.
    #[error("give exactly one of {{ min, max }}, {{ integers = [lo, hi] }}, {{ choice = [...] }}")]
    OneForm,
    /// `{ min, max }` not finite and ordered.
    #[error("min = {min:?}, max = {max:?}: need finite min <= max")]
    Uniform {
        /// The lower end given.
        min: Option<f64>,
        /// The upper end given.
        max: Option<f64>,
    },
    /// `integers = [lo, hi]` with lo > hi.
    #[error("integers = [{lo}, {hi}]: need lo <= hi")]
    Integers {
        /// The lower end given.
        lo: i64,
        /// The upper end given.
        hi: i64,
    },
    /// `choice = []`.
    #[error("an empty choice")]
    EmptyChoice,
    /// `rows/plan.json` of another sweep than the one resumed.
    #[error("the rows there belong to another plan (sweep '{}', sweep_sha256 {}…, models {}…, suite {}) than this one (sweep '{}', {}…, {}…, {}): resume with the same sweep, scenario and model files, or run without --resume", kept.sweep, short(&kept.sweep_sha256, 12), short(&kept.models_sha256, 12), kept.suite_version, this.sweep, short(&this.sweep_sha256, 12), short(&this.models_sha256, 12), this.suite_version)]
    OtherPlan {
        /// The plan of the rows kept.
        kept: Box<checkpoint::PlanId>,
        /// The plan resumed.
        this: Box<checkpoint::PlanId>,
    },
    /// A part of a merge that did not finish.
    #[error("this part did not finish ({kept} rows kept in {}): rerun its shard into this folder with `sweep … --shard I/N --out {} --resume`", rows.display(), part.display())]
    Unfinished {
        /// The rows it kept.
        kept: usize,
        /// Where it kept them.
        rows: std::path::PathBuf,
        /// The part's folder.
        part: std::path::PathBuf,
    },
    /// A part of another sweep.
    #[error("a part of another sweep (or of another version of it) than {}", first.display())]
    OtherSweep {
        /// The first part, which the others must match.
        first: std::path::PathBuf,
    },
    /// A part made with other model files or another suite.
    #[error("made with {what} ({}) than {} ({}): rerun the shards with the same model files and suite", recorded(mine), first.display(), recorded(theirs))]
    OtherMaking {
        /// What differs ("other model files").
        what: &'static str,
        /// This part's record of it.
        mine: String,
        /// The first part.
        first: std::path::PathBuf,
        /// Its record.
        theirs: String,
    },
    /// A row in two parts.
    #[error("row {row} is in two parts")]
    RowTwice {
        /// The row.
        row: usize,
    },
}

/// The first `n` characters of `s`.
fn short(s: &str, n: usize) -> &str {
    &s[..n.min(s.len())]
}

/// A recorded identity as a message shows it: its first 16 characters.
fn recorded(s: &str) -> String {
    if s.is_empty() {
        "(not recorded)".to_string()
    } else {
        s.chars().take(16).collect()
    }
}
