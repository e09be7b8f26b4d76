//! The train–obstacle interface: the nose's contact samples against the
//! obstacle's crushable face, with the front end's absorbers and structure in
//! series.
//!
//! **Contact.** A nose sample inside the obstacle's intact material (behind the
//! crushed surface `d(y, z)` of the [`CrushField`], within its depth) pushes along
//! its own surface normal with the local crush pressure p(x) times its area,
//! while it advances into the material (`v_n > 0`, the normal component of the
//! sample's velocity relative to the obstacle), and drags friction μ·f against
//! the sliding. The crush is rigid-plastic: the force does not depend on how far
//! the sample is in, only on the layer it is crushing, and it vanishes when the
//! sample stops advancing (a perfectly plastic impact, no spring-back); it is
//! regularised below a small approach speed so the explicit step resolves it.
//! A sample enters contact over the activation depth `ε` just in front of the
//! crushed surface, so forces stay continuous when the surface is updated.
//!
//! **Series law.** The obstacle, each region's absorber and the car-body
//! structure are rigid-plastic elements in series, and the front end gives way
//! only along the car's x axis: region r recedes at R_r = ȧ_r + ṡ (its
//! absorber's and the structure's stroke rates), which relieves each of its
//! samples' approach by n_x·R_r; what is left, u = v_n − n_x·R_r, crushes the
//! obstacle with the full local resistance. The rates are the smallest that keep
//! each absorber's x-force Σ f·n_x at most its crush force, and the structure's
//! (the sum over regions) at most its own: the weakest element of each path
//! flows and absorbs the work, the others hold. A sample meeting the obstacle
//! sideways (n_x small) is not relieved by the front end's crush at all. For a
//! flat face pushed squarely this is the one-dimensional law (the weaker of
//! train and obstacle crushes, force F_n along the face normal, F_μ = μ·F_n
//! along it), up to the regularisation's creep: while a train element flows,
//! the obstacle still crushes at v_reg·F/Y ≈ F·`reg_s_per_kg`.
//!
//! **Solid core.** Behind the core's start (the crushable depth plus the
//! pressure ramp, [`CrushField::core_start`]) a sample pushes with
//! y·clamp((u + κ·e)/v_reg, 0, 1), e being how far it is inside intact core
//! material: the core pushes back by depth as well as by rate, so a load below
//! its strength is held at rest (e = F·`reg_s_per_kg`/κ) instead of creeping in
//! at F·`reg_s_per_kg` as the rate law alone lets it (0.38 m/s under the
//! structure's 4 MN). κ = 1/(4·dt) at the design step makes that spring
//! critically damped by the regularisation's damper. The face is crushed into
//! the core only where a sample is deeper than the depth at which its push-back
//! alone reaches the full core pressure (`hold`, the core yielded there), and
//! then to that lag; a sample held in the core pushes while it recedes slower
//! than κ·e (the spring's energy comes back).
//!
//! **Energy.** Every force here is dissipative except the core's push-back,
//! whose stored energy is returned on unloading (booked with the obstacle). The
//! normal work Σ f·v_n splits exactly into the obstacle's Σ f·u, each absorber's
//! ȧ_r·Σ_r f·n_x and the structure's ṡ·Σ f·n_x; friction work goes to friction.
//!
//! Everything is a pure function of the kinematics, the front-end crush states
//! and the committed crush field; [`commit`] updates the field after a completed
//! step.

use super::crush_field::CrushField;
use super::nose::{Nose, NoseSample, MAX_REGIONS};
use crate::body::BodyKin;
use nalgebra::{Matrix3, Vector3};

