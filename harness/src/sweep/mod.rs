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
