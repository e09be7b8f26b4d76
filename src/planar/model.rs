//! Compiled planar model: every input checked and converted to SI once (in
//! `compile`). The `Model` is immutable and shared by all runs of a `--vary` study.
//!
//! Defaults chosen where the published models (ref: \[PLANAR\], docs/references.md)
//! give no value are named `DEFAULT_*` below, each with its reason.

use super::coupler::CouplerModel;
use super::friction::FrictionModel;

/// Time-step safety factor: fraction of the explicit stability limit (see [`step_rule`](super::step::step_rule)).
pub const DEFAULT_STEP_SAFETY: f64 = 0.3;
/// Largest step, s; keeps slow scenarios (no stiff couplers) resolved.
pub const DEFAULT_MAX_STEP_S: f64 = 0.01;
/// Stop criterion, m/s: a car moving slower than this is at rest.
pub const DEFAULT_STOP_SPEED: f64 = 0.05;
/// The reference reports coupler statistics over the first 20 couplers.
pub const DEFAULT_STATS_COUPLERS: usize = 20;
/// Axial coupler damping ratio: a small value so draft-gear ringing dies out
/// (the reference gives stiffness only; set 0 for a pure spring).
pub const DEFAULT_COUPLER_DAMPING: f64 = 0.05;
/// Lateral rail restraint per truck on track, N/m: the order of a track panel's
/// lateral stiffness; only keeps on-track trucks on the centre line.
pub const DEFAULT_RAIL_STIFFNESS: f64 = 5.0e7;
/// Lateral offset of a truck centre beyond which it counts as off the track, m.
/// ASSUMPTION (no value in the reference): the flange has then crossed the rail
/// head: flangeway clearance of a centred wheelset, about 11 mm per side for AAR
/// wheels in 56.5 in gauge, plus the rail-head width, about 75 mm (136 RE; 72 mm
/// for 60E1), rounded to 86 mm. Beyond it the wheel has no rail under its tread.
pub const DEFAULT_LATERAL_THRESHOLD: f64 = 0.086;
/// Rail restraint damping ratio.
pub const DEFAULT_RAIL_DAMPING: f64 = 0.5;
/// Car–car penalty stiffness, N/m: the order of car-body/tank-head crush stiffness.
pub const DEFAULT_CONTACT_STIFFNESS: f64 = 5.0e7;
/// Car–car normal damping ratio (restitution ≈ 0.5).
pub const DEFAULT_CONTACT_DAMPING: f64 = 0.2;
/// Steel-on-steel sliding friction between car bodies.
pub const DEFAULT_CONTACT_MU: f64 = 0.3;
/// Contacts of one pair closer together than this form one impact, s.
pub const DEFAULT_IMPACT_GAP_S: f64 = 0.1;
/// Rollover uses lateral acceleration low-passed over this, s: a penalty-contact
/// spike of a few ms cannot tip a car; a sustained push can.
pub const DEFAULT_ROLLOVER_FILTER_S: f64 = 0.1;
/// Friction ramps to zero below this slip speed, m/s.
pub const DEFAULT_REG_SPEED: f64 = 0.01;
/// Largest consist accepted (keeps a typo from allocating gigabytes).
pub const MAX_CARS: usize = 10_000;
/// Largest number of steps a run may plan (a typo in `duration_s` would otherwise
/// run for days).
pub const MAX_STEPS: f64 = 1.0e8;
/// Largest number of recorded pose samples per run.
pub const MAX_SAMPLES: f64 = 1.0e6;
/// MCAP pose rate, Hz.
pub const DEFAULT_SAMPLE_RATE: f64 = 30.0;

/// One rigid car in the plane.
#[derive(Debug, Clone)]
pub struct CarModel {
    /// Body length, m.
    pub length_m: f64,
    /// Body width, m.
    pub width_m: f64,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Yaw inertia about the CG, kg·m².
    pub yaw_inertia_kg_m2: f64,
    /// Distance from the CG to each truck centre, m (trucks symmetric).
    pub truck_half_spacing_m: f64,
    /// CG height, m.
    pub cg_height_m: f64,
    /// Lateral contact-point spacing, m.
    pub contact_spacing_m: f64,
}

