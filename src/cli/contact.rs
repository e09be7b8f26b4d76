//! `derail contact`: a rigid wheelset placed on the track with lateral shift and yaw,
//! height and roll solved so each wheel carries the vertical load; prints every patch
//! (text or JSON), or a sweep over lateral shifts with the equivalent conicity.

use crate::contact::loader::load_profile;
use crate::contact::profile::ProfileKind;
use crate::contact::quasistatic::{
    equivalent_conicity, main_patch, solve, solve_rolling, QuasiStaticInput,
};
use crate::contact::wheelset::{WheelContact, WheelRailModel};
use crate::contact::CreepLawKind;
use crate::error::Error;
use crate::spec::wheel_rail::WheelRailSpec;
use serde_json::json;
use std::path::PathBuf;

/// Arguments of `derail contact`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Wheel profile file (two-column mm, or SIMPACK .prw).
    #[arg(long)]
    pub wheel: PathBuf,
    /// Rail profile file (two-column mm, or SIMPACK .prr).
    #[arg(long)]
    pub rail: PathBuf,
    /// Lateral shift of the wheelset, mm, positive toward the right rail.
    #[arg(long, allow_hyphen_values = true)]
    pub lateral_mm: Option<f64>,
    /// Yaw, mrad, positive moves the right wheel rearward.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub yaw_mrad: f64,
    /// Vertical load per wheel, N.
    #[arg(long)]
    pub load_n: f64,
    /// Nominal rolling radius, mm (default 460).
    #[arg(long)]
    pub radius_mm: Option<f64>,
    /// Friction coefficient (reported Nadal limit; default 0.3).
    #[arg(long)]
    pub mu: Option<f64>,
    /// Track/contact set-up file (TOML, a `WheelRailSpec`); profile keys in it are
    /// overridden by --wheel/--rail.
    #[arg(long)]
    pub track: Option<PathBuf>,
    /// Rolling speed, km/h: > 0 solves the rolling wheelset (creepages from the
    /// kinematics, spin free unless --traction-n, vertical balance with the
    /// normal and tangential forces); 0 (default) places it without creep.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub speed_kmh: f64,
    /// Longitudinal force the wheelset transmits (drive positive), N: the
    /// contact forces' moment about the axle then balances traction·r0.
    #[arg(long, allow_hyphen_values = true)]
    pub traction_n: Option<f64>,
    /// Creep law, overriding the track file: shen_hedrick_elkins, polach,
    /// coulomb, fastsim.
    #[arg(long)]
    pub creep_law: Option<String>,
    /// Sweep the lateral shift FROM:TO:STEP (mm) instead of one position.
    #[arg(long, allow_hyphen_values = true)]
    pub sweep_lateral: Option<String>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

fn input_err(key: &str, reason: impl Into<String>) -> anyhow::Error {
    Error::input(key, "-", reason).into()
}

fn parse_sweep(s: &str) -> anyhow::Result<(f64, f64, f64)> {
    let parts: Vec<&str> = s.split(':').collect();
    if parts.len() != 3 {
        return Err(input_err(
            "--sweep-lateral",
            format!("expected FROM:TO:STEP, got `{s}`"),
        ));
    }
    let mut v = [0.0; 3];
    for (i, p) in parts.iter().enumerate() {
        v[i] = p
            .trim()
            .parse::<f64>()
            .map_err(|_| input_err("--sweep-lateral", format!("`{p}` is not a number")))?;
        if !v[i].is_finite() {
            return Err(input_err("--sweep-lateral", format!("`{p}` is not finite")));
        }
    }
    if v[2].is_nan() || v[2] <= 0.0 {
        return Err(input_err("--sweep-lateral", "STEP must be positive"));
    }
    if v[1] < v[0] {
        return Err(input_err("--sweep-lateral", "TO must not be below FROM"));
    }
    if (v[1] - v[0]) / v[2] > 10_000.0 {
        return Err(input_err("--sweep-lateral", "more than 10000 steps"));
    }
    Ok((v[0], v[1], v[2]))
}

fn patch_json(w: &WheelContact) -> Vec<serde_json::Value> {
    w.patches()
        .iter()
        .map(|p| {
            json!({
                "y_track_mm": p.point.y * 1e3,
                "contact_angle_deg": p.geom.contact_angle.abs().to_degrees(),
                "normal_n": p.normal_force,
                "a_mm": p.hertz.a * 1e3,
                "b_mm": p.hertz.b * 1e3,
                "pmax_mpa": p.hertz.p0 * 1e-6,
                "rolling_radius_mm": p.geom.rolling_radius * 1e3,
                "creepage": {"longitudinal": p.creepage[0], "lateral": p.creepage[1], "spin_per_m": p.creepage[2]},
                "creep_force_contact_n": {"fx": p.creep.fx, "fy": p.creep.fy},
                "spin_moment_nm": p.creep.mz,
                "force_track_n": {"x": p.force.x, "y": p.force.y, "z": p.force.z},
            })
        })
        .collect()
}

