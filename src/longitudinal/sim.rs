//! Time integration of the 1-D train: classical RK4 at a fixed step (the method
//! the 3-D model uses; the state here is the 1-D one), with the links'
//! internal sets (crush-tube set, permanent crush) and an energy ledger carried
//! as extra states and advanced with the same stages. Allocation-free per step.

use super::brake::BrakeShoe;
use super::model::{Link, Traction, Train1d};
use crate::elements::coupler::CouplerLaw;

/// Ledger entries carried in [`State1d::energy`].
const E_LINKS: usize = 0;
const E_BRAKES: usize = 1;
const E_TRACTION: usize = 2;

/// State of the 1-D train.
#[derive(Debug, Clone)]
pub struct State1d {
    /// Time, s.
    pub t: f64,
    /// Positions of the mass points, m (front first, decreasing).
    pub x: Vec<f64>,
    /// Speeds, m/s.
    pub v: Vec<f64>,
    /// Internal set per link: the coupler's crush-tube set or the contact's
    /// permanent crush, m.
    pub z: Vec<f64>,
    /// Energy dissipated by the links, done by the brakes (≥ 0) and by traction,
    /// J.
    pub energy: [f64; 3],
    /// Energy dissipated by each link (hysteresis, crush tube, crush), plus
    /// what a released link held when it was released, J.
    pub link_energy: Vec<f64>,
}

/// A brake application: the shoe law, the command time and the speed then.
#[derive(Debug, Clone, Copy)]
pub struct BrakeApplication {
    /// Brake-shoe law.
    pub shoe: BrakeShoe,
    /// Time of the brake command, s.
    pub t_cmd: f64,
    /// Speed at the command, m/s.
    pub v0: f64,
}

/// The simulator: the train, what acts on each vehicle, the step and scratch.
#[derive(Debug, Clone)]
pub struct Sim1d {
    /// The train.
    pub train: Train1d,
    /// Brake applied to each vehicle (None: not braking).
    pub brakes: Vec<Option<BrakeApplication>>,
    /// Traction acting on each vehicle (None: none).
    pub traction: Vec<Option<Traction>>,
    /// Speed below which a brake's force falls linearly to zero, m/s
    /// (regularised Coulomb: a braked vehicle comes to rest instead of
    /// reversing). ASSUMPTION: 0.01 m/s; it shortens a stop by about
    /// v_reg·m·v_reg/F_B, micrometres.
    pub brake_v_reg: f64,
    /// Step, s.
    pub dt: f64,
    k: [Rates; 4],
    stage: State1d,
}

#[derive(Debug, Clone, Default)]
struct Rates {
    dx: Vec<f64>,
    dv: Vec<f64>,
    dz: Vec<f64>,
    de: [f64; 3],
    dl: Vec<f64>,
}

impl Rates {
    fn sized(n: usize, m: usize) -> Self {
        Rates {
            dx: vec![0.0; n],
            dv: vec![0.0; n],
            dz: vec![0.0; m],
            de: [0.0; 3],
            dl: vec![0.0; m],
        }
    }
}

impl Sim1d {
    /// A simulator for `train` with no brakes or traction, step `dt`.
    pub fn new(train: Train1d, dt: f64) -> Self {
        let (n, m) = (train.len(), train.links.len());
        assert_eq!(m + 1, n.max(1), "one link between each pair of neighbours");
        Sim1d {
            brakes: vec![None; n],
            traction: vec![None; n],
            brake_v_reg: 0.01,
            dt,
            k: std::array::from_fn(|_| Rates::sized(n, m)),
            stage: State1d {
                t: 0.0,
                x: vec![0.0; n],
                v: vec![0.0; n],
                z: vec![0.0; m],
                energy: [0.0; 3],
                link_energy: vec![0.0; m],
            },
            train,
        }
    }

    /// A state at rest with every link unloaded, the front mass point at `x0`.
    pub fn state_at_rest(&self, x0: f64) -> State1d {
        let mut x = Vec::with_capacity(self.train.len());
        let mut at = x0;
        for (i, _) in self.train.masses.iter().enumerate() {
            if i > 0 {
                at -= self.train.links[i - 1].rest().unwrap_or(0.0);
            }
            x.push(at);
        }
        State1d {
            t: 0.0,
            v: vec![0.0; x.len()],
            x,
            z: vec![0.0; self.train.links.len()],
            energy: [0.0; 3],
            link_energy: vec![0.0; self.train.links.len()],
        }
    }

