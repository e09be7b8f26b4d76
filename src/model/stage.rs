//! Force elements of the running gear from their spec: bump stops, suspension
//! stages, positioning nodes and axial links, each checked (errors name file,
//! key and reason) and converted to SI.
//!
//! Follow one parameter: `secondary.kz_n_per_m` becomes the z entry of
//! `SpringDamper::k` of the four `carN.secondary.bogieM.{left,right}` elements
//! (`add_stage` below), whose force `SpringDamper::evaluate` applies.

use super::builder::ModelBuilder;
use crate::body::Attachment;
use crate::elements::{Axial, BumpAxis, BumpStop, DamperLaw, SpringDamper};
use crate::error::Result;
use crate::model::Body;
use crate::spec::vehicle::{
    BodySpec, BumpAxisSpec, BumpStopsSpec, LinkSpec, PositioningSpec, StageSpec,
};
use crate::util::table::Extrapolation;
use crate::util::PiecewiseLinear;
use crate::validate::Ctx;
use nalgebra::{Matrix3, Vector3};

/// Inertia tensor from principal moments and products, checked to be symmetric
/// positive definite and to satisfy the triangle inequalities of a real body.
pub(super) fn inertia(ctx: &Ctx, key: &str, s: &BodySpec) -> Result<(Matrix3<f64>, Matrix3<f64>)> {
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

pub(super) fn table(ctx: &Ctx, key: &str, pairs: &[[f64; 2]]) -> Result<PiecewiseLinear> {
    PiecewiseLinear::from_pairs(ctx, key, pairs, Extrapolation::Linear)
}

pub(super) fn bump_axis(ctx: &Ctx, key: &str, s: &BumpAxisSpec) -> Result<BumpAxis> {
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
pub(super) struct StageStops {
    axes: [Option<BumpAxis>; 3],
    height: Option<f64>,
}

pub(super) fn bump_stops(ctx: &Ctx, key: &str, s: &BumpStopsSpec) -> Result<Option<StageStops>> {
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

pub(super) fn attach(b: &Body, idx: usize, world: Vector3<f64>) -> Attachment {
    Attachment {
        body: Some(idx),
        point: world - b.nominal_position,
    }
}

/// Stage validation shared by primary and secondary.
pub(super) fn check_stage(ctx: &Ctx, key: &str, s: &StageSpec) -> Result<()> {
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
pub(super) fn check_rates(ctx: &Ctx, key: &str, s: &StageSpec) -> Result<()> {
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
pub(super) fn add_stage(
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
pub(super) fn positioning_stage(n: &PositioningSpec, primary: &StageSpec) -> StageSpec {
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
pub(super) fn add_link(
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

/// Primary stage: the bogie is body `a` (local axes), the wheelset body `b`; the
/// levelled preload pushes the wheelset down.
#[allow(clippy::too_many_arguments)]
pub(super) fn add_stage_primary(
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
