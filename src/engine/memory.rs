//! A job run into memory instead of a directory: every item computed on rayon, in chunks
//! that can be stopped between, and the main table returned as one record batch with the
//! schema and metadata its Parquet file would have. Rows are the same values the
//! directory's table would hold, in index order (each item is a pure function of its
//! index).

use super::{metadata, Error, Job, Progress, Result};
use arrow_array::RecordBatch;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// Items per chunk between checks of the stop flag.
const CHUNK: u64 = 256;

/// What [`collect`] gives back.
pub struct Collected {
    /// The main table (rows in index order).
    pub batch: RecordBatch,
    /// Whether `stop` ended it early (the batch then holds the items before that point).
    pub interrupted: bool,
}

/// Computes every item of `job` on `threads` threads (0: every core) into memory. `stop`,
/// when set, ends the work after the chunk under way; the rows computed so far come back.
pub fn collect<J: Job>(
    job: &J,
    threads: usize,
    stop: Option<&AtomicBool>,
    progress: &dyn Progress,
) -> Result<Collected> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| Error::Threads {
        path: "(memory)".into(),
        threads,
        cause: e.to_string(),
    })?;
    let total = job.total();
    progress.begin(total, 0);
    let mut rows = Vec::with_capacity(total as usize);
    let mut interrupted = false;
    let mut first = 0;
    while first < total {
        if stop.is_some_and(|s| s.load(Ordering::SeqCst)) {
            interrupted = true;
            break;
        }
        let last = (first + CHUNK).min(total);
        let chunk: Vec<J::Row> =
            pool.install(|| (first..last).into_par_iter().map(|i| job.compute(i).row).collect());
        progress.advance(last - first);
        rows.extend(chunk);
        first = last;
    }
    progress.end();
    Ok(Collected { batch: table_of(job, &rows)?, interrupted })
}

/// Computes the items `indices` of `job` (in the order given) on `threads` threads into
/// one batch: the rows the directory's table holds at those indices, the same values.
pub fn collect_items<J: Job>(job: &J, indices: &[u64], threads: usize) -> Result<RecordBatch> {
    if let Some(&i) = indices.iter().find(|&&i| i >= job.total()) {
        return Err(Error::Refused {
            path: "(memory)".into(),
            message: format!(
                "index {i} is beyond the plan's {} items (0 to {})",
                job.total(),
                job.total().saturating_sub(1)
            ),
        });
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| Error::Threads {
        path: "(memory)".into(),
        threads,
        cause: e.to_string(),
    })?;
    let rows: Vec<J::Row> = pool.install(|| indices.par_iter().map(|&i| job.compute(i).row).collect());
    table_of(job, &rows)
}

/// The main table of `job` holding `rows`, with its Parquet file's schema and metadata.
fn table_of<J: Job>(job: &J, rows: &[J::Row]) -> Result<RecordBatch> {
    let def = job.table();
    let schema =
        crate::output::parquet::annotated(&def.schema(), &metadata(job.identity(), job.table_name()));
    def.batch(rows).and_then(|b| b.with_schema(schema)).map_err(|e| Error::Refused {
        path: "(memory)".into(),
        message: format!("building the {} table: {e}", job.table_name()),
    })
}
