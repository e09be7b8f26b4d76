//! Track and wheelset set-up compiled from the files' [`WheelRailSpec`]
//! (`spec::wheel_rail`) into its SI form ([`TrackGeometry`]) — wheel radius
//! and rail height tables placed in the track frame.
//!
//! Defaults (ref: [WR-STD], the standard track and wheelset set-up, with
//! \[EN13715\] and \[Iwnicki1998\]; docs/references.md): gauge 1435 mm measured 14 mm
//! below the rail top, rails inclined 1:40 toward the track centre (a rotation of
//! the rail profile, not an edit of it), flange-back distance 1360 mm, taping line
//! 70 mm from the flange back, r0 = 460 mm (S1002), G = 82 GPa, ν = 0.28, μ = 0.3.
//! Rails are rigid; left and right use the same wheel and rail profiles, mirrored.
//!
//! Side-local lateral coordinate: ℓ = σ·y with σ = +1 for the left and −1 for the
//! right side, so ℓ grows from the track centre toward each field side.

use super::loader::load_profile;
use super::profile::{builtin, Profile, ProfileKind};
use super::sampled::{graph_run, Sampled};
use super::scan_table::ScanTable;
use crate::error::{Error, Result};
use crate::spec::wheel_rail::WheelRailSpec;
use crate::validate::Ctx;
use std::path::Path;

/// Side of the wheelset/track.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// y > 0.
    Left = 0,
    /// y < 0.
    Right = 1,
}

impl Side {
    /// σ = +1 left, −1 right.
    #[inline]
    pub fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
}

/// Compiled track geometry, SI. Tables are shared by both sides (mirrored).
#[derive(Debug, Clone)]
pub struct TrackGeometry {
    /// Wheel radius r(s) (m) over the profile lateral coordinate s (m, from the
    /// taping line, positive toward the field side), with dr/ds, d²r/ds².
    pub wheel: Sampled,
    /// The contact search's scan nodes (see [`super::scan_table::SCAN_STEP_FLAT`]) in
    /// structure-of-arrays form.
    pub wheel_scan: ScanTable,
    /// Rail top height z(ℓ) in the track frame (m) over side-local lateral ℓ (m).
    pub rail: Sampled,
    /// Nominal rolling radius r0, m.
    pub r0: f64,
    /// Largest wheel radius (flange tip), m.
    pub r_max: f64,
    /// Lateral distance of each taping line from the wheelset centre, m.
    pub taping_half: f64,
    /// Height of the ground plane in the track frame (negative), m.
    pub z_ground: f64,
    /// Largest flange contact angle of the wheel profile (between taping line and
    /// flange tip), rad.
    pub max_flange_angle: f64,
    /// ℓ of the gauge point (for checks), m.
    pub gauge_point: f64,
}

/// Resolve a profile reference: `builtin:NAME` or a path relative to `base`.
pub fn resolve_profile(
    reference: &str,
    base: &Path,
    kind: ProfileKind,
    file: &str,
    key: &str,
) -> Result<Profile> {
    if let Some(name) = reference.strip_prefix("builtin:") {
        let p = builtin(name).ok_or_else(|| {
            Error::input(
                file,
                key,
                format!("unknown built-in profile `{name}` (have S1002, 60E1)"),
            )
        })?;
        if p.kind != kind {
            return Err(Error::input(
                file,
                key,
                format!(
                    "`{reference}` is a {:?} profile, a {kind:?} profile is needed here",
                    p.kind
                ),
            ));
        }
        return Ok(p);
    }
    load_profile(&base.join(reference), kind)
}

/// Wheel table step and rail table step, m (fine; the search strides over them).
pub const WHEEL_STEP: f64 = 1e-4;
/// Rail table step, m.
pub const RAIL_STEP: f64 = 5e-5;

