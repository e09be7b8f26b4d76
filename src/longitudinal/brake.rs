//! Brake-shoe braking of earlier work on the crash test ([CRASH-1D],
//! docs/references.md): after an idle time with no force, the brake force is
//! `F_B = K_h·φ_h` with the converted brake-shoe pressure K_h and the
//! friction coefficient
//!
//! ```text
//! φ_h = 0.372·(17 v + 100)/(60 v + 100) + c·(120 − v′)
//! ```
//!
//! v the current speed and v′ the speed at the start of braking, both km/h.
//! The source prints c = 0.012; with it φ_h exceeds 1 below about 40 km/h (1.45
//! at standstill from 30 km/h), which no brake shoe reaches. ASSUMPTION: c =
//! 0.0012, the coefficient of the cast-iron shoe formula this one follows (φ_h
//! 0.23 at 30 km/h and 0.48 at standstill when braking from 30 km/h);
//! configurable. The formula is for braking begun at up to 120 km/h (its second
//! term turns negative above); φ_h is kept at least 0.

/// Brake-shoe law of one braking vehicle (or group acting together).
#[derive(Debug, Clone, Copy)]
pub struct BrakeShoe {
    /// Converted brake-shoe pressure K_h, N.
    pub k_h: f64,
    /// Idle time from the brake command to the first force, s.
    pub idle_s: f64,
    /// Coefficient c of the initial-speed term, 1/(km/h).
    pub c: f64,
}

/// The printed coefficient of the initial-speed term, 1/(km/h) (see the module doc).
pub const C_AS_PRINTED: f64 = 0.012;
/// The default coefficient of the initial-speed term, 1/(km/h) (ASSUMPTION, see the
/// module doc).
pub const C_DEFAULT: f64 = 0.0012;

impl BrakeShoe {
    /// The crash test's brake law ([CRASH-1D]): K_h = 650 kN, 2.5 s idle time,
    /// the initial-speed coefficient [`C_DEFAULT`].
    pub fn crash_test() -> Self {
        BrakeShoe {
            k_h: 650e3,
            idle_s: 2.5,
            c: C_DEFAULT,
        }
    }

    /// Friction coefficient φ_h at speed `v_kmh` for braking begun at `v0_kmh`.
    pub fn phi(&self, v_kmh: f64, v0_kmh: f64) -> f64 {
        let v = v_kmh.abs();
        (0.372 * (17.0 * v + 100.0) / (60.0 * v + 100.0) + self.c * (120.0 - v0_kmh)).max(0.0)
    }

    /// Brake force magnitude, N, `t` seconds after the brake command, at speed
    /// `v` (m/s), braking begun at `v0` (m/s).
    pub fn force(&self, t: f64, v: f64, v0: f64) -> f64 {
        if t < self.idle_s {
            0.0
        } else {
            self.k_h * self.phi(v * 3.6, v0 * 3.6)
        }
    }

    /// Distance, m, a lone vehicle of mass `m` (kg) runs from speed `v0` (m/s)
    /// to rest after the brake command: `v0·t_idle` plus the closed-form
    /// integral of `m·v / F_B(v)` over the speed. With u = 3.6 v (km/h),
    /// `u/φ_h(u) = (60u² + 100u)/(A u + B)`, A = 6.324 + 60β, B = 37.2 + 100β,
    /// β = c·(120 − u0); divided out, `p u + q + r/(A u + B)` with p = 60/A,
    /// q = (100 − pB)/A, r = −qB, whose integral from 0 to U is
    /// `p U²/2 + q U + (r/A) ln((A U + B)/B)`.
    pub fn stopping_distance(&self, m: f64, v0: f64) -> f64 {
        let u0 = v0 * 3.6;
        let beta = self.c * (120.0 - u0);
        let a = 0.372 * 17.0 + 60.0 * beta;
        let b = 0.372 * 100.0 + 100.0 * beta;
        let p = 60.0 / a;
        let q = (100.0 - p * b) / a;
        let r = -q * b;
        let integral = 0.5 * p * u0 * u0 + q * u0 + (r / a) * ((a * u0 + b) / b).ln();
        v0 * self.idle_s + m / (self.k_h * 3.6 * 3.6) * integral
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: φ_h by hand from the formula: braking from 30 km/h, at 30 km/h
    /// 0.372·610/1900 + 0.0012·90 = 0.227432, at rest 0.372 + 0.108 = 0.48; the
    /// printed coefficient gives 1.452 at rest (above 1, the ambiguity); the
    /// chosen one stays between 0 and 1 for every start speed up to the
    /// formula's 120 km/h.
    #[test]
    fn phi_matches_the_formula() {
        let s = BrakeShoe::crash_test();
        assert!((s.phi(30.0, 30.0) - (0.372 * 610.0 / 1900.0 + 0.108)).abs() < 1e-12);
        assert!((s.phi(30.0, 30.0) - 0.227432).abs() < 1e-6);
        assert!((s.phi(0.0, 30.0) - 0.48).abs() < 1e-12);
        let printed = BrakeShoe {
            c: C_AS_PRINTED,
            ..s
        };
        assert!((printed.phi(0.0, 30.0) - 1.452).abs() < 1e-12);
        for u0 in [5.0, 30.0, 60.0, 120.0] {
            for k in 0..=50 {
                let u = u0 * k as f64 / 50.0;
                assert!(s.phi(u, u0) < 1.0 && s.phi(u, u0) > 0.0, "{u} {u0}");
            }
        }
    }

    /// Contract: no force during the idle time, K_h·φ_h after it.
    #[test]
    fn force_waits_for_the_idle_time() {
        let s = BrakeShoe::crash_test();
        assert_eq!(s.force(2.49, 8.0, 8.0), 0.0);
        assert!((s.force(2.5, 8.0, 8.0) - 650e3 * s.phi(28.8, 28.8)).abs() < 1e-6);
    }

    /// Contract: the closed-form stopping distance equals a composite Simpson
    /// quadrature (20 000 intervals) of m·v/F_B(v) over the speed plus the idle
    /// run, to 1e-9 relative (60 t from 30 km/h).
    #[test]
    fn stopping_distance_is_the_integral_of_the_brake_law() {
        let s = BrakeShoe::crash_test();
        let (m, v0) = (60e3, 30.0 / 3.6);
        let n = 20_000;
        let h = v0 / n as f64;
        let f = |v: f64| m * v / s.force(10.0, v, v0);
        let mut sum = f(0.0) + f(v0);
        for i in 1..n {
            sum += if i % 2 == 1 { 4.0 } else { 2.0 } * f(i as f64 * h);
        }
        let numeric = v0 * 2.5 + sum * h / 3.0;
        let closed = s.stopping_distance(m, v0);
        assert!(
            (closed - numeric).abs() < 1e-9 * numeric,
            "{closed} {numeric}"
        );
    }
}
