//! Shards: which cases one task of a job array runs.
//!
//! Shard `K/N` runs the cases whose number `i` has `i mod N = K` (round robin, so each
//! shard gets a share of every region of the sweep and shards take about as long).
//!
//! Without `--shard`, the shard comes from the environment:
//!
//! * **Slurm job arrays** (`sbatch --array=A-B[:S]`): `K = (SLURM_ARRAY_TASK_ID −
//!   SLURM_ARRAY_TASK_MIN) / SLURM_ARRAY_TASK_STEP`, `N = SLURM_ARRAY_TASK_COUNT`. Task
//!   ids may start anywhere (`--array=1-4` is shards 0–3 of 4); an array that is not a
//!   range (`--array=1,5,9`) is refused: give `--shard` then.
//! * **Kubernetes Indexed Jobs** (`completionMode: Indexed`): `K = JOB_COMPLETION_INDEX`,
//!   `N` from `--shards` or `SEABAND_SHARD_COUNT` (Kubernetes does not export the
//!   completion count; set the variable to `.spec.completions`).
//! * Otherwise `0/1`: the whole sweep.

use std::fmt;
use std::str::FromStr;

/// Shard `index` of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Shard {
    /// `K`, 0-based.
    pub index: u32,
    /// `N` ≥ 1.
    pub count: u32,
}

/// Why a shard could not be determined.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct ShardError(pub String);

impl Shard {
    /// The whole sweep.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Shard `index` of `count`, checked.
    pub fn new(index: u32, count: u32) -> Result<Shard, ShardError> {
        if count == 0 || index >= count {
            return Err(ShardError(format!(
                "shard {index}/{count}: needs 0 ≤ K < N and N ≥ 1"
            )));
        }
        Ok(Shard { index, count })
    }

    /// Whether case number `case` belongs to this shard.
    pub fn has(&self, case: u64) -> bool {
        case % u64::from(self.count) == u64::from(self.index)
    }

    /// The shard's result file name, `shard-K-of-N.json` with `K` zero-padded to the
    /// width of `N` (so names sort by shard).
    pub fn file_name(&self) -> String {
        let w = self.count.to_string().len();
        format!("shard-{:0w$}-of-{}.json", self.index, self.count)
    }

    /// The shard given by the environment (see the module docs); `shards` is the
    /// count given on the command line for Kubernetes.
    pub fn from_env(
        get: impl Fn(&str) -> Option<String>,
        shards: Option<u32>,
    ) -> Result<Shard, ShardError> {
        let num = |name: &str| -> Result<Option<i64>, ShardError> {
            match get(name) {
                None => Ok(None),
                Some(s) if s.trim().is_empty() => Ok(None),
                Some(s) => s
                    .trim()
                    .parse::<i64>()
                    .map(Some)
                    .map_err(|_| ShardError(format!("{name}={s} is not an integer"))),
            }
        };
        if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
            let count = num("SLURM_ARRAY_TASK_COUNT")?.ok_or_else(|| {
                ShardError("SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not".into())
            })?;
            let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let step = num("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1).max(1);
            let contiguous = match num("SLURM_ARRAY_TASK_MAX")? {
                Some(max) => (max - min) / step + 1 == count && (max - min) % step == 0,
                None => true,
            };
            let off = id - min;
            if !contiguous || off < 0 || off % step != 0 || off / step >= count {
                return Err(ShardError(format!(
                    "Slurm array task {id} (min {min}, step {step}, count {count}) is not part of a range `A-B[:S]`; give --shard K/N"
                )));
            }
            return Shard::new(
                u32::try_from(off / step)
                    .map_err(|_| ShardError("shard index too large".into()))?,
                u32::try_from(count).map_err(|_| ShardError("shard count too large".into()))?,
            );
        }
        if let Some(k) = num("JOB_COMPLETION_INDEX")? {
            let n = match shards {
                Some(n) => i64::from(n),
                None => num("SEABAND_SHARD_COUNT")?.ok_or_else(|| {
                    ShardError(
                        "JOB_COMPLETION_INDEX is set (a Kubernetes Indexed Job) but the shard count is not: give --shards N or set SEABAND_SHARD_COUNT to the Job's completions".into(),
                    )
                })?,
            };
            return Shard::new(
                u32::try_from(k)
                    .map_err(|_| ShardError(format!("JOB_COMPLETION_INDEX={k} is out of range")))?,
                u32::try_from(n)
                    .map_err(|_| ShardError(format!("shard count {n} is out of range")))?,
            );
        }
        Ok(Shard::WHOLE)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = ShardError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || ShardError(format!("`{s}` is not a shard: expected K/N, e.g. 0/4"));
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        Shard::new(
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        )
    }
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
    fn parses_k_of_n() {
        assert_eq!("2/4".parse::<Shard>(), Ok(Shard { index: 2, count: 4 }));
        for bad in ["4/4", "1/0", "x/2", "3", "-1/2"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
        assert_eq!(
            Shard::new(3, 12).unwrap().file_name(),
            "shard-03-of-12.json"
        );
    }

    #[test]
    fn shards_partition_the_cases() {
        let shards: Vec<Shard> = (0..3).map(|k| Shard::new(k, 3).unwrap()).collect();
        for case in 0..100 {
            assert_eq!(shards.iter().filter(|s| s.has(case)).count(), 1);
        }
    }

    #[test]
    fn slurm_arrays_may_start_at_an_offset() {
        let e = [
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_MAX", "4"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ];
        assert_eq!(
            Shard::from_env(env(&e), None),
            Ok(Shard { index: 2, count: 4 })
        );
        let e = [
            ("SLURM_ARRAY_TASK_ID", "14"),
            ("SLURM_ARRAY_TASK_MIN", "10"),
            ("SLURM_ARRAY_TASK_MAX", "16"),
            ("SLURM_ARRAY_TASK_STEP", "2"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ];
        assert_eq!(
            Shard::from_env(env(&e), None),
            Ok(Shard { index: 2, count: 4 })
        );
        // `--array=1,5,9`: not a range.
        let e = [
            ("SLURM_ARRAY_TASK_ID", "5"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_MAX", "9"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
        ];
        assert!(Shard::from_env(env(&e), None).is_err());
    }

    #[test]
    fn kubernetes_needs_a_count() {
        let e = [("JOB_COMPLETION_INDEX", "1")];
        assert!(Shard::from_env(env(&e), None).is_err());
        assert_eq!(
            Shard::from_env(env(&e), Some(3)),
            Ok(Shard { index: 1, count: 3 })
        );
        let e = [("JOB_COMPLETION_INDEX", "1"), ("SEABAND_SHARD_COUNT", "2")];
        assert_eq!(
            Shard::from_env(env(&e), None),
            Ok(Shard { index: 1, count: 2 })
        );
        let e = [("JOB_COMPLETION_INDEX", "2"), ("SEABAND_SHARD_COUNT", "2")];
        assert!(Shard::from_env(env(&e), None).is_err());
        assert_eq!(Shard::from_env(env(&[]), None), Ok(Shard::WHOLE));
    }
}
