//! The sweep grid: `FROM:TO:STEP` ranges of angles and speeds, and the
//! deterministic split of a sweep into shards by angle.
//!
//! Grid values are computed as `from + i·step` (never by accumulation), so the
//! same range gives bit-identical values on every machine and in every shard.

use crate::error::{Error, Result};

/// An inclusive range `from, from + step, …, ≤ to`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// First value.
    pub from: f64,
    /// Last value (included when it lies on the step).
    pub to: f64,
    /// Step, > 0 (a single value when `from == to`).
    pub step: f64,
}

/// Tolerance on the last step, in steps: `0:45:5` must include 45 although
/// (45 − 0)/5 may be computed a hair below 9 for other ranges.
const LAST_STEP_SLACK: f64 = 1e-9;

/// At most this many values in one range (protects against `0:1e9:1`).
const MAX_VALUES: usize = 100_000;

impl Range {
    /// Parse `FROM:TO:STEP`; `flag` names the option in errors (`--angles`).
    pub fn parse(flag: &str, text: &str) -> Result<Range> {
        let parts: Vec<&str> = text.split(':').collect();
        let bad = |reason: String| Error::input(flag, "-", reason);
        if parts.len() != 3 {
            return Err(bad(format!("expected FROM:TO:STEP, got {text:?}")));
        }
        let mut v = [0.0; 3];
        for (slot, p) in v.iter_mut().zip(&parts) {
            *slot = p
                .trim()
                .parse::<f64>()
                .map_err(|_| bad(format!("{p:?} is not a number (in {text:?})")))?;
            if !slot.is_finite() {
                return Err(bad(format!("{p:?} is not finite (in {text:?})")));
            }
        }
        let r = Range {
            from: v[0],
            to: v[1],
            step: v[2],
        };
        if r.to < r.from {
            return Err(bad(format!("TO ({}) is below FROM ({})", r.to, r.from)));
        }
        if r.step <= 0.0 {
            return Err(bad(format!("STEP must be positive, got {}", r.step)));
        }
        // Counted in f64 first: `0:45:1e-300` would saturate the integer count
        // and wrap to zero values.
        let n = ((r.to - r.from) / r.step + LAST_STEP_SLACK).floor() + 1.0;
        if n > MAX_VALUES as f64 {
            return Err(bad(format!(
                "{text:?} has {n:.3e} values, more than {MAX_VALUES}"
            )));
        }
        Ok(r)
    }

    /// Number of values.
    pub fn count(&self) -> usize {
        ((self.to - self.from) / self.step + LAST_STEP_SLACK).floor() as usize + 1
    }

    /// The values, ascending.
    pub fn values(&self) -> Vec<f64> {
        (0..self.count())
            .map(|i| self.from + i as f64 * self.step)
            .collect()
    }

    /// The `FROM:TO:STEP` spelling (shortest round-trip numbers).
    pub fn spelling(&self) -> String {
        format!("{}:{}:{}", self.from, self.to, self.step)
    }
}

/// Shard `index` of `count` (0-based: `--shard 0/4` … `--shard 3/4`, matching a
/// Slurm job array `--array=0-3`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 0-based shard index, < `count`.
    pub index: usize,
    /// Number of shards, ≥ 1.
    pub count: usize,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Parse `I/N`.
    pub fn parse(text: &str) -> Result<Shard> {
        let bad = |reason: String| Error::input("--shard", "-", reason);
        let (i, n) = text
            .split_once('/')
            .ok_or_else(|| bad(format!("expected I/N, got {text:?}")))?;
        let index: usize = i
            .trim()
            .parse()
            .map_err(|_| bad(format!("{i:?} is not a shard index")))?;
        let count: usize = n
            .trim()
            .parse()
            .map_err(|_| bad(format!("{n:?} is not a shard count")))?;
        if count == 0 || index >= count {
            return Err(bad(format!(
                "shard index must be in 0..{count} (0-based), got {index}/{count}"
            )));
        }
        Ok(Shard { index, count })
    }

    /// Whether angle number `angle_index` of the grid belongs to this shard.
    /// Round-robin by angle: neighbouring angles (similar cost) spread over
    /// shards, and a whole angle (its grid row and its boundary refinement) stays
    /// in one shard.
    pub fn owns(&self, angle_index: usize) -> bool {
        angle_index % self.count == self.index
    }

    /// `I/N`.
    pub fn spelling(&self) -> String {
        format!("{}/{}", self.index, self.count)
    }
}

/// The distinct values of `v`, ascending (the angles or speeds a set of runs
/// covers).
pub fn distinct(v: impl IntoIterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = v.into_iter().collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// The smallest spacing between the distinct values of `v` (a grid's step, for
/// the cells of a plot); `fallback` with fewer than two.
pub fn spacing(v: &[f64], fallback: f64) -> f64 {
    let d = v
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min);
    if d.is_finite() {
        d
    } else {
        fallback
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: the default ranges give 10 angles 0..45 and 21 speeds 50..250,
    /// computed as from + i·step; bad spellings are input errors naming the flag.
    #[test]
    fn default_ranges_and_errors() {
        let a = Range::parse("--angles", "0:45:5").unwrap().values();
        assert_eq!(a.len(), 10);
        assert_eq!((a[0], a[9]), (0.0, 45.0));
        let s = Range::parse("--speeds", "50:250:10").unwrap().values();
        assert_eq!(s.len(), 21);
        assert_eq!(s[20], 250.0);
        assert_eq!(Range::parse("--x", "0:0.3:0.1").unwrap().count(), 4);
        assert_eq!(Range::parse("--x", "7:7:1").unwrap().values(), vec![7.0]);
        for bad in ["0:45", "0:45:0", "45:0:5", "a:1:1", "0:inf:1", "0:1e9:1e-3"] {
            let e = Range::parse("--angles", bad).unwrap_err();
            assert_eq!(e.exit_code(), 2, "{bad}");
            assert!(e.to_string().contains("--angles"), "{e}");
        }
    }

    /// Contract: the shards of a split are disjoint and cover every angle once.
    #[test]
    fn shards_partition_angles() {
        for n in 1..6 {
            for a in 0..13 {
                let owners = (0..n)
                    .filter(|&i| Shard { index: i, count: n }.owns(a))
                    .count();
                assert_eq!(owners, 1);
            }
        }
        assert_eq!(Shard::parse("2/4").unwrap(), Shard { index: 2, count: 4 });
        assert!(Shard::parse("4/4").is_err());
        assert!(Shard::parse("1").is_err());
    }
}
