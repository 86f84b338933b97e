//! The gantry of a scenario as an FMI 2.0 co-simulation FMU, for a controller in Simulink,
//! OpenModelica, Python (fmpy) or any FMI host.
//!
//! - [`export()`] writes the `.fmu` (`gantry-suite export-fmu SCENARIO.toml --out gantry.fmu`):
//!   `modelDescription.xml`, `resources/` (the scenario, its model), and
//!   `binaries/linux64/` (this crate's cdylib as `gantry.so`, beside the MuJoCo runtime it
//!   links, found through an `$ORIGIN` rpath), so the FMU runs where nothing is installed.
//! - [`variables`] numbers the FMU's inputs, outputs and parameters from the scenario, the
//!   same way in the exporter and in the FMU's binary.
//! - `instance` is one instance's state machine over [`harness::plant::SteppedPlant`] (the
//!   closed loop of the suite with the controller taken out, bit for bit the native plant);
//!   `api` is the FMI 2.0 C API over it.
//!
//! **Why not `fmi-export`.** The rust-fmi family's exporter builds FMI 3.0 FMUs only, from a
//! struct whose variables a derive macro fixes at compile time. The gantry's variables
//! depend on the scenario (a driven X axis, a tool site, every number of its effects is a
//! parameter), one binary serves every scenario, and the hosts the issue names import FMI
//! 2.0 co-simulation FMUs most widely (Simulink's FMU Import block, OpenModelica, fmpy).
//! So this crate implements the FMI 2.0 C API itself, with `fmi-sys`'s types (the same
//! headers' bindings the suite's FMU importer uses). FMI 3.0 is not offered.
#![warn(missing_docs)]
mod api;
pub mod export;
mod instance;
pub mod variables;

pub use export::{Exported, export};

/// The FMU's GUID: a digest of its resource scenario (which names its model, whose bytes
/// are in the FMU too) and of this crate's version, so a `modelDescription.xml` and a
/// `resources/` from different exports do not instantiate together.
pub fn guid(scenario_text: &str) -> String {
    use sha2::{Digest, Sha256};
    let mut h = Sha256::new();
    h.update(env!("CARGO_PKG_VERSION").as_bytes());
    h.update([0]);
    h.update(scenario_text.as_bytes());
    let d: String = h.finalize().iter().map(|b| format!("{b:02x}")).collect();
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &d[0..8],
        &d[8..12],
        &d[12..16],
        &d[16..20],
        &d[20..32]
    )
}
