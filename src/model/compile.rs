//! Compile vehicle and consist files into a `Model`: validate every value (errors
//! name file, key and reason), convert to SI, place bodies, build the elements.
//!
//! Follow one parameter: `secondary.kz_n_per_m` in a vehicle file becomes the z
//! entry of `SpringDamper::k` of the four `carN.secondary.bogieM.{left,right}`
//! elements (`add_stage` below), whose force `SpringDamper::evaluate` applies.

use crate::body::Attachment;
use crate::elements::{
    Axial, BumpAxis, BumpStop, DamperLaw, ElementKind, Elements, SpringDamper, Torsion,
};
use crate::error::{Error, Result};
use crate::model::{Body, BodyKind, Model, VehicleIndex, N_ACCUMULATORS};
use crate::spec::parse_toml;
use crate::spec::vehicle::{
    load_vehicle, resolve_vehicle, BodySpec, BumpAxisSpec, BumpStopsSpec, ConsistSpec, LinkSpec,
    PositioningSpec, RunningGear, StageSpec, VehicleFile, VehicleSpec,
};
use crate::units::G;
use crate::util::table::Extrapolation;
use crate::util::PiecewiseLinear;
use crate::validate::Ctx;
use nalgebra::{Matrix3, Vector3};
use std::path::Path;

/// Accumulates bodies and elements while vehicles are compiled.
#[derive(Debug, Default)]
pub struct ModelBuilder {
    /// Bodies so far.
    pub bodies: Vec<Body>,
    /// Elements so far.
    pub elements: Elements,
    /// Vehicles so far.
    pub vehicles: Vec<VehicleIndex>,
    /// Internal states allocated so far (after the accumulators).
    pub n_internal: usize,
    /// Element names per kind, concatenated in report order by `build`.
    names: Names,
}

impl ModelBuilder {
    /// Empty builder.
    pub fn new() -> Self {
        ModelBuilder {
            n_internal: N_ACCUMULATORS,
            ..Default::default()
        }
    }

    /// Add a body; returns its index.
    pub fn add_body(&mut self, body: Body) -> usize {
        self.bodies.push(body);
        self.bodies.len() - 1
    }

    /// Add a coupler named `name`; allocates its internal state.
    pub fn add_coupler(&mut self, name: String, mut c: crate::elements::Coupler) {
        c.z_index = self.n_internal;
        self.n_internal += 1;
        self.elements.couplers.push(c);
        self.names.couplers.push(name);
    }

    /// Add a car-end contact named `name` (no internal state).
    pub fn add_end_contact(&mut self, name: String, c: crate::elements::EndContact) {
        self.elements.end_contacts.push(c);
        self.names.end_contacts.push(name);
    }

    /// Finish: elements sorted into report order with their names.
    pub fn build(self) -> Model {
        let mut elements = self.elements;
        let mut n = self.names;
        // Elements added directly (tests, other models) get generic names.
        let pad = |mut v: Vec<String>, len: usize, kind: &str| {
            for i in v.len()..len {
                v.push(format!("{kind}[{i}]"));
            }
            v
        };
        // In report order, the one `ElementKind::ALL` gives.
        let names: Vec<String> = ElementKind::ALL
            .into_iter()
            .flat_map(|k| {
                let (v, label) = n.take(k);
                pad(v, elements.count(k), label)
            })
            .collect();
        elements.names = names;
        debug_assert_eq!(elements.names.len(), elements.len());
        Model {
            bodies: self.bodies,
            elements,
            vehicles: self.vehicles,
            gravity: Vector3::new(0.0, 0.0, -G),
            n_internal: self.n_internal,
        }
    }
}

/// Names per kind before they are concatenated in report order.
#[derive(Debug, Default)]
struct Names {
    spring_dampers: Vec<String>,
    axials: Vec<String>,
    bump_stops: Vec<String>,
    torsions: Vec<String>,
    couplers: Vec<String>,
    end_contacts: Vec<String>,
}

impl Names {
    /// The names given to elements of `kind` (taken out), and the label of the
    /// generic name of one added without a name.
    fn take(&mut self, kind: ElementKind) -> (Vec<String>, &'static str) {
        let (v, label) = match kind {
            ElementKind::SpringDamper => (&mut self.spring_dampers, "spring_damper"),
            ElementKind::Axial => (&mut self.axials, "axial"),
            ElementKind::BumpStop => (&mut self.bump_stops, "bump_stop"),
            ElementKind::Torsion => (&mut self.torsions, "torsion"),
            ElementKind::Coupler => (&mut self.couplers, "coupler"),
            ElementKind::EndContact => (&mut self.end_contacts, "end_contact"),
        };
        (std::mem::take(v), label)
    }
}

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

