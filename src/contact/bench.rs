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
//! height where the deeper wheel overlaps the rail by 0–0.3 mm (`geometry::min_gap`).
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
mod per_wheel;
mod poses;
mod stats;

pub use per_wheel::{GeometryShare, PerWheel};
pub use poses::{
    pose_set, reference_wheels, BenchPose, PoseClass, CLASSES, MAX_DRAWS, MAX_OVERLAP, SPEED,
};
pub use stats::{patch_force, time_calls, ErrorStats, Stat, Timing};

use super::creep::{creep_forces, CreepParams};
use super::geometry::{reference_search, search_wheel, GeomPatch, MAX_PATCHES};
use super::hertz::HertzSolution;
use super::track::Side;
use super::wheelset::{WheelContact, WheelRailModel, WheelsetContact};
use crate::spec::wheel_rail::CreepLawKind;
use crate::util::rng::Rng;
use mesh::{MeshBaseline, MeshContact};
use serde::Serialize;
use std::hint::black_box;
use std::time::{Duration, Instant};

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
    /// The wheel kernel timed wheel by wheel on the on-rail poses.
    pub wheel_on_rail: PerWheel,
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
    let wheel_on_rail = per_wheel::time_on_rail(model, &poses);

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
        wheel_on_rail,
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
