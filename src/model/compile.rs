//! Compile vehicle and consist files into a `Model`: place the cars of a train,
//! check each car against its running gear, place bodies and build the
//! elements (the stages and links themselves in [`super::stage`]).

pub use super::builder::ModelBuilder;
use super::stage::{
    add_link, add_stage, add_stage_primary, bump_stops, check_rates, check_stage, inertia,
    positioning_stage, StageStops,
};
use crate::body::Attachment;
use crate::elements::Torsion;
use crate::error::{Error, Result};
use crate::model::{Body, BodyKind, Model, VehicleIndex};
use crate::spec::parse_toml;
use crate::spec::vehicle::{
    load_vehicle, resolve_vehicle, ConsistSpec, RunningGear, StageSpec, VehicleFile, VehicleSpec,
};
use crate::units::G;
use crate::validate::Ctx;
use nalgebra::{Matrix3, Vector3};
use std::path::Path;

/// Front and rear car-body end of one placed car, x in the track frame, m.
#[derive(Debug, Clone, Copy)]
pub struct CarEnds {
    /// Front end.
    pub front_x: f64,
    /// Rear end.
    pub rear_x: f64,
}

/// Load a vehicle file or a consist file (a file with a `[train]` table).
pub fn load_model(path: &Path) -> Result<Model> {
    let mut builder = ModelBuilder::new();
    add_train(&mut builder, path)?;
    Ok(builder.build())
}

/// Largest gap between the ends of neighbouring cars of a consist, m.
pub const MAX_CAR_GAP_M: f64 = 10.0;

/// Add the cars of a vehicle or consist file to `builder`, front first: a lone
/// vehicle centred at x = 0; a consist with the first car's front end at x = 0
/// and each next car `gap_m` behind the one ahead.
/// Returns where each car's ends are.
pub fn add_train(builder: &mut ModelBuilder, path: &Path) -> Result<Vec<CarEnds>> {
    let file = path.display().to_string();
    let text = crate::util::input_files::read_text(path)
        .map_err(|e| Error::input(&file, "-", format!("cannot read file: {e}")))?;
    let value: toml::Value = parse_toml(&text, &file)?;
    let mut ends = Vec::new();
    if value.get("train").is_some() {
        let consist: ConsistSpec = parse_toml(&text, &file)?;
        let ctx = Ctx::new(&file);
        if consist.cars.is_empty() {
            return Err(ctx.err("cars", "a train needs at least one car"));
        }
        ctx.non_negative("gap_m", consist.gap_m)?;
        // Coupled car ends are centimetres to a metre or two apart.
        if consist.gap_m > MAX_CAR_GAP_M {
            return Err(ctx.err(
                "gap_m",
                format!(
                    "coupled cars are at most {MAX_CAR_GAP_M} m apart, got {}",
                    consist.gap_m
                ),
            ));
        }
        let dir = path.parent().unwrap_or(Path::new("."));
        let mut x_front = 0.0; // front end of the next car
        for (i, car) in consist.cars.iter().enumerate() {
            if consist.cars[..i].iter().any(|c| c.name == car.name) {
                return Err(ctx.err(
                    &format!("cars[{i}].name"),
                    format!("duplicate car name `{}`", car.name),
                ));
            }
            let vpath = dir.join(&car.vehicle);
            if !vpath.exists() {
                return Err(ctx.err(
                    &format!("cars[{i}].vehicle"),
                    format!("vehicle file {} not found", vpath.display()),
                ));
            }
            let spec = load_vehicle(&vpath)?;
            let len = spec.geometry.carbody_length_m;
            add_vehicle(
                builder,
                &spec,
                &Ctx::new(vpath.display().to_string()),
                &car.name,
                x_front - 0.5 * len,
            )?;
            ends.push(CarEnds {
                front_x: x_front,
                rear_x: x_front - len,
            });
            x_front -= len + consist.gap_m;
        }
    } else {
        let spec = resolve_vehicle(parse_toml::<VehicleFile>(&text, &file)?, path)?;
        let len = spec.geometry.carbody_length_m;
        add_vehicle(builder, &spec, &Ctx::new(&file), "car1", 0.0)?;
        ends.push(CarEnds {
            front_x: 0.5 * len,
            rear_x: -0.5 * len,
        });
    }
    Ok(ends)
}

