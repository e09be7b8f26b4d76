//! The wheel kernel timed wheel by wheel on the on-rail poses: the figure the
//! contact table's speed target is stated in ("one wheel's full evaluation,
//! median on the on-rail poses"), which the batch timing of the other rows (a
//! median over batches that each cycle through every pose) does not give.
//!
//! Each wheel of a pose of the classes [`PoseClass::on_rail`] is called
//! [`CALLS`] times in a row, [`BATCHES`] times; its figure is the median of the
//! batch means. Calling one pose in a row keeps its table cell in cache, as in
//! a simulation, where the stages and sub-steps of a step evaluate a wheel at
//! nearly one pose. The report gives the median over the wheels, and the same
//! by the geometry that answered each wheel (table full cell, mixed cell, the
//! search).

use super::poses::{BenchPose, PoseClass};
use super::stats::median;
use crate::contact::track::Side;
use crate::contact::wheelset::{WheelContact, WheelRailModel};
use serde::Serialize;
use std::hint::black_box;
use std::time::Instant;

/// Calls per batch.
pub const CALLS: usize = 32;
/// Batches per wheel.
pub const BATCHES: usize = 5;

/// Wheels of one kind of geometry and their median time.
#[derive(Debug, Clone, Serialize)]
pub struct GeometryShare {
    /// `full` or `mixed` (a table cell of that kind), or `search`.
    pub geometry: &'static str,
    /// Wheels answered by it.
    pub wheels: usize,
    /// Median over those wheels of each wheel's time, ns (NaN when none).
    pub median_ns: f64,
}

/// The wheel kernel on the on-rail poses, wheel by wheel.
#[derive(Debug, Clone, Serialize)]
pub struct PerWheel {
    /// The pose classes timed.
    pub classes: Vec<&'static str>,
    /// Wheels timed (both wheels of each pose of those classes).
    pub wheels: usize,
    /// Median over the wheels of each wheel's time, ns.
    pub median_ns: f64,
    /// The same, split by the geometry that answered.
    pub by_geometry: Vec<GeometryShare>,
    /// The same, split by pose class: (class, wheels, median ns).
    pub by_class: Vec<(&'static str, usize, f64)>,
}

/// Time `model.evaluate_wheel` wheel by wheel on the on-rail poses of `poses`.
pub fn time_on_rail(model: &WheelRailModel, poses: &[BenchPose]) -> PerWheel {
    let g = &model.geometry;
    let mut wc = WheelContact::default();
    // (geometry, class, ns) per wheel.
    let mut times: Vec<(&'static str, &'static str, f64)> = Vec::new();
    for p in poses.iter().filter(|p| p.class.on_rail()) {
        for side in [Side::Left, Side::Right] {
            let kind = model
                .table
                .as_ref()
                .and_then(|t| t.cell_kind(g, side, &p.frame))
                .unwrap_or("search");
            let mut batch = [0.0; BATCHES];
            for b in &mut batch {
                let t = Instant::now();
                for _ in 0..CALLS {
                    model.evaluate_wheel(
                        side,
                        black_box(&p.frame),
                        &p.kin.velocity,
                        &p.kin.angular_velocity,
                        &mut wc,
                    );
                    black_box(wc.force);
                }
                *b = t.elapsed().as_nanos() as f64 / CALLS as f64;
            }
            times.push((kind, p.class.name(), median(&mut batch)));
        }
    }
    let median_of = |keep: &dyn Fn(&str, &str) -> bool| {
        let mut v: Vec<f64> = times
            .iter()
            .filter(|(k, c, _)| keep(k, c))
            .map(|&(_, _, t)| t)
            .collect();
        (v.len(), median(&mut v))
    };
    let classes: Vec<&'static str> = super::CLASSES
        .iter()
        .filter(|c| c.on_rail())
        .map(|c| c.name())
        .collect();
    let by_class = classes
        .iter()
        .map(|&name| {
            let (n, m) = median_of(&|_, c| c == name);
            (name, n, m)
        })
        .collect();
    let by_geometry = ["full", "mixed", "search"]
        .into_iter()
        .map(|geometry| {
            let (wheels, median_ns) = median_of(&|k, _| k == geometry);
            GeometryShare {
                geometry,
                wheels,
                median_ns,
            }
        })
        .collect();
    let (wheels, median_ns) = median_of(&|_, _| true);
    PerWheel {
        classes,
        wheels,
        median_ns,
        by_geometry,
        by_class,
    }
}

impl PoseClass {
    /// Whether the class is a wheel on its rail (the contact table's domain:
    /// centred, tread, two-point and flange contact; not lifted, not yawed past
    /// the table).
    pub fn on_rail(self) -> bool {
        !matches!(self, PoseClass::Lifted | PoseClass::LargeYaw)
    }
}
