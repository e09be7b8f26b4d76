//! The head car's front end as a shape: the nose surface built from a side-view
//! and a plan-view profile (`spec::nose`), sampled into contact points with area
//! weights and outward normals, split into crush regions by height, each with its
//! rigid-plastic absorber, and the car-body structure behind them.
//!
//! Surface: `x(y, z) = side(z) − plan(|y|)` in the car frame (x forward from the
//! car body's front end, z up from rail top). It is a graph over the car's
//! cross-section, so it is closed against the car body, cannot intersect itself
//! and every normal faces forward (n_x > 0). Samples sit on a regular grid in arc
//! length along both profiles (spacing `sample_spacing_m`), symmetric about the
//! centre line; a sample's area is the surface patch it stands for, so a flat
//! front gives Σ area = its frontal area and a sloping surface its true area.
//!
//! Crush: region r (a height band) recedes along the car's −x by its absorber
//! stroke a_r plus the structure stroke S common to all regions; the sample
//! positions move with it.

use crate::elements::PlasticCurve;
use crate::error::Result;
use crate::spec::nose::NoseFileSpec;
use crate::validate::Ctx;
use nalgebra::Vector3;

/// Upper bound on the number of samples (a guard against a tiny spacing on a
/// large nose).
const MAX_SAMPLES: usize = 20_000;

/// Most crush regions a nose may have (the interface keeps per-region sums on
/// the stack).
pub const MAX_REGIONS: usize = 8;

/// Samples per culling block (consecutive samples of one region, close together).
const BLOCK: usize = 8;

/// One contact sample of the nose surface.
#[derive(Debug, Clone, Copy)]
pub struct NoseSample {
    /// Position relative to the head car body's CG, car-body frame, undeformed, m.
    pub p: Vector3<f64>,
    /// Unit outward normal, car-body frame.
    pub n: Vector3<f64>,
    /// Surface area the sample stands for, m².
    pub area: f64,
    /// Crush region index.
    pub region: usize,
}

/// A crush region.
#[derive(Debug, Clone)]
pub struct NoseRegion {
    /// Name.
    pub name: String,
    /// Height band above rail top `[from, to)`, m.
    pub z_range: [f64; 2],
    /// Absorber (None: the region sits directly on the structure).
    pub absorber: Option<PlasticCurve>,
}

/// A run of consecutive samples of one region with a bounding sphere (car-body
/// frame, undeformed), so the interface can skip blocks far from the obstacle.
#[derive(Debug, Clone, Copy)]
pub struct SampleBlock {
    /// First sample.
    pub start: usize,
    /// One past the last sample.
    pub end: usize,
    /// Sphere centre, m.
    pub centre: Vector3<f64>,
    /// Sphere radius, m.
    pub radius: f64,
    /// Region of its samples.
    pub region: usize,
}

/// The compiled front end.
#[derive(Debug, Clone)]
pub struct Nose {
    /// Name.
    pub name: String,
    /// Contact samples of the nose surface, grouped by region (all of region 0
    /// first, …), each region in half-rows.
    pub samples: Vec<NoseSample>,
    /// Culling blocks over `samples`.
    pub blocks: Vec<SampleBlock>,
    /// Contact samples of the car body's sides and roof behind the nose (fixed
    /// to the car body, no crush of their own; `region` is the crush region at
    /// their height, whose crush front removes them once it passes).
    pub body_samples: Vec<NoseSample>,
    /// Culling blocks over `body_samples`.
    pub body_blocks: Vec<SampleBlock>,
    /// Foremost x of each region's undeformed surface, car-body frame, m.
    pub region_front: Vec<f64>,
    /// Crush regions, bottom first.
    pub regions: Vec<NoseRegion>,
    /// The car-body structure behind the absorbers.
    pub structure: PlasticCurve,
    /// Length of the driver's cab, m.
    pub cab_length: f64,
    /// Surface grid for drawing: rows (bottom to top) of points, car-body frame
    /// relative to the CG, with each row's region.
    pub mesh_rows: Vec<(usize, Vec<Vector3<f64>>)>,
    /// Sample spacing, m.
    pub spacing: f64,
}

/// A polyline parametrised by arc length: (a, b) points with unit tangents.
struct ArcPolyline {
    pts: Vec<[f64; 2]>,
    cum: Vec<f64>,
}

