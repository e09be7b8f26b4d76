//! Design of experiments and response surfaces (`derail::surrogate`, `derail doe`,
//! `derail rsm`): Hammersley points against hand-computed values, the F test's
//! p-values against tabulated critical values, least squares against exact
//! polynomials and the closed-form simple linear regression, stepwise selection
//! on data with one known structure, and the CLI's outputs and error contract.

use derail::surrogate::accuracy::fit_and_check;
use derail::surrogate::design::{hammersley, parse_vars, radical_inverse, scale_points};
use derail::surrogate::rsm::{fit, FitSpec};
use derail::surrogate::stats::f_upper_tail;
use derail::util::Rng;

#[path = "support/surrogate_cli.rs"]
mod cli;
#[path = "support/scratch.rs"]
mod scratch;

fn names(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

/// Rows of `n` points in the box `vars` (a Hammersley design).
fn design(vars: &str, n: usize) -> Vec<Vec<f64>> {
    let v = parse_vars("--vars", vars).unwrap();
    scale_points(&v, &hammersley(n, v.len()))
}

/// Contract: point i is ((i + 0.5)/N, φ2(i), φ3(i), φ5(i)) with the radical
/// inverses φ2(1, 2, 3) = 0.5, 0.25, 0.75 and φ3(1, 2, 3) = 1/3, 2/3, 1/9;
/// point 0 is (0.5/N, 0, 0, 0).
#[test]
fn hammersley_first_points() {
    let p = hammersley(8, 4);
    assert_eq!(p[0], [0.5 / 8.0, 0.0, 0.0, 0.0]);
    let base2: Vec<f64> = (1..4).map(|i| p[i][1]).collect();
    assert_eq!(base2, [0.5, 0.25, 0.75]);
    let base3 = [1.0 / 3.0, 2.0 / 3.0, 1.0 / 9.0];
    for i in 1..4 {
        assert!((p[i][2] - base3[i - 1]).abs() < 1e-15);
        assert_eq!(p[i][0], (i as f64 + 0.5) / 8.0);
    }
    assert!((p[1][3] - 0.2).abs() < 1e-15);
    assert!((radical_inverse(3, 3) - 1.0 / 9.0).abs() < 1e-15);
}

/// Contract: in 12 dimensions and several sizes every coordinate lies in [0, 1),
/// and the first coordinate puts exactly one point in each interval
/// [j/N, (j+1)/N); scaling to `--vars` ranges keeps every value in [lo, hi].
#[test]
fn hammersley_unit_cube_and_stratified() {
    for n in [1, 7, 50, 128, 333] {
        let p = hammersley(n, 12);
        assert_eq!(p.len(), n);
        assert!(p.iter().flatten().all(|&u| (0.0..1.0).contains(&u)));
        let mut cells: Vec<usize> = p
            .iter()
            .map(|r| (r[0] * n as f64).floor() as usize)
            .collect();
        cells.sort_unstable();
        assert_eq!(cells, (0..n).collect::<Vec<_>>());
    }
    let v = parse_vars("--vars", "n=1:8,m=30:60,v=5:55").unwrap();
    for r in scale_points(&v, &hammersley(50, 3)) {
        for (x, var) in r.iter().zip(&v) {
            assert!(*x >= var.lo && *x <= var.hi);
        }
    }
}

/// Contract: the F upper tail at tabulated critical values equals the level
/// within 1e-4: F(1,10) = 4.9646 and F(2,20) = 3.4928 at 0.05, F(5,30) = 3.6990
/// and F(3,12) = 5.9525 at 0.01, F(10,60) = 1.9926 at 0.05.
#[test]
fn f_p_values_match_tables() {
    for (f, d1, d2, alpha) in [
        (4.9646, 1.0, 10.0, 0.05),
        (3.4928, 2.0, 20.0, 0.05),
        (3.6990, 5.0, 30.0, 0.01),
        (5.9525, 3.0, 12.0, 0.01),
        (1.9926, 10.0, 60.0, 0.05),
    ] {
        let p = f_upper_tail(f, d1, d2);
        assert!((p - alpha).abs() < 1e-4, "F({d1},{d2}) at {f}: p = {p}");
    }
}

/// A cubic in three raw inputs with every kind of term.
fn cubic(x: &[f64]) -> f64 {
    let (n, m, v) = (x[0], x[1], x[2]);
    3.0 - 0.5 * n + 0.02 * m * m - 1e-3 * n * m * v + 0.25 * n * n * n + 4e-4 * v * v * m
}

/// Contract: a full order-3 fit to noise-free samples of a cubic on a 60-point
/// Hammersley design predicts the cubic within 1e-9 (relative to its range) at
/// 200 other points of the box, and R² = 1, RMSE ≈ 0 on the fit.
#[test]
fn fit_recovers_known_polynomial() {
    let x = design("n=1:8,m=30:60,v=5:55", 60);
    let y: Vec<f64> = x.iter().map(|r| cubic(r)).collect();
    let spec = FitSpec {
        inputs: names(&["n", "m", "v"]),
        output: "y".into(),
        order: 3,
        alpha: None,
    };
    let s = fit(&spec, "t.csv", &x, &y).unwrap();
    assert_eq!(s.terms.len(), 20);
    let scale = y.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
    let mut rng = Rng::new(7);
    for _ in 0..200 {
        let p = [
            rng.range(1.0, 8.0),
            rng.range(30.0, 60.0),
            rng.range(5.0, 55.0),
        ];
        assert!((s.predict(&p) - cubic(&p)).abs() < 1e-9 * scale);
    }
}

/// Contract: on exact data (a quadratic in two inputs, fitted at order 2 and at
/// order 4) R² = 1 within 1e-12 and RMSE below 1e-9 on the fit and on the 20 %
/// held-out rows (every 5th: rows 4, 9, …), and RE is within ±1e-10.
#[test]
fn exact_data_r2_one() {
    let x = design("a=-2:3,b=10:20", 50);
    let y: Vec<f64> = x
        .iter()
        .map(|r| 5.0 + r[0] - 0.3 * r[0] * r[1] + 0.01 * r[1] * r[1])
        .collect();
    for order in [2, 4] {
        let spec = FitSpec {
            inputs: names(&["a", "b"]),
            output: "y".into(),
            order,
            alpha: None,
        };
        let rep = fit_and_check(&spec, "t.csv", &x, &y, 0.2).unwrap();
        assert_eq!(
            rep.holdout_rows,
            (0..10).map(|j| 5 * j + 4).collect::<Vec<_>>()
        );
        let h = rep.holdout.as_ref().unwrap();
        assert_eq!((rep.fit.points, h.points), (40, 10));
        for a in [&rep.fit, h] {
            assert!((a.r2.unwrap() - 1.0).abs() < 1e-12);
            assert!(a.rmse < 1e-9);
            assert!(a.re_min.unwrap() > -1e-10 && a.re_max.unwrap() < 1e-10);
        }
    }
}

/// Design points and outputs y = 1 + 2·s_x + 3·s_y² + 1e-6·(normal noise,
/// `seed`), with s the inputs scaled to [−1, 1] by the data's min/max (the basis
/// the fitted terms refer to).
fn quadratic_in_y(seed: u64) -> (Vec<Vec<f64>>, Vec<f64>) {
    let x = design("x=0:4,y=-7:-1", 60);
    let sc = |j: usize| {
        let lo = x.iter().map(|r| r[j]).fold(f64::INFINITY, f64::min);
        let hi = x.iter().map(|r| r[j]).fold(f64::NEG_INFINITY, f64::max);
        move |v: f64| 2.0 * (v - lo) / (hi - lo) - 1.0
    };
    let (sx, sy) = (sc(0), sc(1));
    let mut rng = Rng::new(seed);
    let y: Vec<f64> = x
        .iter()
        .map(|r| 1.0 + 2.0 * sx(r[0]) + 3.0 * sy(r[1]).powi(2) + 1e-6 * rng.normal())
        .collect();
    (x, y)
}

fn stepwise_spec(alpha: f64) -> FitSpec {
    FitSpec {
        inputs: names(&["x", "y"]),
        output: "z".into(),
        order: 3,
        alpha: Some(alpha),
    }
}

/// Contract: for [`quadratic_in_y`] with the fixed noise of seed 11, stepwise
/// selection at α = 0.05 among the 10 terms of order 3 keeps exactly
/// {1, x, y^2}, with coefficients within 1e-5 of (1, 2, 3), and converges. (A
/// 5 % test over 7 spurious candidates admits one for some noise draws: about
/// a quarter of seeds do; `stepwise_false_inclusion_rate` checks that rate.)
#[test]
fn stepwise_rejects_spurious_terms() {
    let (x, y) = quadratic_in_y(11);
    let s = fit(&stepwise_spec(0.05), "t.csv", &x, &y).unwrap();
    assert_eq!(s.candidates, 10);
    assert_eq!(s.term_names(), ["1", "x", "y^2"]);
    for (c, want) in s.coefficients.iter().zip([1.0, 2.0, 3.0]) {
        assert!((c - want).abs() < 1e-5, "{:?}", s.coefficients);
    }
    let rep = s.stepwise.unwrap();
    assert!(!rep.stopped_by_guard);
    assert!(rep.steps.iter().all(|st| st.p_value < 0.05 || !st.added));
}

/// Contract: over 200 noise draws of [`quadratic_in_y`], stepwise selection
/// always keeps 1, x and y^2; a spurious term enters in at least 2 % and at most
/// 40 % of draws at α = 0.05 (a level-0.05 test on each of 7 spurious
/// candidates: between α and 1 − 0.95⁷ ≈ 30 % in expectation), and in at most
/// 3 % at α = 0.001.
#[test]
fn stepwise_false_inclusion_rate() {
    for (alpha, lo, hi) in [(0.05, 4, 80), (0.001, 0, 6)] {
        let mut spurious = 0;
        for seed in 0..200 {
            let (x, y) = quadratic_in_y(1000 + seed);
            let names = fit(&stepwise_spec(alpha), "t.csv", &x, &y)
                .unwrap()
                .term_names();
            assert!(["1", "x", "y^2"]
                .iter()
                .all(|t| names.iter().any(|n| n == t)));
            spurious += usize::from(names.len() > 3);
        }
        assert!(
            (lo..=hi).contains(&spurious),
            "alpha {alpha}: {spurious} of 200"
        );
    }
}

/// Contract: an order-1 fit in one input reproduces simple linear regression,
/// slope b = Sxy/Sxx and intercept a = ȳ − b·x̄, mapped to the scaled input
/// (c0 = a + b·(lo + hi)/2, c1 = b·(hi − lo)/2), within 1e-12, and
/// R² = Sxy²/(Sxx·Syy).
#[test]
fn simple_linear_regression_closed_form() {
    let xs = [1.0, 2.0, 3.5, 4.0, 6.0, 7.5, 9.0];
    let ys = [2.1, 3.9, 6.2, 8.1, 11.5, 15.2, 17.8];
    let n = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let sxx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
    let syy: f64 = ys.iter().map(|y| (y - my).powi(2)).sum();
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let b = sxy / sxx;
    let a = my - b * mx;
    let spec = FitSpec {
        inputs: names(&["x"]),
        output: "y".into(),
        order: 1,
        alpha: None,
    };
    let x: Vec<Vec<f64>> = xs.iter().map(|&v| vec![v]).collect();
    let rep = fit_and_check(&spec, "t.csv", &x, &ys, 0.0).unwrap();
    let c = &rep.surface.coefficients;
    assert!((c[0] - (a + b * 5.0)).abs() < 1e-12);
    assert!((c[1] - b * 4.0).abs() < 1e-12);
    assert!((rep.surface.predict(&[0.0]) - a).abs() < 1e-12);
    assert!((rep.fit.r2.unwrap() - sxy * sxy / (sxx * syy)).abs() < 1e-12);
    assert!(rep.holdout.is_none());
}

/// Contract: more terms than points, a rank-deficient design (an input with 3
/// distinct values at order 4: `n^3`, `n^4` undetermined) and a constant input
/// are input errors naming the data file, with the reason.
#[test]
fn underdetermined_fits_are_errors() {
    let spec = |order, inputs: &[&str]| FitSpec {
        inputs: names(inputs),
        output: "y".into(),
        order,
        alpha: None,
    };
    let x = design("a=0:1,b=0:1", 5);
    let y = vec![1.0; 5];
    let e = fit(&spec(3, &["a", "b"]), "d.csv", &x, &y).unwrap_err();
    assert_eq!(e.exit_code(), 2);
    assert!(e
        .to_string()
        .starts_with("d.csv: 5 points cannot determine the 10 terms"));
    let x: Vec<Vec<f64>> = (0..12).map(|i| vec![(i % 3) as f64]).collect();
    let y: Vec<f64> = (0..12).map(|i| i as f64).collect();
    let e = fit(&spec(4, &["n"]), "d.csv", &x, &y)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("rank-deficient") && e.contains("n^3") && e.contains("n^4"),
        "{e}"
    );
    let x: Vec<Vec<f64>> = (0..12).map(|i| vec![i as f64, 2.0]).collect();
    let e = fit(&spec(1, &["n", "k"]), "d.csv", &x, &y)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("d.csv: k: input takes a single value"), "{e}");
}
