//! The train-to-train crash test scenario file (`scenarios/train-to-train.toml`)
//! compiled from its serde spec (`spec::longitudinal`) into the [`CrashTest`].
//! Every value is checked here with an error naming the file, the key and the
//! reason.

use super::brake::BrakeShoe;
use super::front_end;
use super::model::Traction;
use crate::collision::nose::{Mount, Nose};
use crate::elements::coupler::{AxialSpecValues, CouplerLaw};
use crate::elements::crush::CrushLaw;
use crate::error::Result;
use crate::spec::load::{load_toml, load_toml_with_sets, parse_toml};
use crate::spec::longitudinal::{CosimSpec, CrashTestSpec, FrontEndSpec};
use crate::spec::nose::NoseFileSpec;
use crate::util::PiecewiseLinear;
use crate::validate::Ctx;
use nalgebra::Vector3;
use std::path::Path;

/// The compiled crash test (SI units).
#[derive(Debug, Clone)]
pub struct CrashTest {
    /// Name.
    pub name: String,
    /// The file it came from (for errors during the run).
    pub file: String,
    /// Release speed of the moving train, m/s.
    pub impact_speed: f64,
    /// Coasting distance from the release to the impact, m.
    pub coast_distance: f64,
    /// Gap to the braking car at the start, m.
    pub gap_braking_car: f64,
    /// Car masses of one train, kg, head car first.
    pub car_masses: Vec<f64>,
    /// Mass-point spacing, m.
    pub car_length: f64,
    /// Coupler law.
    pub coupler: CouplerLaw,
    /// Coupler dead band, m.
    pub coupler_slack: f64,
    /// One front end's force–crush curve.
    pub front: PiecewiseLinear,
    /// The two fronts in series.
    pub interface: CrushLaw,
    /// The front couplers latch at the impact.
    pub fronts_latch: bool,
    /// Traction car mass, kg.
    pub traction_mass: f64,
    /// Its tractive effort at the driver's setting.
    pub traction: Traction,
    /// Braking car mass, kg.
    pub braking_mass: f64,
    /// Brake law of the traction car and the braking car.
    pub shoe: BrakeShoe,
    /// Impact step, s.
    pub dt: f64,
    /// Coasting step, s.
    pub coast_dt: f64,
    /// Sample interval, s.
    pub output_interval: f64,
    /// Time limit, s.
    pub max_duration: f64,
    /// The co-simulation's 3-D set-up (None: no `[cosim]` section).
    pub cosim: Option<std::sync::Arc<super::cosim::CosimSetup>>,
}

/// Most cars per train.
pub const MAX_CARS: usize = 50;

impl CrashTest {
    /// The link between two coupled vehicles: the coupler law at the
    /// mass-point spacing, with its dead band.
    pub fn coupled_link(&self) -> super::model::Link {
        super::model::Link::Coupler {
            law: self.coupler.clone(),
            rest: self.car_length,
            slack: self.coupler_slack,
        }
    }

    /// Load and compile a scenario file.
    pub fn load(path: &Path) -> Result<CrashTest> {
        let spec: CrashTestSpec = load_toml(path)?;
        Self::compile(&spec, path)
    }

    /// Compile scenario text (`path` names it and anchors relative file names).
    pub fn from_text(text: &str, path: &Path) -> Result<CrashTest> {
        let spec: CrashTestSpec = parse_toml(text, &path.display().to_string())?;
        Self::compile(&spec, path)
    }

    /// Load a scenario file with `--set KEY=VALUE` overrides applied.
    pub fn load_with_sets(path: &Path, sets: &[String]) -> Result<CrashTest> {
        let spec = Self::spec_with_sets(path, sets)?;
        Self::compile(&spec, path)
    }

    /// The parsed spec of a scenario file with `--set` overrides applied.
    pub fn spec_with_sets(path: &Path, sets: &[String]) -> Result<CrashTestSpec> {
        load_toml_with_sets(path, sets)
    }

