//! Car–car contact: each car body a convex outline (a parry2d `Cuboid`, the
//! length × width rectangle), penalty normal force with damping and Coulomb
//! friction at each point of the contact manifold (stiffness per point);
//! impacts recorded with closing speed and peak (summed) normal force.
//!
//! Broad phase: sort-and-sweep on the x-extent of each car's bounding box. The
//! order from the previous step is kept and re-sorted by insertion, which is O(n)
//! when cars barely change order, so a long consist costs O(n) pair tests, not
//! O(n²). The whole step allocates nothing (buffers are sized once).

use super::friction::coulomb;
use super::model::{CarModel, ContactModel};
use super::state::CarState;
use nalgebra::{Isometry2, Vector2};
use parry2d_f64::query::details::contact_manifold_cuboid_cuboid;
use parry2d_f64::query::ContactManifold;
use parry2d_f64::shape::Cuboid;
use serde::Serialize;

/// First contact of a pair, or a later one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ImpactKind {
    /// First time this pair touched.
    Initial,
    /// The pair touched before.
    Secondary,
}

/// One car–car impact (a contact episode of one pair).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Impact {
    /// The two cars, 1-based, lower number first.
    pub cars: [usize; 2],
    /// Time of first contact, s.
    pub time_s: f64,
    /// Normal approach speed at first contact, m/s.
    pub closing_speed_m_per_s: f64,
    /// Largest normal force during the episode, N.
    pub peak_force_n: f64,
    /// Initial or secondary.
    pub kind: ImpactKind,
    /// Yaw of the two cars at first contact, ° (wrapped to ±180°).
    pub yaw_deg: [f64; 2],
}

#[derive(Debug, Clone, Copy)]
struct Episode {
    a: usize,
    b: usize,
    impact: usize,
    last_t: f64,
}

/// Buffers of the contact stage, one per run.
#[derive(Debug, Clone)]
pub struct ContactWorkspace {
    shapes: Vec<Cuboid>,
    /// Per car: takes part in contact.
    active: Vec<bool>,
    order: Vec<usize>,
    min_x: Vec<f64>,
    max_x: Vec<f64>,
    min_y: Vec<f64>,
    max_y: Vec<f64>,
    episodes: Vec<Episode>,
    /// Impacts so far, in time order.
    pub impacts: Vec<Impact>,
    manifold: ContactManifold<(), ()>,
    /// Narrow-phase queries in the last step (for benches and tests of the broad phase).
    pub narrow_tests: usize,
}

