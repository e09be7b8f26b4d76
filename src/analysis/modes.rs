//! Linear modes about equilibrium: M·q̈ + C·q̇ + K·q = 0 in first-order form,
//! eigenvalues by faer; each oscillatory mode gets its undamped natural frequency
//! |λ|/2π, damping ratio −Re λ/|λ| and a label naming its dominant motion.

use super::linearise::{mass_matrix, stiffness_damping, DOF_NAMES};
use crate::dynamics::forward::ExternalForces;
use crate::error::{Error, Result};
use crate::model::{BodyKind, Model};
use crate::state::State;
use faer::linalg::solvers::Solve;
use faer::Mat;
use serde::Serialize;

/// One oscillatory mode.
#[derive(Debug, Clone, Serialize)]
pub struct Mode {
    /// Undamped natural frequency, Hz.
    pub freq_hz: f64,
    /// Damping ratio (0 undamped, 1 critical).
    pub damping_ratio: f64,
    /// Dominant motion, e.g. `carbody bounce`, `carbody lower sway`, `bogie yaw`.
    pub label: String,
}

/// Modes below this frequency are rigid-body motions (rolling along, spin).
const RIGID_HZ: f64 = 0.01;

/// Label from the kinetic-energy distribution of the displacement part `u` (real
/// and imaginary parts) of an eigenvector.
fn label(model: &Model, m: &Mat<f64>, ure: &[f64], uim: &[f64]) -> String {
    let nb = model.bodies.len();
    let energy = |i: usize| m[(i, i)] * (ure[i] * ure[i] + uim[i] * uim[i]);
    // Energy per body kind and DOF, summed over bodies of that kind and vehicle.
    let multi = model.vehicles.len() > 1;
    let mut best: Option<(f64, usize)> = None;
    for b in 0..nb {
        let e: f64 = (0..6).map(|d| energy(6 * b + d)).sum();
        if best.map(|(x, _)| e > x).unwrap_or(true) {
            best = Some((e, b));
        }
    }
    let (_, b) = best.unwrap_or((0.0, 0));
    let body = &model.bodies[b];
    let kind = match body.kind {
        BodyKind::Carbody => "carbody",
        BodyKind::Bogie => "bogie",
        BodyKind::Wheelset => "wheelset",
        BodyKind::Other => "body",
    };
    // Sum the same DOF over all bodies of the dominant body's kind and vehicle, so a
    // mode of both bogies in phase is named by the shared motion.
    let car = body.name.split('.').next().unwrap_or("");
    let same: Vec<usize> = (0..nb)
        .filter(|&i| {
            model.bodies[i].kind == body.kind
                && model.bodies[i].name.starts_with(&format!("{car}."))
        })
        .collect();
    let mut dof_e = [0.0; 6];
    for &i in &same {
        for (d, e) in dof_e.iter_mut().enumerate() {
            *e += energy(6 * i + d);
        }
    }
    let total: f64 = dof_e.iter().sum::<f64>().max(1e-300);
    let d = (0..6)
        .max_by(|&a, &c| dof_e[a].partial_cmp(&dof_e[c]).unwrap())
        .unwrap_or(0);
    let motion = match (body.kind, d) {
        (_, 2) => "bounce".to_string(),
        (BodyKind::Wheelset, 4) => "spin".to_string(),
        (_, 4) => "pitch".to_string(),
        (_, 5) => "yaw".to_string(),
        (_, 0) => "longitudinal".to_string(),
        (BodyKind::Carbody, 1) | (BodyKind::Carbody, 3) => {
            // Lateral and roll couple into sway; the roll centre height relative to
            // the CG tells lower from upper sway: δy(z) = u_y − φ·z is zero at z = u_y/φ.
            let (i_y, i_r) = (6 * b + 1, 6 * b + 3);
            let roll_share = dof_e[3] / total;
            if roll_share < 0.02 {
                "lateral".to_string()
            } else {
                let num = ure[i_y] * ure[i_r] + uim[i_y] * uim[i_r];
                let den = ure[i_r] * ure[i_r] + uim[i_r] * uim[i_r];
                let z_centre = num / den.max(1e-300);
                if z_centre < 0.0 {
                    "lower sway".to_string()
                } else {
                    "upper sway".to_string()
                }
            }
        }
        (_, 1) => "lateral".to_string(),
        (_, 3) => "roll".to_string(),
        _ => DOF_NAMES[d].to_string(),
    };
    if multi {
        format!("{car} {kind} {motion}")
    } else {
        format!("{kind} {motion}")
    }
}

/// Oscillatory modes of `model` linearised about `state` (normally an equilibrium),
/// sorted by frequency. Aperiodic (overdamped) and rigid-body roots are left out.
pub fn modes<E: ExternalForces + ?Sized>(
    model: &Model,
    ext: &mut E,
    state: &State,
) -> Result<Vec<Mode>> {
    let n = 6 * model.bodies.len();
    let (k, c) = stiffness_damping(model, ext, state);
    let m = mass_matrix(model);
    let lu = m.partial_piv_lu();
    let mk = lu.solve(&k);
    let mc = lu.solve(&c);
    // State matrix of x = (σ·q, v): the similarity D·A·D⁻¹ with D = diag(σI, I) of
    // the usual [[0, I], [−M⁻¹K, −M⁻¹C]]. Same eigenvalues; σ = √max|M⁻¹K|ᵢᵢ balances
    // the blocks — unscaled, wheel–rail contact stiffness (≈1e9 N/m against ≈1 Hz
    // car-body modes) left faer's QR iteration cycling for minutes on some rolling
    // states (HST car at 300 km/h), and each solve took seconds instead of ms.
    let sigma = (0..n)
        .map(|i| mk[(i, i)].abs())
        .fold(1.0f64, f64::max)
        .sqrt();
    let a = Mat::<f64>::from_fn(2 * n, 2 * n, |i, j| {
        if i < n {
            if j == i + n {
                sigma
            } else {
                0.0
            }
        } else if j < n {
            -mk[(i - n, j)] / sigma
        } else {
            -mc[(i - n, j - n)]
        }
    });
    let evd = a
        .eigen()
        .map_err(|e| Error::Run(format!("eigenvalue solver failed: {e:?}")))?;
    let s = evd.S();
    let u = evd.U();
    let mut out = Vec::new();
    for i in 0..2 * n {
        let l = s[i];
        if l.im <= 1e-9 {
            continue;
        }
        let w = (l.re * l.re + l.im * l.im).sqrt();
        let f = w / (2.0 * std::f64::consts::PI);
        if f < RIGID_HZ {
            continue;
        }
        let ure: Vec<f64> = (0..n).map(|r| u[(r, i)].re).collect();
        let uim: Vec<f64> = (0..n).map(|r| u[(r, i)].im).collect();
        out.push(Mode {
            freq_hz: f,
            damping_ratio: -l.re / w,
            label: label(model, &m, &ure, &uim),
        });
    }
    out.sort_by(|a, b| a.freq_hz.partial_cmp(&b.freq_hz).unwrap());
    Ok(out)
}
