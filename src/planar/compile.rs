//! Compile a planar scenario into its [`Model`]: every input checked (errors
//! name file, key and reason) and converted to SI once, the step chosen by
//! the step rule.

use super::coupler::CouplerModel;
use super::friction::{stribeck_curve, CurveParts, FrictionModel, GroundFriction, TrackSurface};
use super::model::{
    CarModel, ContactModel, Model, RailModel, RunModel, DEFAULT_CONTACT_DAMPING,
    DEFAULT_CONTACT_MU, DEFAULT_CONTACT_STIFFNESS, DEFAULT_COUPLER_DAMPING, DEFAULT_IMPACT_GAP_S,
    DEFAULT_LATERAL_THRESHOLD, DEFAULT_MAX_STEP_S, DEFAULT_RAIL_DAMPING, DEFAULT_RAIL_STIFFNESS,
    DEFAULT_REG_SPEED, DEFAULT_ROLLOVER_FILTER_S, DEFAULT_SAMPLE_RATE, DEFAULT_STATS_COUPLERS,
    DEFAULT_STEP_SAFETY, DEFAULT_STOP_SPEED, MAX_CARS, MAX_SAMPLES, MAX_STEPS,
};
use super::step::step_rule;
use crate::error::Result;
use crate::spec::planar::{CarSpec, FrictionModelSpec, ScenarioSpec};
use crate::validate::{Bound, Ctx};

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
}
