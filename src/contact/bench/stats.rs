//! The bench's timer (batch medians, no criterion) and error statistics against
//! the reference.

use super::super::geometry::{GeomPatch, MAX_PATCHES};
use super::super::hertz::Hertz;
use super::mesh::MeshContact;
use serde::Serialize;
use std::time::{Duration, Instant};

/// A kernel's timing.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Timing {
    /// Median over batches of the batch time per call, ns.
    pub median_ns: f64,
    /// Calls timed (warm-up excluded).
    pub calls: u64,
    /// Batches timed.
    pub batches: usize,
}

/// Time `call(i)` for inputs i = 0, 1, …, n − 1, 0, 1, … within about `budget`:
/// warm-up (at least one call; one pass over the inputs or a tenth of the budget,
/// whichever is longer, but at most half the budget), then batches of calls, each
/// about a thirtieth of the rest of the budget (whole passes over the inputs where
/// one fits), until the budget is spent (at least 3 and at most 1000 batches).
/// The calls' results should go through [`std::hint::black_box`].
pub fn time_calls(budget: Duration, n: usize, mut call: impl FnMut(usize)) -> Timing {
    let n = n.max(1);
    let start = Instant::now();
    let (mut i, mut warm) = (0usize, 0u64);
    loop {
        call(i);
        i = (i + 1) % n;
        warm += 1;
        let t = start.elapsed();
        if (warm >= n as u64 && t >= budget / 10) || t >= budget / 2 {
            break;
        }
    }
    let per_call = start.elapsed().as_secs_f64() / warm as f64;
    let rest = budget.saturating_sub(start.elapsed());
    let target = rest.as_secs_f64() / 30.0;
    let pass = per_call * n as f64;
    let k = if pass <= target {
        n as u64 * (target / pass).floor().max(1.0) as u64
    } else {
        ((target / per_call).floor() as u64).max(1)
    };
    let timed = Instant::now();
    let mut per = Vec::new();
    while per.len() < 3 || (timed.elapsed() < rest && per.len() < 1000) {
        let t = Instant::now();
        for _ in 0..k {
            call(i);
            i = (i + 1) % n;
        }
        per.push(t.elapsed().as_nanos() as f64 / k as f64);
    }
    Timing {
        median_ns: median(&mut per.clone()),
        calls: k * per.len() as u64,
        batches: per.len(),
    }
}

/// Median of `v` (NaN when empty); sorts `v`.
pub(super) fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

/// Largest and median of a set of errors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stat {
    /// Largest.
    pub max: f64,
    /// Median.
    pub median: f64,
}

impl Stat {
    /// Of `v` scaled by `scale`; `None` when `v` is empty.
    pub(super) fn of(v: &[f64], scale: f64) -> Option<Stat> {
        if v.is_empty() {
            return None;
        }
        let mut s: Vec<f64> = v.iter().map(|x| x * scale).collect();
        Some(Stat {
            max: s.iter().copied().fold(0.0, f64::max),
            median: median(&mut s),
        })
    }
}

/// Errors of one kernel against the reference, collected wheel by wheel.
#[derive(Debug, Clone, Default)]
pub struct ErrorStats {
    /// Distance between paired contact points (wheel side), m.
    pub position: Vec<f64>,
    /// Difference of paired contact angles, rad.
    pub angle: Vec<f64>,
    /// Per wheel, the relative normal-force error (see the module docs).
    pub force: Vec<f64>,
    /// Mesh only: |depth − reference approach| of the paired patch, m.
    pub depth: Vec<f64>,
    /// Reference patches the kernel did not report.
    pub missed: usize,
    /// Kernel patches the reference does not have.
    pub extra: usize,
    /// Wheels compared (with a patch on either side).
    pub wheels: usize,
}

/// Normal force of a patch as the model gives it without damping: w·N(δ), N.
pub fn patch_force(h: &Hertz, p: &GeomPatch) -> f64 {
    p.weight
        * h.from_approach(p.curv_a, p.curv_b, p.penetration)
            .normal_force
}

