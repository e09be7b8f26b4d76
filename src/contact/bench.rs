//! `derail bench-contact`: every contact kernel timed on a fixed, seeded set of
//! wheelset poses, and the geometric kernels' errors against the brute-force
//! reference search ([`reference_search`], every 0.1 mm node of the wheel table).
//!
//! Poses ([`pose_set`]): six classes of `per_class` poses each, drawn from one
//! seeded generator ([`Rng`]); every class is checked against the reference, so
//! it is what its name says (see [`PoseClass`]); a candidate that is not is
//! drawn again (up to [`MAX_DRAWS`] per pose; after that the last candidate is
//! kept and the class reports fewer matching poses, as may happen with profiles
//! on which, say, no two-point contact exists). In-contact poses are set at a
//! height where the deeper wheel overlaps the rail by 0–0.3 mm ([`min_gap`]).
//!
//! Timing ([`time_calls`]): no criterion. Each kernel is warmed up, then called
//! in batches cycling over its inputs (whole passes over them where a pass fits
//! in a batch); the figure is the median over batches of the batch time per
//! call. Each kernel gets an equal share of the time budget.
//!
//! Errors ([`ErrorStats`]): per wheel, the kernel's patches are paired with the
//! reference's by profile abscissa (within 1 mm; the mesh's single contact with
//! the nearest reference patch). Contact position is the distance between paired
//! wheel points, the angle the difference of contact angles; the normal force of
//! a wheel is the sum over its patches of w·N_Hertz(δ) (fade-in weight w,
//! approach δ), and its error is the sum of the paired differences plus every
//! unpaired patch's whole force, relative to the reference's total (or the
//! kernel's, where the reference has none). Wheels without a patch on either
//! side do not enter the statistics.

pub mod mesh;

use super::creep::{creep_forces, CreepLawKind, CreepParams};
use super::geometry::{min_gap, reference_search, search_wheel, GeomPatch, PoseFrame, MAX_PATCHES};
use super::hertz::{Hertz, HertzSolution};
use super::track::Side;
use super::wheelset::{WheelContact, WheelRailModel, WheelsetContact, WheelsetKinematics};
use crate::util::rng::Rng;
use mesh::{MeshBaseline, MeshContact};
use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Most candidates drawn for one pose of a class before the last one is kept.
pub const MAX_DRAWS: usize = 200;
/// Largest vertical overlap of the deeper wheel of an in-contact pose, m.
pub const MAX_OVERLAP: f64 = 3e-4;
/// Rolling speed of every pose, m/s.
pub const SPEED: f64 = 30.0;

/// A class of poses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PoseClass {
    /// Near the running position: lateral ±1 mm, roll ±0.2 mrad, yaw ±2 mrad; in
    /// contact, every patch below 10° contact angle.
    Centred,
    /// Off-centre on the tread: lateral 1.5–4 mm either way, roll ±0.5 mrad, yaw
    /// ±3 mrad; in contact, every patch below 15°.
    Tread,
    /// Tread and flange root (or two tread points): lateral 4–6 mm either way,
    /// roll ±0.3 mrad, yaw ±1 mrad; a wheel with two patches of fade-in weight
    /// at least 0.5.
    TwoPoint,
    /// Flange contact: lateral 6–9 mm either way, roll ±1 mrad, yaw ±5 mrad; a
    /// patch above 30°.
    Flange,
    /// Both wheels 0.5–30 mm above the rails (lateral ±5 mm, roll ±2 mrad, yaw
    /// ±5 mrad): no patch. The search still scans these (its quick reject needs
    /// about 29 mm on S1002).
    Lifted,
    /// Yaw 20–30 mrad either way (beyond the contact table's ±20 mrad), lateral
    /// ±7 mm, roll ±1 mrad; in contact.
    LargeYaw,
}

/// Every class, in report order.
pub const CLASSES: [PoseClass; 6] = [
    PoseClass::Centred,
    PoseClass::Tread,
    PoseClass::TwoPoint,
    PoseClass::Flange,
    PoseClass::Lifted,
    PoseClass::LargeYaw,
];

