//! Scenario file of the planar pile-up model: serde types mirroring
//! `scenarios/planar/*.toml`, and `--set KEY=VALUE` overrides applied on the TOML
//! value tree before deserialising (so errors still name the key).
//!
//! Quantities the reference gives in US units may be written in either unit
//! (`length_ft` or `length_m`); exactly one of each pair may appear. Conversion to
//! SI happens once, in [`crate::planar::model::Model::compile`].

use crate::error::{Error, Result};
pub use crate::spec::overrides::{apply_set, parse_tree, parse_value, split_assignment};
use serde::Deserialize;

/// Whole scenario file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// Short name shown in outputs.
    pub name: Option<String>,
    /// Free text.
    pub description: Option<String>,
    /// Run control.
    pub run: RunSpec,
    /// Initial conditions of the derailment.
    pub initial: InitialSpec,
    /// Cars in the consist.
    pub consist: ConsistSpec,
    /// Couplers between consecutive cars.
    pub coupler: CouplerSpec,
    /// Truck friction (on and off the track).
    pub friction: FrictionSpec,
    /// Lateral guidance of trucks still on the rails.
    #[serde(default)]
    pub rail: RailSpec,
    /// Car–car contact.
    #[serde(default)]
    pub contact: ContactSpec,
    /// Rollover check.
    #[serde(default)]
    pub rollover: RolloverSpec,
    /// When a car counts as derailed.
    #[serde(default)]
    pub derailment: DerailmentSpec,
}

/// `[derailment]`: a car counts as derailed once a truck has passed the point of
/// derailment or has moved off the track centre line by more than a threshold.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DerailmentSpec {
    /// Lateral offset of a truck centre from the track centre line beyond which its
    /// wheels are off the rail head, m (default 0.086).
    pub lateral_threshold_m: Option<f64>,
}

/// `[run]`: duration, step rule, outputs.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Longest simulated time, s (the run ends earlier once every car has stopped).
    pub duration_s: f64,
    /// Fraction of the explicit stability limit used as time step (default 0.3).
    pub step_safety: Option<f64>,
    /// Upper bound on the time step, s (default 0.01).
    pub max_step_s: Option<f64>,
    /// A car counts as stopped below this speed, m/s (default 0.05).
    pub stop_speed_m_per_s: Option<f64>,
    /// Coupler statistics cover the first N couplers (default 20).
    pub stats_couplers: Option<usize>,
    /// Times drawn by `--svg`, s (default: 5 times spread over the run).
    pub snapshot_times_s: Option<Vec<f64>>,
    /// Pose sampling rate for `--out`, Hz (default 30).
    pub sample_rate_hz: Option<f64>,
}

/// `[initial]`: state at the start of the derailment.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    /// Initial speed of every car (one of the three).
    pub speed_mph: Option<f64>,
    /// Initial speed, km/h.
    pub speed_kmh: Option<f64>,
    /// Initial speed, m/s.
    pub speed_m_per_s: Option<f64>,
    /// Initial yaw rate of the lead car (one of the two), °/s.
    pub lead_yaw_rate_deg_per_s: Option<f64>,
    /// Initial yaw rate of the lead car, rad/s.
    pub lead_yaw_rate_rad_per_s: Option<f64>,
}

/// `[consist]`: number of cars, the default car and per-car overrides.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConsistSpec {
    /// Number of cars (car 1 leads).
    pub cars: usize,
    /// Properties shared by every car.
    pub car: CarSpec,
    /// Cars per coupled set, lead set first (e.g. `[8, 8]`); the coupler between two
    /// sets breaking is reported as a set separating (default: one set).
    pub sets: Option<Vec<usize>>,
    /// Per-car changes, `[[consist.override]]` with `car = N` (1-based).
    #[serde(default, rename = "override")]
    pub overrides: Vec<CarSpec>,
}

