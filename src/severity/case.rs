//! Case files (`scenarios/severity/*.toml`): one derailment's inputs in the
//! source's US customary units (the file types are in [`crate::spec::severity`]),
//! compiled (validated, converted) into a [`Model`].
//!
//! Defaults where a key is absent are the typical fixed settings of [FRA-SEV]
//! (docs/references.md): 59 ft cars, 12 s delay, 400 kip blockage, 4 s ramp,
//! grade 0, 7800 lbf per car, locomotives 9 % of weight.

use super::brake::parse_curve_csv;
use super::forces::DavisC;
use super::model::{Inputs, Model, Settings};
use crate::error::Result;
pub use crate::spec::severity::{
    BlockageSpec, BrakeSpec, CaseSpec, LocoSpec, Mode, ResistanceSpec, SolverSpec,
};
use crate::units::{KIP_KG, MLB_KG};
use crate::validate::Ctx;
use std::path::Path;

/// The braking defaults are the model's settings ([`Settings::default`]).
impl Default for BrakeSpec {
    fn default() -> Self {
        let s = Settings::default();
        BrakeSpec {
            car_force_lbf: s.car_brake_lbf,
            delay_s: None,
            onset_s: s.onset_s,
            rise_s: s.rise_s,
            baseline_length_ft: s.baseline_length_ft,
            pipe_speed_ft_per_s: s.pipe_speed_ft_per_s,
            curve_csv: None,
            full_pressure_psi: None,
            shift_curve: false,
        }
    }
}

/// The resistance defaults: Davis on, four axles, the model's frontal area.
impl Default for ResistanceSpec {
    fn default() -> Self {
        ResistanceSpec {
            enabled: true,
            car_axles: 4.0,
            frontal_area_ft2: super::forces::DEFAULT_FRONTAL_AREA_FT2,
            c_lbf_per_ton_mph2: None,
        }
    }
}

/// A compiled case.
#[derive(Debug, Clone)]
pub struct Case {
    /// Display name.
    pub name: String,
    /// The model.
    pub model: Model,
    /// Record every N-th step.
    pub record_every: usize,
    /// Brake delay used, s.
    pub brake_delay_s: f64,
    /// Blockage (delay s, ramp s, force kip) used, if any.
    pub blockage: Option<(f64, f64, f64)>,
}

/// Read and compile a case file.
pub fn load(path: &Path) -> Result<Case> {
    let spec: CaseSpec = crate::spec::load_toml(path)?;
    compile(
        &spec,
        &path.display().to_string(),
        path.parent().unwrap_or(Path::new(".")),
    )
}

