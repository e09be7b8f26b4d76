//! Rollover check: a car tips when the resultant of gravity and the lateral
//! inertial force at its CG passes outside the wheel contact points, i.e. when
//! |a_lat| > g·(s/2)/h (ref: \[PLANAR\], docs/references.md, its EMU model:
//! h = 1.7 m, s = 1.4 m give ≈ 4.0 m/s²). The check is a monitor: the planar model does not
//! continue the car's motion as a rolled body.
//!
//! The lateral acceleration (car frame) is low-passed with a first-order filter
//! so that a few-millisecond penalty-contact spike, which carries too little
//! impulse to rotate a car past its tipping angle, is not counted.

use crate::units::G;
use serde::Serialize;

/// Lateral acceleration limit, m/s²: g·(contact spacing/2)/CG height.
pub fn tipping_limit(cg_height_m: f64, contact_spacing_m: f64) -> f64 {
    G * 0.5 * contact_spacing_m / cg_height_m
}

/// A car that tipped.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Rollover {
    /// Car number, 1-based.
    pub car: usize,
    /// Time the limit was first exceeded, s.
    pub time_s: f64,
    /// Filtered lateral acceleration then, m/s².
    pub lateral_accel_m_per_s2: f64,
}

/// Per-run rollover monitor.
#[derive(Debug, Clone)]
pub struct RolloverMonitor {
    filtered: Vec<f64>,
    limit: Vec<f64>,
    rolled: Vec<bool>,
    /// Rollovers so far.
    pub events: Vec<Rollover>,
}

impl RolloverMonitor {
    /// Monitor for cars with the given limits (m/s²).
    pub fn new(limits: Vec<f64>) -> Self {
        let n = limits.len();
        RolloverMonitor {
            filtered: vec![0.0; n],
            limit: limits,
            rolled: vec![false; n],
            events: Vec::with_capacity(n),
        }
    }

    /// Feed car `i`'s lateral acceleration `a` (m/s², car frame) over a step `dt` (s)
    /// with filter time constant `tau` (s; 0 = unfiltered).
    #[inline]
    pub fn update(&mut self, i: usize, a: f64, dt: f64, tau: f64, t: f64) {
        let alpha = if tau > 0.0 { (dt / tau).min(1.0) } else { 1.0 };
        let f = &mut self.filtered[i];
        *f += alpha * (a - *f);
        if !self.rolled[i] && f.abs() > self.limit[i] {
            self.rolled[i] = true;
            self.events.push(Rollover {
                car: i + 1,
                time_s: t,
                lateral_accel_m_per_s2: *f,
            });
        }
    }

    /// Whether car `i` has rolled.
    pub fn rolled(&self, i: usize) -> bool {
        self.rolled[i]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: the reference's EMU values (h = 1.7 m, s = 1.4 m) give g·0.7/1.7 ≈ 4.04 m/s².
    #[test]
    fn emu_limit() {
        let a = tipping_limit(1.7, 1.4);
        assert!((a - 9.81 * 0.7 / 1.7).abs() < 1e-12);
        assert!((a - 4.0).abs() < 0.05);
    }

    /// Contract: a 5 ms spike above the limit does not count with a 0.1 s filter; a
    /// sustained acceleration above the limit does.
    #[test]
    fn filter_ignores_spikes() {
        let mut m = RolloverMonitor::new(vec![4.0]);
        let dt = 1e-3;
        for k in 0..5 {
            m.update(0, 20.0, dt, 0.1, k as f64 * dt);
        }
        for k in 5..500 {
            m.update(0, 0.0, dt, 0.1, k as f64 * dt);
        }
        assert!(!m.rolled(0));
        for k in 0..500 {
            m.update(0, 5.0, dt, 0.1, 1.0 + k as f64 * dt);
        }
        assert!(m.rolled(0));
    }
}
