//! What can go wrong in an identification.

/// Why a model could not be identified.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SysidError {
    /// Fewer samples than the model needs.
    #[error("too little data: {needed} samples needed for these orders, {got} given")]
    TooLittleData {
        /// Samples needed.
        needed: usize,
        /// Samples given.
        got: usize,
    },
    /// The input and output records differ in length.
    #[error("the input has {input} samples and the output {output}")]
    LengthMismatch {
        /// Input samples.
        input: usize,
        /// Output samples.
        output: usize,
    },
    /// A sample is not a finite number.
    #[error("{signal} sample {index} is not a finite number")]
    NotFinite {
        /// `input` or `output`.
        signal: &'static str,
        /// Its index.
        index: usize,
    },
    /// The sample time is not a positive number.
    #[error("the sample time must be a positive number of seconds, not {0}")]
    SampleTime(f64),
    /// The regressors are linearly dependent: the input does not excite the model's orders.
    #[error(
        "the input does not excite a model of these orders (the least-squares problem is \
         singular): use a richer input (a PRBS) or fewer poles and zeros"
    )]
    NotExcited,
    /// Orders out of range.
    #[error("{0}")]
    Orders(String),
}
