//! `--shard i/n`: one deterministic slice of a sweep's jobs.

use std::fmt;
use std::str::FromStr;

/// Slice `index` (0-based) of `count` slices; job k belongs to slice k mod count.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// Which slice, 0 <= index < count.
    pub index: usize,
    /// Number of slices (>= 1).
    pub count: usize,
}

impl Shard {
    /// The whole sweep as one slice.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Whether job number `job` belongs to this slice. Round robin, so every
    /// slice gets a similar mix of cheap and expensive runs.
    pub fn contains(&self, job: usize) -> bool {
        job % self.count == self.index
    }

    /// File name of this slice's result table: `results.csv` for the whole
    /// sweep, `results.shard-I-of-N.csv` otherwise.
    pub fn table_name(&self) -> String {
        if self.count == 1 {
            "results.csv".to_string()
        } else {
            format!("results.shard-{}-of-{}.csv", self.index, self.count)
        }
    }
}

impl FromStr for Shard {
    type Err = String;

    /// Parses `i/n` with 0 <= i < n (Slurm's `$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT`).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || format!("`{s}` is not a shard: write i/n with 0 <= i < n, e.g. 0/4");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_jobs() {
        let shards: Vec<Shard> = (0..3).map(|i| format!("{i}/3").parse().unwrap()).collect();
        for job in 0..20 {
            assert_eq!(shards.iter().filter(|s| s.contains(job)).count(), 1);
        }
        assert!("3/3".parse::<Shard>().is_err());
        assert!("1".parse::<Shard>().is_err());
    }
}
