//! Shards: a deterministic subset of a plan's chunks, so that the tasks of a Slurm job array
//! or a Kubernetes indexed job each compute their share into one shared results directory.
//! Shard K of N (K counted from 0) takes the chunks c with c mod N = K: every shard gets
//! chunks from the whole plan, so cheap and expensive regions are spread evenly.

use std::fmt;

/// Shard `index` of `count`, `index` counted from 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Shard {
    /// Which shard (0-based).
    pub index: u64,
    /// How many shards.
    pub count: u64,
}

/// The most shards a sweep may be cut into.
pub const MAX_SHARDS: u64 = 100_000;

impl Shard {
    /// A checked shard.
    pub fn new(index: u64, count: u64) -> Result<Shard, ShardError> {
        if count == 0 || count > MAX_SHARDS {
            return Err(ShardError::Count(count));
        }
        if index >= count {
            return Err(ShardError::Index { index, count });
        }
        Ok(Shard { index, count })
    }

    /// Parses `K/N`.
    pub fn parse(s: &str) -> Result<Shard, ShardError> {
        let (k, n) = s.split_once('/').ok_or_else(|| ShardError::Syntax(s.to_string()))?;
        let num = |x: &str| {
            x.trim()
                .parse::<u64>()
                .map_err(|_| ShardError::NotANumber { text: s.to_string(), part: x.to_string() })
        };
        Shard::new(num(k)?, num(n)?).map_err(|e| ShardError::Flag { text: s.to_string(), cause: Box::new(e) })
    }

    /// Whether chunk `c` is this shard's.
    pub fn owns(&self, chunk: u64) -> bool {
        chunk % self.count == self.index
    }

    /// The shard from a scheduler's environment, if any: Slurm job arrays
    /// (`SLURM_ARRAY_TASK_ID` − `SLURM_ARRAY_TASK_MIN` of `SLURM_ARRAY_TASK_COUNT`), or a
    /// Kubernetes indexed job (`JOB_COMPLETION_INDEX` of `shards`, which must then be given).
    pub fn from_env(
        get: impl Fn(&str) -> Option<String>,
        shards: Option<u64>,
    ) -> Result<Option<Shard>, ShardError> {
        let num = |name: &'static str| -> Result<Option<u64>, ShardError> {
            match get(name) {
                None => Ok(None),
                Some(v) if v.trim().is_empty() => Ok(None),
                Some(v) => v.trim().parse().map(Some).map_err(|_| ShardError::Variable { name, value: v }),
            }
        };
        if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
            let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let count = num("SLURM_ARRAY_TASK_COUNT")?.ok_or(ShardError::SlurmCount)?;
            if let Some(n) = shards.filter(|n| *n != count) {
                return Err(ShardError::SlurmDisagrees { shards: n, count });
            }
            let index = id.checked_sub(min).ok_or(ShardError::SlurmBelowMin { id, min })?;
            return Shard::new(index, count)
                .map(Some)
                .map_err(|e| ShardError::SlurmArray { cause: Box::new(e), count });
        }
        if let Some(index) = num("JOB_COMPLETION_INDEX")? {
            let count = shards.ok_or(ShardError::KubernetesCount)?;
            return Shard::new(index, count).map(Some).map_err(|e| ShardError::Kubernetes(Box::new(e)));
        }
        match shards {
            Some(n) => Err(ShardError::NoIndex(n)),
            None => Ok(None),
        }
    }
}