/// Validate `spec` (errors name `file` and the key) and build the model; `dir`
/// resolves a relative `brake.curve_csv`.
pub fn compile(spec: &CaseSpec, file: &str, dir: &Path) -> Result<Case> {
    let c = Ctx::new(file);
    let speed = c.non_negative("speed_mph", spec.speed_mph)?;
    if spec.cars == 0 {
        return Err(c.err("cars", "must be at least 1"));
    }
    let cars = spec.cars as f64;
    let car_length = c.positive("car_length_ft", spec.car_length_ft)?;
    let car_weight = c.positive("car_weight_kip", spec.car_weight_kip)?;
    let grade = c.finite("grade_pct", spec.grade_pct)?;
    if grade.abs() > 10.0 {
        return Err(c.err(
            "grade_pct",
            format!("{grade} % is not a railway grade (|grade| ≤ 10 %)"),
        ));
    }
    let lo = &spec.locomotives;
    let loco_w = c.non_negative("locomotives.weight_kip", lo.weight_kip)?;
    c.positive("locomotives.axles", lo.axles)?;
    c.non_negative("locomotives.brake_ratio", lo.brake_ratio)?;
    let locos = lo.count as f64;
    // Per-car mass on the rails: from the total when given, else the average weight.
    let car_mass_kip = match spec.residual_mass_mlb {
        Some(m) => {
            let m = c.positive("residual_mass_mlb", m)?;
            let cars_kg = m * MLB_KG - locos * loco_w * KIP_KG;
            if cars_kg <= 0.0 {
                return Err(c.err(
                    "residual_mass_mlb",
                    format!(
                        "{m} M lb does not exceed the locomotives' {} M lb",
                        locos * loco_w / 1000.0
                    ),
                ));
            }
            cars_kg / cars / KIP_KG
        }
        None => car_weight,
    };
    let w_res_kip = car_mass_kip * cars + locos * loco_w;
    let b = &spec.brake;
    c.non_negative("brake.car_force_lbf", b.car_force_lbf)?;
    c.non_negative("brake.onset_s", b.onset_s)?;
    c.positive("brake.rise_s", b.rise_s)?;
    c.positive("brake.baseline_length_ft", b.baseline_length_ft)?;
    c.positive("brake.pipe_speed_ft_per_s", b.pipe_speed_ft_per_s)?;
    let delay = match (b.delay_s, &spec.laws) {
        (Some(d), _) => c.non_negative("brake.delay_s", d)?,
        (None, Some(l)) => l.delay_s(speed, car_weight, w_res_kip),
        (None, None) => 12.0,
    };
    let curve = match &b.curve_csv {
        Some(p) => {
            let full = dir.join(p);
            let text = std::fs::read_to_string(&full).map_err(|e| {
                c.err(
                    "brake.curve_csv",
                    format!("cannot read {}: {e}", full.display()),
                )
            })?;
            Some(parse_curve_csv(
                &text,
                &full.display().to_string(),
                b.full_pressure_psi,
            )?)
        }
        None => None,
    };
    let blockage = match (spec.mode, &spec.blockage) {
        (Mode::BrakingOnly, Some(_)) => {
            return Err(c.err(
                "blockage",
                "the braking-only mode has no blockage; remove the [blockage] table",
            ))
        }
        (Mode::BrakingOnly, None) => None,
        (Mode::Residual, bl) => {
            let bl = bl.clone().unwrap_or_default();
            let ramp = c.non_negative("blockage.ramp_s", bl.ramp_s)?;
            let bdelay = match bl.delay_s {
                Some(d) => c.non_negative("blockage.delay_s", d)?,
                None => delay,
            };
            let force = match (bl.force_kip, &spec.laws) {
                (Some(f), _) => c.non_negative("blockage.force_kip", f)?,
                (None, Some(l)) => l.blockage_kip(car_weight),
                (None, None) => 400.0,
            };
            Some((bdelay, ramp, force))
        }
    };
    let r = &spec.resistance;
    c.positive("resistance.car_axles", r.car_axles)?;
    c.non_negative("resistance.frontal_area_ft2", r.frontal_area_ft2)?;
    let davis_c = if !r.enabled {
        None
    } else if let Some(ct) = r.c_lbf_per_ton_mph2 {
        Some(DavisC::PerTon(
            c.non_negative("resistance.c_lbf_per_ton_mph2", ct)?,
        ))
    } else {
        Some(DavisC::Classical {
            frontal_area_ft2: r.frontal_area_ft2,
        })
    };
    let sv = &spec.solver;
    let dt = c.positive("solver.time_step_s", sv.time_step_s)?;
    if dt > 1.0 {
        return Err(c.err(
            "solver.time_step_s",
            format!("{dt} s is too coarse for the ride-down (≤ 1 s)"),
        ));
    }
    let max_t = c.positive("solver.max_time_s", sv.max_time_s)?;
    if max_t / dt > 1e8 {
        return Err(c.err(
            "solver.max_time_s",
            "more than 1e8 steps; raise solver.time_step_s or lower this",
        ));
    }
    if sv.record_every == 0 {
        return Err(c.err("solver.record_every", "must be at least 1"));
    }
    let settings = Settings {
        car_brake_lbf: b.car_force_lbf,
        loco_brake_ratio: lo.brake_ratio,
        car_axles: r.car_axles,
        loco_axles: lo.axles,
        davis_c,
        onset_s: b.onset_s,
        rise_s: b.rise_s,
        baseline_length_ft: b.baseline_length_ft,
        pipe_speed_ft_per_s: b.pipe_speed_ft_per_s,
        ramp_s: blockage.map(|x| x.1).unwrap_or(4.0),
        dt_s: dt,
        max_time_s: max_t,
    };
    let inputs = Inputs {
        speed_mph: speed,
        cars,
        car_length_ft: car_length,
        car_weight_kip: car_mass_kip,
        locos,
        loco_weight_kip: loco_w,
        grade_pct: grade,
        brake_delay_s: delay,
        blockage: blockage.map(|x| (x.0, x.2)),
    };
    let model = Model::build(
        &inputs,
        &settings,
        curve,
        b.shift_curve,
        spec.mode == Mode::Residual,
    );
    Ok(Case {
        name: if spec.name.is_empty() {
            file.to_string()
        } else {
            spec.name.clone()
        },
        model,
        record_every: sv.record_every,
        brake_delay_s: delay,
        blockage,
    })
}