/// Per wheel: P (vertical), Q (lateral) and L/V = |Q|/P.
fn wheel_json(w: &WheelContact) -> serde_json::Value {
    json!({
        "patches": patch_json(w),
        "p_vertical_n": w.p_vertical,
        "q_lateral_n": w.q_lateral,
        "l_over_v": if w.p_vertical > 0.0 { w.q_lateral / w.p_vertical } else { f64::NAN },
    })
}

/// Run `derail contact`.
pub fn run(args: Args) -> anyhow::Result<()> {
    // Output is assembled first and written once: a closed pipe (`| head`) then ends
    // the command quietly instead of panicking inside println!.
    let mut buf = String::new();
    macro_rules! outln {
        ($($t:tt)*) => {{
            use std::fmt::Write as _;
            let _ = writeln!(buf, $($t)*);
        }};
    }
    let mut spec = match &args.track {
        Some(p) => crate::spec::load_toml::<WheelRailSpec>(p)?,
        None => WheelRailSpec::default(),
    };
    if !(args.load_n.is_finite() && args.load_n > 0.0) {
        return Err(input_err(
            "--load-n",
            format!("must be a positive number, got {}", args.load_n),
        ));
    }
    if !args.yaw_mrad.is_finite() || args.yaw_mrad.abs() > 200.0 {
        return Err(input_err(
            "--yaw-mrad",
            format!("must be finite and within ±200 mrad, got {}", args.yaw_mrad),
        ));
    }
    if let Some(r) = args.radius_mm {
        if !(r.is_finite() && r > 100.0 && r < 2000.0) {
            return Err(input_err(
                "--radius-mm",
                format!("must be between 100 and 2000 mm, got {r}"),
            ));
        }
        spec.wheel.nominal_radius_mm = r;
    }
    if let Some(mu) = args.mu {
        if !(mu.is_finite() && (0.0..=2.0).contains(&mu)) {
            return Err(input_err(
                "--mu",
                format!("must be between 0 and 2, got {mu}"),
            ));
        }
        spec.contact.friction = mu;
    }
    if !(args.speed_kmh.is_finite() && (0.0..=600.0).contains(&args.speed_kmh)) {
        return Err(input_err(
            "--speed-kmh",
            format!("must be between 0 and 600 km/h, got {}", args.speed_kmh),
        ));
    }
    if let Some(t) = args.traction_n {
        if !t.is_finite() || t.abs() > 10.0 * args.load_n {
            return Err(input_err(
                "--traction-n",
                format!("must be finite and within ±10 wheel loads, got {t}"),
            ));
        }
        if args.speed_kmh == 0.0 {
            return Err(input_err("--traction-n", "needs --speed-kmh above 0"));
        }
    }
    if let Some(law) = &args.creep_law {
        spec.contact.creep_law = match law.as_str() {
            "shen_hedrick_elkins" => CreepLawKind::ShenHedrickElkins,
            "polach" => CreepLawKind::Polach,
            "coulomb" => CreepLawKind::Coulomb,
            "fastsim" => CreepLawKind::Fastsim,
            other => {
                return Err(input_err(
                    "--creep-law",
                    format!("unknown law `{other}`; expected shen_hedrick_elkins, polach, coulomb or fastsim"),
                ))
            }
        };
    }
    let wheel = load_profile(&args.wheel, ProfileKind::Wheel)?;
    let rail = load_profile(&args.rail, ProfileKind::Rail)?;
    let file = args
        .track
        .as_ref()
        .map(|p| p.display().to_string())
        .unwrap_or_else(|| "the default track set-up".into());
    let model = WheelRailModel::from_profiles(&spec, &wheel, &rail, &file)?;
    let yaw = args.yaw_mrad * 1e-3;
    let load = args.load_n;
    // The wheelset at lateral shift `y_mm`, yaw and load of the command:
    // without creep at speed 0, rolling (spin free or driven) above.
    let speed = args.speed_kmh / 3.6;
    let traction = args.traction_n.unwrap_or(0.0);
    let place = |y_mm: f64| {
        let inp = QuasiStaticInput {
            lateral: y_mm * 1e-3,
            yaw,
            load,
            speed,
            spin: 0.0,
        };
        if speed > 0.0 {
            solve_rolling(&model, &inp, traction)
        } else {
            solve(&model, &inp)
        }
    };

    if let Some(sw) = &args.sweep_lateral {
        let (from, to, step) = parse_sweep(sw)?;
        let n = ((to - from) / step + 1e-9).floor() as usize;
        let mut rows = Vec::new();
        if !args.json {
            outln!(
                "# {} on {}, load {load} N per wheel, yaw {} mrad",
                wheel.name,
                rail.name,
                args.yaw_mrad
            );
            outln!("# lateral_mm  roll_mrad  dr_mm(R-L)  dgamma_deg(R-L)  yL_mm  yR_mm  sL_mm  sR_mm  patches(L,R)");
        }
        for i in 0..=n {
            let y = from + step * i as f64;
            let e = place(y)?;
            let (wl, wr) = (&e.contact.wheels[0], &e.contact.wheels[1]);
            let (pl, pr) = (main_patch(wl.patches()), main_patch(wr.patches()));
            let (Some(pl), Some(pr)) = (pl, pr) else {
                return Err(Error::Run(format!("no rail contact at lateral {y} mm")).into());
            };
            let dr = (pr.geom.rolling_radius - pl.geom.rolling_radius) * 1e3;
            let dg = (pr.geom.contact_angle.abs() - pl.geom.contact_angle.abs()).to_degrees();
            if args.json {
                rows.push(json!({
                    "lateral_mm": y, "roll_mrad": e.roll * 1e3,
                    "rolling_radius_difference_mm": dr, "contact_angle_difference_deg": dg,
                    "wheels": {"left": patch_json(wl), "right": patch_json(wr)},
                }));
            } else {
                outln!(
                    "{y:10.3} {:10.4} {dr:11.4} {dg:16.3} {:8.2} {:8.2} {:6.2} {:6.2}  {},{}",
                    e.roll * 1e3,
                    pl.point.y * 1e3,
                    pr.point.y * 1e3,
                    pl.geom.s_wheel * 1e3,
                    pr.geom.s_wheel * 1e3,
                    wl.n_patches,
                    wr.n_patches
                );
            }
        }
        let lambda = equivalent_conicity(&model, 3e-3, load)?;
        if args.json {
            outln!(
                "{}",
                serde_json::to_string_pretty(
                    &json!({"sweep": rows, "equivalent_conicity_3mm": lambda})
                )?
            );
        } else {
            outln!("# equivalent conicity at 3 mm amplitude (harmonic linearisation): {lambda:.4}");
        }
        return emit(&buf);
    }

    let y = args
        .lateral_mm
        .ok_or_else(|| input_err("--lateral-mm", "required unless --sweep-lateral is given"))?;
    if !(y.is_finite() && y.abs() <= 100.0) {
        return Err(input_err(
            "--lateral-mm",
            format!("must be finite and within ±100 mm, got {y}"),
        ));
    }
    let e = place(y)?;
    let (wl, wr) = (&e.contact.wheels[0], &e.contact.wheels[1]);
    if args.json {
        let v = json!({
            "lateral_mm": y,
            "roll_mrad": e.roll * 1e3,
            "speed_kmh": args.speed_kmh,
            "spin_rad_per_s": e.kinematics.angular_velocity.norm(),
            "wheelset_force_track_n": {"x": e.contact.force.x, "y": e.contact.force.y, "z": e.contact.force.z},
            "wheels": {"left": wheel_json(wl), "right": wheel_json(wr)},
        });
        outln!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        outln!(
            "{} on {}: lateral {y} mm, yaw {} mrad, load {load} N per wheel",
            wheel.name,
            rail.name,
            args.yaw_mrad
        );
        outln!(
            "centre height {:.4} mm, roll {:.4} mrad",
            e.z * 1e3,
            e.roll * 1e3
        );
        if speed > 0.0 {
            outln!(
                "rolling at {} km/h, spin {:.4} rad/s (V/r0 {:.4}); net force on the wheelset x {:.1} N, y {:.1} N",
                args.speed_kmh,
                e.kinematics.angular_velocity.norm(),
                speed / model.geometry.r0,
                e.contact.force.x,
                e.contact.force.y
            );
        }
        for (name, w) in [("left", wl), ("right", wr)] {
            outln!(
                "{name} wheel: {} patch(es), P = {:.1} N, Q = {:.1} N, L/V = {:.4}",
                w.n_patches,
                w.p_vertical,
                w.q_lateral,
                w.q_lateral / w.p_vertical
            );
            for p in w.patches() {
                outln!(
                    "  y {:9.3} mm  angle {:7.3} deg  N {:10.1} N  a {:6.3} mm  b {:6.3} mm  pmax {:7.1} MPa  r {:8.3} mm",
                    p.point.y * 1e3,
                    p.geom.contact_angle.abs().to_degrees(),
                    p.normal_force,
                    p.hertz.a * 1e3,
                    p.hertz.b * 1e3,
                    p.hertz.p0 * 1e-6,
                    p.geom.rolling_radius * 1e3
                );
                if speed > 0.0 {
                    outln!(
                        "      creepage xi {:+.4e} eta {:+.4e} spin {:+.4e} 1/m; Fx {:+9.1} N Fy {:+9.1} N (contact frame), Mz {:+.3} N·m; track x {:+9.1} y {:+9.1} z {:+9.1} N",
                        p.creepage[0],
                        p.creepage[1],
                        p.creepage[2],
                        p.creep.fx,
                        p.creep.fy,
                        p.creep.mz,
                        p.force.x,
                        p.force.y,
                        p.force.z
                    );
                }
            }
        }
        let mu = model.friction;
        let t = model.geometry.max_flange_angle.tan();
        outln!(
            "max flange angle {:.2} deg; Nadal L/V limit at mu = {mu}: {:.3}",
            model.geometry.max_flange_angle.to_degrees(),
            (t - mu) / (1.0 + mu * t)
        );
    }
    emit(&buf)
}

/// Write the assembled output; a closed pipe is not an error.
fn emit(text: &str) -> anyhow::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(Error::output(std::path::Path::new("<stdout>"), e).into()),
        Ok(()) => Ok(()),
    }
}