    /// Command vehicle `i`'s brake now (its idle time starts now).
    pub fn apply_brake(&mut self, state: &State1d, i: usize, shoe: BrakeShoe) {
        self.brakes[i] = Some(BrakeApplication {
            shoe,
            t_cmd: state.t,
            v0: state.v[i].abs(),
        });
    }

    /// Advance `state` by one step.
    pub fn step(&mut self, state: &mut State1d) {
        let h = self.dt;
        let mut k = std::mem::take(&mut self.k);
        let mut stage = std::mem::replace(&mut self.stage, empty_state());
        self.rates(state, &mut k[0]);
        for (s, c) in [(1usize, 0.5), (2, 0.5), (3, 1.0)] {
            let (prev, next) = k.split_at_mut(s);
            set_stage(&mut stage, state, &prev[s - 1], c * h);
            self.rates(&stage, &mut next[0]);
        }
        let w = [h / 6.0, h / 3.0, h / 3.0, h / 6.0];
        for (j, kj) in k.iter().enumerate() {
            for (x, d) in state.x.iter_mut().zip(&kj.dx) {
                *x += w[j] * d;
            }
            for (v, d) in state.v.iter_mut().zip(&kj.dv) {
                *v += w[j] * d;
            }
            for (z, d) in state.z.iter_mut().zip(&kj.dz) {
                *z += w[j] * d;
            }
            for (e, d) in state.energy.iter_mut().zip(&kj.de) {
                *e += w[j] * d;
            }
            for (e, d) in state.link_energy.iter_mut().zip(&kj.dl) {
                *e += w[j] * d;
            }
        }
        state.t += h;
        self.k = k;
        self.stage = stage;
    }

    /// Replace link `i` (a coupling or a release); the new link starts with
    /// no set. What the old link held elastically and the new one does not
    /// goes to the ledger as dissipated by that link.
    pub fn set_link(&mut self, state: &mut State1d, i: usize, link: Link) {
        let before = self.link_stored_energy(i, state);
        state.z[i] = 0.0;
        self.train.links[i] = link;
        // What the new link holds at once (a released coupler still compressed
        // becomes a buffer holding the same energy) stays mechanical.
        let lost = before - self.link_stored_energy(i, state);
        state.energy[E_LINKS] += lost;
        state.link_energy[i] += lost;
    }

    /// Latch the couplers of contact link `i` (front ends that have met): it
    /// keeps its crush law and set and now also holds in tension with `latch`'s
    /// tension branch about the crushed contact position. No energy moves: the
    /// compression side is unchanged. A link that is not a contact is left.
    pub fn latch_link(&mut self, i: usize, latch: CouplerLaw) {
        if let Link::Contact { crush, rest } = &self.train.links[i] {
            self.train.links[i] = Link::Latched {
                crush: crush.clone(),
                rest: *rest,
                latch,
            };
        }
    }

    /// The largest step (s) the explicit integration takes stably in `state`,
    /// from the stiffest loaded link (1/ω with ω² = k/m_red, k the law's
    /// steepest stiffness), the couplers' hysteresis switch acting as a damper
    /// (c = r·|F|/(2·v_switch): 2·m_red/c, inside RK4's real-axis limit 2.78)
    /// and the brakes' regularisation (c = F_B/v_reg on the braked vehicle).
    /// `forces`: each link's compressive force in `state` ([`Sim1d::link_forces`]).
    pub fn stable_step(&self, state: &State1d, forces: &[f64]) -> f64 {
        let m = &self.train.masses;
        let mut dt = f64::INFINITY;
        for (i, link) in self.train.links.iter().enumerate() {
            let m_red = m[i] * m[i + 1] / (m[i] + m[i + 1]);
            dt = dt.min(link.stable_step(forces[i], m_red));
        }
        for (i, b) in self.brakes.iter().enumerate() {
            if let Some(b) = b {
                let f = b.shoe.force(state.t - b.t_cmd, state.v[i], b.v0);
                if f > 0.0 {
                    dt = dt.min(2.0 * m[i] * self.brake_v_reg / f);
                }
            }
        }
        dt
    }