impl PoseClass {
    /// The class's name in reports (`two-point`, `large-yaw`, …).
    pub fn name(self) -> &'static str {
        match self {
            PoseClass::Centred => "centred",
            PoseClass::Tread => "tread",
            PoseClass::TwoPoint => "two-point",
            PoseClass::Flange => "flange",
            PoseClass::Lifted => "lifted",
            PoseClass::LargeYaw => "large-yaw",
        }
    }

    /// Whether the reference patches of a pose's two wheels make it one of this
    /// class (see the variants).
    pub fn matches(self, wheels: &[&[GeomPatch]; 2]) -> bool {
        let all = || wheels.iter().flat_map(|w| w.iter());
        let any = all().next().is_some();
        let max_angle = all()
            .map(|p| p.contact_angle.abs().to_degrees())
            .fold(0.0, f64::max);
        match self {
            PoseClass::Centred => any && max_angle < 10.0,
            PoseClass::Tread => any && max_angle < 15.0,
            PoseClass::TwoPoint => wheels
                .iter()
                .any(|w| w.iter().filter(|p| p.weight >= 0.5).count() >= 2),
            PoseClass::Flange => max_angle > 30.0,
            PoseClass::Lifted => !any,
            PoseClass::LargeYaw => any,
        }
    }
}

/// One benchmark pose.
#[derive(Debug, Clone, Copy)]
pub struct BenchPose {
    /// Its class.
    pub class: PoseClass,
    /// Whether the reference says it is of its class (see [`PoseClass::matches`]).
    pub matches: bool,
    /// The wheelset's state (rolling at [`SPEED`] with small creepages).
    pub kin: WheelsetKinematics,
    /// Its pose frame.
    pub frame: PoseFrame,
}

fn either_way(rng: &mut Rng, lo: f64, hi: f64) -> f64 {
    let v = rng.range(lo, hi);
    if rng.uniform() < 0.5 {
        -v
    } else {
        v
    }
}

fn frame_of(c: Vector3<f64>, q: &UnitQuaternion<f64>) -> PoseFrame {
    PoseFrame::new(c, &q.to_rotation_matrix().into_inner())
}

/// One candidate of `class`: its state, or `None` when no part of a wheel is over
/// its rail at the drawn lateral position and attitude.
fn candidate(
    model: &WheelRailModel,
    rng: &mut Rng,
    class: PoseClass,
) -> Option<WheelsetKinematics> {
    let g = &model.geometry;
    let (y, roll, yaw) = match class {
        PoseClass::Centred => (
            rng.range(-1e-3, 1e-3),
            rng.range(-2e-4, 2e-4),
            rng.range(-2e-3, 2e-3),
        ),
        PoseClass::Tread => (
            either_way(rng, 1.5e-3, 4e-3),
            rng.range(-5e-4, 5e-4),
            rng.range(-3e-3, 3e-3),
        ),
        PoseClass::TwoPoint => (
            either_way(rng, 4e-3, 6e-3),
            rng.range(-3e-4, 3e-4),
            rng.range(-1e-3, 1e-3),
        ),
        PoseClass::Flange => (
            either_way(rng, 6e-3, 9e-3),
            rng.range(-1e-3, 1e-3),
            rng.range(-5e-3, 5e-3),
        ),
        PoseClass::Lifted => (
            rng.range(-5e-3, 5e-3),
            rng.range(-2e-3, 2e-3),
            rng.range(-5e-3, 5e-3),
        ),
        PoseClass::LargeYaw => (
            rng.range(-7e-3, 7e-3),
            rng.range(-1e-3, 1e-3),
            either_way(rng, 20e-3, 30e-3),
        ),
    };
    let q = UnitQuaternion::from_euler_angles(roll, 0.0, yaw);
    let f = frame_of(Vector3::new(0.0, y, g.r0), &q);
    let gmin = min_gap(g, Side::Left, &f).min(min_gap(g, Side::Right, &f));
    if !gmin.is_finite() {
        return None;
    }
    // The gap is linear in a vertical shift: one evaluation places the wheelset.
    let z = match class {
        PoseClass::Lifted => g.r0 - gmin + rng.range(0.5e-3, 30e-3),
        _ => g.r0 - gmin - rng.range(0.0, MAX_OVERLAP),
    };
    let v = Vector3::new(SPEED, rng.range(-0.1, 0.1), 0.0);
    // Spin about the axle near V/r0 (longitudinal creepage ±2e-3 at r0) and a
    // small yaw rate.
    let spin = SPEED / g.r0 * (1.0 + rng.range(-2e-3, 2e-3));
    let w = q * Vector3::new(0.0, spin, 0.0) + Vector3::new(0.0, 0.0, rng.range(-0.05, 0.05));
    Some(WheelsetKinematics {
        position: Vector3::new(0.0, y, z),
        orientation: q,
        velocity: v,
        angular_velocity: w,
        track_x: 0.0,
    })
}

