//! # fmu-controller: an FMU into the suite, as a controller
//!
//! Controllers exported as FMUs (FMI 2.0 or 3.0 co-simulation) run in the suite as
//! `kind = "fmu"` in a scenario: [`register`] adds the kind to a [`Registry`]. (The other
//! way, the suite's plant out as an FMU for another tool, is the `gantry-fmu` crate in
//! `fmu-export/`.)
//!
//! ```toml
//! [[controllers]]
//! kind = "fmu"
//! name = "PD-FMU"
//! path = "pd.fmu"                          # relative to the scenario file
//! inputs = { x = "x_meas", v = "v_meas" }  # the FMU's input variables (default: the names below;
//!                                          # "" for one the FMU does not take)
//! output = "u"                             # its output variable (default "u")
//! parameters = { k_p = 1.0e4 }             # set before initialisation
//! ```
//!
//! Each control tick sets the five inputs `x_d`, `v_d`, `a_d` (the reference), `x`, `v` (the
//! measurement), calls `doStep(t, Ts)` and reads the output: the command `v` (V). An input
//! mapped to `""` is not given to the FMU (a law with no feed-forward needs no `a_d`); two
//! inputs mapped to one variable are refused. The FMU is
//! checked when the scenario is loaded: the file is an FMU (a zip with a
//! modelDescription.xml), of FMI 2.0 or 3.0 with co-simulation, with every mapped variable a
//! scalar Real (FMI 2.0) or Float64 (FMI 3.0) of the right causality (`input`, `output`,
//! `parameter`), and it instantiates and initialises. Every run gets its own instance,
//! initialised at t = 0 (so a run's state never leaks into the next); a `doStep` that returns
//! an error or asks to terminate, or a NaN output, stops the run at that tick with the FMU's
//! status and message.
//!
//! An FMI 3.0 FMU is instantiated without event mode, early return or intermediate update
//! (`fmi3InstantiateCoSimulation(.., eventModeUsed = false, earlyReturnAllowed = false, ..)`):
//! after initialisation it is in Step Mode, and a tick is `fmi3SetFloat64`, `fmi3DoStep`,
//! `fmi3GetFloat64`, the same sequence as FMI 2.0's `fmi2SetReal`, `fmi2DoStep`,
//! `fmi2GetReal`. A controller that needs events or clocks is out of reach of this kind.
//!
//! The FMU is imported with the `fmi` crate (0.8; its `fmi-sys` with the bindgen output
//! committed, `vendor/fmi-sys`). FMI 1.0 FMUs are refused by name.
#![warn(missing_docs)]

use rust_ctrl::registry::{Plan, Registry};

/// The kind name.
pub const KIND: &str = "fmu";

/// The keys of an `fmu` entry besides `kind`, `name` and `params`.
pub const SETTINGS: [&str; 4] = ["path", "inputs", "output", "parameters"];

/// Registers the `fmu` kind (display name "FMU") in `registry`.
pub fn register(registry: &mut Registry) {
    registry
        .register_plan_with_settings(KIND, "FMU", &SETTINGS, |a| {
            Ok(Box::new(FmuPlan::new(a)?) as Box<dyn Plan>)
        })
        .expect("the fmu kind is registered once");
}

mod controller;
mod error;
mod import;
mod instance;
mod plan;
mod settings;

pub use controller::FmuController;
pub use error::{CallError, FmuError};
pub use plan::FmuPlan;