/// Inertia tensor from principal moments and products, checked to be symmetric
/// positive definite and to satisfy the triangle inequalities of a real body.
fn inertia(ctx: &Ctx, key: &str, s: &BodySpec) -> Result<(Matrix3<f64>, Matrix3<f64>)> {
    ctx.positive(&format!("{key}.mass_kg"), s.mass_kg)?;
    let k = format!("{key}.inertia_kg_m2");
    ctx.finite_all(&k, &s.inertia_kg_m2)?;
    ctx.finite_all(&format!("{key}.products_kg_m2"), &s.products_kg_m2)?;
    let [ixx, iyy, izz] = s.inertia_kg_m2;
    let [ixy, ixz, iyz] = s.products_kg_m2;
    let m = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
    let Some(chol) = m.cholesky() else {
        return Err(ctx.err(&k, "inertia tensor is not positive definite"));
    };
    if ixx + iyy < izz || iyy + izz < ixx || izz + ixx < iyy {
        return Err(ctx.err(
            &k,
            format!(
                "moments [{ixx}, {iyy}, {izz}] violate the triangle inequality of a rigid body"
            ),
        ));
    }
    Ok((m, chol.inverse()))
}

fn table(ctx: &Ctx, key: &str, pairs: &[[f64; 2]]) -> Result<PiecewiseLinear> {
    PiecewiseLinear::from_pairs(ctx, key, pairs, Extrapolation::Linear)
}

fn bump_axis(ctx: &Ctx, key: &str, s: &BumpAxisSpec) -> Result<BumpAxis> {
    ctx.non_negative(&format!("{key}.clearance_pos_m"), s.clearance_pos_m)?;
    ctx.non_negative(&format!("{key}.clearance_neg_m"), s.clearance_neg_m)?;
    let ck = format!("{key}.curve_m_n");
    let curve = table(ctx, &ck, &s.curve_m_n)?;
    if curve.xs()[0] != 0.0 || curve.ys()[0] != 0.0 {
        return Err(ctx.err(
            &ck,
            "the curve must start at [0, 0] (penetration beyond the clearance)",
        ));
    }
    if curve.ys().iter().any(|&f| f < 0.0) {
        return Err(ctx.err(&ck, "bump-stop forces must not be negative"));
    }
    Ok(BumpAxis {
        clearance_neg: s.clearance_neg_m,
        clearance_pos: s.clearance_pos_m,
        curve,
    })
}

/// A stage's bump stops: per local axis, and the height they act at (None:
/// the stage's own).
#[derive(Debug, Clone)]
struct StageStops {
    axes: [Option<BumpAxis>; 3],
    height: Option<f64>,
}

fn bump_stops(ctx: &Ctx, key: &str, s: &BumpStopsSpec) -> Result<Option<StageStops>> {
    let x =
        s.x.as_ref()
            .map(|a| bump_axis(ctx, &format!("{key}.x"), a))
            .transpose()?;
    let y =
        s.y.as_ref()
            .map(|a| bump_axis(ctx, &format!("{key}.y"), a))
            .transpose()?;
    let z =
        s.z.as_ref()
            .map(|a| bump_axis(ctx, &format!("{key}.z"), a))
            .transpose()?;
    let height = s
        .height_m
        .map(|h| ctx.positive(&format!("{key}.height_m"), h))
        .transpose()?;
    Ok(if x.is_none() && y.is_none() && z.is_none() {
        if height.is_some() {
            return Err(ctx.err(
                &format!("{key}.height_m"),
                "a height without any stop (give x, y or z)",
            ));
        }
        None
    } else {
        Some(StageStops {
            axes: [x, y, z],
            height,
        })
    })
}

fn attach(b: &Body, idx: usize, world: Vector3<f64>) -> Attachment {
    Attachment {
        body: Some(idx),
        point: world - b.nominal_position,
    }
}

/// Stage validation shared by primary and secondary.
fn check_stage(ctx: &Ctx, key: &str, s: &StageSpec) -> Result<()> {
    ctx.positive(&format!("{key}.half_spacing_m"), s.half_spacing_m)?;
    ctx.finite(&format!("{key}.height_m"), s.height_m)?;
    check_rates(ctx, key, s)?;
    if s.kz_n_per_m == 0.0 {
        return Err(ctx.err(
            &format!("{key}.kz_n_per_m"),
            "a suspension stage needs vertical stiffness to carry the load",
        ));
    }
    Ok(())
}

