//! Vehicle files (`vehicles/*.toml`): one rail vehicle of a car body, two bogie
//! frames and four wheelsets, its geometry and its suspension, every key with its
//! unit. Positions are given in the track frame of the vehicle at rest on level
//! track: x from the car-body centre forward, y to the left, z above the rail top.
//!
//! The running gear (bogie frame, wheelsets, their stages) is given inline or by
//! bogie template files (`vehicles/running-gear/*.toml`) that several vehicles
//! share; [`load_vehicle`] reads either into one [`VehicleSpec`].

use super::load_toml;
use crate::error::Result;
use crate::validate::Ctx;
use serde::Deserialize;
use std::path::Path;

/// A vehicle file as written. Its running gear (bogie frames, wheelsets and
/// their suspension stages) is given either inline (`[bogie]`, `[wheelset]`,
/// `[primary]`, …, with the bogie's four keys in `[geometry]`) or by bogie
/// template files (`[running_gear]`); [`load_vehicle`] resolves either form
/// into a [`VehicleSpec`].
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleFile {
    /// Name and description.
    pub vehicle: VehicleInfo,
    /// Main dimensions.
    pub geometry: GeometryFile,
    /// Car body.
    pub carbody: BodySpec,
    /// Bogie template files (instead of the inline running gear below).
    #[serde(default)]
    pub running_gear: Option<RunningGearRef>,
    /// Each of the two bogie frames (inline running gear).
    #[serde(default)]
    pub bogie: Option<BodySpec>,
    /// Each of the four wheelsets (inline running gear).
    #[serde(default)]
    pub wheelset: Option<BodySpec>,
    /// Primary suspension, per axle box (inline running gear).
    #[serde(default)]
    pub primary: Option<StageSpec>,
    /// Axle-box positioning node (inline running gear; see [`RunningGear`]).
    #[serde(default)]
    pub primary_positioning: Option<PositioningSpec>,
    /// Secondary suspension, per side of each bogie (inline running gear).
    #[serde(default)]
    pub secondary: Option<StageSpec>,
    /// Anti-roll torsion bar per bogie (inline running gear).
    #[serde(default)]
    pub anti_roll_bar: Option<TorsionSpec>,
    /// Bogie yaw stiffness per bogie (inline running gear).
    #[serde(default)]
    pub bogie_yaw: Option<TorsionSpec>,
    /// Axial elements between bogie frame and car body (inline running gear).
    #[serde(default)]
    pub secondary_links: Option<Vec<LinkSpec>>,
    /// Axial elements between axle box and bogie frame (inline running gear).
    #[serde(default)]
    pub primary_links: Option<Vec<LinkSpec>>,
}

/// `[running_gear]` of a vehicle file: which bogie template each bogie uses.
/// Paths are relative to the vehicle file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunningGearRef {
    /// Bogie template of both bogies (of the front one when `rear_bogie` is given).
    pub bogie: String,
    /// Bogie template of the rear bogie, when it differs from the front one
    /// (a motor and a trailer bogie under one car).
    #[serde(default)]
    pub rear_bogie: Option<String>,
}

/// A bogie template file (`vehicles/running-gear/*.toml`): one bogie frame, its
/// wheelsets (two unless `[geometry] axles` says otherwise), the primary stage
/// per axle box and the secondary stage to the car body, in the same sections
/// and keys as the inline running gear of a vehicle file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BogieTemplateFile {
    /// Name and description of the template.
    pub template: VehicleInfo,
    /// The bogie's dimensions.
    pub geometry: BogieGeometry,
    /// The bogie frame.
    pub bogie: BodySpec,
    /// Each of its wheelsets.
    pub wheelset: BodySpec,
    /// Primary suspension, per axle box.
    pub primary: StageSpec,
    /// Axle-box positioning node, per axle box.
    #[serde(default)]
    pub primary_positioning: Option<PositioningSpec>,
    /// Secondary suspension, per side.
    pub secondary: StageSpec,
    /// Anti-roll torsion bar (between bogie and car body).
    #[serde(default)]
    pub anti_roll_bar: Option<TorsionSpec>,
    /// Bogie yaw stiffness (between bogie and car body).
    #[serde(default)]
    pub bogie_yaw: Option<TorsionSpec>,
    /// Axial elements between bogie frame and car body.
    #[serde(default)]
    pub secondary_links: Vec<LinkSpec>,
    /// Axial elements between axle box and bogie frame.
    #[serde(default)]
    pub primary_links: Vec<LinkSpec>,
}

