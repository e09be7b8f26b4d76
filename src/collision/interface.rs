//! The train–obstacle interface: one contact between a nose part of the head car
//! and a part of the obstacle, with the train's absorber and the obstacle's crush
//! characteristic acting in series, and regularised Coulomb friction.
//!
//! Large crush is handled by receding geometry: each side's permanent crush moves
//! its impacted face back (the nose part shortens along the car's x axis, the
//! obstacle part's face recedes along the body axis nearest the contact normal),
//! so the geometric overlap parry reports is only the elastic part δ_e. The
//! normal force is the elastic series force `k_s·δ_e`, capped by the weaker side's
//! crush curve at its current crush; while it is capped and the overlap grows,
//! that side flows plastically (`ẋ_p = δ̇_e / (1 + F′/(k_s·(1 − F′/k_w)))`, the
//! share of the approach not taken up elastically), absorbing `F·ẋ_p`.
//! For a flat face this reduces to the one-dimensional law of earlier work
//! (shared/reference/hst-collision.md): F_n along the face normal and
//! F_μ = μ·F_n along the face, opposing the sliding.

use crate::elements::CrushLaw;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::query;
use parry3d_f64::shape::Cuboid;

/// Time over which overlap beyond the elastic part is turned into crush, s.
pub const DRIFT_TIME: f64 = 2e-3;

/// Internal states of one interface pair, in order.
pub const PAIR_STATES: usize = 6;
/// Offsets inside a pair's state block: train permanent crush, m.
pub const S_TRAIN_SET: usize = 0;
/// Obstacle permanent crush along its body x, y, z axes (three states from
/// here), m: each face recedes by its own set, so the box stays consistent when
/// the contact moves to another face.
pub const S_OBSTACLE_SET: usize = 1;
/// Energy absorbed by the train side, J.
pub const S_TRAIN_ENERGY: usize = 4;
/// Energy absorbed by the obstacle side, J.
pub const S_OBSTACLE_ENERGY: usize = 5;

/// Total obstacle crush of a pair's state block, m.
pub fn obstacle_crush(z: &[f64]) -> f64 {
    z[S_OBSTACLE_SET] + z[S_OBSTACLE_SET + 1] + z[S_OBSTACLE_SET + 2]
}

/// A box fixed in a body: centre and half extents in the body frame, m.
#[derive(Debug, Clone, Copy)]
pub struct BoxPart {
    /// Centre relative to the body CG, body frame, m.
    pub centre: Vector3<f64>,
    /// Half extents along the body axes, m.
    pub half: Vector3<f64>,
}

/// Result of one pair evaluation (for logs and tests).
#[derive(Debug, Clone, Copy, Default)]
pub struct PairResult {
    /// True if the parts touch.
    pub touching: bool,
    /// Contact point (world), m.
    pub point: Vector3<f64>,
    /// Unit normal pointing from the train part into the obstacle part.
    pub normal: Vector3<f64>,
    /// Normal force magnitude, N.
    pub normal_force: f64,
    /// Friction force magnitude, N.
    pub friction_force: f64,
    /// Total force on the obstacle (world), N; the train gets the opposite.
    pub force_on_obstacle: Vector3<f64>,
    /// Elastic overlap, m.
    pub overlap: f64,
    /// Power dissipated by friction, W.
    pub friction_power: f64,
    /// Elastic energy stored, J.
    pub elastic_energy: f64,
}

/// Parameters of one pair.
#[derive(Debug, Clone)]
pub struct PairLaw {
    /// Train absorber of the nose part.
    pub train: CrushLaw,
    /// Obstacle crush characteristic.
    pub obstacle: CrushLaw,
    /// Friction coefficient.
    pub mu: f64,
    /// Sliding speed below which friction is regularised, m/s.
    pub v_reg: f64,
}

impl PairLaw {
    /// Series elastic stiffness of the two sides, N/m.
    pub fn k_series(&self) -> f64 {
        let (a, b) = (self.train.k_unload, self.obstacle.k_unload);
        a * b / (a + b)
    }
}

/// Kinematics of a body as needed here.
#[derive(Debug, Clone, Copy)]
pub struct Pose {
    /// CG position, m.
    pub r: Vector3<f64>,
    /// Orientation body → world.
    pub q: UnitQuaternion<f64>,
    /// CG velocity, m/s.
    pub v: Vector3<f64>,
    /// Angular velocity, world frame, rad/s.
    pub w: Vector3<f64>,
}

impl Pose {
    fn velocity_at(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.v + self.w.cross(&(p - self.r))
    }
}

