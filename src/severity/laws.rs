//! The delay and blockage laws that predict the unknown parameters of a
//! derailment from its features, with the parameters a0…a3, b0, b1 that the
//! annealing fit calibrates.
//!
//! ref: [FRA-SEV] (docs/references.md), its estimation of the unknown parameters:
//! δ_brake = δ_block = a0 + a1·v_D + a2·w_car + a3·w_res (v_D mph, w_car and
//! w_res kip), BF = b0 + b1·w_car (kip).

pub use crate::spec::severity::Laws;

/// Names of the six parameters, in `to_array` order.
pub const NAMES: [&str; 6] = [
    "a0_s",
    "a1_s_per_mph",
    "a2_s_per_kip",
    "a3_s_per_kip",
    "b0_kip",
    "b1",
];

impl Laws {
    /// The typical fixed settings of [FRA-SEV] when nothing is fitted: a 12 s
    /// delay and a 400 kip blockage force for every derailment.
    pub const TYPICAL: Laws = Laws {
        a0_s: 12.0,
        a1_s_per_mph: 0.0,
        a2_s_per_kip: 0.0,
        a3_s_per_kip: 0.0,
        b0_kip: 400.0,
        b1: 0.0,
    };

    /// Brake and blockage delay for a derailment at `v_mph` with average car
    /// weight `w_car_kip` and residual weight `w_res_kip`, s. Clamped at 0: a
    /// negative delay has no meaning (documented choice).
    #[inline]
    pub fn delay_s(&self, v_mph: f64, w_car_kip: f64, w_res_kip: f64) -> f64 {
        (self.a0_s
            + self.a1_s_per_mph * v_mph
            + self.a2_s_per_kip * w_car_kip
            + self.a3_s_per_kip * w_res_kip)
            .max(0.0)
    }

    /// Steady blockage force for average car weight `w_car_kip`, kip (clamped at 0).
    #[inline]
    pub fn blockage_kip(&self, w_car_kip: f64) -> f64 {
        (self.b0_kip + self.b1 * w_car_kip).max(0.0)
    }

    /// As an array in [`NAMES`] order.
    pub fn to_array(&self) -> [f64; 6] {
        [
            self.a0_s,
            self.a1_s_per_mph,
            self.a2_s_per_kip,
            self.a3_s_per_kip,
            self.b0_kip,
            self.b1,
        ]
    }

    /// From an array in [`NAMES`] order.
    pub fn from_array(p: [f64; 6]) -> Self {
        Laws {
            a0_s: p[0],
            a1_s_per_mph: p[1],
            a2_s_per_kip: p[2],
            a3_s_per_kip: p[3],
            b0_kip: p[4],
            b1: p[5],
        }
    }
}