/// Most wheelsets one bogie may carry.
pub const MAX_AXLES: usize = 4;

/// One bogie's running gear, checked and converted: what `add_vehicle` needs
/// of each end of the car.
struct GearParts<'a> {
    spec: &'a RunningGear,
    ctx: Ctx,
    half_wb: f64,
    axles: usize,
    r0: f64,
    e0: f64,
    h_b: f64,
    i_b: (Matrix3<f64>, Matrix3<f64>),
    i_w: (Matrix3<f64>, Matrix3<f64>),
    positioning: Option<StageSpec>,
    primary_stops: Option<StageStops>,
    secondary_stops: Option<StageStops>,
}

/// Check one bogie's running gear against the car it sits under; errors name
/// the file the gear was given in (vehicle file or template).
fn gear_parts<'a>(
    car_ctx: &Ctx,
    gear: &'a RunningGear,
    half_spacing: f64,
    len: f64,
    h_cb: f64,
) -> Result<GearParts<'a>> {
    let ctx = Ctx::new(&gear.file);
    // Link names label their elements (and what the step rule and logs
    // report): each must be unique within its list.
    for (list, links) in [
        ("primary_links", &gear.primary_links),
        ("secondary_links", &gear.secondary_links),
    ] {
        for (n, l) in links.iter().enumerate() {
            if let Some(k) = links[..n].iter().position(|o| o.name == l.name) {
                return Err(ctx.err(
                    &format!("{list}[{n}].name"),
                    format!("duplicate link name `{}` (also {list}[{k}])", l.name),
                ));
            }
        }
    }
    let g = &gear.geometry;
    let half_wb = ctx.positive("geometry.half_wheelbase_m", g.half_wheelbase_m)?;
    let axles = g.axles;
    if !(2..=MAX_AXLES).contains(&axles) {
        return Err(ctx.err(
            "geometry.axles",
            format!("{axles} wheelsets per bogie: give 2 to {MAX_AXLES} (a bogie's wheelsets are spread evenly over its wheelbase)"),
        ));
    }
    let r0 = ctx.positive("geometry.wheel_radius_m", g.wheel_radius_m)?;
    let e0 = ctx.positive("geometry.contact_half_spacing_m", g.contact_half_spacing_m)?;
    let h_b = ctx.positive("geometry.bogie_cg_height_m", g.bogie_cg_height_m)?;
    // A check between the car and its running gear: inline, the key it always
    // had; from a template, the vehicle file's key with the template's key and
    // file in the message.
    let cross = |inline_key: &str, car_key: &str, gear_key: &str, msg: String| {
        if gear.file == car_ctx.file {
            car_ctx.err(inline_key, msg)
        } else {
            car_ctx.err(
                car_key,
                format!("{msg} (bogie template {}, {gear_key})", gear.file),
            )
        }
    };
    if half_wb >= half_spacing {
        return Err(cross(
            "geometry.half_wheelbase_m",
            "geometry.half_bogie_spacing_m",
            "geometry.half_wheelbase_m",
            format!("half wheelbase {half_wb} m must be below half the bogie spacing {half_spacing} m (the bogies would overlap)"),
        ));
    }
    if half_spacing + half_wb > 0.5 * len + 2.0 * half_wb {
        return Err(cross(
            "geometry.carbody_length_m",
            "geometry.carbody_length_m",
            "geometry.half_wheelbase_m",
            format!(
                "car body of {len} m is too short for wheelsets at ±{} m",
                half_spacing + half_wb
            ),
        ));
    }
    if h_cb <= h_b {
        return Err(cross(
            "geometry.carbody_cg_height_m",
            "geometry.carbody_cg_height_m",
            "geometry.bogie_cg_height_m",
            "car-body CG must lie above the bogie CG".to_string(),
        ));
    }
    let i_b = inertia(&ctx, "bogie", &gear.bogie)?;
    let i_w = inertia(&ctx, "wheelset", &gear.wheelset)?;
    check_stage(&ctx, "primary", &gear.primary)?;
    check_stage(&ctx, "secondary", &gear.secondary)?;
    let positioning = gear
        .primary_positioning
        .as_ref()
        .map(|n| positioning_stage(n, &gear.primary));
    if let Some(node) = &positioning {
        check_rates(&ctx, "primary_positioning", node)?;
    }
    if gear.secondary.height_m <= gear.primary.height_m {
        return Err(ctx.err(
            "secondary.height_m",
            "secondary suspension must sit above the primary",
        ));
    }
    let primary_stops = bump_stops(&ctx, "primary.bump_stops", &gear.primary.bump_stops)?;
    let secondary_stops = bump_stops(&ctx, "secondary.bump_stops", &gear.secondary.bump_stops)?;
    Ok(GearParts {
        spec: gear,
        ctx,
        half_wb,
        axles,
        r0,
        e0,
        h_b,
        i_b,
        i_w,
        positioning,
        primary_stops,
        secondary_stops,
    })
}