/// Stiffnesses and damping rates of a stage are non-negative.
fn check_rates(ctx: &Ctx, key: &str, s: &StageSpec) -> Result<()> {
    for (k, v) in [
        ("kx_n_per_m", s.kx_n_per_m),
        ("ky_n_per_m", s.ky_n_per_m),
        ("kz_n_per_m", s.kz_n_per_m),
        ("cx_n_s_per_m", s.cx_n_s_per_m),
        ("cy_n_s_per_m", s.cy_n_s_per_m),
        ("cz_n_s_per_m", s.cz_n_s_per_m),
    ] {
        ctx.non_negative(&format!("{key}.{k}"), v)?;
    }
    Ok(())
}

/// Spring–dampers (and bump stops) of one stage between `lower` (frame of the
/// local axes) and `upper`, at lateral ±half_spacing through the point `centre`.
/// `load_on_upper` is the static vertical force each element carries when levelled.
#[allow(clippy::too_many_arguments)]
fn add_stage(
    b: &mut ModelBuilder,
    s: &StageSpec,
    stops: &Option<StageStops>,
    lower: usize,
    upper: usize,
    centre: Vector3<f64>,
    load_on_upper: f64,
    prefix: &str,
) {
    for (side, sign) in [("left", 1.0), ("right", -1.0)] {
        let p = Vector3::new(centre.x, sign * s.half_spacing_m, s.height_m);
        let a = attach(&b.bodies[lower], lower, p);
        let bb = attach(&b.bodies[upper], upper, p);
        let preload = if s.levelled {
            Vector3::new(0.0, 0.0, load_on_upper)
        } else {
            Vector3::zeros()
        };
        b.elements.spring_dampers.push(SpringDamper {
            a,
            b: bb,
            axes: Matrix3::identity(),
            d0: Vector3::zeros(),
            k: Vector3::new(s.kx_n_per_m, s.ky_n_per_m, s.kz_n_per_m),
            c: Vector3::new(s.cx_n_s_per_m, s.cy_n_s_per_m, s.cz_n_s_per_m),
            preload,
        });
        b.names.spring_dampers.push(format!("{prefix}.{side}"));
        if let Some(stops) = stops {
            let ps = Vector3::new(p.x, p.y, stops.height.unwrap_or(p.z));
            let (a, bb) = (
                attach(&b.bodies[lower], lower, ps),
                attach(&b.bodies[upper], upper, ps),
            );
            b.elements.bump_stops.push(BumpStop {
                a,
                b: bb,
                axes: Matrix3::identity(),
                d0: Vector3::zeros(),
                stops: stops.axes.clone(),
            });
            b.names
                .bump_stops
                .push(format!("{prefix}.{side}.bump_stop"));
        }
    }
}

/// The axle-box positioning node as a suspension stage: at the primary spring's
/// points, in parallel with it, without stops and without preload (the coil
/// spring carries the static load).
fn positioning_stage(n: &PositioningSpec, primary: &StageSpec) -> StageSpec {
    StageSpec {
        half_spacing_m: primary.half_spacing_m,
        height_m: primary.height_m,
        kx_n_per_m: n.kx_n_per_m,
        ky_n_per_m: n.ky_n_per_m,
        kz_n_per_m: n.kz_n_per_m,
        cx_n_s_per_m: n.cx_n_s_per_m,
        cy_n_s_per_m: n.cy_n_s_per_m,
        cz_n_s_per_m: 0.0,
        levelled: false,
        bump_stops: Default::default(),
    }
}

