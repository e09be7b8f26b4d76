//! Compiled planar model: every input checked and converted to SI once, here.
//! The `Model` is immutable and shared by all runs of a `--vary` study.
//!
//! Defaults chosen where the published models (ref: \[PLANAR\], docs/references.md)
//! give no value are named `DEFAULT_*` below, each with its reason.

use super::coupler::CouplerModel;
use super::friction::{stribeck_curve, CurveParts, FrictionModel, GroundFriction, TrackSurface};
use super::step::step_rule;
use crate::error::Result;
use crate::spec::planar::{CarSpec, FrictionModelSpec, ScenarioSpec};
use crate::validate::Ctx;

/// Time-step safety factor: fraction of the explicit stability limit (see [`step_rule`]).
pub const DEFAULT_STEP_SAFETY: f64 = 0.3;
/// Largest step, s; keeps slow scenarios (no stiff couplers) resolved.
pub const DEFAULT_MAX_STEP_S: f64 = 0.01;
/// Stop criterion, m/s: a car moving slower than this is at rest.
pub const DEFAULT_STOP_SPEED: f64 = 0.05;
/// The reference reports coupler statistics over the first 20 couplers.
pub const DEFAULT_STATS_COUPLERS: usize = 20;
/// Axial coupler damping ratio: a small value so draft-gear ringing dies out
/// (the reference gives stiffness only; set 0 for a pure spring).
pub const DEFAULT_COUPLER_DAMPING: f64 = 0.05;
/// Lateral rail restraint per truck on track, N/m: the order of a track panel's
/// lateral stiffness; only keeps on-track trucks on the centre line.
pub const DEFAULT_RAIL_STIFFNESS: f64 = 5.0e7;
/// Lateral offset of a truck centre beyond which it counts as off the track, m.
/// ASSUMPTION (no value in the reference): the flange has then crossed the rail
/// head: flangeway clearance of a centred wheelset, about 11 mm per side for AAR
/// wheels in 56.5 in gauge, plus the rail-head width, about 75 mm (136 RE; 72 mm
/// for 60E1), rounded to 86 mm. Beyond it the wheel has no rail under its tread.
pub const DEFAULT_LATERAL_THRESHOLD: f64 = 0.086;
/// Rail restraint damping ratio.
pub const DEFAULT_RAIL_DAMPING: f64 = 0.5;
/// Car–car penalty stiffness, N/m: the order of car-body/tank-head crush stiffness.
pub const DEFAULT_CONTACT_STIFFNESS: f64 = 5.0e7;
/// Car–car normal damping ratio (restitution ≈ 0.5).
pub const DEFAULT_CONTACT_DAMPING: f64 = 0.2;
/// Steel-on-steel sliding friction between car bodies.
pub const DEFAULT_CONTACT_MU: f64 = 0.3;
/// Contacts of one pair closer together than this form one impact, s.
pub const DEFAULT_IMPACT_GAP_S: f64 = 0.1;
/// Rollover uses lateral acceleration low-passed over this, s: a penalty-contact
/// spike of a few ms cannot tip a car; a sustained push can.
pub const DEFAULT_ROLLOVER_FILTER_S: f64 = 0.1;
/// Friction ramps to zero below this slip speed, m/s.
pub const DEFAULT_REG_SPEED: f64 = 0.01;
/// Largest consist accepted (keeps a typo from allocating gigabytes).
pub const MAX_CARS: usize = 10_000;
/// Largest number of steps a run may plan (a typo in `duration_s` would otherwise
/// run for days).
pub const MAX_STEPS: f64 = 1.0e8;
/// Largest number of recorded pose samples per run.
pub const MAX_SAMPLES: f64 = 1.0e6;
/// MCAP pose rate, Hz.
pub const DEFAULT_SAMPLE_RATE: f64 = 30.0;

