//! Severity model: closed-form checks of the force laws and the integrator,
//! the case files, the CLI, the annealing fit and the truncated geometric model.
//! ref: [FRA-SEV] (docs/references.md)

use derail::severity::brake::{propagation_shift_s, BrakeCurve, CurveShape};
use derail::severity::dataset::{self, Row, TrainType};
use derail::severity::fit::{self, FitOptions};
use derail::severity::forces::{Davis, DavisC};
use derail::severity::laws::Laws;
use derail::severity::model::{Blockage, End, Model, RideDown, Settings};
use derail::severity::{case, tg};
use derail::units;
use derail::util::Rng;
use std::path::Path;
use std::process::Command;

/// A bare model: one body of `mass` kg at `v0` m/s, nothing acting on it.
fn bare(v0: f64, mass: f64) -> Model {
    Model {
        v0_ms: v0,
        n_cars: 10.0,
        car_length_m: 18.0,
        car_mass_kg: mass / 10.0,
        loco_mass_kg: 0.0,
        car_brake_n: 0.0,
        loco_brake_n: 0.0,
        brake: BrakeCurve {
            shape: CurveShape::Parametric {
                onset_s: 0.0,
                rise_s: 1.0,
            },
            delay_s: 0.0,
        },
        blockage: None,
        car_davis: None,
        loco_davis: None,
        grade: 0.0,
        shrinking: false,
        dt_s: 0.01,
        max_time_s: 600.0,
    }
}

/// Contract: a constant force F (a step blockage at t = 0) on a constant mass m
/// stops the body in d = v²/(2a), t = v/a with a = F/m (to 1e-9 relative).
#[test]
fn constant_force_stop_distance() {
    let (v0, m, f) = (20.0, 1.0e6, 4.0e5);
    let mut md = bare(v0, m);
    md.blockage = Some(Blockage {
        delay_s: 0.0,
        ramp_s: 0.0,
        force_n: f,
    });
    md.n_cars = 1000.0; // plenty of cars: no car-count cap
    md.car_mass_kg = m / 1000.0;
    let out = md.run(None).unwrap();
    let a = f / m;
    assert_eq!(out.end, End::Stopped);
    assert!(
        (out.stop_distance_m - v0 * v0 / (2.0 * a)).abs() < 1e-9 * 500.0,
        "{}",
        out.stop_distance_m
    );
    assert!(
        (out.stop_time_s - v0 / a).abs() < 1e-9 * 50.0,
        "{}",
        out.stop_time_s
    );
    assert_eq!(out.cars_derailed, (500.0f64 / 18.0).ceil() as u32);
}

/// Contract: with the mass shrinking as cars pass the POD, m(x) = m0 − μx, and a
/// constant force F, m·v·dv/dx = −F integrates to
/// x_stop = (m0/μ)·(1 − exp(−μ·v0²/(2F))) (closed form, independent of the code).
#[test]
fn shrinking_mass_closed_form() {
    let (v0, lc, n, mc) = (15.0, 18.0, 100.0, 1.0e5);
    let f = 1.0e6;
    let mut md = bare(v0, n * mc);
    md.n_cars = n;
    md.car_length_m = lc;
    md.car_mass_kg = mc;
    md.shrinking = true;
    md.blockage = Some(Blockage {
        delay_s: 0.0,
        ramp_s: 0.0,
        force_n: f,
    });
    let out = md.run(None).unwrap();
    let (m0, mu) = (n * mc, mc / lc);
    let xs = m0 / mu * (1.0 - (-mu * v0 * v0 / (2.0 * f)).exp());
    assert!(
        (out.stop_distance_m - xs).abs() < 1e-6,
        "{} vs {xs}",
        out.stop_distance_m
    );
    // Shrinking mass stops sooner than the constant-mass v²/(2a).
    assert!(xs < v0 * v0 / (2.0 * f / m0));
}

