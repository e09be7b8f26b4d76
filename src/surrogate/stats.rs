//! The F distribution's upper tail, for the partial F test of the stepwise
//! term selection: ln Γ by Lanczos' series, the regularized incomplete beta
//! function by its continued fraction (Numerical Recipes, 3rd ed., §6.1 `gammln`
//! and §6.4 `betacf`/`betai`).

/// ln Γ(x) for x > 0 (Lanczos, g = 671/128, 14 coefficients; relative error
/// below 1e-14). NaN for x ≤ 0 or NaN.
// The published coefficients, verbatim (more digits than an f64 holds).
#[allow(clippy::excessive_precision)]
pub fn ln_gamma(x: f64) -> f64 {
    const COF: [f64; 14] = [
        57.156_235_665_862_923_5,
        -59.597_960_355_475_491_2,
        14.136_097_974_741_747_1,
        -0.491_913_816_097_620_199,
        0.339_946_499_848_118_887e-4,
        0.465_236_289_270_485_756e-4,
        -0.983_744_753_048_795_646e-4,
        0.158_088_703_224_912_494e-3,
        -0.210_264_441_724_104_883e-3,
        0.217_439_618_115_212_643e-3,
        -0.164_318_106_536_763_890e-3,
        0.844_182_239_838_527_433e-4,
        -0.261_908_384_015_814_087e-4,
        0.368_991_826_595_316_234e-5,
    ];
    if x.is_nan() || x <= 0.0 {
        return f64::NAN;
    }
    let t = x + 5.242_187_5;
    let t = (x + 0.5) * t.ln() - t;
    let mut ser = 0.999_999_999_999_997_092;
    let mut y = x;
    for c in COF {
        y += 1.0;
        ser += c / y;
    }
    t + (2.506_628_274_631_000_5 * ser / x).ln()
}

/// Continued fraction of the incomplete beta function (modified Lentz), valid
/// and fast for x < (a + 1)/(a + b + 2).
fn beta_cf(a: f64, b: f64, x: f64) -> f64 {
    const MAX_ITER: usize = 100_000;
    let eps = f64::EPSILON;
    let fpmin = f64::MIN_POSITIVE / eps;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let clamp = |v: f64| if v.abs() < fpmin { fpmin } else { v };
    let mut c = 1.0;
    let mut d = 1.0 / clamp(1.0 - qab * x / qap);
    let mut h = d;
    for m in 1..=MAX_ITER {
        let m = m as f64;
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 / clamp(1.0 + aa * d);
        c = clamp(1.0 + aa / c);
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 / clamp(1.0 + aa * d);
        c = clamp(1.0 + aa / c);
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() <= eps {
            break;
        }
    }
    h
}

/// Regularized incomplete beta function I_x(a, b) = B(x; a, b)/B(a, b), for
/// a, b > 0 and 0 ≤ x ≤ 1 (dimensionless). NaN outside that domain.
pub fn beta_reg(a: f64, b: f64, x: f64) -> f64 {
    if !(a > 0.0 && b > 0.0 && (0.0..=1.0).contains(&x)) {
        return f64::NAN;
    }
    if x == 0.0 || x == 1.0 {
        return x;
    }
    let ln_bt = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (-x).ln_1p();
    let bt = ln_bt.exp();
    if x < (a + 1.0) / (a + b + 2.0) {
        bt * beta_cf(a, b, x) / a
    } else {
        1.0 - bt * beta_cf(b, a, 1.0 - x) / b
    }
}

/// Upper tail P(F > f) of the F distribution with `d1` and `d2` degrees of
/// freedom (the p-value of an observed F statistic):
/// I_{d2/(d2 + d1·f)}(d2/2, d1/2). 1 for f ≤ 0, 0 for f = +∞, NaN for NaN
/// input or non-positive degrees of freedom.
pub fn f_upper_tail(f: f64, d1: f64, d2: f64) -> f64 {
    if f.is_nan() || !(d1 > 0.0 && d2 > 0.0) {
        return f64::NAN;
    }
    if f <= 0.0 {
        return 1.0;
    }
    if f.is_infinite() {
        return 0.0;
    }
    beta_reg(0.5 * d2, 0.5 * d1, d2 / (d2 + d1 * f))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: ln Γ matches ln((n−1)!) for integers and ln √π at 1/2 to 1e-13.
    #[test]
    fn ln_gamma_factorials() {
        let mut fact = 1.0_f64;
        for n in 1..20 {
            assert!((ln_gamma(n as f64) - fact.ln()).abs() < 1e-13 * fact.ln().max(1.0));
            fact *= n as f64;
        }
        assert!((ln_gamma(0.5) - std::f64::consts::PI.sqrt().ln()).abs() < 1e-13);
        assert!(ln_gamma(0.0).is_nan());
    }

    /// Contract: I_x(a, 1) = x^a and I_x(1, b) = 1 − (1 − x)^b (closed forms),
    /// to 1e-13, on both branches of the continued fraction.
    #[test]
    fn beta_closed_forms() {
        for &x in &[0.01, 0.2, 0.5, 0.77, 0.99] {
            for &a in &[0.5, 1.0, 2.5, 7.0] {
                assert!((beta_reg(a, 1.0, x) - x.powf(a)).abs() < 1e-13);
                assert!((beta_reg(1.0, a, x) - (1.0 - (1.0 - x).powf(a))).abs() < 1e-13);
            }
        }
    }

    /// Contract: for d1 = 2, P(F > f) = (1 + 2f/d2)^(−d2/2) exactly.
    #[test]
    fn f_tail_two_numerator_df() {
        for &d2 in &[1.0_f64, 3.0, 10.0, 57.0] {
            for &f in &[0.1, 1.0, 3.0, 20.0] {
                let exact = (1.0 + 2.0 * f / d2).powf(-d2 / 2.0);
                assert!((f_upper_tail(f, 2.0, d2) - exact).abs() < 1e-13);
            }
        }
        assert_eq!(f_upper_tail(0.0, 1.0, 5.0), 1.0);
        assert_eq!(f_upper_tail(f64::INFINITY, 1.0, 5.0), 0.0);
    }
}