/// Contact-law parameters.
///
/// Regularisation: below an approach speed `v_reg` a sample's crush force falls
/// linearly to zero (friction likewise below a sliding speed). `v_reg` is the
/// force scale in contact times `reg_s_per_kg` (the design step over the
/// reduced mass of the two bodies), so the regularised force acts like a
/// damper of `1/reg_s_per_kg` whatever the contact: the largest damping the
/// explicit step resolves, and an obstacle carried on the nose creeps into it
/// only at (carrying force)·`reg_s_per_kg`.
#[derive(Debug, Clone, Copy)]
pub struct InterfaceParams {
    /// Train–obstacle friction coefficient.
    pub mu: f64,
    /// Regularisation speed per newton of contact force, m/(N·s) = s/kg.
    pub reg_s_per_kg: f64,
    /// Floor of the regularisation speeds, m/s.
    pub v_reg_min: f64,
    /// Activation depth in front of the crushed surface, m.
    pub activation: f64,
    /// κ of the solid core, 1/s: a sample e behind the core's start approaches
    /// as if by κ·e more (see the module's "Solid core").
    pub core_rate: f64,
}

/// The front end's crush: absorber stroke per region and structure stroke, m.
#[derive(Debug, Clone, Copy)]
pub struct FrontCrush<'a> {
    /// Absorber stroke per region, m.
    pub absorbers: &'a [f64],
    /// Structure stroke, m.
    pub structure: f64,
}

impl FrontCrush<'_> {
    /// How far region `r` has receded, m.
    #[inline]
    pub fn recession(&self, r: usize) -> f64 {
        self.absorbers[r] + self.structure
    }
}

/// `ContactPoint::sample` of a car-body (side, roof) sample.
const NO_SAMPLE: u32 = u32::MAX;

/// One sample in contact during an evaluation (scratch).
#[derive(Debug, Clone, Copy, Default)]
pub struct ContactPoint {
    /// Index into the nose's surface samples (`NO_SAMPLE` for a car-body one).
    sample: u32,
    region: usize,
    p: Vector3<f64>,
    n: Vector3<f64>,
    nx: f64,
    vn: f64,
    vt: Vector3<f64>,
    y: f64,
    area: f64,
    /// The solid core's push-back as an approach speed, m/s: κ times how far
    /// the sample is behind the core's start (0 outside the core).
    core: f64,
    /// How far behind the core's start the core holds this sample elastically
    /// before it yields (the depth at which its push-back alone reaches the
    /// full core pressure), m; set by `evaluate` for the commit.
    hold: f64,
}

/// What one region of the nose feels.
#[derive(Debug, Clone, Copy, Default)]
pub struct RegionForce {
    /// Force on the train (normal + friction), world frame, N.
    pub force_on_train: Vector3<f64>,
    /// Force-weighted contact centroid, world, m (zero without contact).
    pub centroid: Vector3<f64>,
    /// Area of the samples pushing, m².
    pub area: f64,
    /// True while its absorber crushes.
    pub absorber_flows: bool,
    /// Σ |F| of its samples (centroid weight), N.
    weight: f64,
}

/// Result of one evaluation.
#[derive(Debug, Clone, Default)]
pub struct InterfaceOutput {
    /// Per region.
    pub regions: Vec<RegionForce>,
    /// Total force on the train, world, N (the obstacle gets the opposite).
    pub force_on_train: Vector3<f64>,
    /// Moment on the train about its CG, world, N·m.
    pub torque_on_train: Vector3<f64>,
    /// Moment on the obstacle about its CG, world, N·m.
    pub torque_on_obstacle: Vector3<f64>,
    /// Force-weighted centroid of all contact, world, m.
    pub centroid: Vector3<f64>,
    /// Area of the samples pushing, m².
    pub area: f64,
    /// Σ |F| of all samples (centroid weight), N.
    weight: f64,
    /// True while the car-body structure crushes.
    pub structure_flows: bool,
    /// Power absorbed by the obstacle's crush, W.
    pub power_obstacle: f64,
    /// Power absorbed by each region's absorber, W.
    pub power_absorbers: Vec<f64>,
    /// Power absorbed by the structure, W.
    pub power_structure: f64,
    /// Friction power, W.
    pub power_friction: f64,
    /// Absorber stroke rate per region, m/s.
    pub rate_absorbers: Vec<f64>,
    /// Structure stroke rate, m/s.
    pub rate_structure: f64,
}

