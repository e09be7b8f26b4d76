//! Per-run state of the planar model: each car a rigid body in the horizontal
//! plane (x, y, yaw; track frame: x forward, y left, yaw about z up), plus which
//! trucks have left the track and the couplers' state.

use super::coupler::CouplerState;
use super::model::Model;
use nalgebra::Vector2;

/// Pose and velocity of one car's CG.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CarState {
    /// CG position, m.
    pub pos: Vector2<f64>,
    /// Yaw, rad (unwrapped: a car spun round once reads 2π).
    pub psi: f64,
    /// CG velocity, m/s.
    pub vel: Vector2<f64>,
    /// Yaw rate, rad/s.
    pub w: f64,
}

impl CarState {
    /// Unit vector along the car's axis.
    #[inline]
    pub fn axis(&self) -> Vector2<f64> {
        let (s, c) = self.psi.sin_cos();
        Vector2::new(c, s)
    }

    /// World point at body coordinate `along` on the car's axis, with its velocity
    /// and its lever from the CG.
    #[inline]
    pub fn axis_point(&self, along: f64) -> (Vector2<f64>, Vector2<f64>, Vector2<f64>) {
        let r = self.axis() * along;
        (self.pos + r, self.vel + Vector2::new(-r.y, r.x) * self.w, r)
    }
}

/// State of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// Time, s.
    pub t: f64,
    /// Cars, lead first.
    pub cars: Vec<CarState>,
    /// Per car: [front, rear] truck has passed the point of derailment (or, with
    /// rail guidance and an L/V limit, left the rails before it).
    pub trucks_off: Vec<[bool; 2]>,
    /// Couplers, coupler i between car i and car i+1.
    pub couplers: Vec<CouplerState>,
    /// x of the point of derailment (track frame), m.
    pub x_pod: f64,
}

impl State {
    /// Derailment start: the lead car's CG at the origin, every car at the initial
    /// speed, cars spaced by the coupler's neutral length. The lead car is already
    /// off the rails and yaws about its rear truck centre, so that truck has no
    /// lateral velocity and the CG moves sideways at ω·a (the "lateral velocity that
    /// goes with" the yaw rate). The rear truck's position is the point of derailment.
    pub fn initial(m: &Model) -> State {
        let n = m.cars.len();
        let mut cars = Vec::with_capacity(n);
        let mut x = 0.0;
        for (i, c) in m.cars.iter().enumerate() {
            if i > 0 {
                x -= 0.5 * m.cars[i - 1].length_m + m.car_gap_m + 0.5 * c.length_m;
            }
            cars.push(CarState {
                pos: Vector2::new(x, 0.0),
                psi: 0.0,
                vel: Vector2::new(m.speed_m_per_s, 0.0),
                w: 0.0,
            });
        }
        let a0 = m.cars[0].truck_half_spacing_m;
        cars[0].w = m.lead_yaw_rate_rad_per_s;
        cars[0].vel.y = m.lead_yaw_rate_rad_per_s * a0;
        let mut trucks_off = vec![[false; 2]; n];
        trucks_off[0] = [true, true];
        State {
            t: 0.0,
            cars,
            trucks_off,
            couplers: vec![CouplerState::default(); n.saturating_sub(1)],
            x_pod: -a0,
        }
    }
}