/// A vehicle resolved from its file and templates: one car body on two bogies,
/// each with its wheelsets (front bogie first).
#[derive(Debug, Clone)]
pub struct VehicleSpec {
    /// Name and description.
    pub vehicle: VehicleInfo,
    /// The car's dimensions.
    pub geometry: CarGeometry,
    /// Car body.
    pub carbody: BodySpec,
    /// Front and rear running gear.
    pub bogies: [RunningGear; 2],
}

/// The running gear under one end of a car: bogie frame, two wheelsets and the
/// stages between them and to the car body.
#[derive(Debug, Clone)]
pub struct RunningGear {
    /// The file it was given in (the vehicle file, or the template), for errors.
    pub file: String,
    /// The bogie's dimensions.
    pub geometry: BogieGeometry,
    /// The bogie frame.
    pub bogie: BodySpec,
    /// Each of its two wheelsets.
    pub wheelset: BodySpec,
    /// Primary suspension, per axle box.
    pub primary: StageSpec,
    /// Axle-box positioning node per axle box ([`PositioningSpec`]); absent: the
    /// primary spring alone guides the wheelset.
    pub primary_positioning: Option<PositioningSpec>,
    /// Secondary suspension, per side.
    pub secondary: StageSpec,
    /// Anti-roll torsion bar (between bogie and car body).
    pub anti_roll_bar: Option<TorsionSpec>,
    /// Bogie yaw stiffness (between bogie and car body).
    pub bogie_yaw: Option<TorsionSpec>,
    /// Axial elements between bogie frame and car body (yaw dampers, lateral and
    /// vertical dampers, traction rods), in bogie-centred coordinates.
    pub secondary_links: Vec<LinkSpec>,
    /// Axial elements between wheelset (axle box) and bogie frame (primary
    /// vertical dampers), in axle-centred coordinates.
    pub primary_links: Vec<LinkSpec>,
}

/// Name and description.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleInfo {
    /// Short name.
    pub name: String,
    /// Free text (sources).
    #[serde(default)]
    pub description: String,
}

/// `[geometry]` of a vehicle file: the car's dimensions, and the bogie's
/// (the four optional keys) when the running gear is inline.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeometryFile {
    /// Half the distance between bogie centres, m.
    pub half_bogie_spacing_m: f64,
    /// Half the bogie wheelbase, m (inline running gear).
    #[serde(default)]
    pub half_wheelbase_m: Option<f64>,
    /// Wheelsets per bogie (inline running gear; default 2).
    #[serde(default)]
    pub axles: Option<usize>,
    /// Nominal wheel rolling radius, m (inline running gear).
    #[serde(default)]
    pub wheel_radius_m: Option<f64>,
    /// Lateral half distance between the nominal wheel–rail contact points, m
    /// (inline running gear).
    #[serde(default)]
    pub contact_half_spacing_m: Option<f64>,
    /// Car-body centre of gravity above rail top, m.
    pub carbody_cg_height_m: f64,
    /// Bogie-frame centre of gravity above rail top, m (inline running gear).
    #[serde(default)]
    pub bogie_cg_height_m: Option<f64>,
    /// Car-body length over the ends, m (used to place cars of a train).
    pub carbody_length_m: f64,
    /// Car-body width, m (for drawing).
    #[serde(default = "default_width")]
    pub carbody_width_m: f64,
    /// Car-body height, m (for drawing).
    #[serde(default = "default_height")]
    pub carbody_height_m: f64,
}

/// The car's dimensions.
#[derive(Debug, Clone)]
pub struct CarGeometry {
    /// Half the distance between bogie centres, m.
    pub half_bogie_spacing_m: f64,
    /// Car-body centre of gravity above rail top, m.
    pub carbody_cg_height_m: f64,
    /// Car-body length over the ends, m.
    pub carbody_length_m: f64,
    /// Car-body width, m (for drawing).
    pub carbody_width_m: f64,
    /// Car-body height, m (for drawing).
    pub carbody_height_m: f64,
}

