//! Why the fit's optimiser stopped ([`Stop`]): the state `lm`'s loop ends in, which
//! `FitOutcome`, fit.json, fit.html and the console carry.

/// Why the optimiser stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stop {
    /// At its model's minimum, or where no step lowers the cost.
    Converged,
    /// Converged on a stalled model: the step left counted in the intervals
    /// ([`super::solve::ParamResult::remaining`]).
    Stalled,
    /// At `[optimizer] max_iterations`, unconverged.
    MaxIterations,
}

impl Stop {
    /// Its name in fit.json and fit.html.
    pub fn name(self) -> &'static str {
        match self {
            Stop::Converged => "converged",
            Stop::Stalled => "stalled",
            Stop::MaxIterations => "max_iterations",
        }
    }
}
