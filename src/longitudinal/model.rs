//! The 1-D train: mass points on the track coordinate, ordered front first
//! (vehicle 0 is the one furthest along +x), each pair of neighbours joined by a
//! [`Link`].

use crate::elements::coupler::CouplerLaw;
use crate::elements::crush::CrushLaw;

/// What joins vehicle i (ahead) to vehicle i + 1 (behind). `rest` is their
/// distance (mass point to mass point, m) at which the link is unloaded.
#[derive(Debug, Clone)]
pub enum Link {
    /// Coupled: the 3-D model's coupler law along the track (buffer with
    /// hysteresis and crush tube; its swing limits do not apply in 1-D). Stroke =
    /// distance − rest, tension positive; `slack` (m) is the total free play of
    /// the dead band around rest, in which the coupler carries nothing.
    Coupler {
        law: CouplerLaw,
        rest: f64,
        slack: f64,
    },
    /// An uncoupled coupler (released): the coupler law in compression only,
    /// the heads meeting at `rest`; nothing in tension.
    Buffer { law: CouplerLaw, rest: f64 },
    /// Front ends facing each other (or any two vehicles that may collide): a
    /// one-sided contact through the elastic–plastic crush law of the two
    /// fronts in series, overlap = rest − distance. No force in tension.
    Contact { crush: CrushLaw, rest: f64 },
    /// Front ends that have met and whose automatic couplers have latched:
    /// the contact's crush law in compression; apart from the crushed contact
    /// position (distance > rest − set) the tension branch of `latch`.
    Latched {
        crush: CrushLaw,
        rest: f64,
        latch: CouplerLaw,
    },
    /// Not joined: the vehicles pass through each other freely (the caller
    /// keeps them apart).
    Free,
}

impl Link {
    /// The link's law at distance `d` between the mass points (m), its rate
    /// `ddot` (m/s) and internal set `z` (m): (compressive force on the
    /// vehicle ahead, N — tension negative; rate of the set, m/s; dissipated
    /// power, W). The same law serves the 1-D model and the 1-D links between
    /// 3-D car bodies in the co-simulation.
    #[inline]
    pub fn law(&self, d: f64, ddot: f64, z: f64) -> (f64, f64, f64) {
        match self {
            Link::Coupler { law, rest, slack } => {
                let a = law.axial(take_up(d - rest, *slack), ddot, z);
                // Tension pulls the vehicle ahead back.
                (-a.tension, a.tube_rate, a.dissipation)
            }
            Link::Buffer { law, rest } => {
                if d - rest < 0.0 {
                    let a = law.axial(d - rest, ddot, z);
                    (-a.tension.min(0.0), a.tube_rate, a.dissipation)
                } else {
                    (0.0, 0.0, 0.0)
                }
            }
            Link::Contact { crush, rest } => {
                let overlap = rest - d;
                let f = crush.force(overlap, z);
                let set_rate = crush.plastic_rate(overlap, z, -ddot);
                // Compression pushes the vehicle ahead forward.
                (f, set_rate, f * set_rate)
            }
            Link::Latched { crush, rest, latch } => {
                let overlap = rest - d;
                let pulled = -(overlap - z);
                if pulled > 0.0 {
                    // Apart from the crushed contact position: the latched
                    // couplers' tension branch (no tube in tension).
                    let a = latch.axial(pulled, ddot, 0.0);
                    (-a.tension.max(0.0), 0.0, a.dissipation)
                } else {
                    let f = crush.force(overlap, z);
                    let set_rate = crush.plastic_rate(overlap, z, -ddot);
                    (f, set_rate, f * set_rate)
                }
            }
            Link::Free => (0.0, 0.0, 0.0),
        }
    }

    /// Elastic energy the link holds at distance `d` with set `z`, J.
    pub fn stored_energy(&self, d: f64, z: f64) -> f64 {
        match self {
            Link::Coupler { law, rest, slack } => law.elastic_energy(take_up(d - rest, *slack) + z),
            Link::Buffer { law, rest } if d < *rest => law.elastic_energy(d - rest + z),
            Link::Buffer { .. } => 0.0,
            Link::Contact { crush, rest } => crush.elastic_energy(crush.force(rest - d, z)),
            Link::Latched { crush, rest, latch } => {
                let pulled = d - rest + z;
                if pulled > 0.0 {
                    latch.elastic_energy(pulled)
                } else {
                    crush.elastic_energy(crush.force(rest - d, z))
                }
            }
            Link::Free => 0.0,
        }
    }

