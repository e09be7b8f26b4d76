//! Mean absolute error overall and per severity class, shared by the
//! physics-model fit and the truncated-geometric model so both are reported alike.
//!
//! Classes by observed cars derailed: 1–5, 6–10, 11–20, 21–40, > 40 (the classes
//! suggested in issue 6). Rows with 0 observed cars (possible only with
//! `--keep-outliers`) fall into the first class.

use serde::Serialize;

/// Severity classes as inclusive (lo, hi) observed-car ranges.
pub const CLASSES: [(u32, u32); 5] = [(1, 5), (6, 10), (11, 20), (21, 40), (41, u32::MAX)];

/// Label of class `k` ("1-5", …, ">40").
pub fn class_label(k: usize) -> String {
    let (lo, hi) = CLASSES[k];
    if hi == u32::MAX {
        format!(">{}", lo - 1)
    } else {
        format!("{lo}-{hi}")
    }
}

/// Class index of an observed count.
pub fn class_of(observed: u32) -> usize {
    CLASSES
        .iter()
        .position(|&(lo, hi)| observed >= lo && observed <= hi)
        .unwrap_or(0)
}

/// MAE of one class.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClassMae {
    /// "1-5", "6-10", "11-20", "21-40", ">40".
    pub class: String,
    /// Rows in the class.
    pub n: usize,
    /// Mean absolute error, cars (NaN-free: `None` for an empty class).
    pub mae: Option<f64>,
}

/// MAE overall and per class.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MaeReport {
    /// Rows compared.
    pub n: usize,
    /// Mean absolute error over all rows, cars.
    pub mae: f64,
    /// Per severity class.
    pub classes: Vec<ClassMae>,
}

/// MAE of `predicted` against `observed` (same length), overall and per class.
pub fn mae_report(observed: &[u32], predicted: &[f64]) -> MaeReport {
    let mut sum = [0.0; 5];
    let mut cnt = [0usize; 5];
    for (&o, &p) in observed.iter().zip(predicted) {
        let k = class_of(o);
        sum[k] += (p - o as f64).abs();
        cnt[k] += 1;
    }
    let n: usize = cnt.iter().sum();
    let total: f64 = sum.iter().sum();
    MaeReport {
        n,
        mae: if n > 0 { total / n as f64 } else { 0.0 },
        classes: (0..5)
            .map(|k| ClassMae {
                class: class_label(k),
                n: cnt[k],
                mae: (cnt[k] > 0).then(|| sum[k] / cnt[k] as f64),
            })
            .collect(),
    }
}

impl MaeReport {
    /// Human-readable lines.
    pub fn to_text(&self) -> String {
        let mut s = format!(
            "MAE overall: {:.3} cars over {} derailments\n",
            self.mae, self.n
        );
        for c in &self.classes {
            match c.mae {
                Some(m) => s.push_str(&format!(
                    "  class {:>6} cars: MAE {:>7.3} (n = {})\n",
                    c.class, m, c.n
                )),
                None => s.push_str(&format!("  class {:>6} cars: no rows\n", c.class)),
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: class boundaries are inclusive as labelled and the MAE is the
    /// plain mean of |p − o| (hand-computed: errors 1, 0, 3 → 4/3).
    #[test]
    fn classes_and_mae() {
        assert_eq!(class_of(5), 0);
        assert_eq!(class_of(6), 1);
        assert_eq!(class_of(40), 3);
        assert_eq!(class_of(41), 4);
        assert_eq!(class_label(4), ">40");
        let r = mae_report(&[3, 7, 50], &[4.0, 7.0, 47.0]);
        assert!((r.mae - 4.0 / 3.0).abs() < 1e-12);
        assert_eq!(r.classes[0].mae, Some(1.0));
        assert_eq!(r.classes[2].mae, None);
    }
}