    /// Every link's compressive force (N; tension negative) in `state`, into
    /// `out` (one per link).
    pub fn link_forces(&self, state: &State1d, out: &mut [f64]) {
        for (i, f) in out.iter_mut().enumerate() {
            *f = self.link_force(i, state).0;
        }
    }

    /// Compressive force of link `i` (N; tension negative) in `state`.
    pub fn link_compression(&self, i: usize, state: &State1d) -> f64 {
        self.link_force(i, state).0
    }

    /// Force of link `i` on vehicle i (the one ahead), N; vehicle i + 1 gets
    /// the opposite. Also the rate of the link's set and its dissipation.
    #[inline]
    fn link_force(&self, i: usize, s: &State1d) -> (f64, f64, f64) {
        self.train.links[i].law(s.x[i] - s.x[i + 1], s.v[i] - s.v[i + 1], s.z[i])
    }

    fn rates(&self, s: &State1d, r: &mut Rates) {
        let m = &self.train.masses;
        r.dx.copy_from_slice(&s.v);
        r.dv.iter_mut().for_each(|a| *a = 0.0);
        r.de = [0.0; 3];
        for i in 0..self.train.links.len() {
            let (f, dz, diss) = self.link_force(i, s);
            r.dv[i] += f / m[i];
            r.dv[i + 1] -= f / m[i + 1];
            r.dz[i] = dz;
            r.dl[i] = diss;
            r.de[E_LINKS] += diss;
        }
        for (i, b) in self.brakes.iter().enumerate() {
            if let Some(b) = b {
                let v = s.v[i];
                let sat = (v / self.brake_v_reg).clamp(-1.0, 1.0);
                let f = b.shoe.force(s.t - b.t_cmd, v, b.v0) * sat;
                r.dv[i] -= f / m[i];
                r.de[E_BRAKES] += f * v;
            }
        }
        for (i, tr) in self.traction.iter().enumerate() {
            if let Some(tr) = tr {
                let f = tr.force(s.v[i]);
                r.dv[i] += f / m[i];
                r.de[E_TRACTION] += f * s.v[i];
            }
        }
    }

    /// Kinetic energy plus the links' stored energy, J.
    pub fn mechanical_energy(&self, s: &State1d) -> f64 {
        let kinetic: f64 = self
            .train
            .masses
            .iter()
            .zip(&s.v)
            .map(|(m, v)| 0.5 * m * v * v)
            .sum();
        let stored: f64 = (0..self.train.links.len())
            .map(|i| self.link_stored_energy(i, s))
            .sum();
        kinetic + stored
    }

    /// Elastic energy held by link `i`, J.
    fn link_stored_energy(&self, i: usize, s: &State1d) -> f64 {
        self.train.links[i].stored_energy(s.x[i] - s.x[i + 1], s.z[i])
    }

    /// The ledger: mechanical energy + dissipated + brake work − traction work,
    /// J (constant up to the integration error).
    pub fn ledger(&self, s: &State1d) -> f64 {
        self.mechanical_energy(s) + s.energy[E_LINKS] + s.energy[E_BRAKES] - s.energy[E_TRACTION]
    }

    /// Total momentum, kg·m/s.
    pub fn momentum(&self, s: &State1d) -> f64 {
        self.train.masses.iter().zip(&s.v).map(|(m, v)| m * v).sum()
    }
}

fn empty_state() -> State1d {
    State1d {
        t: 0.0,
        x: Vec::new(),
        v: Vec::new(),
        z: Vec::new(),
        energy: [0.0; 3],
        link_energy: Vec::new(),
    }
}
/// stage = base + c·k (c a time span, s); the ledger entries are not needed
/// by the rates and are not staged.
fn set_stage(stage: &mut State1d, base: &State1d, k: &Rates, c: f64) {
    stage.t = base.t + c;
    for ((y, b), d) in stage.x.iter_mut().zip(&base.x).zip(&k.dx) {
        *y = b + c * d;
    }
    for ((y, b), d) in stage.v.iter_mut().zip(&base.v).zip(&k.dv) {
        *y = b + c * d;
    }
    for ((y, b), d) in stage.z.iter_mut().zip(&base.z).zip(&k.dz) {
        *y = b + c * d;
    }
}