/// A bogie's dimensions.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BogieGeometry {
    /// Half the bogie wheelbase (between its outer wheelsets), m.
    pub half_wheelbase_m: f64,
    /// Wheelsets of the bogie, evenly spaced over the wheelbase (default 2; 3
    /// for a three-axle bogie such as a Co-Co locomotive's).
    #[serde(default = "default_axles")]
    pub axles: usize,
    /// Nominal wheel rolling radius, m.
    pub wheel_radius_m: f64,
    /// Lateral half distance between the nominal wheel–rail contact points, m.
    pub contact_half_spacing_m: f64,
    /// Bogie-frame centre of gravity above rail top, m.
    pub bogie_cg_height_m: f64,
}

fn default_axles() -> usize {
    2
}
fn default_width() -> f64 {
    3.0
}
fn default_height() -> f64 {
    3.5
}

/// Mass properties of one rigid body.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Principal moments about the CG, body axes: [Ixx, Iyy, Izz], kg·m².
    pub inertia_kg_m2: [f64; 3],
    /// Products of inertia [Ixy, Ixz, Iyz], kg·m² (tensor convention: the
    /// off-diagonal entries of the inertia matrix).
    #[serde(default)]
    pub products_kg_m2: [f64; 3],
}

/// One suspension stage: a 3-D spring–damper at each attachment (left and right),
/// with optional bump stops.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StageSpec {
    /// Lateral half distance between the left and right elements, m.
    pub half_spacing_m: f64,
    /// Height of the attachment point above rail top, m.
    pub height_m: f64,
    /// Longitudinal stiffness, N/m.
    pub kx_n_per_m: f64,
    /// Lateral stiffness, N/m.
    pub ky_n_per_m: f64,
    /// Vertical stiffness, N/m.
    pub kz_n_per_m: f64,
    /// Longitudinal damping, N·s/m.
    #[serde(default)]
    pub cx_n_s_per_m: f64,
    /// Lateral damping, N·s/m.
    #[serde(default)]
    pub cy_n_s_per_m: f64,
    /// Vertical damping, N·s/m.
    #[serde(default)]
    pub cz_n_s_per_m: f64,
    /// Levelled: the springs carry the static load at the nominal geometry
    /// (vertical preload from the load path), as ride-height-adjusted vehicles do.
    /// False: free length at the nominal geometry, so the vehicle sags under gravity.
    #[serde(default = "yes")]
    pub levelled: bool,
    /// Bump stops per axis (free play, then a characteristic).
    #[serde(default)]
    pub bump_stops: BumpStopsSpec,
}

/// Axle-box positioning node (rotary-arm bushing, guide arm or axle-box guide):
/// a 3-D spring–damper per axle box at the primary spring's point, in parallel with
/// it, without preload. It carries the longitudinal and lateral wheelset guidance
/// that coil-spring data leave out; it is what keeps a high-speed bogie's wheelsets
/// from hunting at low speed.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PositioningSpec {
    /// Longitudinal stiffness, N/m.
    pub kx_n_per_m: f64,
    /// Lateral stiffness, N/m.
    pub ky_n_per_m: f64,
    /// Vertical stiffness, N/m (default 0: the coil spring carries the load).
    #[serde(default)]
    pub kz_n_per_m: f64,
    /// Longitudinal damping, N·s/m.
    #[serde(default)]
    pub cx_n_s_per_m: f64,
    /// Lateral damping, N·s/m.
    #[serde(default)]
    pub cy_n_s_per_m: f64,
}

fn yes() -> bool {
    true
}

/// Bump stops of a stage, per local axis.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BumpStopsSpec {
    /// Height above rail top at which the stops act, m (default: the stage's
    /// own `height_m`). Longitudinal travel limits of an air-spring bogie often
    /// sit at its traction centre, below the air springs; the height decides
    /// how hard a stop's force pitches the bogie.
    #[serde(default)]
    pub height_m: Option<f64>,
    /// Longitudinal.
    pub x: Option<BumpAxisSpec>,
    /// Lateral.
    pub y: Option<BumpAxisSpec>,
    /// Vertical.
    pub z: Option<BumpAxisSpec>,
}

/// One bump-stop axis.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BumpAxisSpec {
    /// Free travel in the positive direction, m.
    pub clearance_pos_m: f64,
    /// Free travel in the negative direction, m.
    pub clearance_neg_m: f64,
    /// Force against penetration beyond the clearance: [[m, N], …], starting at [0, 0].
    pub curve_m_n: Vec<[f64; 2]>,
}