/// Contract: the brake-pipe shift is (N_c·L_c − L_0)/1150 s (hand value for
/// Aliceville: 91 × 59.3 = 5396.3 ft, (5396.3 − 2852)/1150 = 2.212435 s), and the
/// shifted, delayed parametric curve is half-way up at δ + T_0 + shift + rise/2.
#[test]
fn brake_curve_shift_formula() {
    let s = propagation_shift_s(91.0, 59.3, 2852.0, 1150.0);
    assert!((s - 2.212_434_8).abs() < 1e-6, "{s}");
    assert_eq!(
        propagation_shift_s(56.0, 2852.0 / 56.0, 2852.0, 1150.0),
        0.0
    );
    let c = BrakeCurve::parametric_shifted(2.5, 12.0, 91.0, 59.3, 2852.0, 1150.0, 5.0);
    let mid = 5.0 + 2.5 + s + 6.0;
    assert!((c.fraction(mid) - 0.5).abs() < 1e-12);
    assert_eq!(c.fraction(5.0 + 2.5 + s - 1e-9), 0.0);
    assert_eq!(c.fraction(5.0 + 2.5 + s + 12.0 + 1e-9), 1.0);
    // A short train's onset is clamped at the pipe opening.
    let short = BrakeCurve::parametric_shifted(2.5, 12.0, 20.0, 57.0, 2852.0, 1150.0, 3.0);
    assert_eq!(
        short.shape,
        CurveShape::Parametric {
            onset_s: (2.5 + (1140.0 - 2852.0) / 1150.0f64).max(0.0),
            rise_s: 12.0
        }
    );
}

/// Contract: the recorded blockage force in a ride-down is 0 before δ_block,
/// BF·(t − δ)/ramp on the ramp and BF after it.
#[test]
fn blockage_ramp_in_ride_down() {
    let mut md = bare(20.0, 1.0e7);
    md.n_cars = 1000.0;
    md.car_mass_kg = 1.0e4;
    md.blockage = Some(Blockage {
        delay_s: 3.0,
        ramp_s: 4.0,
        force_n: 2.0e6,
    });
    md.max_time_s = 10.0;
    let mut rd = RideDown::with_capacity(2000);
    md.run(Some((&mut rd, 1))).unwrap();
    for (t, f) in rd.time_s.iter().zip(&rd.blockage_force_n) {
        let want = if *t < 3.0 {
            0.0
        } else if *t >= 7.0 {
            2.0e6
        } else {
            2.0e6 * (t - 3.0) / 4.0
        };
        assert!((f - want).abs() < 1e-6, "t = {t}: {f} vs {want}");
    }
}

/// Contract: Davis resistance of a 263 kip (131.5 ton), 4-axle car at 40 mph with
/// the classical C (0.0005 × 90 ft²) is, by hand,
/// 1.3·131.5 + 29·4 + 0.045·131.5·40 + 0.045·1600 = 170.95 + 116 + 236.7 + 72 = 595.65 lbf;
/// with the source's printed C = 5.2 lbf/(ton·mph²) it is 170.95 + 116 + 236.7 + 5.2·131.5·1600.
#[test]
fn davis_force_at_speed() {
    let m = 263_000.0 * units::LB_KG;
    let v = units::mph_to_ms(40.0);
    let d = Davis::for_vehicle(
        m,
        4.0,
        DavisC::Classical {
            frontal_area_ft2: 90.0,
        },
    );
    assert!(
        (d.force(v) / units::LBF_N - 595.65).abs() < 1e-9,
        "{}",
        d.force(v) / units::LBF_N
    );
    let p = Davis::for_vehicle(m, 4.0, DavisC::PerTon(5.2));
    let want = 170.95 + 116.0 + 236.7 + 5.2 * 131.5 * 1600.0;
    assert!((p.force(v) / units::LBF_N - want).abs() < 1e-6);
}

/// Contract: with no blockage, no brake and no resistance, the body on a grade G
/// accelerates at −g·G (downhill G < 0 speeds it up), also while cars leave it:
/// v(T) = v0 − g·G·T, x(T) = v0·T − g·G·T²/2.
#[test]
fn grade_only_accelerates_at_g_grade() {
    for shrinking in [false, true] {
        let mut md = bare(10.0, 5.0e6);
        md.n_cars = 200.0;
        md.car_mass_kg = 2.5e4;
        md.loco_mass_kg = 1.0e5;
        md.grade = -0.005;
        md.shrinking = shrinking;
        md.max_time_s = 20.0;
        let out = md.run(None).unwrap();
        let a = -units::G * md.grade;
        assert_eq!(out.end, End::MaxTime);
        assert!((out.final_speed_ms - (10.0 + a * 20.0)).abs() < 1e-9);
        assert!((out.stop_distance_m - (10.0 * 20.0 + 0.5 * a * 400.0)).abs() < 1e-8);
    }
}

