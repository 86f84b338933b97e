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
    /// Its name and what it means, as the console and fit.html say it (fit.json has the
    /// name, as `stop`).
    pub fn describe(self) -> &'static str {
        match self {
            Stop::Converged => "converged: at the model's minimum",
            Stop::Stalled => {
                "stalled: converged where the steps stopped approaching the model's minimum; the step left is each \
                 parameter's `remaining`, counted in its interval"
            }
            Stop::MaxIterations => "max_iterations: stopped unconverged at [optimizer] max_iterations",
        }
    }

    /// Its name in fit.json and fit.html.
    pub fn name(self) -> &'static str {
        match self {
            Stop::Converged => "converged",
            Stop::Stalled => "stalled",
            Stop::MaxIterations => "max_iterations",
        }
    }
}