impl ArcPolyline {
    fn new(pts: Vec<[f64; 2]>) -> Self {
        let mut cum = vec![0.0];
        for w in pts.windows(2) {
            let l = ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt();
            cum.push(cum.last().copied().unwrap_or(0.0) + l);
        }
        ArcPolyline { pts, cum }
    }

    fn length(&self) -> f64 {
        *self.cum.last().unwrap_or(&0.0)
    }

    /// Point and unit tangent at arc length `s`.
    fn at(&self, s: f64) -> ([f64; 2], [f64; 2]) {
        let k = self
            .cum
            .partition_point(|&c| c <= s)
            .clamp(1, self.pts.len() - 1)
            - 1;
        let (p0, p1) = (self.pts[k], self.pts[k + 1]);
        let l = self.cum[k + 1] - self.cum[k];
        let f = ((s - self.cum[k]) / l).clamp(0.0, 1.0);
        let t = [(p1[0] - p0[0]) / l, (p1[1] - p0[1]) / l];
        (
            [p0[0] + f * (p1[0] - p0[0]), p0[1] + f * (p1[1] - p0[1])],
            t,
        )
    }
}

/// Where a nose is mounted and how big the car is.
#[derive(Debug, Clone, Copy)]
pub struct Mount {
    /// The car body's front end relative to its CG, along x, m.
    pub front_from_cg: f64,
    /// Car-body CG height above rail top, m.
    pub cg_height: f64,
    /// Car-body length, width, height (the envelope the nose must stay in), m.
    pub size: Vector3<f64>,
}

