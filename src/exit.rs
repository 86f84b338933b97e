//! A command's exit code as a number: std's `ExitCode` keeps its value to itself, and the
//! wheel's console command (`gantry_ctrl.cli`) must hand it to Python's `sys.exit`.

/// The exit code of a command: 0, 1 (a bar or a run failed), 2 (bad input), 128 + a signal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ExitCode(pub u8);

impl ExitCode {
    /// 0: everything passed.
    pub const SUCCESS: ExitCode = ExitCode(0);
}

impl From<u8> for ExitCode {
    fn from(n: u8) -> Self {
        ExitCode(n)
    }
}

impl From<ExitCode> for std::process::ExitCode {
    fn from(c: ExitCode) -> Self {
        std::process::ExitCode::from(c.0)
    }
}