/// One car's properties. In `consist.car` every quantity is required (except
/// `yaw_inertia_kg_m2`); in an override only `car` is, the rest replace defaults.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CarSpec {
    /// Car number (1-based), only in `[[consist.override]]`.
    pub car: Option<usize>,
    /// Body length.
    pub length_ft: Option<f64>,
    /// Body length, m.
    pub length_m: Option<f64>,
    /// Body width.
    pub width_ft: Option<f64>,
    /// Body width, m.
    pub width_m: Option<f64>,
    /// Mass.
    pub mass_lb: Option<f64>,
    /// Mass, kg.
    pub mass_kg: Option<f64>,
    /// Distance between the two truck centres.
    pub truck_centers_ft: Option<f64>,
    /// Distance between the two truck centres, m.
    pub truck_centers_m: Option<f64>,
    /// Height of the centre of gravity above the contact plane.
    pub cg_height_ft: Option<f64>,
    /// CG height, m.
    pub cg_height_m: Option<f64>,
    /// Lateral spacing of the wheel contact points (rollover lever is half of it).
    pub contact_spacing_ft: Option<f64>,
    /// Contact-point spacing, m.
    pub contact_spacing_m: Option<f64>,
    /// Yaw inertia, kg·m² (default: thin rod, m·L²/12).
    pub yaw_inertia_kg_m2: Option<f64>,
}

/// `[coupler]`: one coupler design used between every pair of cars.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CouplerSpec {
    /// `false` leaves the cars uncoupled (default true).
    pub enabled: Option<bool>,
    /// `false`: no coupler ever breaks, whatever its limits (default true).
    pub breaks: Option<bool>,
    /// Only couplers `[first, last]` (1-based, inclusive) can break (default: all).
    pub break_couplers: Option<[usize; 2]>,
    /// Neutral length between the car ends.
    pub length_ft: Option<f64>,
    /// Neutral length, m.
    pub length_m: Option<f64>,
    /// Total free play, split evenly into slack in draft and in buff.
    pub dead_band_ft: Option<f64>,
    /// Total free play, m.
    pub dead_band_m: Option<f64>,
    /// Linear stiffness beyond the dead band.
    pub stiffness_lbf_per_ft: Option<f64>,
    /// Linear stiffness, N/m.
    pub stiffness_n_per_m: Option<f64>,
    /// Axial damping as a fraction of critical for the two cars (default 0.05).
    pub damping_ratio: Option<f64>,
    /// Bell-mouth limit of the swing angle, °.
    pub max_swing_deg: f64,
    /// Restoring moment = slope · (excess angle in °)^order.
    pub torque_slope_lbf_ft_per_deg_n: Option<f64>,
    /// Torque slope, N·m/°ⁿ.
    pub torque_slope_nm_per_deg_n: Option<f64>,
    /// Polynomial order n of the restoring moment.
    pub torque_order: f64,
    /// Coupler breaks above this tensile (draft) force.
    pub break_force_lbf: Option<f64>,
    /// Tensile break force, N.
    pub break_force_n: Option<f64>,
    /// Coupler breaks above this compressive (buff) force (default: never).
    pub break_buff_force_lbf: Option<f64>,
    /// Compressive break force, N.
    pub break_buff_force_n: Option<f64>,
    /// Coupler breaks above this swing moment.
    pub break_moment_lbf_ft: Option<f64>,
    /// Break moment, N·m.
    pub break_moment_nm: Option<f64>,
    /// Connector yield strength (tension and compression): force saturates, set accumulates.
    pub yield_force_lbf: Option<f64>,
    /// Yield strength, N.
    pub yield_force_n: Option<f64>,
    /// A yielding connector separates once its permanent set exceeds this, m.
    pub break_stroke_m: Option<f64>,
}

/// Friction law of derailed trucks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FrictionModelSpec {
    /// Constant μ_off.
    Coulomb,
    /// Slip-rate dependent ballast curve `[friction.stribeck]`.
    Stribeck,
}

/// `[friction]`: trucks on and off the rails.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionSpec {
    /// μ of trucks still on the rails (emergency braking), applied after `brake_response_s`.
    pub mu_on: f64,
    /// μ of derailed trucks (Coulomb model).
    pub mu_off: Option<f64>,
    /// Delay before the brakes act on trucks still on the rails, s (default 0).
    pub brake_response_s: Option<f64>,
    /// `coulomb` (default) or `stribeck`.
    pub model: Option<FrictionModelSpec>,
    /// Ballast curve, required when `model = "stribeck"`.
    pub stribeck: Option<StribeckSpec>,
    /// Track surface (between and on the rails) with its own curve; beside it the
    /// ballast curve applies, scaled by its multiplier. Without this table the
    /// ballast curve covers the whole ground.
    pub track_surface: Option<TrackSurfaceSpec>,
    /// Below this slip speed friction ramps linearly to zero, m/s (default 0.01; raised
    /// automatically to keep the explicit step stable).
    pub regularisation_speed_m_per_s: Option<f64>,
}

