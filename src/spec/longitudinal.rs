//! The train-to-train crash test scenario file (`scenarios/train-to-train.toml`):
//! serde types as users write them. `longitudinal::scenario` compiles them into
//! the SI crash test, checking every value with an error naming the file, the
//! key and the reason.

use serde::Deserialize;

/// The whole scenario file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CrashTestSpec {
    /// Name, speeds and distances of the test.
    pub test: TestSpec,
    /// The moving and the standing train (identical).
    pub trains: TrainsSpec,
    /// Couplers between all coupled vehicles.
    pub couplers: Coupler1dSpec,
    /// The head cars' front ends, which meet at the train-to-train interface.
    pub front_end: FrontEndSpec,
    /// The traction car that pushes the moving train.
    pub traction_car: TractionCarSpec,
    /// The standing braking car the trains run into at the end.
    pub braking_car: BrakingCarSpec,
    /// Brake-shoe law of the traction car and the braking car.
    pub brake: BrakeSpec,
    /// Integration settings.
    #[serde(default)]
    pub run: Run1dSpec,
    /// The 3-D vehicles of the co-simulation (`--cosim`).
    #[serde(default)]
    pub cosim: Option<CosimSpec>,
}

/// `[cosim]`: the 3-D model of the collision phase.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CosimSpec {
    /// Template vehicle file (relative to the scenario) of every car; its car
    /// body's mass and inertias are scaled to each car's mass.
    pub vehicle: String,
    /// Height of the couplers and the fronts' line of action above rail top, m.
    pub coupler_height_m: f64,
    /// Longest 3-D phase, s.
    #[serde(default = "d_cosim_max")]
    pub max_duration_s: f64,
    /// Wheel–rail contact (as in the collision scenarios).
    pub wheel_rail: super::wheel_rail::WheelRailSpec,
}

fn d_cosim_max() -> f64 {
    5.0
}

/// `[test]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TestSpec {
    /// Short name.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Speed at which the traction car releases the moving train, km/h.
    pub impact_speed_kmh: f64,
    /// Distance the moving train coasts from its release to the impact, m
    /// (the standing train stands that far ahead of its front at the release).
    pub coast_distance_m: f64,
    /// Gap between the standing train's far end and the braking car's coupler
    /// at the start, m.
    pub gap_to_braking_car_m: f64,
}

/// `[trains]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainsSpec {
    /// Car masses of one train, t, car 1 (the head car whose front meets the
    /// other train) first.
    pub car_masses_t: Vec<f64>,
    /// Distance between the mass points of two coupled cars, and between the
    /// two head cars' mass points when their fronts touch, m.
    pub car_length_m: f64,
}

/// `[couplers]`: the coupler's axial law (buffer with hysteresis, crush tube)
/// and its dead band.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Coupler1dSpec {
    /// Buffer tension: maximum force, N.
    pub tension_force_n: f64,
    /// Buffer tension: maximum stroke, m.
    pub tension_stroke_m: f64,
    /// Buffer compression: maximum force, N.
    pub compression_force_n: f64,
    /// Buffer compression: maximum stroke, m.
    pub compression_stroke_m: f64,
    /// Stiffness once the buffer bottoms out, N/m.
    pub solid_stiffness_n_per_m: f64,
    /// Fraction of the elastic force lost on unloading, 0…1.
    pub hysteresis: f64,
    /// Crush tube: plateau force, N.
    pub tube_force_n: f64,
    /// Crush tube: stroke, m.
    pub tube_stroke_m: f64,
    /// Total free play of the dead band, m.
    #[serde(default)]
    pub slack_m: f64,
}

/// `[front_end]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrontEndSpec {
    /// Nose file (relative to the scenario): crush regions, absorbers, structure.
    pub nose: String,
    /// Car-body width, m (the nose's envelope).
    pub carbody_width_m: f64,
    /// Car-body height above rail top, m (the nose's envelope).
    pub carbody_height_m: f64,
    /// Unloading stiffness of the two fronts in series, N/m.
    pub unload_stiffness_n_per_m: f64,
    /// The head cars' automatic couplers latch when the fronts meet, so the
    /// trains then also hold together in tension (the `[couplers]` buffer's
    /// tension branch about the crushed contact position).
    #[serde(default = "d_true")]
    pub couplers_latch: bool,
}

fn d_true() -> bool {
    true
}

/// `[traction_car]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TractionCarSpec {
    /// Mass, t.
    pub mass_t: f64,
    /// Starting tractive effort at full power setting, N.
    pub max_tractive_effort_n: f64,
    /// Rated power at the wheel, W.
    pub max_power_w: f64,
    /// Share of the rated power the driver uses, 0…1 (the tractive effort
    /// at each speed is this share of the full curve).
    pub power_share: f64,
}

/// `[braking_car]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BrakingCarSpec {
    /// Mass, t.
    pub mass_t: f64,
}

/// `[brake]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BrakeSpec {
    /// Converted brake-shoe pressure K_h, N.
    pub shoe_pressure_n: f64,
    /// Idle time from the command to the first brake force, s.
    pub idle_time_s: f64,
    /// Coefficient of the initial-speed term of φ_h, 1/(km/h).
    pub speed_coefficient: f64,
}

/// `[run]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Run1dSpec {
    /// Step while any impact or coupling is under way, s.
    #[serde(default = "d_dt")]
    pub dt_s: f64,
    /// Step while the vehicles run apart or together without impact, s.
    #[serde(default = "d_coast_dt")]
    pub coast_dt_s: f64,
    /// Sample interval of the recorded time series, s.
    #[serde(default = "d_output")]
    pub output_interval_s: f64,
    /// The test must be over (everything at rest) by then, s.
    #[serde(default = "d_max")]
    pub max_duration_s: f64,
}

fn d_dt() -> f64 {
    5e-4
}
fn d_coast_dt() -> f64 {
    5e-3
}
fn d_output() -> f64 {
    0.01
}
fn d_max() -> f64 {
    600.0
}

impl Default for Run1dSpec {
    fn default() -> Self {
        Run1dSpec {
            dt_s: d_dt(),
            coast_dt_s: d_coast_dt(),
            output_interval_s: d_output(),
            max_duration_s: d_max(),
        }
    }
}
