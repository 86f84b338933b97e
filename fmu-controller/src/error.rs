//! What goes wrong: an entry that cannot be planned ([`FmuError`], naming the file, the
//! variable or the key) and a call that fails during a run ([`CallError`]).
use rust_ctrl::registry::BuildError;

/// Why an `fmu` entry cannot be planned: each names the file, the variable or the key.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FmuError {
    /// The entry sets `params`, which an FMU does not take.
    #[error("'{name}' is an FMU: its parameters go in `parameters = {{ name = value }}`, not `params`")]
    Params {
        /// The entry's name.
        name: String,
    },
    /// The entry's settings do not fit (`key`: their path; empty for the whole table).
    #[error("{}{message}", if key.is_empty() { String::new() } else { format!("{key}: ") })]
    Settings {
        /// The key.
        key: String,
        /// The underlying message.
        message: String,
    },
    /// `path` names no file.
    #[error("path = \"{written}\": {shown}: no such file")]
    NoSuchFile {
        /// `path` as written.
        written: String,
        /// The FMU's path, as messages show it.
        shown: String,
    },
    /// The file is not a zip with a modelDescription.xml.
    #[error("{shown}: not an FMU (a zip with a modelDescription.xml): {message}")]
    NotAnFmu {
        /// The FMU's path, as messages show it.
        shown: String,
        /// The underlying message.
        message: String,
    },
    /// The fmi crate could not import it.
    #[error("{shown}: {message}")]
    Import {
        /// The FMU's path, as messages show it.
        shown: String,
        /// The underlying message.
        message: String,
    },
    /// Neither FMI 2.0 nor 3.0.
    #[error("{shown}: FMI {version} FMUs are not supported; export it as FMI 2.0 or 3.0 co-simulation")]
    Version {
        /// The FMU's path, as messages show it.
        shown: String,
        /// Its FMI version.
        version: String,
    },
    /// Model exchange only.
    #[error("{shown}: the FMU has no co-simulation interface (model exchange only); export it for co-simulation")]
    NoCoSimulation {
        /// The FMU's path, as messages show it.
        shown: String,
    },
    /// No binary for this platform (`found`: the platforms it has).
    #[error(
        "{shown}: the FMU has no binary for this platform: {lib} is missing (binaries for: {found:?}); export it with a binary for this platform (the suite does not compile source FMUs)"
    )]
    NoBinary {
        /// The FMU's path, as messages show it.
        shown: String,
        /// The binary it lacks.
        lib: String,
        /// The platforms it has binaries for.
        found: Vec<String>,
    },
    /// A mapped variable the model description lacks (`candidates`: its variables of the
    /// causality wanted).
    #[error("{shown}: no variable named '{var}' for the {role} (its {want} variables: {candidates:?})")]
    NoVariable {
        /// The FMU's path, as messages show it.
        shown: String,
        /// The variable's name.
        var: String,
        /// What it is mapped to.
        role: String,
        /// The causality it must have.
        want: &'static str,
        /// The FMU's variables of that causality.
        candidates: Vec<String>,
    },
    /// Two inputs mapped to one variable.
    #[error(
        "{shown}: inputs {first} and {second} are both mapped to variable '{var}'; map each to a variable of its own, or leave one out with {second} = \"\""
    )]
    SameVariable {
        /// The FMU's path, as messages show it.
        shown: String,
        /// The variable's name.
        var: String,
        /// The first input mapped to it.
        first: &'static str,
        /// The second.
        second: &'static str,
    },
    /// A mapped variable of another causality.
    #[error("{shown}: variable '{var}' ({role}) has causality {causality}, not {want}")]
    Causality {
        /// The FMU's path, as messages show it.
        shown: String,
        /// The variable's name.
        var: String,
        /// What it is mapped to.
        role: String,
        /// The causality it has.
        causality: String,
        /// The causality it must have.
        want: &'static str,
    },
    /// A mapped variable that is not a scalar Real (Float64).
    #[error("{shown}: variable '{var}' ({role}) is not a scalar {real}")]
    NotScalarReal {
        /// The FMU's path, as messages show it.
        shown: String,
        /// The variable's name.
        var: String,
        /// What it is mapped to.
        role: String,
        /// The type it must have (Real or Float64).
        real: &'static str,
    },
    /// A parameter value that is not a number.
    #[error("parameters.{key} = {value}: must be a finite number")]
    NotFinite {
        /// The key.
        key: String,
        /// The value given.
        value: f64,
    },
    /// Instantiating or initialising failed when the scenario loaded.
    #[error("{shown}: {source}")]
    Start {
        /// The FMU's path, as messages show it.
        shown: String,
        /// Why.
        source: CallError,
    },
}

impl From<FmuError> for BuildError {
    fn from(e: FmuError) -> Self {
        BuildError::Other(e.to_string())
    }
}

/// A call into an FMU instance that failed (`call`: the FMI function; `status`: what it
/// returned, as the fmi crate shows it).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CallError {
    /// Instantiation failed.
    #[error("{call} failed: {message}")]
    Instantiate {
        /// The FMI function.
        call: &'static str,
        /// The underlying message.
        message: String,
    },
    /// Setting a parameter before initialisation.
    #[error("setting parameter (value reference {vr}): {source}")]
    Parameter {
        /// The value reference.
        vr: u32,
        /// Why.
        source: Box<CallError>,
    },
    /// A call returned a status other than OK.
    #[error("{call} returned {status}")]
    Returned {
        /// The FMI function.
        call: &'static str,
        /// What it returned, as the fmi crate shows it.
        status: String,
    },
    /// Initialisation failed.
    #[error("{call} failed: {status}")]
    Failed {
        /// The FMI function.
        call: &'static str,
        /// What it returned, as the fmi crate shows it.
        status: String,
    },
    /// fmi3DoStep asked to terminate.
    #[error("fmi3DoStep asked to terminate the simulation")]
    Terminate,
    /// fmi3DoStep returned before the step's end.
    #[error("fmi3DoStep returned early, at t = {at:.6} s")]
    Early {
        /// Where it stopped (s).
        at: f64,
    },
    /// The run's instance is missing (its reset failed).
    #[error("no instance")]
    NoInstance,
}