/// A rotational spring–damper between bogie and car body.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorsionSpec {
    /// Stiffness, N·m/rad.
    pub k_n_m_per_rad: f64,
    /// Damping, N·m·s/rad.
    #[serde(default)]
    pub c_n_m_s_per_rad: f64,
}

/// An axial element (damper, rod) between two bodies.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    /// Name (`yaw_damper`, `lateral_damper`, `traction_rod`, …).
    pub name: String,
    /// Point on the lower body (bogie frame for secondary links, axle box for
    /// primary links): [x, y, z] m, x and y from the bogie (axle) centre, z above rail top.
    pub lower_point_m: [f64; 3],
    /// Point on the upper body (car body, bogie frame), same coordinates.
    pub upper_point_m: [f64; 3],
    /// Also create the mirror image (y → −y) on the other side.
    #[serde(default = "yes")]
    pub mirror: bool,
    /// Parallel stiffness, N/m.
    #[serde(default)]
    pub k_n_per_m: f64,
    /// Linear damping, N·s/m (give this or `force_velocity`).
    #[serde(default)]
    pub c_n_s_per_m: Option<f64>,
    /// Damper force–velocity table: [[m/s, N], …], strictly increasing in both.
    #[serde(default)]
    pub force_velocity_m_s_n: Option<Vec<[f64; 2]>>,
    /// Series stiffness of the damper (rubber end mounts), N/m.
    #[serde(default)]
    pub series_stiffness_n_per_m: Option<f64>,
}

/// A train: vehicles from their files, front first.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConsistSpec {
    /// Name and description.
    pub train: VehicleInfo,
    /// Cars, front first.
    pub cars: Vec<CarSpec>,
    /// Gap between car-body ends, m.
    #[serde(default = "default_gap")]
    pub gap_m: f64,
}

fn default_gap() -> f64 {
    1.0
}

/// One car of a consist.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CarSpec {
    /// Car name (`car1`); body names are `<name>.carbody`, `<name>.bogie1`, ….
    pub name: String,
    /// Vehicle file, relative to the consist file.
    pub vehicle: String,
}

/// Read a vehicle file and the bogie templates it names (paths relative to
/// it) into a [`VehicleSpec`]. Errors name the file, the key and the reason.
pub fn load_vehicle(path: &Path) -> Result<VehicleSpec> {
    let file: VehicleFile = load_toml(path)?;
    resolve_vehicle(file, path)
}

/// Resolve a parsed vehicle file (read from `path`) into a [`VehicleSpec`]:
/// the inline running gear serves both bogies; `[running_gear]` reads the
/// template(s) instead. Giving both, or neither, is an error.
pub fn resolve_vehicle(f: VehicleFile, path: &Path) -> Result<VehicleSpec> {
    let name = path.display().to_string();
    let ctx = Ctx::new(&name);
    let g = &f.geometry;
    let geometry = CarGeometry {
        half_bogie_spacing_m: g.half_bogie_spacing_m,
        carbody_cg_height_m: g.carbody_cg_height_m,
        carbody_length_m: g.carbody_length_m,
        carbody_width_m: g.carbody_width_m,
        carbody_height_m: g.carbody_height_m,
    };
    // The first inline running-gear key present, by the name a user wrote.
    let inline = [
        ("geometry.half_wheelbase_m", g.half_wheelbase_m.is_some()),
        ("geometry.axles", g.axles.is_some()),
        ("geometry.wheel_radius_m", g.wheel_radius_m.is_some()),
        (
            "geometry.contact_half_spacing_m",
            g.contact_half_spacing_m.is_some(),
        ),
        ("geometry.bogie_cg_height_m", g.bogie_cg_height_m.is_some()),
        ("bogie", f.bogie.is_some()),
        ("wheelset", f.wheelset.is_some()),
        ("primary", f.primary.is_some()),
        ("primary_positioning", f.primary_positioning.is_some()),
        ("secondary", f.secondary.is_some()),
        ("anti_roll_bar", f.anti_roll_bar.is_some()),
        ("bogie_yaw", f.bogie_yaw.is_some()),
        ("secondary_links", f.secondary_links.is_some()),
        ("primary_links", f.primary_links.is_some()),
    ]
    .into_iter()
    .find_map(|(k, given)| given.then_some(k));
    let bogies = match &f.running_gear {
        Some(r) => {
            if let Some(k) = inline {
                return Err(ctx.err(
                    k,
                    "the running gear comes from `[running_gear]` templates, so the vehicle file must not give it too (move it into the template, or drop `[running_gear]`)",
                ));
            }
            let dir = path.parent().unwrap_or(Path::new("."));
            let front = load_template(&ctx, "running_gear.bogie", &dir.join(&r.bogie))?;
            let rear = match &r.rear_bogie {
                Some(p) => load_template(&ctx, "running_gear.rear_bogie", &dir.join(p))?,
                None => front.clone(),
            };
            same_wheels(&front, &rear)?;
            [front, rear]
        }
        None => {
            let gear = inline_gear(&ctx, &f)?;
            [gear.clone(), gear]
        }
    };
    Ok(VehicleSpec {
        vehicle: f.vehicle,
        geometry,
        carbody: f.carbody,
        bogies,
    })
}