/// Compile one vehicle into `b`, its car-body centre at x = `x_centre`.
pub fn add_vehicle(
    b: &mut ModelBuilder,
    spec: &VehicleSpec,
    ctx: &Ctx,
    car: &str,
    x_centre: f64,
) -> Result<()> {
    let g = &spec.geometry;
    let half_spacing = ctx.positive("geometry.half_bogie_spacing_m", g.half_bogie_spacing_m)?;
    let h_cb = ctx.positive("geometry.carbody_cg_height_m", g.carbody_cg_height_m)?;
    let len = ctx.positive("geometry.carbody_length_m", g.carbody_length_m)?;
    ctx.positive("geometry.carbody_width_m", g.carbody_width_m)?;
    ctx.positive("geometry.carbody_height_m", g.carbody_height_m)?;
    let (i_cb, i_cb_inv) = inertia(ctx, "carbody", &spec.carbody)?;
    let gears = [
        gear_parts(ctx, &spec.bogies[0], half_spacing, len, h_cb)?,
        gear_parts(ctx, &spec.bogies[1], half_spacing, len, h_cb)?,
    ];
    // One nominal wheel radius and contact spacing per vehicle (resolved specs
    // give both bogies the same).
    let r0 = gears[0].r0;
    let e0 = gears[0].e0;

    let cb = b.add_body(Body {
        name: format!("{car}.carbody"),
        kind: BodyKind::Carbody,
        mass: spec.carbody.mass_kg,
        inertia: i_cb,
        inertia_inv: i_cb_inv,
        spins: false,
        nominal_position: Vector3::new(x_centre, 0.0, h_cb),
    });
    let mut bogies = [0; 2];
    // Wheelset k (0-based, front first) of bogie j is ws{first[j] + i + 1}.
    let first = [0, gears[0].axles];
    let mut wheelsets = Vec::with_capacity(gears[0].axles + gears[1].axles);
    for (j, (s, gp)) in [1.0, -1.0].iter().zip(&gears).enumerate() {
        let xb = x_centre + s * half_spacing;
        bogies[j] = b.add_body(Body {
            name: format!("{car}.bogie{}", j + 1),
            kind: BodyKind::Bogie,
            mass: gp.spec.bogie.mass_kg,
            inertia: gp.i_b.0,
            inertia_inv: gp.i_b.1,
            spins: false,
            nominal_position: Vector3::new(xb, 0.0, gp.h_b),
        });
        for i in 0..gp.axles {
            // From +half wheelbase (front) to −half wheelbase, evenly.
            let t = 1.0 - 2.0 * i as f64 / (gp.axles - 1) as f64;
            wheelsets.push(b.add_body(Body {
                name: format!("{car}.ws{}", first[j] + i + 1),
                kind: BodyKind::Wheelset,
                mass: gp.spec.wheelset.mass_kg,
                inertia: gp.i_w.0,
                inertia_inv: gp.i_w.1,
                spins: true,
                nominal_position: Vector3::new(xb + t * gp.half_wb, 0.0, gp.r0),
            }));
        }
    }

    // Static load path (used when a stage is levelled): the bogies sit
    // symmetrically about the car-body CG, so each carries half its weight.
    let w_cb = spec.carbody.mass_kg * G;
    let secondary_load = w_cb / 4.0;

    for (j, gp) in gears.iter().enumerate() {
        let gear = gp.spec;
        let ctx = &gp.ctx;
        let w_b = gear.bogie.mass_kg * G;
        // Half the car body and the frame, over two axle boxes per wheelset.
        let primary_load = (w_cb / 2.0 + w_b) / (2 * gp.axles) as f64;
        let bogie = bogies[j];
        let cbody = b.bodies[bogie].nominal_position;
        add_stage(
            b,
            &gear.secondary,
            &gp.secondary_stops,
            bogie,
            cb,
            cbody,
            secondary_load,
            &format!("{car}.secondary.bogie{}", j + 1),
        );
        for i in 0..gp.axles {
            let n_ws = first[j] + i + 1;
            let ws = wheelsets[n_ws - 1];
            let c = b.bodies[ws].nominal_position;
            // The wheelset is the upper body of nothing: the primary spring pushes it down.
            add_stage_primary(
                b,
                &gear.primary,
                &gp.primary_stops,
                bogie,
                ws,
                c,
                primary_load,
                &format!("{car}.primary.ws{n_ws}"),
            );
            if let Some(node) = &gp.positioning {
                add_stage(
                    b,
                    node,
                    &None,
                    bogie,
                    ws,
                    c,
                    0.0,
                    &format!("{car}.primary_positioning.ws{n_ws}"),
                );
            }
            for (n, l) in gear.primary_links.iter().enumerate() {
                add_link(
                    b,
                    ctx,
                    &format!("primary_links[{n}]"),
                    l,
                    ws,
                    bogie,
                    Vector3::new(c.x, 0.0, 0.0),
                    &format!("{car}.ws{n_ws}"),
                )?;
            }
        }
        for (n, l) in gear.secondary_links.iter().enumerate() {
            add_link(
                b,
                ctx,
                &format!("secondary_links[{n}]"),
                l,
                bogie,
                cb,
                Vector3::new(cbody.x, 0.0, 0.0),
                &format!("{car}.bogie{}", j + 1),
            )?;
        }
        let zero = Attachment {
            body: Some(bogie),
            point: Vector3::zeros(),
        };
        let top = Attachment {
            body: Some(cb),
            point: Vector3::zeros(),
        };
        // One torsion block per secondary rotational spring: the anti-roll bar
        // about x (roll), the bogie's yaw stiffness about z.
        for (t, key, axis) in [
            (&gear.anti_roll_bar, "anti_roll_bar", Vector3::x()),
            (&gear.bogie_yaw, "bogie_yaw", Vector3::z()),
        ] {
            if let Some(t) = t {
                let k = ctx.non_negative(&format!("{key}.k_n_m_per_rad"), t.k_n_m_per_rad)?;
                let c = ctx.non_negative(&format!("{key}.c_n_m_s_per_rad"), t.c_n_m_s_per_rad)?;
                b.elements.torsions.push(Torsion {
                    a: zero,
                    b: top,
                    axes: Matrix3::identity(),
                    k: axis * k,
                    c: axis * c,
                });
                b.names.torsions.push(format!("{car}.bogie{}.{key}", j + 1));
            }
        }
    }
    b.vehicles.push(VehicleIndex {
        name: car.to_string(),
        carbody: cb,
        bogies,
        wheelsets,
        axles: [gears[0].axles, gears[1].axles],
        wheel_radius: r0,
        contact_half_spacing: e0,
        carbody_size: Vector3::new(len, g.carbody_width_m, g.carbody_height_m),
    });
    Ok(())
}