impl ErrorStats {
    /// Add one wheel: `kernel` patches against `reference` patches.
    pub fn add_wheel(&mut self, h: &Hertz, reference: &[GeomPatch], kernel: &[GeomPatch]) {
        if reference.is_empty() && kernel.is_empty() {
            return;
        }
        self.wheels += 1;
        let total_ref: f64 = reference.iter().map(|p| patch_force(h, p)).sum();
        let total_k: f64 = kernel.iter().map(|p| patch_force(h, p)).sum();
        let mut used = [false; MAX_PATCHES];
        let mut diff = 0.0;
        for p in kernel {
            let pair = reference
                .iter()
                .enumerate()
                .filter(|(j, r)| !used[*j] && (r.s_wheel - p.s_wheel).abs() < 1e-3)
                .min_by(|a, b| {
                    (a.1.s_wheel - p.s_wheel)
                        .abs()
                        .total_cmp(&(b.1.s_wheel - p.s_wheel).abs())
                });
            match pair {
                Some((j, r)) => {
                    used[j] = true;
                    self.position.push((p.wheel_point - r.wheel_point).norm());
                    self.angle.push((p.contact_angle - r.contact_angle).abs());
                    diff += (patch_force(h, p) - patch_force(h, r)).abs();
                }
                None => {
                    self.extra += 1;
                    diff += patch_force(h, p);
                }
            }
        }
        for (j, r) in reference.iter().enumerate() {
            if !used[j] {
                self.missed += 1;
                diff += patch_force(h, r);
            }
        }
        self.force.push(relative(diff, total_ref, total_k));
    }

    /// Add one wheel: mesh contacts against `reference` patches. Each contact is
    /// paired with the nearest reference patch not yet paired (by wheel point);
    /// its force is Hertz on its depth with that patch's curvatures (the mesh has
    /// none of its own; an unpaired contact is priced as a sphere of its rolling
    /// radius on a plane).
    pub fn add_mesh_wheel(&mut self, h: &Hertz, reference: &[GeomPatch], mesh: &[MeshContact]) {
        if reference.is_empty() && mesh.is_empty() {
            return;
        }
        self.wheels += 1;
        let total_ref: f64 = reference.iter().map(|p| patch_force(h, p)).sum();
        let mut used = [false; MAX_PATCHES];
        let (mut diff, mut total_k) = (0.0, 0.0);
        for m in mesh {
            let pair = reference
                .iter()
                .enumerate()
                .filter(|(j, _)| !used[*j])
                .min_by(|a, b| {
                    (a.1.wheel_point - m.wheel_point)
                        .norm()
                        .total_cmp(&(b.1.wheel_point - m.wheel_point).norm())
                });
            match pair {
                Some((j, r)) => {
                    used[j] = true;
                    self.position.push((m.wheel_point - r.wheel_point).norm());
                    self.angle.push((m.contact_angle - r.contact_angle).abs());
                    self.depth.push((m.depth - r.penetration).abs());
                    let fm = h.from_approach(r.curv_a, r.curv_b, m.depth).normal_force;
                    total_k += fm;
                    diff += (fm - patch_force(h, r)).abs();
                }
                None => {
                    self.extra += 1;
                    let c = 0.5 / m.rolling_radius.max(0.1);
                    let fm = h.from_approach(c, c, m.depth).normal_force;
                    total_k += fm;
                    diff += fm;
                }
            }
        }
        for (j, r) in reference.iter().enumerate() {
            if !used[j] {
                self.missed += 1;
                diff += patch_force(h, r);
            }
        }
        self.force.push(relative(diff, total_ref, total_k));
    }
}

/// `diff` relative to the reference's total, or the kernel's where the reference
/// has none (then any force is a 100 % error).
fn relative(diff: f64, total_ref: f64, total_k: f64) -> f64 {
    if total_ref > 0.0 {
        diff / total_ref
    } else if total_k > 0.0 {
        diff / total_k
    } else {
        0.0
    }
}
