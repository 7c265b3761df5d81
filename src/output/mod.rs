//! Results on disk: Parquet files (schemas kept in one place) written atomically.
//!
//! - [`parquet`]: field helpers, writer properties and the atomic writer;
//! - [`trace`]: the time-history schema and batches.

pub mod parquet;
pub mod trace;

/// Key-value metadata key holding the rollsweep version that wrote a file.
pub const META_VERSION: &str = "rollsweep.version";

/// The crate version, as written into every file.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