/// Read one bogie template named by `key` of the vehicle file.
fn load_template(ctx: &Ctx, key: &str, path: &Path) -> Result<RunningGear> {
    if !path.is_file() {
        return Err(ctx.err(
            key,
            format!(
                "bogie template {} not found (a file is needed)",
                path.display()
            ),
        ));
    }
    let t: BogieTemplateFile = load_toml(path)?;
    Ok(RunningGear {
        file: path.display().to_string(),
        geometry: t.geometry,
        bogie: t.bogie,
        wheelset: t.wheelset,
        primary: t.primary,
        primary_positioning: t.primary_positioning,
        secondary: t.secondary,
        anti_roll_bar: t.anti_roll_bar,
        bogie_yaw: t.bogie_yaw,
        secondary_links: t.secondary_links,
        primary_links: t.primary_links,
    })
}

/// The inline running gear of a vehicle file; a missing section or key is an
/// error naming it.
fn inline_gear(ctx: &Ctx, f: &VehicleFile) -> Result<RunningGear> {
    fn need<T: Clone>(ctx: &Ctx, key: &str, v: &Option<T>) -> Result<T> {
        v.clone().ok_or_else(|| {
            ctx.err(
                key,
                "missing (give the running gear inline, or name a bogie template: `[running_gear] bogie = \"FILE\"`)",
            )
        })
    }
    let g = &f.geometry;
    Ok(RunningGear {
        file: ctx.file.clone(),
        geometry: BogieGeometry {
            half_wheelbase_m: need(ctx, "geometry.half_wheelbase_m", &g.half_wheelbase_m)?,
            axles: g.axles.unwrap_or_else(default_axles),
            wheel_radius_m: need(ctx, "geometry.wheel_radius_m", &g.wheel_radius_m)?,
            contact_half_spacing_m: need(
                ctx,
                "geometry.contact_half_spacing_m",
                &g.contact_half_spacing_m,
            )?,
            bogie_cg_height_m: need(ctx, "geometry.bogie_cg_height_m", &g.bogie_cg_height_m)?,
        },
        bogie: need(ctx, "bogie", &f.bogie)?,
        wheelset: need(ctx, "wheelset", &f.wheelset)?,
        primary: need(ctx, "primary", &f.primary)?,
        primary_positioning: f.primary_positioning.clone(),
        secondary: need(ctx, "secondary", &f.secondary)?,
        anti_roll_bar: f.anti_roll_bar.clone(),
        bogie_yaw: f.bogie_yaw.clone(),
        secondary_links: f.secondary_links.clone().unwrap_or_default(),
        primary_links: f.primary_links.clone().unwrap_or_default(),
    })
}

/// A vehicle keeps one nominal wheel radius and contact spacing (the wheel–rail
/// set-up and the initial spin use them), so a different rear bogie must agree
/// in both.
fn same_wheels(front: &RunningGear, rear: &RunningGear) -> Result<()> {
    let ctx = Ctx::new(&rear.file);
    for (key, a, b) in [
        (
            "geometry.wheel_radius_m",
            front.geometry.wheel_radius_m,
            rear.geometry.wheel_radius_m,
        ),
        (
            "geometry.contact_half_spacing_m",
            front.geometry.contact_half_spacing_m,
            rear.geometry.contact_half_spacing_m,
        ),
    ] {
        if a != b {
            return Err(ctx.err(
                key,
                format!("the rear bogie's {b} m differs from the front bogie's {a} m ({}); one vehicle has one nominal value", front.file),
            ));
        }
    }
    Ok(())
}