impl TrackGeometry {
    /// Compile the geometry from a spec and the two profiles. `file` names the spec
    /// in errors.
    pub fn new(
        spec: &WheelRailSpec,
        wheel: &Profile,
        rail: &Profile,
        file: &str,
    ) -> Result<TrackGeometry> {
        let ctx = Ctx::new(file);
        let t = &spec.track;
        let w = &spec.wheel;
        let gauge = ctx.positive("track.gauge_mm", t.gauge_mm)? * 1e-3;
        let depth = ctx.positive("track.gauge_depth_mm", t.gauge_depth_mm)? * 1e-3;
        let incl = ctx.non_negative("track.rail_inclination_one_in", t.rail_inclination_one_in)?;
        let r0 = ctx.positive("wheel.nominal_radius_mm", w.nominal_radius_mm)? * 1e-3;
        let fb = ctx.positive("wheel.flange_back_mm", w.flange_back_mm)? * 1e-3;
        let tl = ctx.non_negative(
            "wheel.taping_line_from_flange_back_mm",
            w.taping_line_from_flange_back_mm,
        )? * 1e-3;
        let gd = ctx.positive("track.ground_depth_mm", t.ground_depth_mm)? * 1e-3;

        // Wheel: the graph run around the taping line, trimmed where the flange back
        // turns vertical (slope > 10, 84°) — that part never meets the running rail.
        let anchor = nearest(&wheel.points, 0.0);
        let run = graph_run(&wheel.points, anchor, 10.0);
        if run.len() < 4 || run[0][0] > -1.0 || run[run.len() - 1][0] < 1.0 {
            return Err(Error::input(
                &wheel.source,
                "-",
                format!(
                    "wheel profile `{}` has no usable tread around the taping line (lateral 0), as {file}'s wheel.wheel_profile",
                    wheel.name
                ),
            ));
        }
        let xs: Vec<f64> = run.iter().map(|p| p[0] * 1e-3).collect();
        let ys: Vec<f64> = run.iter().map(|p| r0 - p[1] * 1e-3).collect();
        let wheel_t = Sampled::from_spline(&xs, &ys, WHEEL_STEP);
        let r_max = wheel_t.nodes.iter().map(|n| n[0]).fold(f64::MIN, f64::max);
        let i_tip = wheel_t
            .nodes
            .iter()
            .enumerate()
            .max_by(|a, b| a.1[0].total_cmp(&b.1[0]))
            .map(|x| x.0)
            .unwrap_or(0);
        let i_tape =
            (((0.0 - wheel_t.u0) / WHEEL_STEP).round() as usize).min(wheel_t.nodes.len() - 1);
        let max_flange_angle = wheel_t.nodes[i_tip.min(i_tape)..=i_tape.max(i_tip)]
            .iter()
            .map(|n| (-n[1]).atan())
            .fold(0.0, f64::max);

        // Rail: rotate by the inclination (head tilts toward the centre, i.e. toward
        // −ℓ), keep the upper graph around the top, put the top at z = 0 and the gauge
        // point (depth below the top, on the gauge side) at ℓ = gauge/2.
        let beta = if incl > 0.0 { (1.0 / incl).atan() } else { 0.0 };
        let (sb, cb) = beta.sin_cos();
        let rot: Vec<[f64; 2]> = rail
            .points
            .iter()
            .map(|p| [p[0] * cb - p[1] * sb, p[0] * sb + p[1] * cb])
            .collect();
        let top = rot
            .iter()
            .enumerate()
            .max_by(|a, b| a.1[1].total_cmp(&b.1[1]))
            .map(|x| x.0)
            .unwrap_or(0);
        let run = graph_run(&rot, top, 60.0);
        if run.len() < 4 {
            return Err(Error::input(
                &rail.source,
                "-",
                format!(
                    "rail profile `{}` has no usable rail head, as {file}'s track.rail_profile",
                    rail.name
                ),
            ));
        }
        let ztop = run.iter().map(|p| p[1]).fold(f64::MIN, f64::max);
        let itop = run.iter().position(|p| p[1] == ztop).unwrap_or(0);
        let zg = ztop - depth * 1e3;
        let mut lg = None;
        for i in (0..itop).rev() {
            let (p, q) = (run[i], run[i + 1]);
            if p[1] <= zg && q[1] >= zg {
                let f = (zg - p[1]) / (q[1] - p[1]);
                lg = Some(p[0] + f * (q[0] - p[0]));
                break;
            }
        }
        let lg = lg.ok_or_else(|| {
            Error::input(
                &rail.source,
                "-",
                format!(
                    "rail profile `{}` does not reach {} mm below its top on the gauge side ({file}'s track.gauge_depth_mm)",
                    rail.name, t.gauge_depth_mm
                ),
            )
        })?;
        let shift = gauge / 2.0 - lg * 1e-3;
        let xs: Vec<f64> = run.iter().map(|p| p[0] * 1e-3 + shift).collect();
        let ys: Vec<f64> = run.iter().map(|p| (p[1] - ztop) * 1e-3).collect();
        let rail_t = Sampled::from_spline(&xs, &ys, RAIL_STEP);

        let wheel_scan = ScanTable::for_wheel(&wheel_t);
        Ok(TrackGeometry {
            wheel_scan,
            wheel: wheel_t,
            rail: rail_t,
            r0,
            r_max,
            taping_half: fb / 2.0 + tl,
            z_ground: -gd,
            max_flange_angle,
            gauge_point: gauge / 2.0,
        })
    }
}

fn nearest(points: &[[f64; 2]], lateral: f64) -> usize {
    points
        .iter()
        .enumerate()
        .min_by(|a, b| {
            (a.1[0] - lateral)
                .abs()
                .total_cmp(&(b.1[0] - lateral).abs())
        })
        .map(|x| x.0)
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: with default set-up the rail top is at z = 0, the rail surface
    /// passes 14 mm below the top at ℓ = 717.5 mm (gauge point), and S1002's maximum
    /// flange angle is the 70° flank (section E, slope 2.747477419).
    #[test]
    fn default_geometry() {
        let spec = WheelRailSpec::default();
        let g = TrackGeometry::new(
            &spec,
            &builtin("S1002").unwrap(),
            &builtin("60E1").unwrap(),
            "test",
        )
        .unwrap();
        let top = g.rail.nodes.iter().map(|n| n[0]).fold(f64::MIN, f64::max);
        assert!(top.abs() < 1e-7, "top {top}");
        let z = g.rail.value(0.7175).unwrap();
        assert!((z + 0.014).abs() < 2e-5, "gauge point height {z}");
        let want = 2.747477419f64.atan();
        assert!(
            (g.max_flange_angle - want).abs() < 2e-3,
            "{} vs {want}",
            g.max_flange_angle
        );
        assert!((g.taping_half - 0.75).abs() < 1e-12);
        assert!((g.r_max - 0.488).abs() < 1e-6);
    }
}
