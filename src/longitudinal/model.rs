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