/// The nose part with its front face receded by the train's crush `set` (along
/// the car's +x face).
fn train_box(part: &BoxPart, set: f64) -> BoxPart {
    let s = set.clamp(0.0, 2.0 * part.half.x * RECEDE_LIMIT);
    BoxPart {
        centre: part.centre - Vector3::new(0.5 * s, 0.0, 0.0),
        half: part.half - Vector3::new(0.5 * s, 0.0, 0.0),
    }
}

/// Body axis most nearly along `v`.
fn dominant_axis(v: &Vector3<f64>) -> usize {
    (0..3)
        .max_by(|&a, &b| {
            v[a].abs()
                .partial_cmp(&v[b].abs())
                .unwrap_or(std::cmp::Ordering::Equal)
        })
        .unwrap_or(0)
}

/// Fraction of a box's depth that can be crushed away.
const RECEDE_LIMIT: f64 = 0.95;

/// The obstacle part with each body axis's impacted face (the one on the −normal
/// side, the face the train pushes into) receded by that axis's set.
fn obstacle_box(part: &BoxPart, sets: &[f64], normal_local: &Vector3<f64>) -> BoxPart {
    let mut out = *part;
    for axis in 0..3 {
        let set = sets[axis];
        if set <= 0.0 {
            continue;
        }
        let side = if normal_local[axis].abs() > 1e-3 {
            -normal_local[axis].signum()
        } else {
            -1.0
        };
        let s = set.min(2.0 * part.half[axis] * RECEDE_LIMIT);
        out.half[axis] -= 0.5 * s;
        out.centre[axis] -= side * 0.5 * s;
    }
    out
}

fn iso(pose: &Pose, part: &BoxPart) -> Isometry3<f64> {
    let c = pose.r + pose.q * part.centre;
    Isometry3::from_parts(Translation3::from(c), pose.q)
}