#[inline]
fn cross(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

#[inline]
fn point_velocity(c: &CarState, p: Vector2<f64>) -> Vector2<f64> {
    let r = p - c.pos;
    c.vel + Vector2::new(-r.y, r.x) * c.w
}

impl ContactWorkspace {
    /// Buffers for `cars`; only cars flagged in `active` touch each other.
    pub fn new(cars: &[CarModel], active: &[bool]) -> Self {
        let n = cars.len();
        assert_eq!(active.len(), n, "one contact flag per car");
        ContactWorkspace {
            active: active.to_vec(),
            shapes: cars
                .iter()
                .map(|c| Cuboid::new(Vector2::new(0.5 * c.length_m, 0.5 * c.width_m)))
                .collect(),
            order: (0..n).collect(),
            min_x: vec![0.0; n],
            max_x: vec![0.0; n],
            min_y: vec![0.0; n],
            max_y: vec![0.0; n],
            episodes: Vec::with_capacity(4 * n + 8),
            impacts: Vec::with_capacity(4 * n + 8),
            manifold: ContactManifold::new(),
            narrow_tests: 0,
        }
    }

    fn update_bounds(&mut self, cars: &[CarModel], st: &[CarState]) {
        for (i, (c, s)) in cars.iter().zip(st).enumerate() {
            let (sn, cs) = s.psi.sin_cos();
            let hx = 0.5 * (c.length_m * cs.abs() + c.width_m * sn.abs());
            let hy = 0.5 * (c.length_m * sn.abs() + c.width_m * cs.abs());
            self.min_x[i] = s.pos.x - hx;
            self.max_x[i] = s.pos.x + hx;
            self.min_y[i] = s.pos.y - hy;
            self.max_y[i] = s.pos.y + hy;
        }
        // Insertion sort by min_x: nearly sorted from the last step, no allocation.
        for k in 1..self.order.len() {
            let mut j = k;
            while j > 0 && self.min_x[self.order[j - 1]] > self.min_x[self.order[j]] {
                self.order.swap(j - 1, j);
                j -= 1;
            }
        }
    }

    /// Add contact forces to `f` ([fx, fy, mz] per car) and record impacts at time `t`.
    pub fn forces(
        &mut self,
        m: &ContactModel,
        cars: &[CarModel],
        st: &[CarState],
        t: f64,
        eps: f64,
        f: &mut [[f64; 3]],
    ) {
        if !m.enabled {
            return;
        }
        self.update_bounds(cars, st);
        self.narrow_tests = 0;
        let n = self.order.len();
        for k in 0..n {
            let i = self.order[k];
            for kk in k + 1..n {
                let j = self.order[kk];
                if self.min_x[j] > self.max_x[i] {
                    break;
                }
                if self.min_y[j] > self.max_y[i] || self.min_y[i] > self.max_y[j] {
                    continue;
                }
                if !(self.active[i] && self.active[j]) {
                    continue;
                }
                let (a, b) = if i < j { (i, j) } else { (j, i) };
                self.pair(m, cars, st, a, b, t, eps, f);
            }
        }
        // Close episodes that ended more than the gap ago.
        let gap = m.impact_gap_s;
        self.episodes.retain(|e| t - e.last_t <= gap);
    }

    /// Contact manifold of cars `a`, `b` (up to two points in 2-D: a face-on-face
    /// contact gets both ends of the overlap, so a square impact makes no spurious yaw).
    fn manifold(
        &mut self,
        st: &[CarState],
        a: usize,
        b: usize,
    ) -> (Isometry2<f64>, Isometry2<f64>) {
        let pos1 = Isometry2::new(st[a].pos, st[a].psi);
        let pos2 = Isometry2::new(st[b].pos, st[b].psi);
        // Cleared first: the one manifold is reused for every pair, so its
        // spatial-coherence cache must never serve another pair's points.
        self.manifold.clear();
        contact_manifold_cuboid_cuboid(
            &pos1.inv_mul(&pos2),
            &self.shapes[a],
            &self.shapes[b],
            0.0,
            &mut self.manifold,
        );
        (pos1, pos2)
    }

    #[allow(clippy::too_many_arguments)]
    fn pair(
        &mut self,
        m: &ContactModel,
        cars: &[CarModel],
        st: &[CarState],
        a: usize,
        b: usize,
        t: f64,
        eps: f64,
        f: &mut [[f64; 3]],
    ) {
        self.narrow_tests += 1;
        let (pos1, pos2) = self.manifold(st, a, b);
        let (sa, sb) = (&st[a], &st[b]);
        let nrm = pos1.rotation * self.manifold.local_n1;
        let (ma, mb) = (cars[a].mass_kg, cars[b].mass_kg);
        let damping = 2.0 * m.damping_ratio * (m.stiffness_n_per_m * ma * mb / (ma + mb)).sqrt();
        let (mut total, mut closing_max, mut any) = (0.0, f64::NEG_INFINITY, false);
        for c in self.manifold.points.iter().filter(|c| c.dist < 0.0) {
            any = true;
            let p = ((pos1 * c.local_p1).coords + (pos2 * c.local_p2).coords) * 0.5;
            let vrel = point_velocity(sb, p) - point_velocity(sa, p);
            let closing = -vrel.dot(&nrm);
            closing_max = closing_max.max(closing);
            let fn_ = (m.stiffness_n_per_m * -c.dist + damping * closing).max(0.0);
            total += fn_;
            let vt = vrel - nrm * vrel.dot(&nrm);
            let ft = coulomb(vt, vt.norm(), m.mu * fn_, eps);
            let fb = nrm * fn_ + ft;
            let (ra, rb) = (p - sa.pos, p - sb.pos);
            f[a][0] -= fb.x;
            f[a][1] -= fb.y;
            f[a][2] -= cross(ra, fb);
            f[b][0] += fb.x;
            f[b][1] += fb.y;
            f[b][2] += cross(rb, fb);
        }
        if any {
            let yaw = [
                super::coupler::wrap(sa.psi).to_degrees(),
                super::coupler::wrap(sb.psi).to_degrees(),
            ];
            self.record(a, b, t, closing_max, total, m.impact_gap_s, yaw);
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn record(
        &mut self,
        a: usize,
        b: usize,
        t: f64,
        closing: f64,
        force: f64,
        gap: f64,
        yaw_deg: [f64; 2],
    ) {
        if let Some(e) = self
            .episodes
            .iter_mut()
            .find(|e| e.a == a && e.b == b && t - e.last_t <= gap)
        {
            e.last_t = t;
            let imp = &mut self.impacts[e.impact];
            imp.peak_force_n = imp.peak_force_n.max(force);
            return;
        }
        let cars = [a + 1, b + 1];
        let kind = if self.impacts.iter().any(|i| i.cars == cars) {
            ImpactKind::Secondary
        } else {
            ImpactKind::Initial
        };
        self.impacts.push(Impact {
            cars,
            time_s: t,
            closing_speed_m_per_s: closing,
            peak_force_n: force,
            kind,
            yaw_deg,
        });
        self.episodes.push(Episode {
            a,
            b,
            impact: self.impacts.len() - 1,
            last_t: t,
        });
    }

    /// Penalty energy stored in all overlaps, J (every pair tested: for checks only).
    pub fn energy(&mut self, m: &ContactModel, st: &[CarState]) -> f64 {
        let mut e = 0.0;
        if !m.enabled {
            return e;
        }
        for a in 0..st.len() {
            for b in a + 1..st.len() {
                if !(self.active[a] && self.active[b]) {
                    continue;
                }
                self.manifold(st, a, b);
                e += self
                    .manifold
                    .points
                    .iter()
                    .filter(|c| c.dist < 0.0)
                    .map(|c| 0.5 * m.stiffness_n_per_m * c.dist * c.dist)
                    .sum::<f64>();
            }
        }
        e
    }
}
