//! Quasi-static wheelset on track: given lateral shift and yaw, solve the wheelset
//! height and roll so that each wheel carries a vertical load; and the equivalent
//! conicity from the rolling-radius difference.
//!
//! Conventions of this query (as in `derail contact`): lateral shift Y positive
//! toward the RIGHT rail (track y = −Y), yaw ψ positive moves the right wheel
//! rearward (track-frame yaw −ψ, the wheelset heading into the right rail).
//!
//! Equivalent conicity: harmonic linearisation of the rolling-radius difference
//! Δr(Y) = r_right − r_left over a lateral oscillation Y = Ŷ sin θ:
//! λ = 1/(π Ŷ) ∫₀^{2π} Δr(Ŷ sin θ)/2 · sin θ dθ (exact λ for a cone of slope λ).
//! This is one of the linearisations admitted by UIC 519; it is the default here.

use super::geometry::{min_gap, PoseFrame};
use super::track::Side;
use super::wheelset::{Patch, WheelRailModel, WheelsetContact, WheelsetKinematics};
use crate::error::{Error, Result};
use nalgebra::{UnitQuaternion, Vector3};

/// Inputs of one quasi-static solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuasiStaticInput {
    /// Lateral shift toward the right rail, m.
    pub lateral: f64,
    /// Yaw, positive moving the right wheel rearward, rad.
    pub yaw: f64,
    /// Vertical load each wheel must carry, N.
    pub load: f64,
    /// Forward speed, m/s (0: no creep forces).
    pub speed: f64,
    /// Spin about the axle, rad/s.
    pub spin: f64,
}

/// A solved equilibrium.
#[derive(Debug, Clone, Copy)]
pub struct Equilibrium {
    /// Wheelset centre height, m.
    pub z: f64,
    /// Roll (about track x, positive raises the left wheel), rad.
    pub roll: f64,
    /// The contact state at the solution.
    pub contact: WheelsetContact,
    /// The kinematics at the solution.
    pub kinematics: WheelsetKinematics,
}

impl QuasiStaticInput {
    /// Kinematics for a height and roll.
    pub fn kinematics(&self, z: f64, roll: f64) -> WheelsetKinematics {
        let q = UnitQuaternion::from_euler_angles(roll, 0.0, -self.yaw);
        let axle = q * Vector3::y();
        WheelsetKinematics {
            position: Vector3::new(0.0, -self.lateral, z),
            orientation: q,
            velocity: Vector3::new(self.speed, 0.0, 0.0),
            angular_velocity: axle * self.spin,
            track_x: 0.0,
        }
    }
}

/// Root of a decreasing function (f > 0 below the root, < 0 above): bracket by
/// expanding steps from `x0`, then Illinois regula falsi to `xtol`.
fn decreasing_root(
    mut f: impl FnMut(f64) -> f64,
    x0: f64,
    step0: f64,
    xtol: f64,
    what: &str,
) -> Result<f64> {
    let (mut lo, mut hi) = (x0, x0);
    let f0 = f(x0);
    if !f0.is_finite() {
        return Err(Error::Run(format!(
            "quasi-static: non-finite residual ({what})"
        )));
    }
    let (mut flo, mut fhi) = (f0, f0);
    let mut step = step0;
    let mut n = 0;
    while flo < 0.0 {
        hi = lo;
        fhi = flo;
        lo -= step;
        step *= 2.0;
        flo = f(lo);
        n += 1;
        if n > 50 {
            return Err(Error::Run(format!("quasi-static: no bracket ({what})")));
        }
    }
    while fhi > 0.0 {
        lo = hi;
        flo = fhi;
        hi += step;
        step *= 2.0;
        fhi = f(hi);
        n += 1;
        if n > 100 {
            return Err(Error::Run(format!("quasi-static: no bracket ({what})")));
        }
    }
    let mut last = 0i32;
    for _ in 0..200 {
        if hi - lo < xtol {
            break;
        }
        let mut x = if flo > fhi {
            lo + flo * (hi - lo) / (flo - fhi)
        } else {
            0.5 * (lo + hi)
        };
        if !(x > lo && x < hi) {
            x = 0.5 * (lo + hi);
        }
        let fx = f(x);
        if fx == 0.0 {
            return Ok(x);
        }
        if fx > 0.0 {
            lo = x;
            flo = fx;
            if last == 1 {
                fhi *= 0.5;
            }
            last = 1;
        } else {
            hi = x;
            fhi = fx;
            if last == -1 {
                flo *= 0.5;
            }
            last = -1;
        }
    }
    Ok(if flo.abs() < fhi.abs() { lo } else { hi })
}