/// One rigid car in the plane.
#[derive(Debug, Clone)]
pub struct CarModel {
    /// Body length, m.
    pub length_m: f64,
    /// Body width, m.
    pub width_m: f64,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Yaw inertia about the CG, kg·m².
    pub yaw_inertia_kg_m2: f64,
    /// Distance from the CG to each truck centre, m (trucks symmetric).
    pub truck_half_spacing_m: f64,
    /// CG height, m.
    pub cg_height_m: f64,
    /// Lateral contact-point spacing, m.
    pub contact_spacing_m: f64,
}

impl CarModel {
    /// Lateral acceleration at which the car tips: g·(spacing/2)/h_cg, m/s².
    pub fn rollover_limit_m_per_s2(&self) -> f64 {
        super::rollover::tipping_limit(self.cg_height_m, self.contact_spacing_m)
    }
}

/// Lateral restraint of trucks still on the rails (track centre line y = 0).
#[derive(Debug, Clone, Copy)]
pub struct RailModel {
    /// Trucks before the POD are held on the centre line (`rail.rail_guidance`);
    /// false in the reference model: friction only.
    pub guidance: bool,
    /// Stiffness per truck, N/m.
    pub stiffness_n_per_m: f64,
    /// Damping ratio against the truck's effective mass.
    pub damping_ratio: f64,
    /// A truck on the rails derails once |lateral rail force| / (its vertical load)
    /// exceeds this (∞ by default: trucks leave the rails only at the POD, as in
    /// the reference model).
    pub derail_lv_ratio: f64,
}

/// Car–car contact parameters.
#[derive(Debug, Clone, Copy)]
pub struct ContactModel {
    /// Car–car contact on at all.
    pub enabled: bool,
    /// Penalty stiffness, N/m.
    pub stiffness_n_per_m: f64,
    /// Damping ratio against the pair's reduced mass.
    pub damping_ratio: f64,
    /// Coulomb friction coefficient.
    pub mu: f64,
    /// Impact grouping gap, s.
    pub impact_gap_s: f64,
}

/// Run control, SI.
#[derive(Debug, Clone)]
pub struct RunModel {
    /// Longest simulated time, s.
    pub duration_s: f64,
    /// Time step, s: the largest; a step is shortened while a coupler's swing
    /// moment is stiffer than this step resolves (see [`super::step::StepControl`]).
    pub dt_s: f64,
    /// Fraction of the stability limit used (`run.step_safety`).
    pub step_safety: f64,
    /// Lightest car, kg (for the step-size control).
    pub lightest_car_kg: f64,
    /// Stop speed, m/s.
    pub stop_speed_m_per_s: f64,
    /// Number of couplers the statistics cover.
    pub stats_couplers: usize,
    /// SVG snapshot times, s.
    pub snapshot_times_s: Vec<f64>,
    /// MCAP sample rate, Hz.
    pub sample_rate_hz: f64,
}

/// Compiled scenario.
#[derive(Debug, Clone)]
pub struct Model {
    /// Scenario name.
    pub name: String,
    /// Cars, lead first.
    pub cars: Vec<CarModel>,
    /// Coupler design (None: cars uncoupled).
    pub coupler: Option<CouplerModel>,
    /// Initial distance between consecutive car ends (the coupler's neutral length), m.
    pub car_gap_m: f64,
    /// Axial damping coefficient of coupler i (between car i and i+1, 0-based), N·s/m.
    pub coupler_damping_n_s_per_m: Vec<f64>,
    /// Truck friction.
    pub friction: FrictionModel,
    /// Rail restraint.
    pub rail: RailModel,
    /// Car–car contact.
    pub contact: ContactModel,
    /// Per car: takes part in car–car contact (`contact.cars`).
    pub contact_cars: Vec<bool>,
    /// Per coupler: may break (`coupler.breaks`, `coupler.break_couplers`).
    pub coupler_breakable: Vec<bool>,
    /// A truck this far off the centre line counts as off the track, m.
    pub lateral_threshold_m: f64,
    /// Per car: index of its coupled set (0 for the lead set).
    pub set_of_car: Vec<usize>,
    /// Rollover filter time constant, s.
    pub rollover_filter_s: f64,
    /// Run control.
    pub run: RunModel,
    /// Initial speed, m/s.
    pub speed_m_per_s: f64,
    /// Initial yaw rate of the lead car, rad/s.
    pub lead_yaw_rate_rad_per_s: f64,
}