impl CarModel {
    /// Lateral acceleration at which the car tips: g·(spacing/2)/h_cg, m/s².
    pub fn rollover_limit_m_per_s2(&self) -> f64 {
        super::rollover::tipping_limit(self.cg_height_m, self.contact_spacing_m)
    }
}

/// Lateral restraint of trucks still on the rails (track centre line y = 0).
#[derive(Debug, Clone, Copy)]
pub struct RailModel {
    /// Trucks before the POD are held on the centre line (`rail.rail_guidance`);
    /// false in the reference model: friction only.
    pub guidance: bool,
    /// Stiffness per truck, N/m.
    pub stiffness_n_per_m: f64,
    /// Damping ratio against the truck's effective mass.
    pub damping_ratio: f64,
    /// A truck on the rails derails once |lateral rail force| / (its vertical load)
    /// exceeds this (∞ by default: trucks leave the rails only at the POD, as in
    /// the reference model).
    pub derail_lv_ratio: f64,
}

/// Car–car contact parameters.
#[derive(Debug, Clone, Copy)]
pub struct ContactModel {
    /// Car–car contact on at all.
    pub enabled: bool,
    /// Penalty stiffness, N/m.
    pub stiffness_n_per_m: f64,
    /// Damping ratio against the pair's reduced mass.
    pub damping_ratio: f64,
    /// Coulomb friction coefficient.
    pub mu: f64,
    /// Impact grouping gap, s.
    pub impact_gap_s: f64,
}

/// Run control, SI.
#[derive(Debug, Clone)]
pub struct RunModel {
    /// Longest simulated time, s.
    pub duration_s: f64,
    /// Time step, s: the largest; a step is shortened while a coupler's swing
    /// moment is stiffer than this step resolves (see [`super::step::StepControl`]).
    pub dt_s: f64,
    /// Fraction of the stability limit used (`run.step_safety`).
    pub step_safety: f64,
    /// Lightest car, kg (for the step-size control).
    pub lightest_car_kg: f64,
    /// Stop speed, m/s.
    pub stop_speed_m_per_s: f64,
    /// Number of couplers the statistics cover.
    pub stats_couplers: usize,
    /// SVG snapshot times, s.
    pub snapshot_times_s: Vec<f64>,
    /// MCAP sample rate, Hz.
    pub sample_rate_hz: f64,
}

/// Compiled scenario.
#[derive(Debug, Clone)]
pub struct Model {
    /// Scenario name.
    pub name: String,
    /// Cars, lead first.
    pub cars: Vec<CarModel>,
    /// Coupler design (None: cars uncoupled).
    pub coupler: Option<CouplerModel>,
    /// Initial distance between consecutive car ends (the coupler's neutral length), m.
    pub car_gap_m: f64,
    /// Axial damping coefficient of coupler i (between car i and i+1, 0-based), N·s/m.
    pub coupler_damping_n_s_per_m: Vec<f64>,
    /// Truck friction.
    pub friction: FrictionModel,
    /// Rail restraint.
    pub rail: RailModel,
    /// Car–car contact.
    pub contact: ContactModel,
    /// Per car: takes part in car–car contact (`contact.cars`).
    pub contact_cars: Vec<bool>,
    /// Per coupler: may break (`coupler.breaks`, `coupler.break_couplers`).
    pub coupler_breakable: Vec<bool>,
    /// A truck this far off the centre line counts as off the track, m.
    pub lateral_threshold_m: f64,
    /// Per car: index of its coupled set (0 for the lead set).
    pub set_of_car: Vec<usize>,
    /// Rollover filter time constant, s.
    pub rollover_filter_s: f64,
    /// Run control.
    pub run: RunModel,
    /// Initial speed, m/s.
    pub speed_m_per_s: f64,
    /// Initial yaw rate of the lead car, rad/s.
    pub lead_yaw_rate_rad_per_s: f64,
}

impl Model {
    /// Number of couplers (cars − 1, whether coupled or not).
    pub fn n_couplers(&self) -> usize {
        self.cars.len().saturating_sub(1)
    }
}