    /// Compile a parsed spec read from `path`.
    pub fn compile(spec: &CrashTestSpec, path: &Path) -> Result<CrashTest> {
        let file = path.display().to_string();
        let ctx = Ctx::new(&file);
        let t = &spec.test;
        let impact = ctx.positive("test.impact_speed_kmh", t.impact_speed_kmh)?;
        if impact > 120.0 {
            return Err(ctx.err(
                "test.impact_speed_kmh",
                format!("the brake law holds for braking begun at up to 120 km/h, got {impact}"),
            ));
        }
        let coast_distance = ctx.positive("test.coast_distance_m", t.coast_distance_m)?;
        if coast_distance > 1e4 {
            return Err(ctx.err("test.coast_distance_m", "must not exceed 10 km"));
        }
        let gap_braking_car = ctx.positive("test.gap_to_braking_car_m", t.gap_to_braking_car_m)?;
        if gap_braking_car > 1e4 {
            return Err(ctx.err("test.gap_to_braking_car_m", "must not exceed 10 km"));
        }
        let tr = &spec.trains;
        if tr.car_masses_t.is_empty() || tr.car_masses_t.len() > MAX_CARS {
            return Err(ctx.err(
                "trains.car_masses_t",
                format!(
                    "a train needs 1 to {MAX_CARS} cars, got {}",
                    tr.car_masses_t.len()
                ),
            ));
        }
        let mut car_masses = Vec::new();
        for (i, m) in tr.car_masses_t.iter().enumerate() {
            let m = ctx.positive(&format!("trains.car_masses_t[{i}]"), *m)?;
            car_masses.push(mass_kg(&ctx, &format!("trains.car_masses_t[{i}]"), m)?);
        }
        let car_length = ctx.positive("trains.car_length_m", tr.car_length_m)?;
        let c = &spec.couplers;
        // The 3-D scenario's axial law and checks; no swing in 1-D.
        let coupler = CouplerLaw::axial_from_spec(
            &ctx,
            "couplers",
            &AxialSpecValues {
                tension_force_n: c.tension_force_n,
                tension_stroke_m: c.tension_stroke_m,
                compression_force_n: c.compression_force_n,
                compression_stroke_m: c.compression_stroke_m,
                solid_stiffness_n_per_m: c.solid_stiffness_n_per_m,
                hysteresis: c.hysteresis,
                tube_force_n: c.tube_force_n,
                tube_stroke_m: c.tube_stroke_m,
            },
        )?;
        let coupler_slack = ctx.non_negative("couplers.slack_m", c.slack_m)?;
        if coupler_slack > 0.5 * car_length {
            return Err(ctx.err("couplers.slack_m", "must be less than half the car length"));
        }
        let (front, interface) = front_ends(&ctx, &spec.front_end, path)?;
        let tc = &spec.traction_car;
        let traction_mass = mass_kg(&ctx, "traction_car.mass_t", tc.mass_t)?;
        let share = ctx.positive("traction_car.power_share", tc.power_share)?;
        if share > 1.0 {
            return Err(ctx.err("traction_car.power_share", "must not exceed 1"));
        }
        let traction = Traction {
            max_force: share
                * ctx.positive(
                    "traction_car.max_tractive_effort_n",
                    tc.max_tractive_effort_n,
                )?,
            power: share * ctx.positive("traction_car.max_power_w", tc.max_power_w)?,
        };
        let braking_mass = mass_kg(&ctx, "braking_car.mass_t", spec.braking_car.mass_t)?;
        let b = &spec.brake;
        let shoe = BrakeShoe {
            k_h: ctx.positive("brake.shoe_pressure_n", b.shoe_pressure_n)?,
            idle_s: ctx.non_negative("brake.idle_time_s", b.idle_time_s)?,
            c: ctx.non_negative("brake.speed_coefficient", b.speed_coefficient)?,
        };
        let r = &spec.run;
        let dt = ctx.positive("run.dt_s", r.dt_s)?;
        if !(1e-6..=0.01).contains(&dt) {
            return Err(ctx.err(
                "run.dt_s",
                format!("must lie between 1e-6 and 0.01 s, got {dt}"),
            ));
        }
        let coast_dt = ctx.positive("run.coast_dt_s", r.coast_dt_s)?;
        if coast_dt < dt || coast_dt > 0.01 {
            return Err(ctx.err(
                "run.coast_dt_s",
                format!("must lie between run.dt_s ({dt} s) and 0.01 s, got {coast_dt}"),
            ));
        }
        let output_interval = ctx.positive("run.output_interval_s", r.output_interval_s)?;
        if output_interval < dt {
            return Err(ctx.err(
                "run.output_interval_s",
                format!("must not be below run.dt_s ({dt} s)"),
            ));
        }
        let max_duration = ctx.positive("run.max_duration_s", r.max_duration_s)?;
        if max_duration > 3600.0 || max_duration / dt > 1e8 {
            return Err(ctx.err(
                "run.max_duration_s",
                "must not exceed 3600 s or 1e8 impact steps",
            ));
        }
        let cosim = match &spec.cosim {
            None => None,
            Some(c) => Some(std::sync::Arc::new(cosim_setup(&ctx, c, path)?)),
        };
        Ok(CrashTest {
            cosim,
            name: t.name.clone(),
            file,
            impact_speed: impact / 3.6,
            coast_distance,
            gap_braking_car,
            car_masses,
            car_length,
            coupler,
            coupler_slack,
            front,
            interface,
            fronts_latch: spec.front_end.couplers_latch,
            traction_mass,
            traction,
            braking_mass,
            shoe,
            dt,
            coast_dt,
            output_interval,
            max_duration,
        })
    }
}