impl Nose {
    /// Compile a nose file already parsed into `spec` (errors name `ctx`'s file
    /// and the key) for a car described by `mount`.
    pub fn compile(ctx: &Ctx, spec: &NoseFileSpec, mount: &Mount) -> Result<Nose> {
        let s = &spec.nose;
        let half_width = 0.5 * mount.size.y;
        // Side profile: (x, z) with z strictly increasing inside the envelope.
        let key = "nose.side_profile_z_x_m";
        check_profile(ctx, key, &s.side_profile_z_x_m)?;
        for (i, p) in s.side_profile_z_x_m.iter().enumerate() {
            if p[0] < 0.0 || p[0] > mount.size.z {
                return Err(ctx.err(
                    &format!("{key}[{i}]"),
                    format!(
                        "height {} m is outside the car body's envelope (0 to {} m above rail top)",
                        p[0], mount.size.z
                    ),
                ));
            }
            if p[1] > 3.0 || p[1] < -mount.size.x {
                return Err(ctx.err(
                    &format!("{key}[{i}]"),
                    format!(
                        "x = {} m is outside the car's envelope (from the car's rear end, {} m behind its front end, to 3 m ahead of it)",
                        p[1], mount.size.x
                    ),
                ));
            }
        }
        // Plan profile: (recession, y) from the centre line outwards.
        let key = "nose.plan_profile_y_recession_m";
        check_profile(ctx, key, &s.plan_profile_y_recession_m)?;
        let plan = &s.plan_profile_y_recession_m;
        if plan[0] != [0.0, 0.0] {
            return Err(ctx.err(
                &format!("{key}[0]"),
                "the plan profile must start on the centre line with no recession: [0.0, 0.0]",
            ));
        }
        for (i, p) in plan.iter().enumerate() {
            if p[0] > half_width + 1e-9 {
                return Err(ctx.err(
                    &format!("{key}[{i}]"),
                    format!(
                        "|y| = {} m is outside the car body's half width {half_width} m",
                        p[0]
                    ),
                ));
            }
            if p[1] < 0.0 {
                return Err(ctx.err(
                    &format!("{key}[{i}]"),
                    format!("a recession must not be negative, got {}", p[1]),
                ));
            }
        }
        let spacing = ctx.positive("nose.sample_spacing_m", s.sample_spacing_m)?;
        if !(0.02..=0.5).contains(&spacing) {
            return Err(ctx.err(
                "nose.sample_spacing_m",
                format!("must lie between 0.02 and 0.5 m, got {spacing}"),
            ));
        }
        // Regions: contiguous height bands covering the side profile.
        if spec.regions.is_empty() || spec.regions.len() > MAX_REGIONS {
            return Err(ctx.err(
                "region",
                format!(
                    "the nose needs between 1 and {MAX_REGIONS} crush regions, got {}",
                    spec.regions.len()
                ),
            ));
        }
        let z_lo = s.side_profile_z_x_m[0][0];
        let z_hi = s.side_profile_z_x_m[s.side_profile_z_x_m.len() - 1][0];
        let mut regions = Vec::new();
        for (k, r) in spec.regions.iter().enumerate() {
            let key = format!("region[{k}]");
            ctx.finite_all(&format!("{key}.z_range_m"), &r.z_range_m)?;
            if r.z_range_m[1] <= r.z_range_m[0] {
                return Err(ctx.err(
                    &format!("{key}.z_range_m"),
                    "the range must go upwards: [from, to] with to > from",
                ));
            }
            if k == 0 && r.z_range_m[0] > z_lo + 1e-9 {
                return Err(ctx.err(
                    &format!("{key}.z_range_m"),
                    format!(
                        "the lowest region must start at or below the nose's bottom ({z_lo} m)"
                    ),
                ));
            }
            if k > 0 && (r.z_range_m[0] - spec.regions[k - 1].z_range_m[1]).abs() > 1e-9 {
                return Err(ctx.err(
                    &format!("{key}.z_range_m"),
                    format!(
                        "regions must follow each other without gap or overlap: starts at {} m, the one below ends at {} m",
                        r.z_range_m[0],
                        spec.regions[k - 1].z_range_m[1]
                    ),
                ));
            }
            if spec.regions[..k].iter().any(|o| o.name == r.name) {
                return Err(ctx.err(
                    &format!("{key}.name"),
                    format!("duplicate region name '{}'", r.name),
                ));
            }
            let absorber = match &r.absorber_curve_m_n {
                Some(c) => Some(PlasticCurve::from_pairs(
                    ctx,
                    &format!("{key}.absorber_curve_m_n"),
                    c,
                )?),
                None => None,
            };
            regions.push(NoseRegion {
                name: r.name.clone(),
                z_range: r.z_range_m,
                absorber,
            });
        }
        let top = spec.regions[spec.regions.len() - 1].z_range_m[1];
        if top < z_hi - 1e-9 {
            return Err(ctx.err(
                &format!("region[{}].z_range_m", spec.regions.len() - 1),
                format!("the highest region must reach the nose's top ({z_hi} m)"),
            ));
        }
        let structure =
            PlasticCurve::from_pairs(ctx, "structure.curve_m_n", &spec.structure.curve_m_n)?;
        let cab_length = ctx.positive("structure.cab_length_m", spec.structure.cab_length_m)?;
        if cab_length > mount.size.x {
            return Err(ctx.err(
                "structure.cab_length_m",
                format!(
                    "{cab_length} m is longer than the car body ({} m)",
                    mount.size.x
                ),
            ));
        }

        // Sampling on the translation surface.
        let side_arc =
            ArcPolyline::new(s.side_profile_z_x_m.iter().map(|p| [p[1], p[0]]).collect());
        let plan_arc = ArcPolyline::new(plan.iter().map(|p| [p[1], p[0]]).collect());
        let ns = (side_arc.length() / spacing).ceil().max(1.0) as usize;
        let np = (plan_arc.length() / spacing).ceil().max(1.0) as usize;
        if 2 * ns * np > MAX_SAMPLES {
            return Err(ctx.err(
                "nose.sample_spacing_m",
                format!(
                    "{spacing} m gives {} samples (at most {MAX_SAMPLES})",
                    2 * ns * np
                ),
            ));
        }
        let (hs, hp) = (side_arc.length() / ns as f64, plan_arc.length() / np as f64);
        let offset = Vector3::new(mount.front_from_cg, 0.0, -mount.cg_height);
        let surface = |sp: f64, ss: f64, sign: f64| -> (Vector3<f64>, Vector3<f64>) {
            let ([x_side, z], [dx, dz]) = side_arc.at(ss);
            let ([r, y], [dr, dy]) = plan_arc.at(sp);
            let p = Vector3::new(x_side - r, sign * y, z);
            // Tangents along the plan and side profiles; their cross product is
            // the outward normal times the area factor.
            let tp = Vector3::new(-dr, sign * dy, 0.0);
            let ts = Vector3::new(dx, 0.0, dz);
            let mut n = tp.cross(&ts);
            if sign < 0.0 {
                n = -n;
            }
            (p, n)
        };
        let region_of = |z: f64| {
            regions
                .iter()
                .position(|r| z < r.z_range[1])
                .unwrap_or(regions.len() - 1)
        };
        let mut by_region: Vec<Vec<NoseSample>> = vec![Vec::new(); regions.len()];
        for j in 0..ns {
            let ss = (j as f64 + 0.5) * hs;
            for sign in [1.0, -1.0] {
                for i in 0..np {
                    let sp = (i as f64 + 0.5) * hp;
                    let (p, n) = surface(sp, ss, sign);
                    let a = n.norm();
                    if a < 1e-6 {
                        return Err(ctx.err(
                            "nose.plan_profile_y_recession_m",
                            "the plan and side profiles are parallel somewhere (a plan segment along x meets a horizontal side segment): the surface is degenerate there",
                        ));
                    }
                    let region = region_of(p.z);
                    by_region[region].push(NoseSample {
                        p: p + offset,
                        n: n / a,
                        area: a * hs * hp,
                        region,
                    });
                }
            }
        }
        let samples: Vec<NoseSample> = by_region.into_iter().flatten().collect();
        let mut region_front = vec![f64::MIN; regions.len()];
        for p in &samples {
            region_front[p.region] = region_front[p.region].max(p.p.x);
        }
        if let Some(r) = region_front.iter().position(|&x| x == f64::MIN) {
            return Err(ctx.err(
                &format!("region[{r}].z_range_m"),
                "the region holds no part of the nose surface (narrower than the sample spacing)",
            ));
        }
        // The car body's sides and roof behind the nose.
        let length = ctx.non_negative("nose.body_contact_length_m", s.body_contact_length_m)?;
        if length > mount.size.x {
            return Err(ctx.err(
                "nose.body_contact_length_m",
                format!(
                    "{length} m is longer than the car body ({} m)",
                    mount.size.x
                ),
            ));
        }
        let hb = ctx.positive("nose.body_sample_spacing_m", s.body_sample_spacing_m)?;
        if !(0.05..=1.0).contains(&hb) {
            return Err(ctx.err(
                "nose.body_sample_spacing_m",
                format!("must lie between 0.05 and 1 m, got {hb}"),
            ));
        }
        let nx = (length / hb).round() as usize;
        let side_x = |z: f64| {
            let pts = &s.side_profile_z_x_m;
            let k = pts.partition_point(|p| p[0] <= z).clamp(1, pts.len() - 1) - 1;
            let (a, b) = (pts[k], pts[k + 1]);
            a[1] + (b[1] - a[1]) * ((z - a[0]) / (b[0] - a[0])).clamp(0.0, 1.0)
        };
        let plan_r = |y: f64| {
            let k = plan.partition_point(|p| p[0] <= y).clamp(1, plan.len() - 1) - 1;
            let (a, b) = (plan[k], plan[k + 1]);
            a[1] + (b[1] - a[1]) * ((y - a[0]) / (b[0] - a[0])).clamp(0.0, 1.0)
        };
        let hw = plan[plan.len() - 1][0];
        let mut body = Vec::new();
        let nzb = ((z_hi - z_lo) / hb).ceil().max(1.0) as usize;
        let hzb = (z_hi - z_lo) / nzb as f64;
        for sign in [1.0, -1.0] {
            for j in 0..nzb {
                let z = z_lo + (j as f64 + 0.5) * hzb;
                let x0 = side_x(z) - plan_r(hw);
                for i in 0..nx {
                    body.push(NoseSample {
                        p: Vector3::new(x0 - (i as f64 + 0.5) * hb, sign * hw, z) + offset,
                        n: Vector3::new(0.0, sign, 0.0),
                        area: hb * hzb,
                        region: region_of(z),
                    });
                }
            }
        }
        let nyb = ((2.0 * hw) / hb).ceil().max(1.0) as usize;
        let hyb = 2.0 * hw / nyb as f64;
        for j in 0..nyb {
            let y = -hw + (j as f64 + 0.5) * hyb;
            let x0 = side_x(z_hi) - plan_r(y.abs());
            for i in 0..nx {
                body.push(NoseSample {
                    p: Vector3::new(x0 - (i as f64 + 0.5) * hb, y, z_hi) + offset,
                    n: Vector3::z(),
                    area: hb * hyb,
                    region: regions.len() - 1,
                });
            }
        }
        let blocks = blocks_of(&samples);
        let body_blocks = blocks_of(&body);
        // Drawing grid: the same parametrisation on its nodes.
        let mut mesh_rows = Vec::new();
        for j in 0..=ns {
            let ss = j as f64 * hs;
            let mut row = Vec::new();
            for i in (0..=np).rev() {
                row.push(surface(i as f64 * hp, ss, -1.0).0 + offset);
            }
            for i in 1..=np {
                row.push(surface(i as f64 * hp, ss, 1.0).0 + offset);
            }
            let z = side_arc.at(ss).0[1];
            mesh_rows.push((region_of(z), row));
        }
        Ok(Nose {
            name: s.name.clone(),
            samples,
            blocks,
            body_samples: body,
            body_blocks,
            region_front,
            regions,
            structure,
            cab_length,
            mesh_rows,
            spacing,
        })
    }

