//! Case files (`scenarios/severity/*.toml`): one derailment's inputs in the
//! source's US customary units, compiled (validated, converted) into a [`Model`].
//!
//! Defaults where a key is absent are the typical fixed settings of [FRA-SEV]
//! (docs/references.md): 59 ft cars, 12 s delay, 400 kip blockage, 4 s ramp,
//! grade 0, 7800 lbf per car, locomotives 9 % of weight.

use super::brake::parse_curve_csv;
use super::forces::DavisC;
use super::laws::Laws;
use super::model::{Inputs, Model, Settings};
use crate::error::Result;
use crate::units::{KIP_KG, MLB_KG};
use crate::validate::Ctx;
use serde::Deserialize;
use std::path::Path;

/// What is modelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// The residual train behind the POD, with blockage and mass loss (default).
    #[default]
    Residual,
    /// Validation of the braking model alone: the part of the train ahead of the
    /// POD, no blockage, no cars lost.
    BrakingOnly,
}

/// A case file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseSpec {
    /// Display name.
    #[serde(default)]
    pub name: String,
    /// Where the data came from (free text, not used).
    #[serde(default)]
    pub source: String,
    /// `residual` (default) or `braking_only`.
    #[serde(default)]
    pub mode: Mode,
    /// Derailment speed, mph.
    pub speed_mph: f64,
    /// Cars in the modelled part (residual: cars behind the POD).
    pub cars: u32,
    /// Car length, ft (default 59).
    #[serde(default = "d_car_length")]
    pub car_length_ft: f64,
    /// Average car weight, kip (the feature of the laws; also the per-car weight
    /// when `residual_mass_mlb` is absent).
    pub car_weight_kip: f64,
    /// Total mass of the modelled part incl. locomotives, million lb. When given,
    /// the per-car mass on the rails is (this − locomotives)/cars.
    pub residual_mass_mlb: Option<f64>,
    /// Grade, %, uphill positive (default 0).
    #[serde(default)]
    pub grade_pct: f64,
    /// Trailing locomotives.
    #[serde(default)]
    pub locomotives: LocoSpec,
    /// Braking.
    #[serde(default)]
    pub brake: BrakeSpec,
    /// Blockage at the POD (residual mode only).
    pub blockage: Option<BlockageSpec>,
    /// Delay/blockage laws used for whatever `brake.delay_s` / `blockage.force_kip` leave unset.
    pub laws: Option<Laws>,
    /// Train resistance.
    #[serde(default)]
    pub resistance: ResistanceSpec,
    /// Integration settings.
    #[serde(default)]
    pub solver: SolverSpec,
}

fn d_car_length() -> f64 {
    59.0
}

/// Locomotives in the modelled part.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LocoSpec {
    /// Number of locomotives (default 0).
    pub count: u32,
    /// Weight of one, kip (default 415: a six-axle road locomotive; not in [FRA-SEV]).
    pub weight_kip: f64,
    /// Axles per locomotive (default 6).
    pub axles: f64,
    /// Brake force as a fraction of weight (default 0.09, ref).
    pub brake_ratio: f64,
}

impl Default for LocoSpec {
    fn default() -> Self {
        LocoSpec {
            count: 0,
            weight_kip: 415.0,
            axles: 6.0,
            brake_ratio: 0.09,
        }
    }
}

/// Braking.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BrakeSpec {
    /// Car brake force at full pressure, lbf (default 7800, ref).
    pub car_force_lbf: f64,
    /// Brake delay δ_brake, s (default 12, ref; or from `[laws]` when given).
    pub delay_s: Option<f64>,
    /// Baseline curve onset T_0, s (default 2.5).
    pub onset_s: f64,
    /// Baseline curve rise time, s (default 12).
    pub rise_s: f64,
    /// Baseline train length L_0, ft (default 2852, ref).
    pub baseline_length_ft: f64,
    /// Brake-pipe propagation speed, ft/s (default 1150, ref).
    pub pipe_speed_ft_per_s: f64,
    /// Recorded curve CSV (`time_s,fraction` or `time_s,pressure_psi`), path relative to the case file.
    pub curve_csv: Option<String>,
    /// Full pressure for a psi curve (default: the curve's maximum).
    pub full_pressure_psi: Option<f64>,
    /// Shift the recorded curve by the propagation formula (default false: used as recorded).
    pub shift_curve: bool,
}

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

/// Blockage force at the POD.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BlockageSpec {
    /// Steady value BF, kip (default 400, ref; or from `[laws]`).
    pub force_kip: Option<f64>,
    /// δ_block, s (default = the brake delay, ref).
    pub delay_s: Option<f64>,
    /// Ramp time, s (default 4, ref).
    pub ramp_s: f64,
}

impl Default for BlockageSpec {
    fn default() -> Self {
        BlockageSpec {
            force_kip: None,
            delay_s: None,
            ramp_s: 4.0,
        }
    }
}

/// Train resistance.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ResistanceSpec {
    /// Davis resistance on (default true).
    pub enabled: bool,
    /// Axles per car (default 4).
    pub car_axles: f64,
    /// Frontal area for the classical C term, ft² (default 90).
    pub frontal_area_ft2: f64,
    /// Fixed C per ton instead, lbf/(ton·mph²) (the source prints 5.2; flagged ambiguous).
    pub c_lbf_per_ton_mph2: Option<f64>,
}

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

/// Integration settings.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverSpec {
    /// Fixed RK4 step, s (default 0.01).
    pub time_step_s: f64,
    /// Run limit, s (default 600).
    pub max_time_s: f64,
    /// Record every N-th step in the ride-down output (default 10).
    pub record_every: usize,
}

impl Default for SolverSpec {
    fn default() -> Self {
        SolverSpec {
            time_step_s: 0.01,
            max_time_s: 600.0,
            record_every: 10,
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
