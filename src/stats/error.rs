//! Why sensitivity indices cannot be computed from the outputs given.

/// The outputs do not fit the design, or cannot be analysed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// Fewer or more outputs than a Saltelli design of `dims` parameters holds.
    #[error(
        "{outputs} outputs do not fill a Saltelli design of {dims} parameters ({step} rows per base point)"
    )]
    SaltelliLength {
        /// Outputs given.
        outputs: usize,
        /// Parameters of the design.
        dims: usize,
        /// Rows per base point.
        step: usize,
    },
    /// Not as many outputs as the Morris design has rows.
    #[error("{outputs} outputs for a design of {rows} rows")]
    MorrisLength {
        /// Outputs given.
        outputs: usize,
        /// Rows of the design.
        rows: u64,
    },
    /// Morris statistics asked of a design of another method.
    #[error("Morris statistics need a Morris design, not {0}")]
    NotMorris(&'static str),
    /// An output that is NaN or infinite.
    #[error("output of row {row} is {value}: every output must be a finite number")]
    NotFinite {
        /// Its row.
        row: usize,
        /// Its value.
        value: f64,
    },
    /// The output does not vary.
    #[error("the output is the same for every sample, so no parameter explains any of its variance")]
    Constant,
}