    /// Foremost x of the undeformed nose relative to the car CG, m.
    pub fn front_x(&self) -> f64 {
        self.samples.iter().map(|s| s.p.x).fold(f64::MIN, f64::max)
    }

    /// Frontal (projected on the y–z plane) area of each region, m².
    pub fn frontal_areas(&self) -> Vec<f64> {
        let mut a = vec![0.0; self.regions.len()];
        for s in &self.samples {
            a[s.region] += s.area * s.n.x;
        }
        a
    }

    /// Range of sample indices of region `r`.
    pub fn region_samples(&self, r: usize) -> std::ops::Range<usize> {
        let start = self.samples.partition_point(|s| s.region < r);
        let end = self.samples.partition_point(|s| s.region <= r);
        start..end
    }

    /// Crush front of region `r` (car-body frame x, m): its foremost point
    /// pushed back by its absorber stroke and the structure stroke. Everything
    /// of the region ahead of it has been crushed into a flat front there.
    #[inline]
    pub fn crush_front(&self, r: usize, absorber: f64, structure: f64) -> f64 {
        self.region_front[r] - absorber - structure
    }

    /// A nose sample's deformed position, normal and area (car-body frame): its
    /// region's absorber pushes it back, and where the structure's crush front
    /// has passed it, it lies on that front (normal +x, its frontal area).
    #[inline]
    pub fn deformed(
        &self,
        s: &NoseSample,
        absorber: f64,
        structure: f64,
    ) -> (Vector3<f64>, Vector3<f64>, f64) {
        let x = s.p.x - absorber;
        let front = self.crush_front(s.region, absorber, structure);
        if x > front {
            (
                Vector3::new(front, s.p.y, s.p.z),
                Vector3::x(),
                s.area * s.n.x,
            )
        } else {
            (Vector3::new(x, s.p.y, s.p.z), s.n, s.area)
        }
    }