/// Solve height and roll so that each wheel carries `inp.load` vertically.
///
/// Nested 1-D root searches, each on a monotonic function and therefore robust
/// through the tread-to-flange jumps of real profiles: for a given roll the height
/// makes the two loads sum to 2Q (the sum rises as the wheelset is lowered); the
/// roll makes them equal (raising the left side unloads the left wheel). Residuals
/// use P^(2/3), nearly linear in height for Hertz contact.
pub fn solve(model: &WheelRailModel, inp: &QuasiStaticInput) -> Result<Equilibrium> {
    let g = &model.geometry;
    let d = g.taping_half;
    let (mut z, mut roll) = (g.r0, 0.0);
    // Geometric seed: close both gaps.
    for _ in 0..6 {
        let k = inp.kinematics(z, roll);
        let f = PoseFrame::new(k.position, &k.orientation.to_rotation_matrix().into_inner());
        let (gl, gr) = (min_gap(g, Side::Left, &f), min_gap(g, Side::Right, &f));
        if !(gl.is_finite() && gr.is_finite()) {
            return Err(Error::Run(format!(
                "quasi-static: a wheel is off the rail at lateral {:.2} mm",
                inp.lateral * 1e3
            )));
        }
        z -= 0.5 * (gl + gr);
        roll += (gr - gl) / (2.0 * d);
    }
    let mut out = WheelsetContact::default();
    let w23 = inp.load.powf(2.0 / 3.0);
    let p23 = |p: f64| p.max(0.0).powf(2.0 / 3.0);
    let z_of_roll = |r: f64, z0: f64, out: &mut WheelsetContact| -> Result<f64> {
        decreasing_root(
            |zz| {
                model.evaluate(&inp.kinematics(zz, r), out);
                p23(out.wheels[0].force.z + out.wheels[1].force.z) - p23(2.0 * inp.load)
            },
            z0,
            2e-5,
            1e-12,
            "height",
        )
    };
    let mut z_last = z;
    let roll_sol = decreasing_root(
        |r| {
            let Ok(zz) = z_of_roll(r, z_last, &mut out) else {
                return f64::NAN;
            };
            z_last = zz;
            model.evaluate(&inp.kinematics(zz, r), &mut out);
            (p23(out.wheels[0].force.z) - p23(out.wheels[1].force.z)) / w23
        },
        roll,
        2e-5,
        1e-12,
        "roll",
    )?;
    roll = roll_sol;
    z = z_of_roll(roll, z_last, &mut out)?;
    model.evaluate(&inp.kinematics(z, roll), &mut out);
    let (pl, pr) = (out.wheels[0].force.z, out.wheels[1].force.z);
    if (pl - inp.load).abs() > 1e-4 * inp.load || (pr - inp.load).abs() > 1e-4 * inp.load {
        return Err(Error::Run(format!(
            "quasi-static equilibrium did not converge at lateral {:.3} mm (loads {pl:.1}, {pr:.1} N)",
            inp.lateral * 1e3
        )));
    }
    Ok(Equilibrium {
        z,
        roll,
        contact: out,
        kinematics: inp.kinematics(z, roll),
    })
}

/// The patch carrying the largest normal force of a wheel, if any.
pub fn main_patch(p: &[Patch]) -> Option<&Patch> {
    p.iter()
        .max_by(|a, b| a.normal_force.total_cmp(&b.normal_force))
}

/// Rolling-radius difference r_right − r_left (main patches) at lateral shift `y`.
pub fn rolling_radius_difference(model: &WheelRailModel, y: f64, load: f64) -> Result<f64> {
    let e = solve(
        model,
        &QuasiStaticInput {
            lateral: y,
            yaw: 0.0,
            load,
            speed: 0.0,
            spin: 0.0,
        },
    )?;
    let rl = main_patch(e.contact.wheels[0].patches()).map(|p| p.geom.rolling_radius);
    let rr = main_patch(e.contact.wheels[1].patches()).map(|p| p.geom.rolling_radius);
    match (rl, rr) {
        (Some(l), Some(r)) => Ok(r - l),
        _ => Err(Error::Run(format!(
            "no rail contact at lateral {:.2} mm",
            y * 1e3
        ))),
    }
}

