//! The fixed scan nodes of a wheel profile ([`ScanTable`]): the nodes at which the
//! contact search scans the gap (`contact::geometry`), laid out once per wheel
//! table by `contact::track`. A leaf: it knows the sampled profile only.

use crate::contact::sampled::Sampled;

/// Scan steps in s, m: the scan reads [`crate::contact::TrackGeometry::wheel_scan`], wheel-table
/// nodes 2 mm apart where the profile is flat (the tread: every node of the step
/// within [`SCAN_FLAT_SLOPE`] and [`SCAN_FLAT_CURVATURE`]) and 1 mm apart elsewhere
/// (the flange and its root, where contact basins are narrow in s).
pub const SCAN_STEP_FINE: f64 = 1e-3;
/// Scan step on the flat part of the profile, m.
pub const SCAN_STEP_FLAT: f64 = 2e-3;
/// Largest |dr/ds| of a flat step (S1002: reached on the flange root at s ≈ −27 mm).
pub const SCAN_FLAT_SLOPE: f64 = 0.3;
/// Largest |d²r/ds²| of a flat step, 1/m (S1002: the flange root's curvature falls
/// below it at s ≈ −25 mm; the tread stays within ±6 /m).
pub const SCAN_FLAT_CURVATURE: f64 = 20.0;
/// The scan nodes of the wheel table in structure-of-arrays form, so the first
/// scan pass reads contiguous memory and vectorises. The nodes are fixed (the same
/// for every pose; a pose only selects the range over the rail).
#[derive(Debug, Clone)]
pub struct ScanTable {
    /// s of each node, m (increasing).
    pub s: Vec<f64>,
    /// Wheel radius r, m.
    pub r: Vec<f64>,
    /// dr/ds.
    pub r1: Vec<f64>,
    /// d²r/ds², 1/m.
    pub r2: Vec<f64>,
    /// Smallest wheel radius of the table, m.
    pub r_min: f64,
    /// Largest wheel radius, m.
    pub r_max: f64,
    /// Largest |dr/ds| of the table.
    pub r1_abs_max: f64,
}

impl ScanTable {
    /// Wheel-table nodes from the first to the last: from each node the next is
    /// `step_flat` further when every table node of that step has |r′| ≤
    /// `flat_slope` and |r″| ≤ `flat_curvature`, else `step` further (steps rounded
    /// to whole table steps, at least one). Fixed by the profile alone, so the same
    /// for every pose; `step = step_flat = 0` keeps every node.
    pub fn new(
        wheel: &Sampled,
        step: f64,
        step_flat: f64,
        flat_slope: f64,
        flat_curvature: f64,
    ) -> ScanTable {
        let nodes = &wheel.nodes;
        let stride = |step: f64| ((step / wheel.h).round() as usize).max(1);
        let (sf, st) = (stride(step), stride(step_flat));
        let s_of = |i: usize| wheel.u0 + wheel.h * i as f64;
        let last = nodes.len() - 1;
        let mut idx = vec![0];
        let mut i = 0;
        while i < last {
            let flat_end = (i + st).min(last);
            let flat = nodes[i..=flat_end]
                .iter()
                .all(|w| w[1].abs() <= flat_slope && w[2].abs() <= flat_curvature);
            i = if flat { flat_end } else { (i + sf).min(last) };
            idx.push(i);
        }
        let col = |c: usize| idx.iter().map(|&i| nodes[i][c]).collect::<Vec<f64>>();
        let r_min = nodes.iter().map(|w| w[0]).fold(f64::INFINITY, f64::min);
        let r_max = nodes.iter().map(|w| w[0]).fold(f64::NEG_INFINITY, f64::max);
        let r1_abs_max = nodes.iter().map(|w| w[1].abs()).fold(0.0, f64::max);
        ScanTable {
            s: idx.iter().map(|&i| s_of(i)).collect(),
            r: col(0),
            r1: col(1),
            r2: col(2),
            r_min,
            r_max,
            r1_abs_max,
        }
    }

    /// The contact search's scan nodes of `wheel`: [`SCAN_STEP_FINE`] apart, and
    /// [`SCAN_STEP_FLAT`] where the profile is flat.
    pub fn for_wheel(wheel: &Sampled) -> ScanTable {
        ScanTable::new(
            wheel,
            SCAN_STEP_FINE,
            SCAN_STEP_FLAT,
            SCAN_FLAT_SLOPE,
            SCAN_FLAT_CURVATURE,
        )
    }
}