    /// True while a body sample is still there (its region's crush front has not
    /// passed it).
    #[inline]
    pub fn body_present(&self, s: &NoseSample, absorber: f64, structure: f64) -> bool {
        s.p.x < self.crush_front(s.region, absorber, structure)
    }

    /// The surface as a triangle list (car-body frame relative to the CG),
    /// deformed by the absorber strokes `absorbers[r]` and the structure stroke.
    pub fn triangles(&self, absorbers: &[f64], structure: f64) -> Vec<[f64; 3]> {
        let mut out = Vec::new();
        let shift = |r: usize, p: &Vector3<f64>| {
            let front = self.crush_front(r, absorbers[r], structure);
            [(p.x - absorbers[r]).min(front), p.y, p.z]
        };
        for w in self.mesh_rows.windows(2) {
            let ((ra, a), (rb, b)) = (&w[0], &w[1]);
            for k in 0..a.len().saturating_sub(1) {
                let (p00, p01) = (shift(*ra, &a[k]), shift(*ra, &a[k + 1]));
                let (p10, p11) = (shift(*rb, &b[k]), shift(*rb, &b[k + 1]));
                out.extend([p00, p01, p10, p01, p11, p10]);
            }
        }
        out
    }
}

/// The (least, largest) corners of the box around `samples`' positions, `None`
/// for no samples.
pub fn bounding_box(samples: &[NoseSample]) -> Option<(Vector3<f64>, Vector3<f64>)> {
    let first = samples.first()?.p;
    Some(
        samples
            .iter()
            .fold((first, first), |(lo, hi), s| (lo.inf(&s.p), hi.sup(&s.p))),
    )
}

