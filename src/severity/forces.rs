//! Force laws on the residual train (all SI, positive = opposing forward motion):
//! Davis train resistance, blockage force at the POD, grade, braking.
//!
//! ref: [FRA-SEV] (docs/references.md), the forces on the residual train; the
//! classical Davis C term from \[Davis\].

use crate::units::{LBF_N, MPH_MS, TON_KG};

/// Davis coefficient A's per-ton part, lbf/ton. ref: [FRA-SEV]
pub const DAVIS_A_PER_TON_LBF: f64 = 1.3;
/// Davis coefficient A's per-axle part: 29/w lbf/ton with w tons per axle = 29 lbf per axle.
/// ref: [FRA-SEV]
pub const DAVIS_A_PER_AXLE_LBF: f64 = 29.0;
/// Davis B, lbf/(ton·mph). ref: [FRA-SEV]
pub const DAVIS_B_LBF_PER_TON_MPH: f64 = 0.045;
/// Classical Davis aerodynamic coefficient for trailing freight cars: the C term is
/// 0.0005·A_f/(w·n) lbf/(ton·mph²), i.e. 0.0005·A_f lbf/mph² per vehicle.
/// ref: \[Davis\] (docs/references.md), in place of the C = 5.2 printed in [FRA-SEV],
/// far too large for a freight car.
pub const DAVIS_CLASSICAL_DRAG: f64 = 0.0005;
/// Default frontal area of a freight car or locomotive, ft² (typical 85–120 ft²;
/// 90 ft² is a common textbook value for freight cars). Documented default.
pub const DEFAULT_FRONTAL_AREA_FT2: f64 = 90.0;

/// How the Davis C (speed-squared) coefficient is obtained.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DavisC {
    /// Classical 0.0005·A_f/(w·n) lbf/(ton·mph²) with frontal area A_f in ft² (default).
    Classical {
        /// Frontal area, ft².
        frontal_area_ft2: f64,
    },
    /// A fixed per-ton value, lbf/(ton·mph²) (e.g. the source's printed 5.2).
    PerTon(f64),
}

/// Davis resistance of one vehicle, SI: R(v) = a + b·v + c·v² in N with v in m/s.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Davis {
    /// Constant term, N.
    pub a_n: f64,
    /// Linear term, N/(m/s).
    pub b_n_per_ms: f64,
    /// Quadratic term, N/(m/s)².
    pub c_n_per_ms2: f64,
}

impl Davis {
    /// Davis resistance of one vehicle of mass `mass_kg` on `axles` axles:
    /// R = W·(1.3 + 29/w + 0.045·V + C·V²) lbf, W in short tons, w = W/axles,
    /// V in mph; converted to SI.
    pub fn for_vehicle(mass_kg: f64, axles: f64, c: DavisC) -> Self {
        let w_tons = mass_kg / TON_KG;
        let a_lbf = DAVIS_A_PER_TON_LBF * w_tons + DAVIS_A_PER_AXLE_LBF * axles;
        let b_lbf_per_mph = DAVIS_B_LBF_PER_TON_MPH * w_tons;
        let c_lbf_per_mph2 = match c {
            DavisC::Classical { frontal_area_ft2 } => DAVIS_CLASSICAL_DRAG * frontal_area_ft2,
            DavisC::PerTon(c) => c * w_tons,
        };
        Davis {
            a_n: a_lbf * LBF_N,
            b_n_per_ms: b_lbf_per_mph * LBF_N / MPH_MS,
            c_n_per_ms2: c_lbf_per_mph2 * LBF_N / (MPH_MS * MPH_MS),
        }
    }

    /// Resistance at speed `v_ms` ≥ 0, N.
    #[inline]
    pub fn force(&self, v_ms: f64) -> f64 {
        self.a_n + v_ms * (self.b_n_per_ms + self.c_n_per_ms2 * v_ms)
    }

    /// Sum of two resistances scaled by vehicle counts (`n1`·self + `n2`·other).
    pub fn combine(&self, n1: f64, other: &Davis, n2: f64) -> Davis {
        Davis {
            a_n: n1 * self.a_n + n2 * other.a_n,
            b_n_per_ms: n1 * self.b_n_per_ms + n2 * other.b_n_per_ms,
            c_n_per_ms2: n1 * self.c_n_per_ms2 + n2 * other.c_n_per_ms2,
        }
    }
}

/// Blockage force at the POD, N: zero until `delay_s`, a linear ramp over
/// `ramp_s` (a step when `ramp_s` = 0), then the steady value `steady_n`.
#[inline]
pub fn blockage_force(t_s: f64, delay_s: f64, ramp_s: f64, steady_n: f64) -> f64 {
    let tau = t_s - delay_s;
    if tau < 0.0 {
        0.0
    } else if tau >= ramp_s {
        steady_n
    } else {
        steady_n * tau / ramp_s
    }
}

/// Grade force on `mass_kg` on a grade of `grade` (rise/run, uphill positive), N.
/// Small-angle form m·g·G (the railway "20 lbf/ton per %" rule); the exact
/// sin(atan G) differs by < 1e-5 relative below 0.5 % grades.
#[inline]
pub fn grade_force(mass_kg: f64, grade: f64) -> f64 {
    mass_kg * crate::units::G * grade
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: ramp is 0 before the delay, half-way at mid-ramp, steady after;
    /// a zero ramp is a step.
    #[test]
    fn blockage_shape() {
        assert_eq!(blockage_force(4.9, 5.0, 4.0, 100.0), 0.0);
        assert_eq!(blockage_force(7.0, 5.0, 4.0, 100.0), 50.0);
        assert_eq!(blockage_force(9.0, 5.0, 4.0, 100.0), 100.0);
        assert_eq!(blockage_force(0.0, 0.0, 0.0, 100.0), 100.0);
    }
}