/// Axial links of one kind between `lower` and `upper`, with points given relative
/// to `centre` (x, y) and absolute heights.
#[allow(clippy::too_many_arguments)]
fn add_link(
    b: &mut ModelBuilder,
    ctx: &Ctx,
    key: &str,
    l: &LinkSpec,
    lower: usize,
    upper: usize,
    centre: Vector3<f64>,
    prefix: &str,
) -> Result<()> {
    ctx.finite_all(&format!("{key}.lower_point_m"), &l.lower_point_m)?;
    ctx.finite_all(&format!("{key}.upper_point_m"), &l.upper_point_m)?;
    ctx.non_negative(&format!("{key}.k_n_per_m"), l.k_n_per_m)?;
    let law = match (&l.c_n_s_per_m, &l.force_velocity_m_s_n) {
        (Some(_), Some(_)) => {
            return Err(ctx.err(
                key,
                "give either c_n_s_per_m or force_velocity_m_s_n, not both",
            ))
        }
        (Some(c), None) => Some(DamperLaw::Linear(
            ctx.positive(&format!("{key}.c_n_s_per_m"), *c)?,
        )),
        (None, Some(t)) => {
            let tk = format!("{key}.force_velocity_m_s_n");
            let force = table(ctx, &tk, t)?;
            // The inverse table exists only for a strictly increasing characteristic.
            let inverse = PiecewiseLinear::new(
                ctx,
                &tk,
                force.ys().to_vec(),
                force.xs().to_vec(),
                Extrapolation::Linear,
            )
            .map_err(|_| ctx.err(&tk, "damper force must increase strictly with velocity"))?;
            Some(DamperLaw::Table { force, inverse })
        }
        (None, None) => None,
    };
    if law.is_none() && l.k_n_per_m == 0.0 {
        return Err(ctx.err(
            key,
            "a link needs a stiffness (k_n_per_m) or a damper (c_n_s_per_m / force_velocity_m_s_n)",
        ));
    }
    let series = l
        .series_stiffness_n_per_m
        .map(|k| ctx.positive(&format!("{key}.series_stiffness_n_per_m"), k))
        .transpose()?;
    if series.is_some() && law.is_none() {
        return Err(ctx.err(
            &format!("{key}.series_stiffness_n_per_m"),
            "series stiffness needs a damper",
        ));
    }
    let sides: &[(&str, f64)] = if l.mirror {
        &[("left", 1.0), ("right", -1.0)]
    } else {
        &[("", 1.0)]
    };
    for &(side, sign) in sides {
        let pl = Vector3::new(
            centre.x + l.lower_point_m[0],
            sign * l.lower_point_m[1],
            l.lower_point_m[2],
        );
        let pu = Vector3::new(
            centre.x + l.upper_point_m[0],
            sign * l.upper_point_m[1],
            l.upper_point_m[2],
        );
        let len = (pu - pl).norm();
        if len < 1e-3 {
            return Err(ctx.err(key, "link end points coincide (length below 1 mm)"));
        }
        let z_index = if series.is_some() {
            b.n_internal += 1;
            b.n_internal - 1
        } else {
            0
        };
        b.elements.axials.push(Axial {
            a: attach(&b.bodies[lower], lower, pl),
            b: attach(&b.bodies[upper], upper, pu),
            l0: len,
            k: l.k_n_per_m,
            preload: 0.0,
            damper: law.clone(),
            series_k: series,
            z_index,
        });
        let suffix = if side.is_empty() {
            String::new()
        } else {
            format!(".{side}")
        };
        b.names.axials.push(format!("{prefix}.{}{suffix}", l.name));
    }
    Ok(())
}

/// One bogie's running gear, checked and converted: what `add_vehicle` needs
/// of each end of the car.
struct GearParts<'a> {
    spec: &'a RunningGear,
    ctx: Ctx,
    half_wb: f64,
    r0: f64,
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
    let r0 = ctx.positive("geometry.wheel_radius_m", g.wheel_radius_m)?;
    ctx.positive("geometry.contact_half_spacing_m", g.contact_half_spacing_m)?;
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
        r0,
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
    let e0 = spec.bogies[0].geometry.contact_half_spacing_m;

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
    let mut wheelsets = [0; 4];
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
        for (i, t) in [1.0, -1.0].iter().enumerate() {
            wheelsets[2 * j + i] = b.add_body(Body {
                name: format!("{car}.ws{}", 2 * j + i + 1),
                kind: BodyKind::Wheelset,
                mass: gp.spec.wheelset.mass_kg,
                inertia: gp.i_w.0,
                inertia_inv: gp.i_w.1,
                spins: true,
                nominal_position: Vector3::new(xb + t * gp.half_wb, 0.0, gp.r0),
            });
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
        let primary_load = (w_cb / 2.0 + w_b) / 4.0;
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
        for i in 0..2 {
            let ws = wheelsets[2 * j + i];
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
                &format!("{car}.primary.ws{}", 2 * j + i + 1),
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
                    &format!("{car}.primary_positioning.ws{}", 2 * j + i + 1),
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
                    &format!("{car}.ws{}", 2 * j + i + 1),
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
        wheel_radius: r0,
        contact_half_spacing: e0,
        carbody_size: Vector3::new(len, g.carbody_width_m, g.carbody_height_m),
    });
    Ok(())
}

/// Primary stage: the bogie is body `a` (local axes), the wheelset body `b`; the
/// levelled preload pushes the wheelset down.
#[allow(clippy::too_many_arguments)]
fn add_stage_primary(
    b: &mut ModelBuilder,
    s: &StageSpec,
    stops: &Option<StageStops>,
    bogie: usize,
    ws: usize,
    centre: Vector3<f64>,
    load: f64,
    prefix: &str,
) {
    add_stage(b, s, stops, bogie, ws, centre, -load, prefix);
}