/// What a quantity must be, checked on the value as the user wrote it (in
/// the unit variant they chose), so errors quote their key and number.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bound {
    /// Any finite value.
    Any,
    /// Positive.
    Positive,
    /// Zero or positive.
    NonNegative,
}

impl Bound {
    /// Check `v` under `key`.
    pub fn check(self, ctx: &Ctx, key: &str, v: f64) -> Result<f64> {
        match self {
            Bound::Any => ctx.finite(key, v),
            Bound::Positive => ctx.positive(key, v),
            Bound::NonNegative => ctx.non_negative(key, v),
        }
    }
}

/// Exactly one of several unit variants of one quantity, checked against
/// `bound` as given, converted to SI.
fn pick(
    ctx: &Ctx,
    prefix: &str,
    opts: &[(&str, Option<f64>, f64)],
    bound: Bound,
) -> Result<Option<f64>> {
    let given: Vec<_> = opts.iter().filter(|o| o.1.is_some()).collect();
    match given.len() {
        0 => Ok(None),
        1 => {
            let (k, v, f) = given[0];
            let key = format!("{prefix}{k}");
            Ok(Some(bound.check(ctx, &key, v.unwrap_or(0.0))? * f))
        }
        _ => Err(ctx.err(
            &format!("{prefix}{}", given[1].0),
            format!(
                "give only one of {}",
                given.iter().map(|g| g.0).collect::<Vec<_>>().join(", ")
            ),
        )),
    }
}

/// A 1-based inclusive range `[first, last]` within 1..=`n`.
fn range(ctx: &Ctx, key: &str, r: [usize; 2], n: usize) -> Result<(usize, usize)> {
    if r[0] == 0 || r[0] > r[1] || r[1] > n {
        return Err(ctx.err(
            key,
            format!(
                "must be [first, last] with 1 <= first <= last <= {n}, got [{}, {}]",
                r[0], r[1]
            ),
        ));
    }
    Ok((r[0], r[1]))
}

fn need(ctx: &Ctx, prefix: &str, key: &str, v: Option<f64>) -> Result<f64> {
    v.ok_or_else(|| ctx.err(&format!("{prefix}{key}"), "missing value"))
}

/// Car quantities of one spec (default or override), SI, each optional.
struct CarParts {
    length: Option<f64>,
    width: Option<f64>,
    mass: Option<f64>,
    trucks: Option<f64>,
    cg: Option<f64>,
    spacing: Option<f64>,
    inertia: Option<f64>,
}

fn car_parts(ctx: &Ctx, p: &str, c: &CarSpec) -> Result<CarParts> {
    use crate::units::*;
    Ok(CarParts {
        length: pick(
            ctx,
            p,
            &[
                ("length_ft", c.length_ft, FT_M),
                ("length_m", c.length_m, 1.0),
            ],
            Bound::Positive,
        )?,
        width: pick(
            ctx,
            p,
            &[("width_ft", c.width_ft, FT_M), ("width_m", c.width_m, 1.0)],
            Bound::Positive,
        )?,
        mass: pick(
            ctx,
            p,
            &[("mass_lb", c.mass_lb, LB_KG), ("mass_kg", c.mass_kg, 1.0)],
            Bound::Positive,
        )?,
        trucks: pick(
            ctx,
            p,
            &[
                ("truck_centers_ft", c.truck_centers_ft, FT_M),
                ("truck_centers_m", c.truck_centers_m, 1.0),
            ],
            Bound::NonNegative,
        )?,
        cg: pick(
            ctx,
            p,
            &[
                ("cg_height_ft", c.cg_height_ft, FT_M),
                ("cg_height_m", c.cg_height_m, 1.0),
            ],
            Bound::Positive,
        )?,
        spacing: pick(
            ctx,
            p,
            &[
                ("contact_spacing_ft", c.contact_spacing_ft, FT_M),
                ("contact_spacing_m", c.contact_spacing_m, 1.0),
            ],
            Bound::Positive,
        )?,
        inertia: c.yaw_inertia_kg_m2,
    })
}

