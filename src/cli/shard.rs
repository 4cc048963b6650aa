//! Render farms: which slice of the frame range this process renders. From
//! `--shard K/N`, or from the scheduler's environment: a Slurm array task
//! (`SLURM_ARRAY_TASK_ID` with `SLURM_ARRAY_TASK_COUNT`, or with
//! `SLURM_ARRAY_TASK_MIN`/`MAX`) or a Kubernetes Indexed Job
//! (`JOB_COMPLETION_INDEX`, with `--shards N` for the Job's completions).

use std::fmt;

/// Slice `index` of `count` contiguous, balanced slices (`index` from 0):
/// slice k of C frames starting at `first` is `first + floor(k*C/N)` up to
/// `first + floor((k+1)*C/N) - 1`, so slices differ by at most one frame
/// and together cover the range once, in order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: u32,
    pub count: u32,
}

impl Shard {
    pub fn new(index: u32, count: u32) -> Result<Shard, ShardError> {
        if count == 0 {
            return Err(ShardError::NoShards);
        }
        if index >= count {
            return Err(ShardError::IndexTooBig { index, count });
        }
        Ok(Shard { index, count })
    }

    /// This shard's frames of `first..=last`, both ends included; None when
    /// there are more shards than frames and this one has none.
    pub fn slice(self, first: u32, last: u32) -> Option<(u32, u32)> {
        let frames = (last - first) as u64 + 1;
        let at = |k: u64| first as u64 + k * frames / self.count as u64;
        let (start, end) = (at(self.index as u64), at(self.index as u64 + 1));
        (end > start).then(|| (start as u32, (end - 1) as u32))
    }
}

impl std::str::FromStr for Shard {
    type Err = ShardError;

    /// `K/N`.
    fn from_str(s: &str) -> Result<Shard, ShardError> {
        let bad = || ShardError::Syntax(s.to_string());
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let num = |t: &str| t.trim().parse::<u32>().map_err(|_| bad());
        Shard::new(num(k)?, num(n)?)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// Where the shard came from, to say so.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Choice {
    pub shard: Shard,
    /// `--shard`, or the environment variables that gave it.
    pub from: String,
}

#[derive(Debug, PartialEq, Eq, thiserror::Error)]
pub enum ShardError {
    #[error("`{0}` is not a shard like 2/8 (the third of 8 slices; K counts from 0)")]
    Syntax(String),
    #[error("the number of shards must be at least 1")]
    NoShards,
    #[error("shard {index}/{count} does not exist: K counts from 0, so it must be below {count}")]
    IndexTooBig { index: u32, count: u32 },
    #[error("{name}=`{value}` is not a whole number >= 0")]
    NotANumber { name: String, value: String },
    #[error(
        "SLURM_ARRAY_TASK_ID is set, but neither SLURM_ARRAY_TASK_COUNT nor \
         SLURM_ARRAY_TASK_MIN and SLURM_ARRAY_TASK_MAX: pass --shards N"
    )]
    SlurmWithoutCount,
    #[error(
        "JOB_COMPLETION_INDEX is set (a Kubernetes Indexed Job): pass --shards N, \
         the Job's completions"
    )]
    KubernetesWithoutCount,
    #[error(
        "--shards {0} needs JOB_COMPLETION_INDEX (Kubernetes) or SLURM_ARRAY_TASK_ID (Slurm) \
         in the environment; to choose the slice by hand, use --shard K/N"
    )]
    NoIndex(u32),
    #[error(
        "both SLURM_ARRAY_TASK_ID and JOB_COMPLETION_INDEX are set: pass --shard K/N to say which slice"
    )]
    TwoSchedulers,
    #[error("--shards {flag} disagrees with {name}={value}")]
    CountsDisagree {
        flag: u32,
        name: &'static str,
        value: u32,
    },
    #[error(
        "SLURM_ARRAY_TASK_ID={id} is outside SLURM_ARRAY_TASK_MIN={min} .. SLURM_ARRAY_TASK_MAX"
    )]
    BelowMin { id: u32, min: u32 },
}

/// The shard to render: `--shard` when given, else the scheduler's
/// environment (read through `var`, so tests need not touch the process's),
/// else none: the whole range. `shards` is `--shards N`.
pub fn choose(
    flag: Option<Shard>,
    shards: Option<u32>,
    var: impl Fn(&str) -> Option<String>,
) -> Result<Option<Choice>, ShardError> {
    if let Some(shard) = flag {
        return Ok(Some(Choice {
            shard,
            from: "--shard".into(),
        }));
    }
    let num = |name: &str| -> Result<Option<u32>, ShardError> {
        match var(name) {
            None => Ok(None),
            Some(v) => v
                .trim()
                .parse::<u32>()
                .map(Some)
                .map_err(|_| ShardError::NotANumber {
                    name: name.into(),
                    value: v,
                }),
        }
    };
    if let Some(0) = shards {
        return Err(ShardError::NoShards);
    }
    let slurm = num("SLURM_ARRAY_TASK_ID")?;
    let k8s = num("JOB_COMPLETION_INDEX")?;
    match (slurm, k8s) {
        (None, None) => match shards {
            Some(n) => Err(ShardError::NoIndex(n)),
            None => Ok(None),
        },
        (Some(_), Some(_)) => Err(ShardError::TwoSchedulers),
        (None, Some(index)) => {
            let count = shards.ok_or(ShardError::KubernetesWithoutCount)?;
            Ok(Some(Choice {
                shard: Shard::new(index, count)?,
                from: format!("JOB_COMPLETION_INDEX={index}, --shards {count}"),
            }))
        }
        (Some(id), None) => {
            let min = num("SLURM_ARRAY_TASK_MIN")?;
            let max = num("SLURM_ARRAY_TASK_MAX")?;
            let step = num("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1).max(1);
            let task_count = num("SLURM_ARRAY_TASK_COUNT")?;
            let index = match min {
                Some(min) if id < min => return Err(ShardError::BelowMin { id, min }),
                Some(min) => (id - min) / step,
                None => id,
            };
            let from_range = match (min, max) {
                (Some(min), Some(max)) if max >= min => Some((max - min) / step + 1),
                _ => None,
            };
            let mut from = format!("SLURM_ARRAY_TASK_ID={id}");
            let count = match (shards, task_count, from_range) {
                (Some(n), Some(c), _) if n != c => {
                    return Err(ShardError::CountsDisagree {
                        flag: n,
                        name: "SLURM_ARRAY_TASK_COUNT",
                        value: c,
                    });
                }
                (Some(n), _, _) => {
                    from.push_str(&format!(", --shards {n}"));
                    n
                }
                (None, Some(c), _) => {
                    from.push_str(&format!(", SLURM_ARRAY_TASK_COUNT={c}"));
                    c
                }
                (None, None, Some(c)) => {
                    let (lo, hi) = (min.unwrap_or(0), max.unwrap_or(0));
                    from.push_str(&format!(
                        ", SLURM_ARRAY_TASK_MIN={lo}, SLURM_ARRAY_TASK_MAX={hi}"
                    ));
                    c
                }
                (None, None, None) => return Err(ShardError::SlurmWithoutCount),
            };
            Ok(Some(Choice {
                shard: Shard::new(index, count)?,
                from,
            }))
        }
    }
}