/// Mass in t to kg, between 0.1 t and 10 000 t.
fn mass_kg(ctx: &Ctx, key: &str, t: f64) -> Result<f64> {
    let t = ctx.positive(key, t)?;
    if !(0.1..=1e4).contains(&t) {
        return Err(ctx.err(key, format!("must lie between 0.1 and 10000 t, got {t}")));
    }
    Ok(t * 1e3)
}

/// One front's curve and the two fronts in series as a crush law.
fn front_ends(ctx: &Ctx, f: &FrontEndSpec, path: &Path) -> Result<(PiecewiseLinear, CrushLaw)> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let nose_path = dir.join(&f.nose);
    if !nose_path.exists() {
        return Err(ctx.err(
            "front_end.nose",
            format!("nose file {} not found", nose_path.display()),
        ));
    }
    let nose_file = nose_path.display().to_string();
    let nose_ctx = Ctx::new(&nose_file);
    let nose_spec: NoseFileSpec = load_toml(&nose_path)?;
    // Physical bounds of a rail vehicle's body (widest gauges ≈ 3.8 m wide,
    // ≈ 5 m high), checked here so a wrong value is not reported against the
    // nose file it is then compared with.
    let width = ctx.positive("front_end.carbody_width_m", f.carbody_width_m)?;
    if !(1.0..=5.0).contains(&width) {
        return Err(ctx.err(
            "front_end.carbody_width_m",
            format!("a car body is 1 to 5 m wide, got {width}"),
        ));
    }
    let height = ctx.positive("front_end.carbody_height_m", f.carbody_height_m)?;
    if !(1.0..=6.0).contains(&height) {
        return Err(ctx.err(
            "front_end.carbody_height_m",
            format!("a car body is 1 to 6 m high, got {height}"),
        ));
    }
    // Only the regions' fronts and crush laws are used here; the mount's
    // length just has to hold the nose.
    let mount = Mount {
        front_from_cg: 12.5,
        cg_height: 0.5 * height,
        size: Vector3::new(25.0, width, height),
    };
    let nose = Nose::compile(&nose_ctx, &nose_spec, &mount)?;
    let front = front_end::front_curve(&nose_ctx, "region", &nose)?;
    let pair = front_end::series(&nose_ctx, "region", &front, &front)?;
    let k_unload = ctx.positive(
        "front_end.unload_stiffness_n_per_m",
        f.unload_stiffness_n_per_m,
    )?;
    let steepest = pair.max_abs_slope();
    if k_unload < steepest {
        return Err(ctx.err(
            "front_end.unload_stiffness_n_per_m",
            format!(
                "must be at least the steepest rise of the two fronts' crush curve, {steepest:.4e} N/m, got {k_unload}"
            ),
        ));
    }
    Ok((
        front,
        CrushLaw {
            curve: pair,
            k_unload,
        },
    ))
}

/// Compile the `[cosim]` section.
fn cosim_setup(ctx: &Ctx, c: &CosimSpec, path: &Path) -> Result<super::cosim::CosimSetup> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let vpath = dir.join(&c.vehicle);
    if !vpath.exists() {
        return Err(ctx.err(
            "cosim.vehicle",
            format!("vehicle file {} not found", vpath.display()),
        ));
    }
    let vehicle = crate::spec::vehicle::load_vehicle(&vpath)?;
    let h = ctx.positive("cosim.coupler_height_m", c.coupler_height_m)?;
    if h > vehicle.geometry.carbody_height_m {
        return Err(ctx.err(
            "cosim.coupler_height_m",
            "must lie below the template's car-body height",
        ));
    }
    let max_duration = ctx.positive("cosim.max_duration_s", c.max_duration_s)?;
    if max_duration > 60.0 {
        return Err(ctx.err("cosim.max_duration_s", "must not exceed 60 s"));
    }
    let contact =
        crate::contact::WheelRailModel::from_spec(&c.wheel_rail, dir, &path.display().to_string())?;
    Ok(super::cosim::CosimSetup {
        vehicle,
        vehicle_file: vpath.display().to_string(),
        contact,
        coupler_height: h,
        max_duration,
    })
}
