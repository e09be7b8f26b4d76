//! Time step of the planar model: the fixed explicit step from the stiffest element
//! ([`step_rule`]), and its control while a swing stop is hard engaged
//! ([`StepControl`]).

use super::coupler::CouplerModel;
use super::model::{CarModel, ContactModel, RailModel, RunModel};
use crate::error::{Error, Result};

/// Steps in a row a shortened step must have been unnecessary before it is doubled
/// again. Every change of step shifts the energy the symplectic update conserves,
/// so the step changes in powers of two and is lengthened only slowly: a swing
/// stop that engages and releases repeatedly does not make the step chatter.
const CALM_STEPS_BEFORE_LONGER: u32 = 64;
/// Deepest step level: 2^-12 of the fixed step (the shipped cases need 2^-5 at
/// most). A swing moment that needs a shorter step has swung so far past its limit
/// that the polynomial law means nothing physical; the run stops with an error
/// instead of crawling.
const MAX_LEVEL: i32 = 12;

/// Step for a lateral stiffness `k` (N/m) by the rule of [`step_rule`]:
/// safety·2/(4·√(k/m_min)), at most the fixed step.
#[inline]
pub fn stable_step(run: &RunModel, k: f64) -> f64 {
    if k <= 0.0 {
        return run.dt_s;
    }
    explicit_step(k, run.lightest_car_kg, run.step_safety).min(run.dt_s)
}

/// safety·2/ω with ω = 4·√(k/m): the step rule's formula (see [`step_rule`]).
#[inline]
fn explicit_step(k: f64, m: f64, safety: f64) -> f64 {
    safety * 2.0 / (4.0 * (k / m).sqrt())
}

/// Step-size control of one run. The swing moment grows as the angle's 8th power,
/// so no fixed step covers every angle a coupler that cannot break may reach; the
/// step is halved only while a stop is hard engaged, and the rest of the run keeps
/// the fixed step.
#[derive(Debug, Clone, Default)]
pub struct StepControl {
    /// The step is the fixed step / 2^level.
    level: i32,
    /// Steps in a row at which a longer step would have been stable.
    calm_steps: u32,
}

impl StepControl {
    /// This step's length at time `t` (s) for the stiffest swing moment `k` (N/m,
    /// taken a step ahead by `CouplerModel::evaluate`): the fixed step halved as often
    /// as twice `k` (margin) needs, lengthened again one level per
    /// [`CALM_STEPS_BEFORE_LONGER`] calm steps. Errs past [`MAX_LEVEL`].
    pub fn next(&mut self, run: &RunModel, k: f64, t: f64) -> Result<f64> {
        let base = run.dt_s;
        let need = stable_step(run, 2.0 * k);
        let level_needed = if need >= base {
            0
        } else {
            (base / need).log2().ceil().min(f64::from(MAX_LEVEL + 1)) as i32
        };
        if level_needed > MAX_LEVEL {
            return Err(Error::Run(format!(
                "at t = {t:.3} s a coupler's swing moment needs a step below {:.1e} s: a \
                 coupler that cannot break has swung far past coupler.max_swing_deg (allow \
                 breaks with coupler.breaks / coupler.break_couplers, or enable car-car contact)",
                base * 2f64.powi(-MAX_LEVEL)
            )));
        }
        if level_needed > self.level {
            self.level = level_needed;
            self.calm_steps = 0;
        } else if level_needed < self.level {
            self.calm_steps += 1;
            if self.calm_steps >= CALM_STEPS_BEFORE_LONGER {
                self.level -= 1;
                self.calm_steps = 0;
            }
        } else {
            self.calm_steps = 0;
        }
        Ok(base * 2f64.powi(-self.level))
    }
}

/// Explicit step from the stiffest element and the lightest car.
///
/// A force at a car end acts on an effective mass m/(1 + (L/2)²·m/I) = m/4 for a
/// slender rod; two such ends on one spring, in a chain (highest chain mode twice
/// the single-pair frequency in ω²) give ω_max = 4·√(k_max/m_min). Semi-implicit
/// Euler is stable for ω·dt < 2, so dt = safety · 2/ω_max.
/// k_max covers the coupler, the contact penalty, the rail restraint and the
/// lateral stiffness of the swing moment at its break limit (dM/dα / L_c²).
pub fn step_rule(
    cars: &[CarModel],
    coupler: Option<&CouplerModel>,
    rail: &RailModel,
    contact: &ContactModel,
    safety: f64,
) -> f64 {
    let m_min = cars.iter().map(|c| c.mass_kg).fold(f64::INFINITY, f64::min);
    // Only the springs that act: no rail restraint without guidance, no penalty
    // without car–car contact.
    let k_rail = if rail.guidance {
        rail.stiffness_n_per_m
    } else {
        0.0
    };
    let k_contact = if contact.enabled {
        contact.stiffness_n_per_m
    } else {
        0.0
    };
    let mut k_max = k_contact.max(k_rail);
    if let Some(c) = coupler {
        k_max = k_max
            .max(c.stiffness_n_per_m)
            .max(c.swing_lateral_stiffness_n_per_m());
    }
    explicit_step(k_max, m_min, safety)
}
