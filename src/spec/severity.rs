//! Severity case files (`scenarios/severity/*.toml`): one derailment's inputs
//! in the source's US customary units, as written. `severity::case` compiles
//! them (checks, converts) into a model; the defaults of [`BrakeSpec`] and
//! [`ResistanceSpec`] are the model's own settings and are set there.
//!
//! Defaults where a key is absent are the typical fixed settings of [FRA-SEV]
//! (docs/references.md): 59 ft cars, 12 s delay, 400 kip blockage, 4 s ramp,
//! grade 0, 7800 lbf per car, locomotives 9 % of weight.

use serde::{Deserialize, Serialize};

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

/// Parameters of the delay and blockage laws (source units, as published).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Laws {
    /// a0, s.
    pub a0_s: f64,
    /// a1, s/mph.
    pub a1_s_per_mph: f64,
    /// a2, s/kip (car weight).
    pub a2_s_per_kip: f64,
    /// a3, s/kip (residual-train weight).
    pub a3_s_per_kip: f64,
    /// b0, kip.
    pub b0_kip: f64,
    /// b1, kip/kip (dimensionless).
    pub b1: f64,
}