impl InterfaceOutput {
    /// Output sized for `n_regions`.
    pub fn new(n_regions: usize) -> Self {
        InterfaceOutput {
            regions: vec![RegionForce::default(); n_regions],
            power_absorbers: vec![0.0; n_regions],
            rate_absorbers: vec![0.0; n_regions],
            ..Default::default()
        }
    }

    fn reset(&mut self) {
        for r in &mut self.regions {
            *r = RegionForce::default();
        }
        self.power_absorbers.iter_mut().for_each(|p| *p = 0.0);
        self.rate_absorbers.iter_mut().for_each(|p| *p = 0.0);
        self.force_on_train = Vector3::zeros();
        self.torque_on_train = Vector3::zeros();
        self.torque_on_obstacle = Vector3::zeros();
        self.centroid = Vector3::zeros();
        self.area = 0.0;
        self.weight = 0.0;
        self.structure_flows = false;
        self.power_obstacle = 0.0;
        self.power_structure = 0.0;
        self.power_friction = 0.0;
        self.rate_structure = 0.0;
    }

    /// True if any sample pushes.
    pub fn touching(&self) -> bool {
        self.area > 0.0
    }

    /// Total dissipated power, W.
    pub fn dissipation(&self) -> f64 {
        self.power_obstacle
            + self.power_structure
            + self.power_friction
            + self.power_absorbers.iter().sum::<f64>()
    }
}

/// The transform from the head car's body frame to the obstacle's face frame:
/// `q = a·p + b`.
#[derive(Debug, Clone, Copy)]
pub struct FaceTransform {
    a: Matrix3<f64>,
    b: Vector3<f64>,
}

impl FaceTransform {
    /// For the car and obstacle kinematics; `cg_in_face` is the obstacle's CG in
    /// its face frame.
    pub fn new(car: &BodyKin, obstacle: &BodyKin, cg_in_face: &Vector3<f64>) -> Self {
        let rt = obstacle.rot.transpose();
        FaceTransform {
            a: rt * car.rot,
            b: rt * (car.r - obstacle.r) + cg_in_face,
        }
    }

    /// A car-frame point in the face frame.
    #[inline]
    pub fn point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.a * p + self.b
    }

    /// A car-frame direction in the face frame.
    #[inline]
    pub fn direction(&self, n: &Vector3<f64>) -> Vector3<f64> {
        self.a * n
    }
}

/// Evaluate the interface: forces and torques on both bodies, powers and the
/// front end's crush rates, into `out` (`scratch` is reused; it grows once to
/// the number of samples).
#[allow(clippy::too_many_arguments)]
pub fn evaluate(
    nose: &Nose,
    field: &CrushField,
    params: &InterfaceParams,
    car: &BodyKin,
    obstacle: &BodyKin,
    cg_in_face: &Vector3<f64>,
    crush: &FrontCrush,
    scratch: &mut Vec<ContactPoint>,
    out: &mut InterfaceOutput,
) {
    evaluate_among(
        nose, field, params, car, obstacle, cg_in_face, crush, None, scratch, out,
    );
}