/// Culling blocks: runs of at most `BLOCK` consecutive samples of one region.
fn blocks_of(samples: &[NoseSample]) -> Vec<SampleBlock> {
    let mut out = Vec::new();
    let mut start = 0;
    while start < samples.len() {
        let region = samples[start].region;
        let mut end = start + 1;
        while end < samples.len() && end - start < BLOCK && samples[end].region == region {
            end += 1;
        }
        let (lo, hi) = bounding_box(&samples[start..end]).expect("a block holds a sample");
        let centre = 0.5 * (lo + hi);
        let radius = samples[start..end]
            .iter()
            .map(|s| (s.p - centre).norm())
            .fold(0.0, f64::max);
        out.push(SampleBlock {
            start,
            end,
            centre,
            radius,
            region,
        });
        start = end;
    }
    out
}

/// A profile: at least two points, finite, the first coordinate strictly increasing.
fn check_profile(ctx: &Ctx, key: &str, pts: &[[f64; 2]]) -> Result<()> {
    if pts.len() < 2 {
        return Err(ctx.err(key, "a profile needs at least two points"));
    }
    for (i, p) in pts.iter().enumerate() {
        ctx.finite_all(&format!("{key}[{i}]"), p)?;
        if i > 0 && p[0] <= pts[i - 1][0] {
            return Err(ctx.err(
                &format!("{key}[{i}]"),
                format!(
                    "the first coordinate must increase strictly (the profile would fold back on itself): {} is not above {}",
                    p[0],
                    pts[i - 1][0]
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::nose::{NoseRegionSpec, NoseShapeSpec, StructureSpec};

    fn mount() -> Mount {
        Mount {
            front_from_cg: 13.0,
            cg_height: 1.7,
            size: Vector3::new(26.0, 3.4, 3.7),
        }
    }

    fn spec(side: Vec<[f64; 2]>, plan: Vec<[f64; 2]>) -> NoseFileSpec {
        NoseFileSpec {
            nose: NoseShapeSpec {
                name: "t".into(),
                description: String::new(),
                side_profile_z_x_m: side,
                plan_profile_y_recession_m: plan,
                sample_spacing_m: 0.1,
                body_contact_length_m: 6.0,
                body_sample_spacing_m: 0.25,
            },
            regions: vec![
                NoseRegionSpec {
                    name: "lower".into(),
                    z_range_m: [0.0, 1.0],
                    absorber_curve_m_n: Some(vec![[0.0, 1e6], [0.5, 1e6]]),
                },
                NoseRegionSpec {
                    name: "upper".into(),
                    z_range_m: [1.0, 3.7],
                    absorber_curve_m_n: None,
                },
            ],
            structure: StructureSpec {
                curve_m_n: vec![[0.0, 3e6], [4.0, 3e6]],
                cab_length_m: 4.0,
            },
        }
    }

    /// Contract: a flat vertical front 3.0 m wide from 0.5 to 2.5 m high has
    /// outward normals +x, total area 6 m² (= its frontal area), samples
    /// symmetric in y and grouped by region (lower below 1 m, upper above), at
    /// the car-frame x of the front end.
    #[test]
    fn flat_front_has_its_area_and_normals() {
        let n = Nose::compile(
            &Ctx::new("t"),
            &spec(vec![[0.5, 0.0], [2.5, 0.0]], vec![[0.0, 0.0], [1.5, 0.0]]),
            &mount(),
        )
        .unwrap();
        let area: f64 = n.samples.iter().map(|s| s.area).sum();
        assert!((area - 6.0).abs() < 1e-9, "{area}");
        assert!(n
            .samples
            .iter()
            .all(|s| (s.n - Vector3::x()).norm() < 1e-12));
        assert!(n.samples.iter().all(|s| (s.p.x - 13.0).abs() < 1e-12));
        let fa = n.frontal_areas();
        assert!(
            (fa[0] - 1.5).abs() < 1e-9 && (fa[1] - 4.5).abs() < 1e-9,
            "{fa:?}"
        );
        let sy: f64 = n.samples.iter().map(|s| s.p.y * s.area).sum();
        assert!(sy.abs() < 1e-12);
        for r in 0..2 {
            assert!(n.samples[n.region_samples(r)].iter().all(|s| s.region == r));
        }
    }

    /// Contract: a side profile inclined at 30° from the vertical (x falls by
    /// tan 30° per metre of height) gives normals (cos 30°, 0, sin 30°) and a
    /// surface area of frontal area / cos 30°; a plan profile at 45° gives side
    /// normals (1, ±1, 0)/√2.
    #[test]
    fn inclined_profiles_give_the_inclined_normals() {
        let t = 30f64.to_radians().tan();
        let n = Nose::compile(
            &Ctx::new("t"),
            &spec(
                vec![[0.5, 0.0], [2.5, -2.0 * t]],
                vec![[0.0, 0.0], [1.5, 0.0]],
            ),
            &mount(),
        )
        .unwrap();
        let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
        assert!(n
            .samples
            .iter()
            .all(|p| (p.n - Vector3::new(c, 0.0, s)).norm() < 1e-12));
        let area: f64 = n.samples.iter().map(|s| s.area).sum();
        assert!((area - 6.0 / c).abs() < 1e-9);
        let n = Nose::compile(
            &Ctx::new("t"),
            &spec(vec![[0.5, 0.0], [2.5, 0.0]], vec![[0.0, 0.0], [1.5, 1.5]]),
            &mount(),
        )
        .unwrap();
        let r = std::f64::consts::FRAC_1_SQRT_2;
        assert!(n
            .samples
            .iter()
            .all(|p| (p.n - Vector3::new(r, p.p.y.signum() * r, 0.0)).norm() < 1e-12));
    }

    /// Contract: shapes that are open, fold back, leave the car's envelope or
    /// have inconsistent regions are refused naming the key.
    #[test]
    fn bad_shapes_are_refused() {
        let ctx = Ctx::new("nose.toml");
        let cases: Vec<(NoseFileSpec, &str)> = vec![
            (
                spec(vec![[0.5, 0.0], [0.4, 0.0]], vec![[0.0, 0.0], [1.5, 0.0]]),
                "side_profile_z_x_m[1]",
            ),
            (
                spec(vec![[0.5, 0.0], [4.5, 0.0]], vec![[0.0, 0.0], [1.5, 0.0]]),
                "side_profile_z_x_m[1]",
            ),
            (
                spec(vec![[0.5, 0.0], [2.5, 0.0]], vec![[0.0, 0.0], [2.5, 0.0]]),
                "plan_profile_y_recession_m[1]",
            ),
            (
                spec(vec![[0.5, 0.0], [2.5, 0.0]], vec![[0.2, 0.0], [1.5, 0.0]]),
                "plan_profile_y_recession_m[0]",
            ),
            (
                spec(
                    vec![[0.5, 0.0], [2.5, 0.0]],
                    vec![[0.0, 0.0], [1.0, 0.5], [0.8, 0.6]],
                ),
                "plan_profile_y_recession_m[2]",
            ),
            (
                spec(vec![[0.5, 9.0], [2.5, 0.0]], vec![[0.0, 0.0], [1.5, 0.0]]),
                "side_profile_z_x_m[0]",
            ),
        ];
        for (s, key) in cases {
            let e = Nose::compile(&ctx, &s, &mount()).unwrap_err().to_string();
            assert!(e.contains(key) && e.contains("nose.toml"), "{key}: {e}");
        }
        let mut s = spec(vec![[0.5, 0.0], [2.5, 0.0]], vec![[0.0, 0.0], [1.5, 0.0]]);
        s.regions[1].z_range_m = [1.2, 3.7];
        let e = Nose::compile(&ctx, &s, &mount()).unwrap_err().to_string();
        assert!(e.contains("region[1].z_range_m"), "{e}");
        let mut s = spec(vec![[0.5, 0.0], [2.5, 0.0]], vec![[0.0, 0.0], [1.5, 0.0]]);
        s.regions[1].z_range_m = [1.0, 2.0];
        let e = Nose::compile(&ctx, &s, &mount()).unwrap_err().to_string();
        assert!(e.contains("region[1].z_range_m"), "{e}");
        let mut s = spec(vec![[0.5, 0.0], [2.5, 0.0]], vec![[0.0, 0.0], [1.5, 0.0]]);
        s.regions[0].absorber_curve_m_n = Some(vec![[0.0, -1.0], [1.0, 1e6]]);
        let e = Nose::compile(&ctx, &s, &mount()).unwrap_err().to_string();
        assert!(e.contains("region[0].absorber_curve_m_n"), "{e}");
    }
}