/// Contract: braking-only mode with full cylinder pressure from t = 0 (a flat
/// recorded curve) decelerates a constant mass at (N·7800 lbf + 0.09·W_loco)/M,
/// so it stops in v²/(2a); the case is built from TOML, so this also checks the
/// unit conversions (mph, lbf, kip, M lb).
#[test]
fn braking_only_full_pressure_stop() {
    let dir = std::env::temp_dir().join(format!("derail-sev-brake-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("flat.csv"), "time_s,fraction\n0,1\n100,1\n").unwrap();
    let toml = r#"
mode = "braking_only"
speed_mph = 30.0
cars = 50
car_length_ft = 60.0
car_weight_kip = 260.0
[locomotives]
count = 2
weight_kip = 400.0
[brake]
delay_s = 0.0
curve_csv = "flat.csv"
[resistance]
enabled = false
"#;
    let spec: case::CaseSpec = derail::spec::parse_toml(toml, "b.toml").unwrap();
    let c = case::compile(&spec, "b.toml", &dir).unwrap();
    let out = c.model.run(None).unwrap();
    let lbf = 4.448_221_615_260_5;
    let force = (50.0 * 7800.0 + 0.09 * 800_000.0) * lbf;
    let mass = (50.0 * 260_000.0 + 800_000.0) * 0.453_592_37;
    let a = force / mass;
    let v = 30.0 * 0.447_04;
    assert!(
        (out.stop_distance_m - v * v / (2.0 * a)).abs() < 1e-6,
        "{}",
        out.stop_distance_m
    );
    assert!(c.blockage.is_none());
    let _ = std::fs::remove_dir_all(&dir);
}

fn scenario(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios/severity")
        .join(name)
}

/// Contract: every shipped case file compiles and its residual train stops
/// before running out of cars, with a severity between 1 and the cars behind the
/// POD; the table's residual mass is honoured (initial mass = M lb × 0.4536).
#[test]
fn shipped_scenarios_run() {
    for (f, mlb) in [
        ("aliceville.toml", 23.8),
        ("brainerd.toml", 16.9),
        ("graettinger.toml", 20.7),
        ("wagner.toml", 5.0),
        ("casselton.toml", 28.0),
        ("brainerd-braking-only.toml", 16.9),
    ] {
        let c = case::load(&scenario(f)).unwrap();
        assert!(
            (c.model.initial_mass_kg() - mlb * 1.0e6 * units::LB_KG).abs() < 1e-3,
            "{f}"
        );
        let out = c.model.run(None).unwrap();
        assert_eq!(out.end, End::Stopped, "{f}");
        assert!(
            out.cars_derailed >= 1 && (out.cars_derailed as f64) < c.model.n_cars,
            "{f}: {}",
            out.cars_derailed
        );
    }
}

fn derail() -> Command {
    Command::new(env!("CARGO_BIN_EXE_derail"))
}

/// Contract: `derail severity --json` prints the documented keys with ride-down
/// arrays of equal length, and `--out X.csv` writes the same profile.
#[test]
fn cli_severity_json_and_csv() {
    let csv = std::env::temp_dir().join(format!("derail-sev-{}.csv", std::process::id()));
    let o = derail()
        .args(["severity", "--json", "--case"])
        .arg(scenario("aliceville.toml"))
        .arg("--out")
        .arg(&csv)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let n = j["cars_derailed"].as_u64().unwrap();
    assert!((1..91).contains(&n));
    assert!(
        j["stop_time_s"].as_f64().unwrap() > 0.0 && j["stop_distance_m"].as_f64().unwrap() > 0.0
    );
    let rd = &j["ride_down"];
    let len = rd["time_s"].as_array().unwrap().len();
    for k in [
        "speed_m_per_s",
        "distance_m",
        "brake_force_n",
        "blockage_force_n",
        "resistance_force_n",
        "grade_force_n",
        "cars_past_pod",
    ] {
        assert_eq!(rd[k].as_array().unwrap().len(), len, "{k}");
    }
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), len + 1);
    assert!(text.starts_with("time_s,speed_m_per_s,distance_m"));
    let _ = std::fs::remove_file(&csv);
}