impl Model {
    /// Validate `spec` (read from `file`) and convert it to SI.
    pub fn compile(spec: &ScenarioSpec, file: &str) -> Result<Model> {
        use crate::units::*;
        let ctx = Ctx::new(file);
        // --- consist
        let n = spec.consist.cars;
        if n == 0 || n > MAX_CARS {
            return Err(ctx.err("consist.cars", format!("must be 1 to {MAX_CARS}, got {n}")));
        }
        if spec.consist.car.car.is_some() {
            return Err(ctx.err(
                "consist.car.car",
                "`car` belongs in [[consist.override]] only",
            ));
        }
        let base = car_parts(&ctx, "consist.car.", &spec.consist.car)?;
        let mut parts: Vec<(String, CarParts)> = (0..n)
            .map(|_| {
                (
                    "consist.car.".to_string(),
                    CarParts {
                        length: base.length,
                        width: base.width,
                        mass: base.mass,
                        trucks: base.trucks,
                        cg: base.cg,
                        spacing: base.spacing,
                        inertia: base.inertia,
                    },
                )
            })
            .collect();
        for (k, o) in spec.consist.overrides.iter().enumerate() {
            let p = format!("consist.override[{k}].");
            let idx = o
                .car
                .ok_or_else(|| ctx.err(&format!("{p}car"), "missing car number (1-based)"))?;
            if idx == 0 || idx > n {
                return Err(ctx.err(&format!("{p}car"), format!("car {idx} not in 1..={n}")));
            }
            let op = car_parts(&ctx, &p, o)?;
            let slot = &mut parts[idx - 1];
            let dst = &mut slot.1;
            // Keys named in errors follow the override that supplied the value.
            macro_rules! take {
                ($f:ident) => {
                    if op.$f.is_some() {
                        dst.$f = op.$f;
                    }
                };
            }
            take!(length);
            take!(width);
            take!(mass);
            take!(trucks);
            take!(cg);
            take!(spacing);
            take!(inertia);
            slot.0 = p;
        }
        let mut cars = Vec::with_capacity(n);
        for (p, c) in &parts {
            let length_m = ctx.positive(
                &format!("{p}length_m"),
                need(&ctx, p, "length_m", c.length)?,
            )?;
            let width_m =
                ctx.positive(&format!("{p}width_m"), need(&ctx, p, "width_m", c.width)?)?;
            let mass_kg =
                ctx.positive(&format!("{p}mass_kg"), need(&ctx, p, "mass_kg", c.mass)?)?;
            let trucks = ctx.non_negative(
                &format!("{p}truck_centers_m"),
                need(&ctx, p, "truck_centers_m", c.trucks)?,
            )?;
            if trucks > length_m {
                return Err(ctx.err(
                    &format!("{p}truck_centers_m"),
                    "truck centres lie beyond the car ends",
                ));
            }
            let cg_height_m = ctx.positive(
                &format!("{p}cg_height_m"),
                need(&ctx, p, "cg_height_m", c.cg)?,
            )?;
            let contact_spacing_m = ctx.positive(
                &format!("{p}contact_spacing_m"),
                need(&ctx, p, "contact_spacing_m", c.spacing)?,
            )?;
            // Slender body: yaw inertia of a thin rod (ref: [PLANAR], docs/references.md).
            let yaw_inertia_kg_m2 = match c.inertia {
                Some(i) => ctx.positive(&format!("{p}yaw_inertia_kg_m2"), i)?,
                None => mass_kg * length_m * length_m / 12.0,
            };
            cars.push(CarModel {
                length_m,
                width_m,
                mass_kg,
                yaw_inertia_kg_m2,
                truck_half_spacing_m: 0.5 * trucks,
                cg_height_m,
                contact_spacing_m,
            });
        }

        // --- initial
        let i = &spec.initial;
        let speed_m_per_s = pick(
            &ctx,
            "initial.",
            &[
                ("speed_mph", i.speed_mph, MPH_MS),
                ("speed_kmh", i.speed_kmh, KMH_MS),
                ("speed_m_per_s", i.speed_m_per_s, 1.0),
            ],
            Bound::NonNegative,
        )?
        .ok_or_else(|| {
            ctx.err(
                "initial.speed_mph",
                "missing initial speed (speed_mph, speed_kmh or speed_m_per_s)",
            )
        })?;
        ctx.non_negative("initial.speed_m_per_s", speed_m_per_s)?;
        let lead_yaw_rate_rad_per_s = pick(
            &ctx,
            "initial.",
            &[
                (
                    "lead_yaw_rate_deg_per_s",
                    i.lead_yaw_rate_deg_per_s,
                    std::f64::consts::PI / 180.0,
                ),
                ("lead_yaw_rate_rad_per_s", i.lead_yaw_rate_rad_per_s, 1.0),
            ],
            Bound::Any,
        )?
        .unwrap_or(0.0);

        // --- coupler
        let compiled = CouplerModel::compile(&ctx, &spec.coupler)?;
        let car_gap_m = compiled.length_m;
        let coupler = if spec.coupler.enabled == Some(false) {
            None
        } else {
            Some(compiled)
        };
        let cd = spec
            .coupler
            .damping_ratio
            .unwrap_or(DEFAULT_COUPLER_DAMPING);
        ctx.non_negative("coupler.damping_ratio", cd)?;
        let coupler_damping_n_s_per_m = match &coupler {
            Some(c) => cars
                .windows(2)
                .map(|w| {
                    let mr = w[0].mass_kg * w[1].mass_kg / (w[0].mass_kg + w[1].mass_kg);
                    2.0 * cd * (c.stiffness_n_per_m * mr).sqrt()
                })
                .collect(),
            None => vec![0.0; n.saturating_sub(1)],
        };

        // --- friction
        let f = &spec.friction;
        let mu_on = ctx.non_negative("friction.mu_on", f.mu_on)?;
        let brake_response_s = ctx.non_negative(
            "friction.brake_response_s",
            f.brake_response_s.unwrap_or(0.0),
        )?;
        let off = match f.model.unwrap_or(FrictionModelSpec::Coulomb) {
            FrictionModelSpec::Coulomb => {
                let mu = f.mu_off.ok_or_else(|| {
                    ctx.err("friction.mu_off", "missing (needed by model = \"coulomb\")")
                })?;
                GroundFriction::Coulomb {
                    mu: ctx.non_negative("friction.mu_off", mu)?,
                }
            }
            FrictionModelSpec::Stribeck => {
                let s = f.stribeck.as_ref().ok_or_else(|| {
                    ctx.err(
                        "friction.stribeck",
                        "missing table (needed by model = \"stribeck\")",
                    )
                })?;
                GroundFriction::Stribeck(stribeck_curve(
                    &ctx,
                    "friction.stribeck.",
                    CurveParts {
                        boundary: s.boundary,
                        dynamic: s.dynamic,
                        stribeck_speed_m_per_s: s.stribeck_speed_m_per_s,
                        exponent: s.exponent,
                        viscous_s_per_m: s.viscous_s_per_m,
                    },
                    s.ballast_multiplier,
                )?)
            }
        };
        let track_surface = match &f.track_surface {
            Some(t) => Some(TrackSurface {
                half_width_m: ctx
                    .positive("friction.track_surface.half_width_m", t.half_width_m)?,
                curve: stribeck_curve(
                    &ctx,
                    "friction.track_surface.",
                    CurveParts {
                        boundary: t.boundary,
                        dynamic: t.dynamic,
                        stribeck_speed_m_per_s: t.stribeck_speed_m_per_s,
                        exponent: t.exponent,
                        viscous_s_per_m: t.viscous_s_per_m,
                    },
                    None,
                )?,
            }),
            None => None,
        };
        if f.stribeck.is_some() && matches!(off, GroundFriction::Coulomb { .. }) {
            return Err(ctx.err(
                "friction.stribeck",
                "given but friction.model is not \"stribeck\"",
            ));
        }
        let reg_user = ctx.positive(
            "friction.regularisation_speed_m_per_s",
            f.regularisation_speed_m_per_s.unwrap_or(DEFAULT_REG_SPEED),
        )?;

        // --- rail, contact, rollover
        let guidance = spec.rail.rail_guidance.unwrap_or(false);
        if !guidance {
            let r = &spec.rail;
            for (key, given) in [
                (
                    "lateral_stiffness_n_per_m",
                    r.lateral_stiffness_n_per_m.is_some(),
                ),
                ("damping_ratio", r.damping_ratio.is_some()),
                ("derail_lv_ratio", r.derail_lv_ratio.is_some()),
            ] {
                if given {
                    return Err(ctx.err(
                        &format!("rail.{key}"),
                        "given but rail.rail_guidance is not true (trucks carry friction only)",
                    ));
                }
            }
        }
        let rail = RailModel {
            guidance,
            stiffness_n_per_m: ctx.non_negative(
                "rail.lateral_stiffness_n_per_m",
                spec.rail
                    .lateral_stiffness_n_per_m
                    .unwrap_or(DEFAULT_RAIL_STIFFNESS),
            )?,
            damping_ratio: ctx.non_negative(
                "rail.damping_ratio",
                spec.rail.damping_ratio.unwrap_or(DEFAULT_RAIL_DAMPING),
            )?,
            derail_lv_ratio: match spec.rail.derail_lv_ratio {
                Some(v) => ctx.positive("rail.derail_lv_ratio", v)?,
                None => f64::INFINITY,
            },
        };
        let c = &spec.contact;
        let contact_cars = match c.cars {
            Some(r) => {
                let (a, b) = range(&ctx, "contact.cars", r, n)?;
                (1..=n).map(|i| (a..=b).contains(&i)).collect()
            }
            None => vec![true; n],
        };
        let contact = ContactModel {
            enabled: c.enabled.unwrap_or(true),
            stiffness_n_per_m: ctx.positive(
                "contact.stiffness_n_per_m",
                c.stiffness_n_per_m.unwrap_or(DEFAULT_CONTACT_STIFFNESS),
            )?,
            damping_ratio: ctx.non_negative(
                "contact.damping_ratio",
                c.damping_ratio.unwrap_or(DEFAULT_CONTACT_DAMPING),
            )?,
            mu: ctx.non_negative("contact.mu", c.mu.unwrap_or(DEFAULT_CONTACT_MU))?,
            impact_gap_s: ctx.non_negative(
                "contact.impact_gap_s",
                c.impact_gap_s.unwrap_or(DEFAULT_IMPACT_GAP_S),
            )?,
        };
        let rollover_filter_s = ctx.non_negative(
            "rollover.filter_s",
            spec.rollover.filter_s.unwrap_or(DEFAULT_ROLLOVER_FILTER_S),
        )?;

        let coupler_breakable = {
            let on = spec.coupler.breaks.unwrap_or(true);
            let nc = n.saturating_sub(1);
            match spec.coupler.break_couplers {
                Some(r) if nc > 0 => {
                    let (a, b) = range(&ctx, "coupler.break_couplers", r, nc)?;
                    (1..=nc).map(|j| on && (a..=b).contains(&j)).collect()
                }
                Some(_) => {
                    return Err(ctx.err("coupler.break_couplers", "a single car has no couplers"))
                }
                None => vec![on; nc],
            }
        };
        let lateral_threshold_m = ctx.positive(
            "derailment.lateral_threshold_m",
            spec.derailment
                .lateral_threshold_m
                .unwrap_or(DEFAULT_LATERAL_THRESHOLD),
        )?;
        let set_of_car = match &spec.consist.sets {
            Some(sets) => {
                if sets.iter().sum::<usize>() != n || sets.contains(&0) {
                    return Err(ctx.err(
                        "consist.sets",
                        format!("set sizes must be positive and add up to consist.cars = {n}"),
                    ));
                }
                sets.iter()
                    .enumerate()
                    .flat_map(|(k, &m)| std::iter::repeat_n(k, m))
                    .collect()
            }
            None => vec![0; n],
        };

        // --- run
        let r = &spec.run;
        let duration_s = ctx.positive("run.duration_s", r.duration_s)?;
        let safety = ctx.positive(
            "run.step_safety",
            r.step_safety.unwrap_or(DEFAULT_STEP_SAFETY),
        )?;
        if safety > 1.0 {
            return Err(ctx.err(
                "run.step_safety",
                format!("must be at most 1 (the stability limit), got {safety}"),
            ));
        }
        let max_step =
            ctx.positive("run.max_step_s", r.max_step_s.unwrap_or(DEFAULT_MAX_STEP_S))?;
        let stop_user = ctx.positive(
            "run.stop_speed_m_per_s",
            r.stop_speed_m_per_s.unwrap_or(DEFAULT_STOP_SPEED),
        )?;
        let stats_couplers = r.stats_couplers.unwrap_or(DEFAULT_STATS_COUPLERS);
        let snapshot_times_s = match &r.snapshot_times_s {
            Some(v) => {
                ctx.finite_all("run.snapshot_times_s", v)?;
                let mut v = v.clone();
                v.sort_by(f64::total_cmp);
                v
            }
            None => (0..5).map(|k| duration_s * k as f64 / 4.0).collect(),
        };
        let sample_rate_hz = ctx.positive(
            "run.sample_rate_hz",
            r.sample_rate_hz.unwrap_or(DEFAULT_SAMPLE_RATE),
        )?;

        let dt_s = step_rule(&cars, coupler.as_ref(), &rail, &contact, safety).min(max_step);
        let mut coupler = coupler;
        if let Some(c) = coupler.as_mut() {
            c.step_horizon_s = dt_s;
        }
        if duration_s * sample_rate_hz > MAX_SAMPLES {
            return Err(ctx.err(
                "run.sample_rate_hz",
                format!(
                    "{sample_rate_hz} Hz over {duration_s} s is more than {MAX_SAMPLES:e} samples"
                ),
            ));
        }
        if duration_s / dt_s > MAX_STEPS {
            return Err(ctx.err(
                "run.duration_s",
                format!("{duration_s} s at the {dt_s:.3e} s step is more than {MAX_STEPS:e} steps"),
            ));
        }
        // Friction ramp wide enough that the explicit step stays stable on it.
        let mut friction = FrictionModel {
            mu_on,
            brake_response_s,
            off,
            track_surface,
            reg_speed_m_per_s: reg_user,
        };
        let mu_max = friction.max_mu();
        let lever = cars
            .iter()
            .map(|c| {
                // Per-wheel ground contacts sit s/2 across the car as well.
                let across = if track_surface.is_some() {
                    0.5 * c.contact_spacing_m
                } else {
                    0.0
                };
                c.mass_kg * (c.truck_half_spacing_m.powi(2) + across * across) / c.yaw_inertia_kg_m2
            })
            .fold(0.0, f64::max);
        friction.reg_speed_m_per_s = reg_user.max(mu_max * crate::units::G * dt_s * (1.0 + lever));
        let stop_speed_m_per_s = stop_user.max(2.0 * friction.reg_speed_m_per_s);

        let lightest_car_kg = cars.iter().map(|c| c.mass_kg).fold(f64::INFINITY, f64::min);
        Ok(Model {
            name: spec.name.clone().unwrap_or_else(|| file.to_string()),
            cars,
            coupler,
            car_gap_m,
            coupler_damping_n_s_per_m,
            friction,
            rail,
            contact,
            contact_cars,
            coupler_breakable,
            lateral_threshold_m,
            set_of_car,
            rollover_filter_s,
            run: RunModel {
                duration_s,
                dt_s,
                step_safety: safety,
                lightest_car_kg,
                stop_speed_m_per_s,
                stats_couplers,
                snapshot_times_s,
                sample_rate_hz,
            },
            speed_m_per_s,
            lead_yaw_rate_rad_per_s,
        })
    }

    /// Number of couplers (cars − 1, whether coupled or not).
    pub fn n_couplers(&self) -> usize {
        self.cars.len().saturating_sub(1)
    }
}
