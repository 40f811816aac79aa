//! structured errors: bad models before a run, numerical failures during one.

/// A model that cannot be simulated, found before any work starts.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    #[error("body '{body}': {what}")]
    Body { body: String, what: String },
    #[error("spring '{spring}': {what}")]
    Spring { spring: String, what: String },
    #[error("contact '{contact}': {what}")]
    Contact { contact: String, what: String },
    #[error("wheel-rail element '{element}': {what}")]
    WheelRail { element: String, what: String },
    #[error("solver settings: {what}")]
    Settings { what: String },
    /// two output channels with one name (a body and an element named alike): one of them
    /// would be lost to whoever reads the channels by name
    #[error("output channel '{channel}' is named twice: give the body or element another name")]
    DuplicateChannel { channel: String },
}

/// Why a simulation could not go on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimErrorKind {
    /// error control or Newton convergence drove the step below the minimum
    #[error("step size {step:.3e} s fell below the minimum {min:.3e} s ({cause})")]
    StepTooSmall { step: f64, min: f64, cause: String },
    /// a state or force became NaN or infinite
    #[error("non-finite value in {what}")]
    NonFinite { what: String },
    /// a wheelset left the lateral range of its contact table (derailed, or a table too narrow
    /// for the motion)
    #[error("{what}")]
    OutOfTable { what: String },
    /// the integrator cannot advance: steps stuck at the minimum, or simulated time per wall
    /// second below the floor of the stall guard; `involved` names the body whose states
    /// dominate the local error estimate and the closed contact on it carrying most load
    #[error("stalled: {cause}{}", involved.as_deref().map(|s| format!("; most involved: {s}")).unwrap_or_default())]
    Stalled {
        cause: String,
        involved: Option<String>,
    },
}

/// A numerical failure during a run: when (simulated time, s) and why. The output recorded up
/// to `time` is kept by the simulator.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("simulation stopped at t = {time:.6} s: {kind}")]
pub struct SimError {
    /// simulated time of the last accepted step (s)
    pub time: f64,
    /// what went wrong
    pub kind: SimErrorKind,
}