/// [`evaluate`] over the kept samples only: `kept` holds the indices of the
/// front and car-body samples to evaluate, ascending (the broad phase's
/// `Candidates::kept`), every sample if `None`. A list that holds every sample
/// able to touch the obstacle gives the same result to the bit: the samples it
/// leaves out would add no contact point, and the ones it keeps come in the
/// same order.
#[allow(clippy::too_many_arguments)]
pub fn evaluate_among(
    nose: &Nose,
    field: &CrushField,
    params: &InterfaceParams,
    car: &BodyKin,
    obstacle: &BodyKin,
    cg_in_face: &Vector3<f64>,
    crush: &FrontCrush,
    kept: Option<(&[u32], &[u32])>,
    scratch: &mut Vec<ContactPoint>,
    out: &mut InterfaceOutput,
) {
    out.reset();
    scratch.clear();
    let k = PairKinematics::new(car, obstacle, cg_in_face);
    let nr = nose.regions.len();
    match kept {
        Some((front, _)) => {
            for &i in front {
                let smp = &nose.samples[i as usize];
                let (p, n, area) = nose.deformed(smp, crush.absorbers[smp.region], crush.structure);
                if let Some(cp) = k.contact(field, params, i, smp.region, &p, &n, area) {
                    scratch.push(cp);
                }
            }
        }
        None => front_contacts(nose, field, params, &k, crush, scratch),
    }
    let n_front = scratch.len();
    // The car body's sides and roof: rigid against the obstacle's crush.
    match kept {
        Some((_, body)) => {
            for &i in body {
                body_contact(
                    nose,
                    field,
                    params,
                    &k,
                    crush,
                    &nose.body_samples[i as usize],
                    scratch,
                );
            }
        }
        None => {
            let size = field.size();
            for b in &nose.body_blocks {
                if !k.near(&size, &b.centre, b.radius, params.activation) {
                    continue;
                }
                for smp in &nose.body_samples[b.start..b.end] {
                    body_contact(nose, field, params, &k, crush, smp, scratch);
                }
            }
        }
    }
    if scratch.is_empty() {
        return;
    }
    // Regularise: v_reg from the force scale in contact.
    let force_scale: f64 = scratch.iter().map(|c| c.y).sum();
    let v_reg = (force_scale * params.reg_s_per_kg).max(params.v_reg_min);
    let v_reg_friction = (params.mu * force_scale * params.reg_s_per_kg).max(params.v_reg_min);
    let (front, body) = scratch.split_at_mut(n_front);
    // Flow rule. The front end gives way only along the car's x axis: region r
    // recedes at R_r = ȧ_r + ṡ (its absorber's and the structure's stroke
    // rates), which relieves a sample's approach by n_x·R_r. What is left,
    // u = v_n − n_x·R_r, crushes the obstacle there with its full local
    // resistance (regularised: y·clamp(u/v_reg, 0, 1)). So a sample that meets
    // the obstacle sideways (n_x small) is not relieved by the absorbers at all,
    // and the obstacle must crush or move there. The rates are the smallest that
    // keep each absorber's x-force at most its crush force and the structure's
    // at most its own: Y_r(R), the region's x-force, falls with R.
    // The nose's samples are stored region by region, so the front points are
    // too: each region's are one slice.
    debug_assert!(front.windows(2).all(|w| w[0].region <= w[1].region));
    let mut by_region = [(0usize, 0usize); MAX_REGIONS];
    let mut start = 0;
    for (r, range) in by_region.iter_mut().enumerate().take(nr) {
        let end = start + front[start..].partition_point(|c| c.region == r);
        *range = (start, end);
        start = end;
    }
    let mut rate = [0.0f64; MAX_REGIONS];
    let mut rate_abs = [0.0f64; MAX_REGIONS];
    for (r, ra) in rate_abs.iter_mut().enumerate().take(nr) {
        if let Some(a) = &nose.regions[r].absorber {
            let fa = a.force(crush.absorbers[r]);
            *ra = flow_rate(&front[by_region[r].0..by_region[r].1], v_reg, fa);
        }
    }
    let fs = nose.structure.force(crush.structure);
    let total = |sd: f64| -> f64 {
        (0..nr)
            .map(|r| {
                x_force(
                    &front[by_region[r].0..by_region[r].1],
                    sd.max(rate_abs[r]),
                    v_reg,
                )
            })
            .sum()
    };
    let total_at_rest = total(0.0);
    let sdot = if total_at_rest > fs {
        solve_decreasing(&total, fs, upper_rate(front), total_at_rest)
    } else {
        0.0
    };
    for r in 0..nr {
        rate[r] = sdot.max(rate_abs[r]);
    }
    let mut q_body = 0.0;
    let mut t_region = [0.0f64; MAX_REGIONS];
    for c in front.iter_mut() {
        let u = c.vn - c.nx * rate[c.region];
        c.y *= ((u + c.core) / v_reg).clamp(0.0, 1.0);
        if params.core_rate > 0.0 {
            c.hold = ((v_reg - u) / params.core_rate).max(0.0);
        }
        t_region[c.region] += c.y * c.nx;
        out.power_obstacle += c.y * u;
    }
    for c in body.iter_mut() {
        c.y *= ((c.vn + c.core) / v_reg).clamp(0.0, 1.0);
        q_body += c.y * c.vn;
    }
    if sdot > 0.0 {
        out.structure_flows = true;
        out.rate_structure = sdot;
        out.power_structure = sdot * t_region[..nr].iter().sum::<f64>();
    }
    for r in 0..nr {
        let ar = rate[r] - sdot;
        if ar > 0.0 {
            out.regions[r].absorber_flows = true;
            out.rate_absorbers[r] = ar;
            out.power_absorbers[r] = ar * t_region[r];
        }
    }
    out.power_obstacle += q_body;
    apply_forces(params.mu, v_reg_friction, scratch, out);
    k.finish(out);
}