/// Evaluate one pair: force on the obstacle (applied at the contact point; the
/// train part gets the opposite) and the rates of the pair's states.
/// `last_normal_obstacle` is the previous normal in the obstacle frame (used to
/// pick the receding face; zero before first contact).
#[allow(clippy::too_many_arguments)]
pub fn evaluate_pair(
    law: &PairLaw,
    train_part: &BoxPart,
    train: &Pose,
    obstacle_part: &BoxPart,
    obstacle: &Pose,
    z: &[f64],
    dz: &mut [f64],
    last_normal_obstacle: &mut Vector3<f64>,
) -> PairResult {
    dz[..PAIR_STATES].iter_mut().for_each(|d| *d = 0.0);
    let tb = train_box(train_part, z[S_TRAIN_SET]);
    let guess = if last_normal_obstacle.norm_squared() > 0.0 {
        *last_normal_obstacle
    } else {
        obstacle.q.inverse() * (train.q * Vector3::x())
    };
    let ob = obstacle_box(
        obstacle_part,
        &z[S_OBSTACLE_SET..S_OBSTACLE_SET + 3],
        &guess,
    );
    let c = query::contact(
        &iso(train, &tb),
        &Cuboid::new(tb.half),
        &iso(obstacle, &ob),
        &Cuboid::new(ob.half),
        0.0,
    );
    let Ok(Some(c)) = c else {
        return PairResult::default();
    };
    if c.dist >= 0.0 {
        return PairResult::default();
    }
    let n = c.normal1.into_inner(); // from train part into obstacle part
    *last_normal_obstacle = obstacle.q.inverse() * n;
    let overlap = -c.dist;
    let p1: Point3<f64> = c.point1;
    let p2: Point3<f64> = c.point2;
    let p = 0.5 * (p1.coords + p2.coords);
    let v_rel = train.velocity_at(&p) - obstacle.velocity_at(&p); // train relative to obstacle
    let approach = v_rel.dot(&n);
    let k_s = law.k_series();
    let f_el = k_s * overlap;
    let x_t = z[S_TRAIN_SET].max(0.0);
    let x_o = obstacle_crush(z).max(0.0);
    // Each side's curve is a function of its total crush (set + elastic part):
    // F = curve(x_p + F/k_u). Fixed-point steps from F = curve(x_p) converge fast
    // because every curve slope is far below k_u; the elastic trial force caps it.
    let limit = |c: &CrushLaw, xp: f64| {
        let mut f = c.curve.eval(xp).max(0.0);
        for _ in 0..6 {
            f = c.curve.eval(xp + f / c.k_unload).max(0.0);
        }
        f.min(f_el)
    };
    // A side crushed through its whole depth along the contact direction is a
    // solid block: it cannot flow any more (its box cannot recede further), so
    // only the other side or the elastic series spring can give.
    let axis_o = dominant_axis(&(obstacle.q.inverse() * n));
    let cap_t = RECEDE_LIMIT * 2.0 * train_part.half.x;
    let cap_o = RECEDE_LIMIT * 2.0 * obstacle_part.half[axis_o];
    let lim_t = if x_t >= cap_t {
        f64::INFINITY
    } else {
        limit(&law.train, x_t)
    };
    let lim_o = if z[S_OBSTACLE_SET + axis_o] >= cap_o {
        f64::INFINITY
    } else {
        limit(&law.obstacle, x_o)
    };
    let fn_ = f_el.min(lim_t).min(lim_o);
    if fn_ < f_el {
        // The weaker side is on its curve: while the overlap grows, it crushes.
        let (c, xp, idx, eidx) = if lim_t <= lim_o {
            (&law.train, x_t, S_TRAIN_SET, S_TRAIN_ENERGY)
        } else {
            (
                &law.obstacle,
                x_o,
                S_OBSTACLE_SET + axis_o,
                S_OBSTACLE_ENERGY,
            )
        };
        // On the curve F = curve(x_p + F/k_w): dF = s·dx_p/(1 − s/k_w), and the
        // approach splits into plastic flow and the elastic change of both sides,
        // δ̇ = ẋ_p + Ḟ/k_s, so ẋ_p = δ̇ / (1 + s/(k_s·(1 − s/k_w))). Softening
        // (s < 0) speeds the flow up, bounded by the elastic spring-back.
        let slope = c.curve.slope(xp + fn_ / c.k_unload).min(0.999 * c.k_unload);
        let denom = (1.0 + slope / (k_s * (1.0 - slope / c.k_unload))).max(0.05);
        // Rate-consistent flow while loading, plus a drift correction that turns
        // any overlap beyond the elastic F/k_s into set within `DRIFT_TIME`, so
        // the work done always equals absorbed plus elastic energy.
        let excess = (overlap - fn_ / k_s).max(0.0);
        let rate = approach.max(0.0) / denom + excess / DRIFT_TIME;
        dz[idx] = rate;
        dz[eidx] = fn_ * rate;
    }
    let v_t = v_rel - n * approach;
    let speed = v_t.norm();
    let reg = (speed * speed + law.v_reg * law.v_reg).sqrt();
    let f_mu = law.mu * fn_ * speed / reg;
    // Friction on the obstacle is dragged along with the train's sliding.
    let t_dir = if speed > 0.0 {
        v_t / speed
    } else {
        Vector3::zeros()
    };
    let force = n * fn_ + t_dir * f_mu;
    PairResult {
        touching: true,
        point: p,
        normal: n,
        normal_force: fn_,
        friction_force: f_mu,
        force_on_obstacle: force,
        overlap,
        friction_power: f_mu * speed,
        elastic_energy: 0.5 * fn_ * fn_ / k_s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::validate::Ctx;
    use crate::util::table::Extrapolation;
    use crate::util::PiecewiseLinear;

    fn law(mu: f64) -> PairLaw {
        let ctx = Ctx::new("t");
        let train = CrushLaw {
            curve: PiecewiseLinear::new(
                &ctx,
                "c",
                vec![0.0, 0.01, 0.6],
                vec![0.0, 2e6, 2e6],
                Extrapolation::Clamp,
            )
            .unwrap(),
            k_unload: 1e9,
        };
        let obstacle = CrushLaw {
            curve: PiecewiseLinear::new(
                &ctx,
                "c",
                vec![0.0, 0.7, 1.5],
                vec![0.0, 4.5e6, 3.0e6],
                Extrapolation::Clamp,
            )
            .unwrap(),
            k_unload: 1e9,
        };
        PairLaw {
            train,
            obstacle,
            mu,
            v_reg: 1e-3,
        }
    }

    /// Place the obstacle so that its receded face (set `s_o`) lies `overlap`
    /// behind the receded nose front (set `s_t`), face normal n at angle θ.
    fn poses(th: f64, s_t: f64, s_o: f64, overlap: f64) -> (Pose, Pose, BoxPart, BoxPart) {
        let nose = BoxPart {
            centre: Vector3::zeros(),
            half: Vector3::new(0.5, 1.0, 0.5),
        };
        let obst = BoxPart {
            centre: Vector3::zeros(),
            half: Vector3::new(1.25, 4.0, 1.5),
        };
        let n = Vector3::new(th.cos(), th.sin(), 0.0);
        let front = Vector3::new(0.5 - s_t, 0.0, 0.0);
        let centre = front - n * overlap + n * (1.25 - s_o);
        let ob = Pose {
            r: centre,
            q: UnitQuaternion::from_axis_angle(&Vector3::z_axis(), th),
            v: Vector3::zeros(),
            w: Vector3::zeros(),
        };
        let tr = Pose {
            r: Vector3::zeros(),
            q: UnitQuaternion::identity(),
            v: Vector3::new(30.0, 0.0, 0.0),
            w: Vector3::zeros(),
        };
        (tr, ob, nose, obst)
    }

    /// Contract: a nose box moving at +x into an obstacle box turned by θ about z
    /// (face normal n = (cos θ, sin θ, 0)), both already crushed (train on its
    /// 2 MN plateau): force on the obstacle = F_n·n + F_μ·(sin θ, −cos θ) with
    /// F_n = 2 MN and F_μ = μ·F_n while sliding, i.e. F_x = F_n cos θ + F_μ sin θ,
    /// F_y = F_n sin θ − F_μ cos θ (shared/reference/hst-collision.md), for θ = 0°,
    /// 15°, 30°, 45°.
    #[test]
    fn flat_face_reduces_to_the_reference_decomposition() {
        for deg in [0.0f64, 15.0, 30.0, 45.0] {
            let th = deg.to_radians();
            let l = law(0.2);
            let (tr, ob, nose, obst) = poses(th, 0.05, 0.35, 0.01);
            let z = [0.05, 0.35, 0.0, 0.0, 0.0, 0.0];
            let mut dz = [0.0; PAIR_STATES];
            let mut last = Vector3::zeros();
            let r = evaluate_pair(&l, &nose, &tr, &obst, &ob, &z, &mut dz, &mut last);
            assert!(r.touching, "{deg}°");
            let n = Vector3::new(th.cos(), th.sin(), 0.0);
            assert!(
                (r.normal - n).norm() < 1e-6,
                "{deg}°: normal {:?}",
                r.normal
            );
            let fn_ = r.normal_force;
            assert!((fn_ - 2e6).abs() < 1.0, "{deg}°: F_n {fn_}");
            // Sliding speed 30·sin θ ≫ the regularisation speed, except at 0° (no sliding).
            let fmu = if deg == 0.0 { 0.0 } else { 0.2 * fn_ };
            let fx = fn_ * th.cos() + fmu * th.sin();
            let fy = fn_ * th.sin() - fmu * th.cos();
            assert!(
                (r.force_on_obstacle.x - fx).abs() < 1e-5 * fn_,
                "{deg}°: {:?} vs ({fx}, {fy})",
                r.force_on_obstacle
            );
            assert!((r.force_on_obstacle.y - fy).abs() < 1e-5 * fn_, "{deg}°");
            assert!(r.friction_power >= 0.0);
        }
    }

    /// Contract: the weaker side alone crushes: train on its 2 MN plateau against an
    /// obstacle at 3.2 MN (0.5 m crush) — F_n = 2 MN, the train set grows at the
    /// approach speed, the obstacle's does not; absorbed power F·ẋ_p. Against an
    /// obstacle crushed only 0.1 m (0.64 MN on its rising curve) the obstacle is
    /// the weaker side and crushes instead.
    #[test]
    fn weaker_side_crushes() {
        let l = law(0.0);
        let (tr, ob, nose, obst) = poses(0.0, 0.1, 0.5, 0.01);
        let z = [0.1, 0.5, 0.0, 0.0, 0.0, 0.0];
        let mut dz = [0.0; PAIR_STATES];
        let mut last = Vector3::zeros();
        let r = evaluate_pair(&l, &nose, &tr, &obst, &ob, &z, &mut dz, &mut last);
        assert!(r.touching);
        assert!((r.normal_force - 2e6).abs() < 1.0, "{}", r.normal_force);
        // On the plateau the set follows the approach (30 m/s) plus the drift term
        // that turns the 10 mm overlap beyond F/k_s into crush.
        let expect = 30.0 + (0.01 - 2e6 / l.k_series()) / DRIFT_TIME;
        assert!(
            (dz[S_TRAIN_SET] - expect).abs() < 1e-6 * expect && dz[S_OBSTACLE_SET] == 0.0,
            "{dz:?} vs {expect}"
        );
        assert!((dz[S_TRAIN_ENERGY] - 2e6 * dz[S_TRAIN_SET]).abs() < 1e-6);
        // Obstacle barely crushed: its curve (6.43 MN/m initial slope) is weaker.
        let (tr, ob, nose, obst) = poses(0.0, 0.1, 0.1, 0.01);
        let z = [0.1, 0.1, 0.0, 0.0, 0.0, 0.0];
        let r = evaluate_pair(&l, &nose, &tr, &obst, &ob, &z, &mut dz, &mut last);
        let expect = 4.5e6 / 0.7 * 0.1;
        assert!(
            (r.normal_force - expect).abs() < 0.01 * expect,
            "{} vs {expect}",
            r.normal_force
        );
        assert!(
            dz[S_OBSTACLE_SET] > 29.0 && dz[S_TRAIN_SET] == 0.0,
            "{dz:?}"
        );
    }
}