/// `[friction.stribeck]`: μ(v) = μ_B·(μ_d + (μ_s − μ_d)·exp(−(v/v_s)^δ) + k_v·v).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StribeckSpec {
    /// Boundary friction at standstill μ_s.
    pub boundary: f64,
    /// Dynamic friction at speed μ_d.
    pub dynamic: f64,
    /// Stribeck speed v_s, m/s.
    pub stribeck_speed_m_per_s: f64,
    /// Shape exponent δ (default 2).
    pub exponent: Option<f64>,
    /// Viscous term k_v, s/m (default 0).
    pub viscous_s_per_m: Option<f64>,
    /// Ballast multiplier μ_B (default 1).
    pub ballast_multiplier: Option<f64>,
}

/// `[friction.track_surface]`: μ(v) = μ_d + (μ_s − μ_d)·exp(−(v/v_s)^δ) + k_v·v for
/// wheel contacts with |y| ≤ `half_width_m` (track frame), not scaled by μ_B.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackSurfaceSpec {
    /// Half-width of the track surface about the centre line, m.
    pub half_width_m: f64,
    /// Boundary friction at standstill μ_s.
    pub boundary: f64,
    /// Dynamic friction at speed μ_d.
    pub dynamic: f64,
    /// Stribeck speed v_s, m/s.
    pub stribeck_speed_m_per_s: f64,
    /// Shape exponent δ (default 2).
    pub exponent: Option<f64>,
    /// Viscous term k_v, s/m (default 0).
    pub viscous_s_per_m: Option<f64>,
}

/// `[rail]`: lateral restraint of trucks that have not reached the point of derailment.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RailSpec {
    /// `true`: trucks that have not reached the point of derailment are held on the
    /// centre line by a lateral spring (real trucks are guided until they climb).
    /// Default `false`, as in the reference model: every truck carries friction only.
    pub rail_guidance: Option<bool>,
    /// Lateral stiffness per truck, N/m (default 5e7).
    pub lateral_stiffness_n_per_m: Option<f64>,
    /// Damping as a fraction of critical (default 0.5).
    pub damping_ratio: Option<f64>,
    /// Optional L/V limit: a truck on the rails pushed sideways harder than this
    /// times its vertical load derails there (default: none).
    pub derail_lv_ratio: Option<f64>,
}

/// `[contact]`: car–car contact between convex outlines.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// `false`: car bodies pass through each other (default true).
    pub enabled: Option<bool>,
    /// Only cars `[first, last]` (1-based, inclusive) take part (default: all).
    pub cars: Option<[usize; 2]>,
    /// Penalty stiffness, N/m (default 5e7).
    pub stiffness_n_per_m: Option<f64>,
    /// Normal damping as a fraction of critical for the pair (default 0.2).
    pub damping_ratio: Option<f64>,
    /// Coulomb friction between car bodies (default 0.3).
    pub mu: Option<f64>,
    /// Contacts of one pair less than this apart belong to one impact, s (default 0.1).
    pub impact_gap_s: Option<f64>,
}

/// `[rollover]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RolloverSpec {
    /// Time constant of the low-pass filter on the lateral acceleration, s (default 0.1).
    pub filter_s: Option<f64>,
}

/// Deserialise a value tree into a [`ScenarioSpec`]; errors name `file` and the key path.
pub fn from_tree(tree: toml::Value, file: &str) -> Result<ScenarioSpec> {
    serde_path_to_error::deserialize(tree).map_err(|e| {
        let key = e.path().to_string();
        let key = if key.is_empty() || key == "." {
            "-".to_string()
        } else {
            key
        };
        Error::input(file, key, e.into_inner().message().to_string())
    })
}
