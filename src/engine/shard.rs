//! Static shards: `--shard I/N` runs the items whose stable hash falls in shard `I` of `N`
//! (0-based). The hash is of the item's source content key ([`super::exec::Item::digest`]),
//! so renaming, moving or reordering inputs moves no item to another shard, and every
//! process of a sharded run agrees on the split without talking to the others.
//!
//! `--shard auto` takes `I/N` from the scheduler: a Slurm job array (`SLURM_ARRAY_TASK_ID` of
//! `--shards N` / `SYMFLOW_SHARDS`, or without them `SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN`
//! of `SLURM_ARRAY_TASK_COUNT`) or a Kubernetes Indexed Job (`JOB_COMPLETION_INDEX` of
//! `--shards N` / `SYMFLOW_SHARDS`). Nothing is read from the environment without `--shard auto`.

/// Shard `index` of `count` (0 ≤ index < count).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    /// 0-based shard number.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

/// Why a shard could not be chosen (a usage error: exit code 2).
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum ShardError {
    /// `--shard` is not `I/N` or `auto`.
    #[error("--shard {0}: expected I/N (0-based shard I of N, e.g. 0/4) or `auto`")]
    Syntax(String),
    /// `N` is zero.
    #[error("--shard {0}: the number of shards must be at least 1")]
    NoShards(String),
    /// `I ≥ N`.
    #[error("--shard {given}: shard {index} does not exist among {count} (shards are numbered 0 to {})", count - 1)]
    OutOfRange {
        /// As given.
        given: String,
        /// I.
        index: usize,
        /// N.
        count: usize,
    },
    /// An environment variable is not a number, or inconsistent with the others.
    #[error("--shard auto: {0}")]
    Env(String),
}

impl Shard {
    /// Parses `I/N`.
    ///
    /// # Errors
    /// Not two numbers, `N = 0`, or `I ≥ N`.
    pub fn parse(s: &str) -> Result<Self, ShardError> {
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| ShardError::Syntax(s.into()))?;
        let num = |t: &str| {
            t.trim()
                .parse::<usize>()
                .map_err(|_| ShardError::Syntax(s.into()))
        };
        Self::checked(num(i)?, num(n)?, s)
    }

    fn checked(index: usize, count: usize, given: &str) -> Result<Self, ShardError> {
        if count == 0 {
            return Err(ShardError::NoShards(given.into()));
        }
        if index >= count {
            return Err(ShardError::OutOfRange {
                given: given.into(),
                index,
                count,
            });
        }
        Ok(Self { index, count })
    }

    /// The shard of a scheduler task, from the environment `env` (a lookup such as
    /// `|k| std::env::var(k).ok()`), with `shards` from `--shards` or `SYMFLOW_SHARDS`.
    ///
    /// # Errors
    /// Neither a Slurm array task nor a Kubernetes indexed job; a variable that is not a
    /// number; an Indexed Job without a shard count; a task id outside the shards.
    pub fn from_env(
        env: &dyn Fn(&str) -> Option<String>,
        shards: Option<usize>,
    ) -> Result<Self, ShardError> {
        let num = |k: &str| -> Result<Option<usize>, ShardError> {
            env(k)
                .map(|v| {
                    v.trim().parse::<usize>().map_err(|_| {
                        ShardError::Env(format!("{k}={v} is not a non-negative number"))
                    })
                })
                .transpose()
        };
        let shards = match shards {
            Some(n) => Some(n),
            None => num("SYMFLOW_SHARDS")?,
        };
        if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
            // With a shard count given, the task id is the shard (so `sbatch --array=2` reruns
            // shard 2 of N alone); without, the array is the shards: id − min of count.
            if let Some(n) = shards {
                return Self::checked(id, n, &format!("SLURM_ARRAY_TASK_ID={id} of {n}"))
                    .map_err(|e| ShardError::Env(e.to_string()));
            }
            let count = num("SLURM_ARRAY_TASK_COUNT")?.ok_or_else(|| {
                ShardError::Env(
                    "SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not".into(),
                )
            })?;
            let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let index = id.checked_sub(min).ok_or_else(|| {
                ShardError::Env(format!(
                    "SLURM_ARRAY_TASK_ID={id} is below SLURM_ARRAY_TASK_MIN={min}"
                ))
            })?;
            let given = format!("SLURM_ARRAY_TASK_ID={id} (min {min}, count {count})");
            return Self::checked(index, count, &given).map_err(|e| {
                ShardError::Env(format!(
                    "{e}; submit the array as --array=0-{} (no step), or give --shards N",
                    count.saturating_sub(1)
                ))
            });
        }
        if let Some(index) = num("JOB_COMPLETION_INDEX")? {
            let count = shards.ok_or_else(|| {
                ShardError::Env(
                    "JOB_COMPLETION_INDEX is set: give the job's completions as --shards N or SYMFLOW_SHARDS"
                        .into(),
                )
            })?;
            return Self::checked(
                index,
                count,
                &format!("JOB_COMPLETION_INDEX={index} of {count}"),
            )
            .map_err(|e| ShardError::Env(e.to_string()));
        }
        Err(ShardError::Env(
            "neither SLURM_ARRAY_TASK_ID (a Slurm job array) nor JOB_COMPLETION_INDEX (a Kubernetes Indexed Job) is set; give --shard I/N".into(),
        ))
    }

    /// Whether the item with source content key `digest` belongs to this shard.
    pub fn contains(&self, digest: &str) -> bool {
        shard_of(digest, self.count) == self.index
    }
}