/// The front samples' contacts, block by block (a block whose bounding sphere
/// cannot reach the obstacle's box is skipped), in sample order.
fn front_contacts(
    nose: &Nose,
    field: &CrushField,
    params: &InterfaceParams,
    k: &PairKinematics,
    crush: &FrontCrush,
    scratch: &mut Vec<ContactPoint>,
) {
    let size = field.size();
    for b in &nose.blocks {
        let (a, s) = (crush.absorbers[b.region], crush.structure);
        // Truncation moves a point back by at most the structure stroke.
        let c = Vector3::new(b.centre.x - a, b.centre.y, b.centre.z);
        if !k.near(&size, &c, b.radius + s, params.activation) {
            continue;
        }
        for (i, smp) in nose.samples[b.start..b.end].iter().enumerate() {
            let (p, n, area) = nose.deformed(smp, a, s);
            let index = (b.start + i) as u32;
            if let Some(cp) = k.contact(field, params, index, smp.region, &p, &n, area) {
                scratch.push(cp);
            }
        }
    }
}

/// The contact of one car-body sample (side or roof), if it is still there.
#[inline(always)]
fn body_contact(
    nose: &Nose,
    field: &CrushField,
    params: &InterfaceParams,
    k: &PairKinematics,
    crush: &FrontCrush,
    smp: &NoseSample,
    scratch: &mut Vec<ContactPoint>,
) {
    let (a, s) = (crush.absorbers[smp.region], crush.structure);
    if !nose.body_present(smp, a, s) {
        return;
    }
    if let Some(cp) = k.contact(
        field, params, NO_SAMPLE, smp.region, &smp.p, &smp.n, smp.area,
    ) {
        scratch.push(cp);
    }
}

/// The relative kinematics of the head car and the obstacle, in the car-body
/// frame: face-frame transform, relative velocity field.
pub(super) struct PairKinematics {
    pub(super) face: FaceTransform,
    /// Velocity of the car point at its CG relative to the obstacle, car frame.
    pub(super) v0: Vector3<f64>,
    /// Relative angular velocity, car frame.
    pub(super) w: Vector3<f64>,
    car_rot: nalgebra::Matrix3<f64>,
    car_r: Vector3<f64>,
    obstacle_r: Vector3<f64>,
}

impl PairKinematics {
    pub(super) fn new(car: &BodyKin, obstacle: &BodyKin, cg_in_face: &Vector3<f64>) -> Self {
        let rt = car.rot.transpose();
        // v_rel(p) = v_c + ω_c × ρ − v_o − ω_o × (r_c + ρ − r_o), ρ = p − r_c.
        let v0 = rt * (car.v - obstacle.v - obstacle.w.cross(&(car.r - obstacle.r)));
        PairKinematics {
            face: FaceTransform::new(car, obstacle, cg_in_face),
            v0,
            w: rt * (car.w - obstacle.w),
            car_rot: car.rot,
            car_r: car.r,
            obstacle_r: obstacle.r,
        }
    }