/// Why a shard, or the scheduler's environment that names one, is refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ShardError {
    /// A shard count out of range.
    #[error("shard count {0}: allowed is 1 to {MAX_SHARDS}")]
    Count(u64),
    /// An index not below the count.
    #[error("shard {index}/{count}: the index counts from 0, so allowed is 0 to {}", .count - 1)]
    Index {
        /// The index given.
        index: u64,
        /// The count given.
        count: u64,
    },
    /// `--shard` without a `/`.
    #[error("--shard {0}: expected K/N, e.g. 0/4")]
    Syntax(String),
    /// `--shard` with a part that is not a whole number.
    #[error("--shard {text}: `{part}` is not a whole number")]
    NotANumber {
        /// The flag's value.
        text: String,
        /// The part that is not a number.
        part: String,
    },
    /// `--shard K/N` naming a shard that does not exist.
    #[error("--shard {text}: {cause}")]
    Flag {
        /// The flag's value.
        text: String,
        /// Why.
        cause: Box<ShardError>,
    },
    /// A scheduler variable that is not a whole number.
    #[error("{name}={value} is not a whole number")]
    Variable {
        /// The variable.
        name: &'static str,
        /// Its value.
        value: String,
    },
    /// A Slurm array task without the array's size.
    #[error("SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not: pass --shard K/N")]
    SlurmCount,
    /// `--shards` and the Slurm array disagree.
    #[error("--shards {shards} disagrees with SLURM_ARRAY_TASK_COUNT={count}")]
    SlurmDisagrees {
        /// `--shards`.
        shards: u64,
        /// The array's size.
        count: u64,
    },
    /// A task id below the array's first.
    #[error("SLURM_ARRAY_TASK_ID={id} is below SLURM_ARRAY_TASK_MIN={min}")]
    SlurmBelowMin {
        /// The task id.
        id: u64,
        /// The array's first id.
        min: u64,
    },
    /// A Slurm array whose ids do not make shards.
    #[error("from the Slurm array ({cause}): submit a contiguous array, e.g. --array=0-{}", .count - 1)]
    SlurmArray {
        /// Why.
        cause: Box<ShardError>,
        /// The array's size.
        count: u64,
    },
    /// A Kubernetes index without `--shards`.
    #[error("JOB_COMPLETION_INDEX is set: pass --shards N (the job's completions)")]
    KubernetesCount,
    /// A Kubernetes index that does not make a shard.
    #[error("from JOB_COMPLETION_INDEX: {0}")]
    Kubernetes(Box<ShardError>),
    /// `--shard K/N` and `--shards M` with M ≠ N.
    #[error("--shard {shard} and --shards {shards} disagree")]
    Disagree {
        /// `--shard`.
        shard: Shard,
        /// `--shards`.
        shards: u64,
    },
    /// `--shards` with no index to go with it.
    #[error("--shards {0} needs JOB_COMPLETION_INDEX (a Kubernetes indexed job) or --shard K/N")]
    NoIndex(u64),
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |k| vars.iter().find(|(n, _)| *n == k).map(|(_, v)| v.to_string())
    }

    #[test]
    fn parses_and_checks() {
        assert_eq!(Shard::parse("2/4"), Ok(Shard { index: 2, count: 4 }));
        assert!(Shard::parse("4/4").unwrap_err().to_string().contains("allowed is 0 to 3"));
        assert!(Shard::parse("1-4").unwrap_err().to_string().contains("expected K/N"));
        assert!(Shard::parse("a/4").unwrap_err().to_string().contains("`a` is not a whole number"));
        assert!(Shard::parse("0/0").unwrap_err().to_string().contains("allowed is 1 to"));
        let s = Shard::parse("1/3").unwrap();
        assert_eq!((0..7).filter(|&c| s.owns(c)).collect::<Vec<_>>(), [1, 4]);
    }

    #[test]
    fn reads_slurm_and_kubernetes_environments() {
        let slurm =
            [("SLURM_ARRAY_TASK_ID", "5"), ("SLURM_ARRAY_TASK_MIN", "3"), ("SLURM_ARRAY_TASK_COUNT", "4")];
        assert_eq!(Shard::from_env(env(&slurm), None), Ok(Some(Shard { index: 2, count: 4 })));
        let k8s = [("JOB_COMPLETION_INDEX", "1")];
        assert_eq!(Shard::from_env(env(&k8s), Some(3)), Ok(Some(Shard { index: 1, count: 3 })));
        assert!(Shard::from_env(env(&k8s), None).unwrap_err().to_string().contains("pass --shards N"));
        assert_eq!(Shard::from_env(env(&[]), None), Ok(None));
        assert!(Shard::from_env(env(&[]), Some(4))
            .unwrap_err()
            .to_string()
            .contains("needs JOB_COMPLETION_INDEX"));
        let gap =
            [("SLURM_ARRAY_TASK_ID", "8"), ("SLURM_ARRAY_TASK_MIN", "0"), ("SLURM_ARRAY_TASK_COUNT", "4")];
        assert!(Shard::from_env(env(&gap), None).unwrap_err().to_string().contains("contiguous array"));
    }
}
