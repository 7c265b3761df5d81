//! Results on disk: Parquet files (schemas kept in one place) written atomically.
//!
//! - [`parquet`]: field helpers, writer properties and the atomic writer;
//! - [`trace`]: the time-history schema and batches.

pub mod error;
pub mod fault;
pub mod manifest;
pub mod parquet;
pub mod runs;
pub mod studies;
pub mod table;
pub mod trace;

pub use error::{Error, Result};

/// Key-value metadata key holding the rollsweep version that wrote a file.
pub const META_VERSION: &str = "rollsweep.version";

/// Key-value metadata key holding the spec hash of a sweep's files.
pub const META_SPEC_HASH: &str = "rollsweep.spec_hash";

/// Key-value metadata key holding the sweep name.
pub const META_SWEEP: &str = "rollsweep.sweep";

/// The crate version, as written into every file.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