    /// True if a sphere (car frame centre, radius) may touch the obstacle box
    /// (`size` = depth, width, height of the face field, widened by `eps`).
    #[inline]
    pub(super) fn near(
        &self,
        size: &Vector3<f64>,
        c: &Vector3<f64>,
        radius: f64,
        eps: f64,
    ) -> bool {
        let q = self.face.point(c);
        let r = radius + eps;
        q.x > -r && q.x < size.x + r && q.y.abs() < 0.5 * size.y + r && q.z > -r && q.z < size.z + r
    }

    /// The contact of one sample (car-frame position, unit normal, area), if it
    /// is inside the obstacle's intact material and advancing into it.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn contact(
        &self,
        field: &CrushField,
        params: &InterfaceParams,
        sample: u32,
        region: usize,
        p: &Vector3<f64>,
        n: &Vector3<f64>,
        area: f64,
    ) -> Option<ContactPoint> {
        let eps = params.activation;
        let q = self.face.point(p);
        // Most samples near the obstacle are outside its box: skip the crushed
        // surfaces' look-ups for them.
        if field.box_depth(q.x, q.y, q.z) <= -eps {
            return None;
        }
        let e = field.penetration(q.x, q.y, q.z);
        if e <= -eps {
            return None;
        }
        // Behind the core's start (and inside the material) the core pushes
        // back by how far the sample is in.
        let core = params.core_rate * e.min(q.x - field.core_start).max(0.0);
        // Receding samples (about half of those inside) first: the pressure
        // look-up is dearer than the speed. A sample in the core pushes while
        // its push-back exceeds its recession.
        let v_rel = self.v0 + self.w.cross(p);
        let vn = n.dot(&v_rel);
        if vn + core <= 0.0 {
            return None;
        }
        let pressure = field.pressure(q.x);
        if pressure <= 0.0 {
            return None;
        }
        let w = ((e + eps) / eps).min(1.0);
        Some(ContactPoint {
            sample,
            region,
            p: *p,
            n: *n,
            nx: n.x,
            vn,
            vt: v_rel - n * vn,
            // The full crush force; `evaluate` applies the regularisation.
            y: pressure * area * w,
            area,
            core,
            hold: 0.0,
        })
    }

    /// Turn the car-frame sums in `out` into world forces and moments on both
    /// bodies.
    fn finish(&self, out: &mut InterfaceOutput) {
        let r = &self.car_rot;
        let (f_c, t_c) = (out.force_on_train, out.torque_on_train);
        let f = r * f_c;
        out.force_on_train = f;
        out.torque_on_train = r * t_c;
        // The obstacle gets −f at the same points: its moment about its own CG
        // is −(moment about the car CG) − (r_c − r_o) × f.
        out.torque_on_obstacle = -out.torque_on_train - (self.car_r - self.obstacle_r).cross(&f);
        let to_world = |p: &Vector3<f64>| self.car_r + r * p;
        if out.weight > 0.0 {
            out.centroid = to_world(&(out.centroid / out.weight));
        }
        for rf in &mut out.regions {
            rf.force_on_train = r * rf.force_on_train;
            if rf.weight > 0.0 {
                rf.centroid = to_world(&(rf.centroid / rf.weight));
            }
        }
    }
}

/// The x-force Σ f·n_x of `points` (one region's) when their region recedes at
/// `rr`: each pushes with y·clamp((v_n + κe − n_x·rr)/v_reg, 0, 1).
fn x_force(points: &[ContactPoint], rr: f64, v_reg: f64) -> f64 {
    points
        .iter()
        .map(|c| c.y * c.nx * ((c.vn + c.core - c.nx * rr) / v_reg).clamp(0.0, 1.0))
        .sum()
}

/// A recession rate beyond which none of `points` with n_x > 0 still pushes:
/// there their x-force is at most 0.
fn upper_rate(points: &[ContactPoint]) -> f64 {
    points
        .iter()
        .filter(|c| c.nx > 0.0)
        .map(|c| (c.vn + c.core) / c.nx)
        .fold(0.0, f64::max)
}