/// Contract: bad input exits with code 2 and a one-line message naming file and
/// key; nothing is written for a refused `--out`.
#[test]
fn cli_bad_input_exit_2() {
    let dir = std::env::temp_dir().join(format!("derail-sev-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        "speed_mph = 30.0\ncars = 10\ncar_weight_kip = 260.0\nspeed_kmh = 3.0\n",
    )
    .unwrap();
    let o = derail()
        .args(["severity", "--case"])
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("bad.toml") && e.contains("speed_kmh"), "{e}");
    std::fs::write(
        &bad,
        "speed_mph = 30.0\ncars = 10\ncar_weight_kip = -260.0\n",
    )
    .unwrap();
    let o = derail()
        .args(["severity", "--case"])
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("car_weight_kip"));
    let out = dir.join("x.txt");
    let o = derail()
        .args(["severity", "--case"])
        .arg(scenario("wagner.toml"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(!out.exists());
    let data = dir.join("d.csv");
    std::fs::write(&data, "speed_mph,cars_in_train,cars_behind_pod,car_weight_kip,car_length_ft,trailing_locos,loco_weight_kip,grade_pct,cars_derailed\n30,100,50,260,59,1,415,0,abc\n").unwrap();
    let o = derail()
        .args(["severity-tg", "--data"])
        .arg(&data)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("row 1.cars_derailed"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Contract: the outlier rule drops rows below 0.1× or above 1.6× the speed in mph.
#[test]
fn outlier_rule() {
    let text = "speed_mph,cars_in_train,cars_behind_pod,car_weight_kip,car_length_ft,trailing_locos,loco_weight_kip,grade_pct,cars_derailed\n\
                30,100,90,260,59,0,0,0,2\n30,100,90,260,59,0,0,0,3\n30,100,90,260,59,0,0,0,48\n30,100,90,260,59,0,0,0,49\n";
    let rows = dataset::parse(text, "t.csv").unwrap();
    let flags: Vec<bool> = rows.iter().map(Row::is_outlier).collect();
    assert_eq!(flags, [true, false, false, true]);
    let (kept, removed) = dataset::select(&rows, Some(TrainType::Manifest), false);
    assert_eq!((kept.len(), removed), (2, 2));
}

const TRUE_LAWS: Laws = Laws {
    a0_s: 3.0,
    a1_s_per_mph: 0.12,
    a2_s_per_kip: 0.015,
    a3_s_per_kip: 0.0002,
    b0_kip: 250.0,
    b1: 0.8,
};

fn fit_settings() -> Settings {
    Settings {
        dt_s: 0.1,
        ..Settings::default()
    }
}

/// Contract: the fit is deterministic for a fixed seed — bit-identical laws on
/// one thread and on the default pool; another seed gives another path.
#[test]
fn fit_is_deterministic() {
    let s = fit_settings();
    let rows = dataset::synthesize(30, TrainType::Manifest, &TRUE_LAWS, &s, 1.0, 7).unwrap();
    let opts = FitOptions {
        seed: 11,
        iterations: 150,
        ..FitOptions::default()
    };
    let a = fit::fit(&rows, &s, &opts).unwrap();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let b = one.install(|| fit::fit(&rows, &s, &opts).unwrap());
    assert_eq!(a, b);
    let c = fit::fit(&rows, &s, &FitOptions { seed: 12, ..opts }).unwrap();
    assert_ne!(a.laws, c.laws);
}

/// Contract: on a synthetic data set generated by the model with known laws plus
/// Gaussian noise (0.3 car s.d., then rounded to whole cars), the annealing fit
/// recovers the laws: it reaches the noise floor (MAE at the true laws) and the
/// fitted delay and blockage laws agree with the true ones over the data set
/// (RMS over the rows < 1 s and < 75 kip, against true blockage forces of
/// 300–480 kip; the spread seen over data seeds 2024 and 1–4 is 0.43–0.75 s and
/// 26–56 kip: the delay/blockage trade-off is only weakly identified from
/// severities, so single coefficients are not compared).
#[test]
fn fit_recovers_synthetic_laws() {
    let s = fit_settings();
    let rows = dataset::synthesize(80, TrainType::Manifest, &TRUE_LAWS, &s, 0.3, 2024).unwrap();
    let (rows, _) = dataset::select(&rows, Some(TrainType::Manifest), false);
    let opts = FitOptions {
        seed: 5,
        iterations: 1000,
        ..FitOptions::default()
    };
    let r = fit::fit(&rows, &s, &opts).unwrap();
    let mut buf = vec![0.0; rows.len()];
    let floor = fit::objective(&rows, &TRUE_LAWS, &s, &mut buf).unwrap();
    let (mut sd, mut sb) = (0.0f64, 0.0f64);
    for row in &rows {
        let w = row.residual_weight_kip();
        sd += (r.laws.delay_s(row.speed_mph, row.car_weight_kip, w)
            - TRUE_LAWS.delay_s(row.speed_mph, row.car_weight_kip, w))
        .powi(2)
            / rows.len() as f64;
        sb += (r.laws.blockage_kip(row.car_weight_kip)
            - TRUE_LAWS.blockage_kip(row.car_weight_kip))
        .powi(2)
            / rows.len() as f64;
    }
    let (sd, sb) = (sd.sqrt(), sb.sqrt());
    eprintln!(
        "objective {} (true laws {floor}, start {}); rms delay {sd} s, blockage {sb} kip; {:?}",
        r.objective, r.start_objective, r.laws
    );
    assert!(
        r.objective <= floor + 0.02,
        "{} vs floor {floor}",
        r.objective
    );
    assert!(
        r.start_objective > floor + 0.3,
        "the start point must be far from the truth"
    );
    assert!(sd < 1.0, "delay law RMS error {sd} s");
    assert!(sb < 75.0, "blockage law RMS error {sb} kip");
}

/// Draw from the truncated geometric by inverting its CDF:
/// n = ⌈ln(1 − u·(1 − q^L)) / ln q⌉.
fn draw_tg(rng: &mut Rng, p: f64, l: u32) -> u32 {
    let q = 1.0 - p;
    let u = rng.uniform();
    let n = ((1.0 - u * (1.0 - q.powi(l as i32))).ln() / q.ln()).ceil();
    (n.max(1.0) as u32).min(l)
}

/// Contract: intercept-only TG with truncation far above the data (L = 10⁶) is
/// the plain geometric, whose MLE is p̂ = 1/mean(n) in closed form.
#[test]
fn tg_intercept_only_closed_form() {
    let mut rng = Rng::new(3);
    let ns: Vec<u32> = (0..500)
        .map(|_| draw_tg(&mut rng, 0.08, 1_000_000))
        .collect();
    let ls = vec![1_000_000u32; ns.len()];
    let xs = vec![vec![1.0]; ns.len()];
    let f = tg::fit(&ns, &ls, &xs).unwrap();
    let mean = ns.iter().map(|&n| n as f64).sum::<f64>() / ns.len() as f64;
    assert!(
        (f.p(&[1.0]) - 1.0 / mean).abs() < 1e-6,
        "{} vs {}",
        f.p(&[1.0]),
        1.0 / mean
    );
}

/// Contract: TG maximum likelihood recovers known logit coefficients on 3000
/// synthetic truncated draws within 4 standard errors, the s.e. taken from the
/// observed information (inverse of −Hessian of the log-likelihood at the MLE).
#[test]
fn tg_recovers_coefficients() {
    let mut rng = Rng::new(17);
    let (g0, g1) = (0.5, -0.06);
    let (mut ns, mut ls, mut xs) = (vec![], vec![], vec![]);
    for _ in 0..3000 {
        let v = rng.range(10.0, 60.0);
        let l = rng.range(10.0, 120.0) as u32;
        let p = 1.0 / (1.0 + (-(g0 + g1 * v)).exp());
        ns.push(draw_tg(&mut rng, p, l));
        ls.push(l);
        xs.push(vec![1.0, v]);
    }
    let f = tg::fit(&ns, &ls, &xs).unwrap();
    let c = &f.coefficients;
    let (mut h00, mut h01, mut h11) = (0.0, 0.0, 0.0);
    for ((&n, &l), x) in ns.iter().zip(&ls).zip(&xs) {
        let d2 = tg::loglik_eta(n, l, c[0] + c[1] * x[1]).2;
        h00 -= d2;
        h01 -= d2 * x[1];
        h11 -= d2 * x[1] * x[1];
    }
    let det = h00 * h11 - h01 * h01;
    let (se0, se1) = ((h11 / det).sqrt(), (h00 / det).sqrt());
    eprintln!("tg coefficients {c:?}, s.e. {se0} {se1}");
    assert!((c[0] - g0).abs() < 4.0 * se0, "{c:?} s.e. {se0}");
    assert!((c[1] - g1).abs() < 4.0 * se1, "{c:?} s.e. {se1}");
    // The MLE is a maximum: nudging either coefficient lowers the likelihood.
    let ll = |c: &[f64]| -> f64 {
        ns.iter()
            .zip(&ls)
            .zip(&xs)
            .map(|((&n, &l), x)| tg::loglik_eta(n, l, c[0] + c[1] * x[1]).0)
            .sum()
    };
    assert!((ll(c) - f.log_likelihood).abs() < 1e-6 * f.log_likelihood.abs());
    for d in [[1e-3, 0.0], [-1e-3, 0.0], [0.0, 1e-4], [0.0, -1e-4]] {
        assert!(ll(&[c[0] + d[0], c[1] + d[1]]) < f.log_likelihood);
    }
}

/// Contract: `severity-fit` and `severity-tg` run on the same CSV, print the MAE
/// overall and per class, and write their tables (and the scatter plot).
#[test]
fn cli_fit_and_tg_report() {
    let dir = std::env::temp_dir().join(format!("derail-sev-fit-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let s = Settings {
        dt_s: 0.1,
        ..Settings::default()
    };
    let rows = dataset::synthesize(25, TrainType::LoadedUnit, &TRUE_LAWS, &s, 0.5, 8).unwrap();
    let data = dir.join("d.csv");
    std::fs::write(&data, dataset::to_csv(&rows)).unwrap();
    let o = derail()
        .args([
            "severity-fit",
            "--train-type",
            "loaded-unit",
            "--iterations",
            "40",
            "--time-step-s",
            "0.1",
            "--json",
            "--data",
        ])
        .arg(&data)
        .arg("--out")
        .arg(dir.join("fit"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["mae"]["classes"].as_array().unwrap().len(), 5);
    assert!(j["laws"]["a0_s"].is_number());
    let table = std::fs::read_to_string(dir.join("fit/predicted_vs_observed.csv")).unwrap();
    assert_eq!(
        table.lines().count(),
        j["rows"].as_u64().unwrap() as usize + 1
    );
    assert!(std::fs::read_to_string(dir.join("fit/scatter.svg"))
        .unwrap()
        .contains("<circle"));
    let o = derail()
        .args(["severity-tg", "--data"])
        .arg(&data)
        .arg("--out")
        .arg(dir.join("tg"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("MAE overall") && text.contains("class    >40"),
        "{text}"
    );
    assert!(dir.join("tg/predicted_vs_observed.csv").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The laws and settings behind the shipped synthetic example data set.
const EXAMPLE_LAWS: Laws = Laws {
    a0_s: 4.0,
    a1_s_per_mph: 0.1,
    a2_s_per_kip: 0.01,
    a3_s_per_kip: 0.0001,
    b0_kip: 300.0,
    b1: 0.6,
};

/// Contract: `scenarios/severity/synthetic-manifest.csv` is exactly what the
/// model generates with `EXAMPLE_LAWS` (seed 42, 120 rows, 1 car noise, RK4 at
/// 0.05 s), i.e. the shipped example is synthetic and reproducible, not data.
/// Regenerate with `DERAIL_WRITE_EXAMPLE=1 cargo test --release --test severity example`.
#[test]
fn shipped_synthetic_example_is_reproducible() {
    let s = Settings {
        dt_s: 0.05,
        ..Settings::default()
    };
    let rows = dataset::synthesize(120, TrainType::Manifest, &EXAMPLE_LAWS, &s, 1.0, 42).unwrap();
    let text = format!(
        "# SYNTHETIC data generated by the derail severity model (not observations):\n# laws a0=4 s, a1=0.1 s/mph, a2=0.01 s/kip, a3=0.0001 s/kip, b0=300 kip, b1=0.6; 1 car noise; seed 42.\n{}",
        dataset::to_csv(&rows)
    );
    let path = scenario("synthetic-manifest.csv");
    if std::env::var("DERAIL_WRITE_EXAMPLE").is_ok() {
        std::fs::write(&path, &text).unwrap();
    }
    assert_eq!(std::fs::read_to_string(&path).unwrap(), text);
    assert_eq!(dataset::parse(&text, "x").unwrap(), rows);
}

/// Contract: a residual train whose energy the blockage cannot absorb before its
/// last car reaches the POD ends with every car derailed, at distance N·L_c
/// exactly (the event is located inside the step), still moving.
#[test]
fn all_cars_past_ends_the_run() {
    let mut md = bare(25.0, 1.0e6);
    md.n_cars = 5.0;
    md.car_mass_kg = 1.0e5;
    md.loco_mass_kg = 5.0e5;
    md.shrinking = true;
    md.blockage = Some(Blockage {
        delay_s: 0.0,
        ramp_s: 0.0,
        force_n: 1.0e4,
    });
    let out = md.run(None).unwrap();
    assert_eq!(out.end, End::AllCarsPast);
    assert_eq!(out.cars_derailed, 5);
    assert!((out.stop_distance_m - 5.0 * 18.0).abs() < 1e-9);
    assert!(out.final_speed_ms > 20.0);
}

/// Contract: a case without `brake.delay_s` / `blockage.force_kip` takes them
/// from its `[laws]` table: δ = a0 + a1·v + a2·w_car + a3·w_res and
/// BF = b0 + b1·w_car (hand values: 2 + 0.1·30 + 0.01·250 + 0.0001·(40·250) = 8.5 s,
/// 300 + 0.5·250 = 425 kip), and the blockage delay follows the brake delay.
#[test]
fn case_uses_laws_when_values_absent() {
    let toml = r#"
speed_mph = 30.0
cars = 40
car_weight_kip = 250.0
[laws]
a0_s = 2.0
a1_s_per_mph = 0.1
a2_s_per_kip = 0.01
a3_s_per_kip = 0.0001
b0_kip = 300.0
b1 = 0.5
"#;
    let spec: case::CaseSpec = derail::spec::parse_toml(toml, "l.toml").unwrap();
    let c = case::compile(&spec, "l.toml", Path::new(".")).unwrap();
    assert!((c.brake_delay_s - 8.5).abs() < 1e-12, "{}", c.brake_delay_s);
    let (d, r, f) = c.blockage.unwrap();
    assert!((d - 8.5).abs() < 1e-12 && r == 4.0 && (f - 425.0).abs() < 1e-12);
}

/// Contract: `--out X.mcap` writes a finished MCAP file (no `.partial` left)
/// whose `/severity/ride_down` topic holds one message per ride-down sample,
/// the same samples as the JSON output, and whose `summary` metadata carries
/// the predicted cars derailed.
#[test]
fn cli_severity_mcap() {
    let dir = std::env::temp_dir().join(format!("derail-sev-mcap-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("wagner.mcap");
    let o = derail()
        .args(["severity", "--json", "--case"])
        .arg(scenario("wagner.toml"))
        .arg("--out")
        .arg(&path)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let f = derail::output::McapFile::open(&path).unwrap();
    assert!(!dir.join("wagner.mcap.partial").exists());
    let msgs: Vec<_> = f
        .messages("/severity/ride_down")
        .unwrap()
        .map(|m| m.unwrap())
        .collect();
    let times = j["ride_down"]["time_s"].as_array().unwrap();
    let speeds = j["ride_down"]["speed_m_per_s"].as_array().unwrap();
    assert_eq!(msgs.len(), times.len());
    for (k, m) in msgs.iter().enumerate() {
        assert_eq!(m.value["speed_m_per_s"], speeds[k]);
        assert!((m.time_s() - times[k].as_f64().unwrap()).abs() < 1e-9);
    }
    let s = f.metadata_json("summary").unwrap();
    assert_eq!(s["cars_derailed"], j["cars_derailed"]);
    let _ = std::fs::remove_dir_all(&dir);
}