/// The shard (of `count`) of the item whose source content key is `digest`: the first 8
/// bytes of `blake3("symflow-shard\0" ‖ digest)`, little-endian, modulo `count`.
pub fn shard_of(digest: &str, count: usize) -> usize {
    let h = blake3::Hasher::new()
        .update(b"symflow-shard\0")
        .update(digest.as_bytes())
        .finalize();
    let x = u64::from_le_bytes(h.as_bytes()[..8].try_into().expect("8 bytes"));
    (x % count.max(1) as u64) as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |k| {
            vars.iter()
                .find(|(n, _)| *n == k)
                .map(|(_, v)| v.to_string())
        }
    }

    #[test]
    fn bad_shards_are_refused_with_their_reason() {
        assert_eq!(Shard::parse("1/3"), Ok(Shard { index: 1, count: 3 }));
        assert!(matches!(
            Shard::parse("3/2"),
            Err(ShardError::OutOfRange {
                index: 3,
                count: 2,
                ..
            })
        ));
        assert!(matches!(Shard::parse("0/0"), Err(ShardError::NoShards(_))));
        for bad in ["a/2", "1", "1/2/3", "-1/2", "", "/"] {
            assert!(
                matches!(Shard::parse(bad), Err(ShardError::Syntax(_))),
                "{bad}"
            );
        }
    }

    #[test]
    fn slurm_and_kubernetes_variables_give_the_shard() {
        let slurm = [
            ("SLURM_ARRAY_TASK_ID", "7"),
            ("SLURM_ARRAY_TASK_MIN", "5"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ];
        assert_eq!(
            Shard::from_env(&env(&slurm), None),
            Ok(Shard { index: 2, count: 4 })
        );
        assert!(
            Shard::from_env(&env(&slurm), Some(3)).is_err(),
            "--shards must agree"
        );
        let k8s = [("JOB_COMPLETION_INDEX", "2")];
        assert_eq!(
            Shard::from_env(&env(&k8s), Some(3)),
            Ok(Shard { index: 2, count: 3 })
        );
        assert!(
            Shard::from_env(&env(&k8s), None).is_err(),
            "an Indexed Job needs N"
        );
        let k8s_env = [("JOB_COMPLETION_INDEX", "0"), ("SYMFLOW_SHARDS", "2")];
        assert_eq!(
            Shard::from_env(&env(&k8s_env), None),
            Ok(Shard { index: 0, count: 2 })
        );
        assert!(Shard::from_env(&env(&[("JOB_COMPLETION_INDEX", "3")]), Some(3)).is_err());
        assert!(Shard::from_env(
            &env(&[
                ("SLURM_ARRAY_TASK_ID", "x"),
                ("SLURM_ARRAY_TASK_COUNT", "2")
            ]),
            None
        )
        .is_err());
        assert!(Shard::from_env(&env(&[]), Some(2)).is_err(), "no scheduler");
    }

    #[test]
    fn shards_partition_items_evenly_and_depend_only_on_the_content_key() {
        let n = 4;
        let mut counts = vec![0usize; n];
        for i in 0..4000 {
            let d = blake3::hash(format!("mesh {i}").as_bytes())
                .to_hex()
                .to_string();
            let s = shard_of(&d, n);
            counts[s] += 1;
            let owners = (0..n)
                .filter(|&j| Shard { index: j, count: n }.contains(&d))
                .count();
            assert_eq!(owners, 1);
        }
        // 1000 expected per shard; 5 standard deviations is about ±137.
        assert!(
            counts.iter().all(|&c| (860..=1140).contains(&c)),
            "{counts:?}"
        );
    }
}