/// The absorber rate of a region (its `points`) whose crush force is `fa`: 0
/// while the region's x-force at rest does not exceed it, else the rate at
/// which it equals it.
fn flow_rate(points: &[ContactPoint], v_reg: f64, fa: f64) -> f64 {
    let y = |rr: f64| x_force(points, rr, v_reg);
    let at_rest = y(0.0);
    if at_rest > fa {
        solve_decreasing(&y, fa, upper_rate(points), at_rest)
    } else {
        0.0
    }
}

/// The root in [0, hi] of g(x) = target for a continuous non-increasing g with
/// g(0) > target ≥ g(hi): false position with the Illinois modification (g is
/// piecewise linear here, so it converges in a few steps), to 1e-12 of the
/// target or of the bracket. `g0` is g(0), which the caller has already
/// computed to decide whether to solve.
fn solve_decreasing(g: &dyn Fn(f64) -> f64, target: f64, hi: f64, g0: f64) -> f64 {
    let (mut a, mut b) = (0.0, hi.max(0.0));
    let (mut fa, mut fb) = (g0 - target, g(b) - target);
    if fb >= 0.0 {
        return b;
    }
    let tol = 1e-12 * target.abs().max(1.0);
    let mut side = 0;
    for _ in 0..100 {
        let x = (a * fb - b * fa) / (fb - fa);
        let fx = g(x) - target;
        if fx.abs() <= tol || (b - a) <= 1e-12 * b.abs().max(1e-9) {
            return x;
        }
        if fx > 0.0 {
            (a, fa) = (x, fx);
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        } else {
            (b, fb) = (x, fx);
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        }
    }
    0.5 * (a + b)
}

/// Second pass: the final sample forces `y` (already regularised and relieved
/// by the flow rule) with friction, summed in the car frame into forces,
/// moments about the car CG, centroids and areas.
fn apply_forces(mu: f64, v_reg: f64, points: &[ContactPoint], out: &mut InterfaceOutput) {
    // Centroids are accumulated as Σ |F|·p, normalised in `finish`.
    for c in points {
        let f = c.y;
        if f <= 0.0 {
            continue;
        }
        let vt2 = c.vt.norm_squared();
        let reg = (vt2 + v_reg * v_reg).sqrt();
        let friction = c.vt * (-mu * f / reg);
        let on_train = -c.n * f + friction;
        out.power_friction += mu * f * vt2 / reg;
        out.force_on_train += on_train;
        out.torque_on_train += c.p.cross(&on_train);
        let mag = on_train.norm();
        out.weight += mag;
        out.centroid += c.p * mag;
        out.area += c.area;
        let rf = &mut out.regions[c.region];
        rf.force_on_train += on_train;
        rf.weight += mag;
        rf.centroid += c.p * mag;
        rf.area += c.area;
    }
}

/// After a completed step: the nose-surface samples of the step's last
/// evaluation that were in contact (`last`, the scratch `evaluate` filled)
/// crush the face to the nose's tangent plane where they are now (see
/// [`CrushField::splat`]). Samples out of contact in that evaluation are not
/// pushing into the material and change nothing; a splat only raises nodes, so
/// the result does not depend on the order of the samples.
pub fn commit(
    nose: &Nose,
    field: &mut CrushField,
    car: &BodyKin,
    obstacle: &BodyKin,
    cg_in_face: &Vector3<f64>,
    crush: &FrontCrush,
    last: &[ContactPoint],
) {
    let tf = FaceTransform::new(car, obstacle, cg_in_face);
    for c in last {
        // The car body's sides and roof do not dig: they meet the obstacle
        // through its top and sides, where a crush column along the face normal
        // would misrepresent what they remove (a roof under the obstacle's top
        // edge would cut a column through its whole depth).
        if c.sample == NO_SAMPLE {
            continue;
        }
        let s = &nose.samples[c.sample as usize];
        let (p, n, _) = nose.deformed(s, crush.absorbers[s.region], crush.structure);
        let q = tf.point(&p);
        let n = tf.direction(&n);
        field.record_held(&[q.x, q.y, q.z], &[n.x, n.y, n.z], c.hold);
    }
}