/// The reference patches of both wheels of `f` into `out`; their counts.
pub fn reference_wheels(
    model: &WheelRailModel,
    f: &PoseFrame,
    out: &mut [[GeomPatch; MAX_PATCHES]; 2],
) -> [usize; 2] {
    let g = &model.geometry;
    let [l, r] = out;
    [
        reference_search(g, Side::Left, f, f64::INFINITY, l),
        reference_search(g, Side::Right, f, f64::INFINITY, r),
    ]
}

/// The seeded pose set: `per_class` poses of every class in [`CLASSES`], in that
/// order. The same seed and model give the same poses, bit for bit.
pub fn pose_set(model: &WheelRailModel, seed: u64, per_class: usize) -> Vec<BenchPose> {
    let mut rng = Rng::new(seed);
    let mut poses = Vec::with_capacity(per_class * CLASSES.len());
    let mut refs = [[GeomPatch::default(); MAX_PATCHES]; 2];
    for class in CLASSES {
        for _ in 0..per_class {
            let mut kept: Option<BenchPose> = None;
            for _ in 0..MAX_DRAWS {
                let Some(kin) = candidate(model, &mut rng, class) else {
                    continue;
                };
                let frame = frame_of(kin.position, &kin.orientation);
                let n = reference_wheels(model, &frame, &mut refs);
                let matches = class.matches(&[&refs[0][..n[0]], &refs[1][..n[1]]]);
                kept = Some(BenchPose {
                    class,
                    matches,
                    kin,
                    frame,
                });
                if matches {
                    break;
                }
            }
            if let Some(p) = kept {
                poses.push(p);
            }
        }
    }
    poses
}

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
/// The calls' results should go through [`black_box`].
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
fn median(v: &mut [f64]) -> f64 {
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
    fn of(v: &[f64], scale: f64) -> Option<Stat> {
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

/// One row of the report.
#[derive(Debug, Clone, Serialize)]
pub struct KernelRow {
    /// Kernel name.
    pub name: String,
    /// Median time per call, ns.
    pub median_ns: f64,
    /// Calls timed.
    pub calls: u64,
    /// Batches timed.
    pub batches: usize,
    /// What one call is (a wheel, a patch, a wheelset).
    pub per: &'static str,
    /// Contact-position error against the reference, mm (`None`: not compared).
    pub position_error_mm: Option<Stat>,
    /// Contact-angle error, deg.
    pub angle_error_deg: Option<Stat>,
    /// Normal-force error per wheel, %.
    pub normal_force_error_pct: Option<Stat>,
    /// Reference patches missed and extra patches, where compared.
    pub missed_patches: Option<usize>,
    /// Patches the reference does not have.
    pub extra_patches: Option<usize>,
    /// Remarks (coverage, what the inputs are).
    pub notes: String,
}

impl KernelRow {
    fn new(name: &str, per: &'static str, t: Timing, notes: String) -> KernelRow {
        KernelRow {
            name: name.to_string(),
            median_ns: t.median_ns,
            calls: t.calls,
            batches: t.batches,
            per,
            position_error_mm: None,
            angle_error_deg: None,
            normal_force_error_pct: None,
            missed_patches: None,
            extra_patches: None,
            notes,
        }
    }

    fn with_errors(mut self, e: &ErrorStats) -> KernelRow {
        self.position_error_mm = Stat::of(&e.position, 1e3);
        self.angle_error_deg = Stat::of(&e.angle, 180.0 / std::f64::consts::PI);
        self.normal_force_error_pct = Stat::of(&e.force, 100.0);
        self.missed_patches = Some(e.missed);
        self.extra_patches = Some(e.extra);
        self
    }
}

/// A class in the report.
#[derive(Debug, Clone, Serialize)]
pub struct ClassRow {
    /// Class name.
    pub name: &'static str,
    /// Poses drawn.
    pub poses: usize,
    /// Of those, poses of the class by the reference ([`PoseClass::matches`]).
    pub matching: usize,
    /// Reference patches over both wheels of all its poses.
    pub reference_patches: usize,
    /// Search: largest contact-position error, mm (null: no patch).
    pub search_position_max_mm: Option<f64>,
    /// Table: share of the class's wheels it answered.
    pub table_coverage: f64,
    /// Mesh contact query: largest contact-position error, mm.
    pub mesh_position_max_mm: Option<f64>,
    /// Mesh contact query: largest normal-force error per wheel, %.
    pub mesh_normal_force_max_pct: Option<f64>,
    /// Mesh vertices: largest contact-position error, mm.
    pub vertices_position_max_mm: Option<f64>,
    /// Mesh vertices: largest normal-force error per wheel, %.
    pub vertices_normal_force_max_pct: Option<f64>,
}

/// The mesh baseline's set-up figures.
#[derive(Debug, Clone, Serialize)]
pub struct MeshInfo {
    /// Triangles of one wheel's band.
    pub wheel_triangles: usize,
    /// Triangles of one rail.
    pub rail_triangles: usize,
    /// Time to build the four meshes (both wheels, both rails), s.
    pub build_s: f64,
    /// Angular half-width of the wheel band about the bottom, rad.
    pub band_half_angle_rad: f64,
    /// Half-length of the rail, m.
    pub rail_half_length_m: f64,
    /// Profile sampling, mm.
    pub step_mm: f64,
    /// Contact query: |depth − reference approach| of the paired patch, mm.
    pub depth_error_mm: Option<Stat>,
    /// Mesh vertices: |depth − reference approach| of the paired patch, mm.
    pub vertices_depth_error_mm: Option<Stat>,
}

/// What [`run`] measured.
#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    /// Wheel profile name.
    pub wheel: String,
    /// Rail profile name.
    pub rail: String,
    /// Seed of the pose set.
    pub seed: u64,
    /// Poses per class.
    pub poses_per_class: usize,
    /// The timing budget, s.
    pub budget_s: f64,
    /// The pose classes.
    pub classes: Vec<ClassRow>,
    /// One row per kernel.
    pub kernels: Vec<KernelRow>,
    /// Share of all wheels the contact table answered.
    pub table_coverage: f64,
    /// Time the contact table took to build, s.
    pub table_build_s: f64,
    /// The mesh baseline.
    pub mesh: MeshInfo,
    /// Wall time of the whole benchmark, s.
    pub elapsed_s: f64,
}

/// What to run.
#[derive(Debug, Clone, Copy)]
pub struct BenchConfig {
    /// Seed of the pose set.
    pub seed: u64,
    /// Poses per class.
    pub per_class: usize,
    /// Timing budget for all kernels together (the error pass and set-up come on
    /// top).
    pub budget: Duration,
}

/// Seeded creepages [ξ, η, φ (1/m)] for the creep kernels.
fn creepages(n: usize, seed: u64) -> Vec<[f64; 3]> {
    let mut rng = Rng::new(seed ^ 0x5eed_c4ee9);
    (0..n)
        .map(|_| {
            [
                rng.range(-3e-3, 3e-3),
                rng.range(-3e-3, 3e-3),
                rng.range(-0.5, 0.5),
            ]
        })
        .collect()
}

/// Run the benchmark on `model` (its contact table is used, built if need be):
/// poses, errors against the reference, then the timings. `progress` gets one
/// line per stage.
pub fn run(
    model: &WheelRailModel,
    wheel: &str,
    rail: &str,
    cfg: &BenchConfig,
    progress: &mut dyn FnMut(&str),
) -> crate::Result<BenchReport> {
    let start = Instant::now();
    let g = &model.geometry;
    let h = &model.hertz;
    let sides = [Side::Left, Side::Right];
    progress(&format!(
        "{} classes x {} poses (seed {}), reference search on every wheel",
        CLASSES.len(),
        cfg.per_class,
        cfg.seed
    ));
    let poses = pose_set(model, cfg.seed, cfg.per_class);
    let table = model.table.clone();
    let table_build_s = table.as_ref().map_or(0.0, |t| t.build_seconds);
    // Every wheel: (pose index, side).
    let wheels: Vec<(usize, Side)> = (0..poses.len())
        .flat_map(|i| sides.map(|s| (i, s)))
        .collect();
    let mut refs = vec![[GeomPatch::default(); MAX_PATCHES]; wheels.len()];
    let mut n_ref = vec![0usize; wheels.len()];
    for (k, &(i, side)) in wheels.iter().enumerate() {
        n_ref[k] = reference_search(g, side, &poses[i].frame, f64::INFINITY, &mut refs[k]);
    }
    let reference = |k: usize| &refs[k][..n_ref[k]];

    // Errors of the search, the table and the table-or-search.
    let mut buf = [GeomPatch::default(); MAX_PATCHES];
    let (mut e_search, mut e_table, mut e_geo) = (
        ErrorStats::default(),
        ErrorStats::default(),
        ErrorStats::default(),
    );
    let mut covered: Vec<usize> = Vec::new();
    let mut per_class_search = vec![ErrorStats::default(); CLASSES.len()];
    for (k, &(i, side)) in wheels.iter().enumerate() {
        let f = &poses[i].frame;
        let c = class_index(poses[i].class);
        let n = search_wheel(g, side, f, f64::INFINITY, &mut buf);
        e_search.add_wheel(h, reference(k), &buf[..n]);
        per_class_search[c].add_wheel(h, reference(k), &buf[..n]);
        if let Some(t) = &table {
            if let Some(n) = t.patches(g, side, f, f64::INFINITY, &mut buf) {
                covered.push(k);
                e_table.add_wheel(h, reference(k), &buf[..n]);
            }
        }
        let n = model.contact_geometry(side, f, f64::INFINITY, &mut buf);
        e_geo.add_wheel(h, reference(k), &buf[..n]);
    }

    progress("building the mesh baseline (parry3d TriMesh, 1 mm)");
    let mesh = MeshBaseline::build(g)?;
    progress(&format!(
        "meshes built in {:.2} s ({} triangles per wheel band, {} per rail); mesh contact on every wheel",
        mesh.build_seconds, mesh.wheel_triangles, mesh.rail_triangles
    ));
    let (mut e_mesh, mut e_vertex) = (ErrorStats::default(), ErrorStats::default());
    let mut per_class_mesh = vec![ErrorStats::default(); CLASSES.len()];
    let mut per_class_vertex = vec![ErrorStats::default(); CLASSES.len()];
    for (k, &(i, side)) in wheels.iter().enumerate() {
        let p = &poses[i];
        let c = class_index(p.class);
        let m: Vec<MeshContact> = mesh
            .contact(side, &p.kin.position, &p.kin.orientation)
            .into_iter()
            .collect();
        e_mesh.add_mesh_wheel(h, reference(k), &m);
        per_class_mesh[c].add_mesh_wheel(h, reference(k), &m);
        let v = mesh.vertex_contacts(side, &p.kin.position, &p.kin.orientation);
        e_vertex.add_mesh_wheel(h, reference(k), &v);
        per_class_vertex[c].add_mesh_wheel(h, reference(k), &v);
    }

    // Inputs of the per-patch kernels: the search's patches.
    let mut patches = Vec::new();
    for &(i, side) in &wheels {
        let n = search_wheel(g, side, &poses[i].frame, f64::INFINITY, &mut buf);
        patches.extend_from_slice(&buf[..n]);
    }
    let sols: Vec<HertzSolution> = patches
        .iter()
        .map(|p| {
            let mut s = h.from_approach(p.curv_a, p.curv_b, p.penetration);
            s.normal_force *= p.weight;
            s
        })
        .collect();
    let creeps = creepages(patches.len(), cfg.seed);

    // Timings: an equal share of the budget per kernel.
    let laws = [
        ("creep SHE", CreepLawKind::ShenHedrickElkins),
        ("creep Polach", CreepLawKind::Polach),
        ("creep Coulomb", CreepLawKind::Coulomb),
        ("creep FASTSIM", CreepLawKind::Fastsim),
    ];
    let n_kernels = 10 + laws.len();
    let share = cfg.budget / n_kernels as u32;
    let mut step = 0;
    let mut timing = |name: &str, progress: &mut dyn FnMut(&str)| {
        step += 1;
        progress(&format!("timing {name} ({step}/{n_kernels})"));
    };
    let nw = wheels.len();
    let mut rows = Vec::new();

    timing("reference", progress);
    let t = time_calls(share, nw, |k| {
        let (i, side) = wheels[k];
        black_box(reference_search(
            g,
            side,
            black_box(&poses[i].frame),
            f64::INFINITY,
            &mut buf,
        ));
    });
    rows.push(KernelRow::new(
        "reference",
        "wheel",
        t,
        "the arbiter: every 0.1 mm wheel node a scan node; builds its nodes per call".into(),
    ));

    timing("search", progress);
    let t = time_calls(share, nw, |k| {
        let (i, side) = wheels[k];
        black_box(search_wheel(
            g,
            side,
            black_box(&poses[i].frame),
            f64::INFINITY,
            &mut buf,
        ));
    });
    rows.push(
        KernelRow::new(
            "search",
            "wheel",
            t,
            "production scan: 1 mm flange, 2 mm tread".into(),
        )
        .with_errors(&e_search),
    );

    let coverage = covered.len() as f64 / nw.max(1) as f64;
    timing("table", progress);
    if let (Some(tb), false) = (&table, covered.is_empty()) {
        let t = time_calls(share, covered.len(), |j| {
            let (i, side) = wheels[covered[j]];
            black_box(tb.patches(g, side, black_box(&poses[i].frame), f64::INFINITY, &mut buf));
        });
        rows.push(
            KernelRow::new(
                "table",
                "wheel",
                t,
                format!(
                    "covers {:.0} % of the wheels; timed and compared on those",
                    100.0 * coverage
                ),
            )
            .with_errors(&e_table),
        );
    } else {
        let t = Timing {
            median_ns: f64::NAN,
            calls: 0,
            batches: 0,
        };
        rows.push(KernelRow::new(
            "table",
            "wheel",
            t,
            "no wheel covered by the table".into(),
        ));
    }

    timing("table or search", progress);
    let t = time_calls(share, nw, |k| {
        let (i, side) = wheels[k];
        black_box(model.contact_geometry(
            side,
            black_box(&poses[i].frame),
            f64::INFINITY,
            &mut buf,
        ));
    });
    rows.push(
        KernelRow::new(
            "table or search",
            "wheel",
            t,
            "what the model runs: the table where it covers, else the search".into(),
        )
        .with_errors(&e_geo),
    );

    timing("Hertz", progress);
    let np = patches.len();
    if np > 0 {
        let t = time_calls(share, np, |j| {
            let p = &patches[j];
            black_box(h.from_approach(p.curv_a, p.curv_b, black_box(p.penetration)));
        });
        rows.push(KernelRow::new(
            "Hertz",
            "patch",
            t,
            format!("from_approach on the search's {np} patches"),
        ));
    }
    for (name, law) in laws {
        timing(name, progress);
        if np == 0 {
            continue;
        }
        let prm = CreepParams { law, ..model.creep };
        let mu = model.friction;
        let t = time_calls(share, np, |j| {
            let (s, c) = (&sols[j], &creeps[j]);
            black_box(creep_forces(
                &prm,
                mu,
                s.normal_force,
                s.a,
                s.b,
                black_box(c[0]),
                c[1],
                c[2],
            ));
        });
        rows.push(KernelRow::new(
            name,
            "patch",
            t,
            "on the Hertz patches; creepages ±3e-3, spin ±0.5 1/m".into(),
        ));
    }

    timing("wheel", progress);
    let mut wc = WheelContact::default();
    let t = time_calls(share, nw, |k| {
        let (i, side) = wheels[k];
        let p = &poses[i];
        model.evaluate_wheel(
            side,
            black_box(&p.frame),
            &p.kin.velocity,
            &p.kin.angular_velocity,
            &mut wc,
        );
        black_box(wc.force);
    });
    rows.push(KernelRow::new(
        "wheel",
        "wheel",
        t,
        "evaluate_wheel: geometry, Hertz, creep, ground, rail side".into(),
    ));

    timing("wheelset", progress);
    let mut ws = WheelsetContact::default();
    let t = time_calls(share, poses.len(), |i| {
        model.evaluate(black_box(&poses[i].kin), &mut ws);
        black_box(ws.force);
    });
    rows.push(KernelRow::new(
        "wheelset",
        "wheelset",
        t,
        "evaluate: both wheels from the kinematics".into(),
    ));

    timing("mesh", progress);
    let t = time_calls(share, nw, |k| {
        let (i, side) = wheels[k];
        let p = &poses[i];
        black_box(mesh.contact(side, black_box(&p.kin.position), &p.kin.orientation));
    });
    rows.push(
        KernelRow::new(
            "mesh (parry3d)",
            "wheel",
            t,
            "TriMesh-TriMesh query::contact: deepest crossing triangle pair".into(),
        )
        .with_errors(&e_mesh),
    );

    timing("mesh vertices", progress);
    let t = time_calls(share, nw, |k| {
        let (i, side) = wheels[k];
        let p = &poses[i];
        black_box(mesh.vertex_contacts(side, black_box(&p.kin.position), &p.kin.orientation));
    });
    rows.push(
        KernelRow::new(
            "mesh vertices",
            "wheel",
            t,
            "wheel vertices projected on the rail TriMesh, deepest per run of columns".into(),
        )
        .with_errors(&e_vertex),
    );

    let classes = CLASSES
        .iter()
        .enumerate()
        .map(|(c, &class)| {
            let of: Vec<usize> = (0..nw)
                .filter(|&k| poses[wheels[k].0].class == class)
                .collect();
            let covered_here = covered
                .iter()
                .filter(|&&k| poses[wheels[k].0].class == class)
                .count();
            let pos_max = |e: &ErrorStats| Stat::of(&e.position, 1e3).map(|s| s.max);
            let force_max = |e: &ErrorStats| Stat::of(&e.force, 100.0).map(|s| s.max);
            ClassRow {
                name: class.name(),
                poses: poses.iter().filter(|p| p.class == class).count(),
                matching: poses
                    .iter()
                    .filter(|p| p.class == class && p.matches)
                    .count(),
                reference_patches: of.iter().map(|&k| n_ref[k]).sum(),
                search_position_max_mm: pos_max(&per_class_search[c]),
                table_coverage: covered_here as f64 / of.len().max(1) as f64,
                mesh_position_max_mm: pos_max(&per_class_mesh[c]),
                mesh_normal_force_max_pct: force_max(&per_class_mesh[c]),
                vertices_position_max_mm: pos_max(&per_class_vertex[c]),
                vertices_normal_force_max_pct: force_max(&per_class_vertex[c]),
            }
        })
        .collect();

    Ok(BenchReport {
        wheel: wheel.to_string(),
        rail: rail.to_string(),
        seed: cfg.seed,
        poses_per_class: cfg.per_class,
        budget_s: cfg.budget.as_secs_f64(),
        classes,
        kernels: rows,
        table_coverage: coverage,
        table_build_s,
        mesh: MeshInfo {
            wheel_triangles: mesh.wheel_triangles,
            rail_triangles: mesh.rail_triangles,
            build_s: mesh.build_seconds,
            band_half_angle_rad: mesh::BAND_HALF_ANGLE,
            rail_half_length_m: mesh::RAIL_HALF_LENGTH,
            step_mm: mesh::STEP * 1e3,
            depth_error_mm: Stat::of(&e_mesh.depth, 1e3),
            vertices_depth_error_mm: Stat::of(&e_vertex.depth, 1e3),
        },
        elapsed_s: start.elapsed().as_secs_f64(),
    })
}

fn class_index(c: PoseClass) -> usize {
    CLASSES.iter().position(|&k| k == c).unwrap_or(0)
}