    /// The same link with its unloaded distance set to `rest` (m).
    pub fn with_rest(&self, new_rest: f64) -> Link {
        let mut l = self.clone();
        match &mut l {
            Link::Coupler { rest, .. }
            | Link::Buffer { rest, .. }
            | Link::Contact { rest, .. }
            | Link::Latched { rest, .. } => *rest = new_rest,
            Link::Free => {}
        }
        l
    }

    /// The largest explicit (RK4) step, s, at which the link carrying force
    /// `f` (N) between reduced mass `m_red` (kg) stays stable: 1/ω with
    /// ω² = k/m_red (k the law's steepest stiffness) and, for the couplers'
    /// hysteresis switch acting as a damper c = r·|F|/(2·v_switch), 2·m_red/c
    /// (inside RK4's real-axis limit 2.78). Unbounded while unloaded.
    pub fn stable_step(&self, f: f64, m_red: f64) -> f64 {
        let f = f.abs();
        if f == 0.0 {
            return f64::INFINITY;
        }
        let c = match self {
            Link::Coupler { law, .. } | Link::Buffer { law, .. } => {
                0.5 * law.hysteresis * f / law.switch_speed
            }
            Link::Latched { latch, .. } => 0.5 * latch.hysteresis * f / latch.switch_speed,
            Link::Contact { .. } | Link::Free => 0.0,
        };
        let mut dt = (m_red / self.max_stiffness()).sqrt();
        if c > 0.0 {
            dt = dt.min(2.0 * m_red / c);
        }
        dt
    }

    /// Steepest stiffness of the link's law, N/m (0 for `Free`).
    pub fn max_stiffness(&self) -> f64 {
        match self {
            Link::Coupler { law, .. } | Link::Buffer { law, .. } => law.solid_stiffness,
            Link::Contact { crush, .. } => crush.max_stiffness(),
            Link::Latched { crush, latch, .. } => crush.max_stiffness().max(latch.solid_stiffness),
            Link::Free => 0.0,
        }
    }

    /// Distance at which the link is unloaded, m (`Free`: none).
    pub fn rest(&self) -> Option<f64> {
        match self {
            Link::Coupler { rest, .. }
            | Link::Buffer { rest, .. }
            | Link::Contact { rest, .. }
            | Link::Latched { rest, .. } => Some(*rest),
            Link::Free => None,
        }
    }
}

/// Tractive-effort curve: constant force up to the speed where the power
/// limit takes over, then constant power, `F(v) = min(F_max, P/|v|)`, along the
/// direction of travel (+x).
#[derive(Debug, Clone, Copy)]
pub struct Traction {
    /// Starting tractive effort, N.
    pub max_force: f64,
    /// Power at the wheel, W.
    pub power: f64,
}

impl Traction {
    /// Tractive effort at speed `v` (m/s), N.
    pub fn force(&self, v: f64) -> f64 {
        let v = v.abs();
        if v * self.max_force <= self.power {
            self.max_force
        } else {
            self.power / v
        }
    }
}

/// A line of vehicles on straight level track.
#[derive(Debug, Clone)]
pub struct Train1d {
    /// Vehicle names, front first.
    pub names: Vec<String>,
    /// Vehicle masses, kg, front first.
    pub masses: Vec<f64>,
    /// Links between neighbours: `links[i]` joins vehicle i and i + 1.
    pub links: Vec<Link>,
}

impl Train1d {
    /// Number of vehicles.
    pub fn len(&self) -> usize {
        self.masses.len()
    }

    /// True with no vehicles.
    pub fn is_empty(&self) -> bool {
        self.masses.is_empty()
    }
}

/// Stroke past the dead band: a coupler with total free play `slack` carries
/// nothing while |stroke| ≤ slack/2.
#[inline]
fn take_up(stroke: f64, slack: f64) -> f64 {
    let half = 0.5 * slack;
    if stroke > half {
        stroke - half
    } else if stroke < -half {
        stroke + half
    } else {
        0.0
    }
}
