//! Physical constants and unit conversions shared by every model.
//!
//! - **Gravity**: one value, [`G`] = 9.81 m/s², for every model's weight, normal
//!   loads, grade forces and rollover limit (the value rail-vehicle codes commonly
//!   take; the shipped results are computed with it).
//! - **US customary units** are exact by definition (NIST SP 811, appendix B):
//!   the pound is 0.453 592 37 kg, and the pound-force is the weight of one pound
//!   under *standard* gravity [`STANDARD_GRAVITY`] = 9.806 65 m/s², which enters
//!   only that definition. Input files in these units (the freight severity and
//!   planar pile-up models) are converted once, when they are compiled; everything
//!   inside the code is SI.

/// Gravitational acceleration of every model, m/s².
pub const G: f64 = 9.81;
/// Standard gravity g_n, m/s²: the definition of the pound-force (and of the
/// kilogram-force), not the gravity of a model.
pub const STANDARD_GRAVITY: f64 = 9.806_65;

/// One pound (mass), kg.
pub const LB_KG: f64 = 0.453_592_37;
/// One pound-force, N (= 1 lb × g_n).
pub const LBF_N: f64 = LB_KG * STANDARD_GRAVITY;
/// One kip (1000 lbf), N.
pub const KIP_N: f64 = 1000.0 * LBF_N;
/// A weight of one kip expressed as mass, kg.
pub const KIP_KG: f64 = 1000.0 * LB_KG;
/// One million pounds, kg.
pub const MLB_KG: f64 = 1.0e6 * LB_KG;
/// One short ton (2000 lb), kg.
pub const TON_KG: f64 = 2000.0 * LB_KG;
/// One foot, m.
pub const FT_M: f64 = 0.3048;
/// One mile per hour, m/s.
pub const MPH_MS: f64 = 0.447_04;
/// One kilometre per hour, m/s.
pub const KMH_MS: f64 = 1.0 / 3.6;
/// One lbf/ft (a stiffness), N/m.
pub const LBF_PER_FT_N_PER_M: f64 = LBF_N / FT_M;
/// One lbf·ft (a moment), N·m.
pub const LBF_FT_N_M: f64 = LBF_N * FT_M;

/// mph → m/s.
pub fn mph_to_ms(v_mph: f64) -> f64 {
    v_mph * MPH_MS
}

/// m/s → mph.
pub fn ms_to_mph(v_ms: f64) -> f64 {
    v_ms / MPH_MS
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: the derived factors equal the NIST SP 811 values to the digits
    /// printed there (lbf 4.448 222 N, lbf/ft 14.593 90 N/m, lbf·ft 1.355 818 N·m,
    /// kip 4 448.222 N), and the literal pound-force of the planar model's old
    /// table (4.448 221 615 260 5) is the same double.
    #[test]
    fn conversions_match_the_published_factors() {
        assert_eq!(LBF_N, 4.448_221_615_260_5);
        assert!((LBF_PER_FT_N_PER_M - 14.593_90).abs() < 5e-6);
        assert!((LBF_FT_N_M - 1.355_818).abs() < 5e-7);
        assert!((KIP_N - 4_448.222).abs() < 5e-4);
        assert!((mph_to_ms(60.0) - 26.8224).abs() < 1e-12);
        assert!((ms_to_mph(mph_to_ms(37.0)) - 37.0).abs() < 1e-12);
    }
}