/// Equivalent conicity for oscillation amplitude `amp` (m) by harmonic linearisation.
pub fn equivalent_conicity(model: &WheelRailModel, amp: f64, load: f64) -> Result<f64> {
    const N: usize = 41;
    let ys: Vec<f64> = (0..N)
        .map(|i| -amp + 2.0 * amp * i as f64 / (N - 1) as f64)
        .collect();
    let mut dr = Vec::with_capacity(N);
    for &y in &ys {
        dr.push(rolling_radius_difference(model, y, load)?);
    }
    let interp = |y: f64| {
        let t = ((y + amp) / (2.0 * amp) * (N - 1) as f64).clamp(0.0, (N - 1) as f64 - 1e-12);
        let i = t as usize;
        dr[i] + (t - i as f64) * (dr[i + 1] - dr[i])
    };
    let m = 720;
    let mut sum = 0.0;
    for k in 0..m {
        let th = 2.0 * std::f64::consts::PI * (k as f64 + 0.5) / m as f64;
        sum += interp(amp * th.sin()) / 2.0 * th.sin();
    }
    Ok(sum * (2.0 * std::f64::consts::PI / m as f64) / (std::f64::consts::PI * amp))
}

/// Solve the rolling wheelset: as [`solve`] (height and roll so each wheel
/// carries `inp.load` vertically, with the normal **and** tangential forces),
/// with the spin about the axle free: the contact forces' moment about the
/// axle balances the drive torque `traction·r0` (0: a free wheelset, no net
/// creep torque). `inp.speed` must be positive; `inp.spin` is the start value
/// (0: rolling, V/r0).
pub fn solve_rolling(
    model: &WheelRailModel,
    inp: &QuasiStaticInput,
    traction: f64,
) -> Result<Equilibrium> {
    if !(inp.speed > 0.0) {
        return Err(Error::Run(
            "quasi-static rolling: the speed must be positive".into(),
        ));
    }
    let r0 = model.geometry.r0;
    let w0 = if inp.spin > 0.0 {
        inp.spin
    } else {
        inp.speed / r0
    };
    // Torque of the contact forces about the axle plus the drive torque: it
    // falls as the spin grows (a faster-spinning wheel is pushed back).
    let residual = |w: f64| -> f64 {
        let q = QuasiStaticInput { spin: w, ..*inp };
        match solve(model, &q) {
            Ok(e) => {
                let axle = e.kinematics.orientation * Vector3::y();
                e.contact.moment.dot(&axle) + traction * r0
            }
            Err(_) => f64::NAN,
        }
    };
    let w = decreasing_root(residual, w0, 1e-5 * w0, 1e-11 * w0, "spin")?;
    solve(model, &QuasiStaticInput { spin: w, ..*inp })
}

/// Set-up estimates that run a quasi-static solution (here, not in
/// `wheelset`, so the kernel does not depend on the solver).
impl WheelRailModel {
    /// Hertz normal stiffness dN/dδ (N/m) of the main patch of a centred wheelset
    /// whose wheels each carry `load_n` (N) — for step-size and coupling estimates
    /// made once at set-up (it runs a quasi-static solution). Falls back to a
    /// sphere of radius r0 on a plane if the solution fails.
    pub fn hertz_stiffness_estimate(&self, load_n: f64) -> f64 {
        let inp = QuasiStaticInput {
            lateral: 0.0,
            yaw: 0.0,
            load: load_n,
            speed: 0.0,
            spin: 0.0,
        };
        if let Ok(e) = solve(self, &inp) {
            if let Some(p) = main_patch(e.contact.wheels[0].patches()) {
                return self
                    .hertz
                    .from_force(p.geom.curv_a, p.geom.curv_b, load_n)
                    .stiffness;
            }
        }
        let c = 0.5 / self.geometry.r0;
        self.hertz.from_force(c, c, load_n).stiffness
    }
}
