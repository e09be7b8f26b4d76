//! Collision scenario files (`scenarios/*.toml`): the train, the track and
//! wheel–rail contact, the obstacle and its placement, the head car's front end,
//! the inter-car couplers, the derailment criteria and the run settings.
//!
//! Collision angle θ0 (given on the command line): the angle between the
//! obstacle's impacted face and the plane square to the direction of travel.
//! θ0 = 0° is the obstacle face square to the track (the long side of the lorry
//! across the track); a positive θ0 turns the obstacle counter-clockwise seen
//! from above (about +z, track frame), so its face normal points forward and to
//! the left and the train is deflected to the right.

use super::criteria::CriteriaSpec;
use super::wheel_rail::WheelRailSpec;
use serde::Deserialize;

/// A whole scenario file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// Name and the train.
    pub scenario: ScenarioInfo,
    /// Track, wheel profile and contact laws.
    #[serde(default)]
    pub wheel_rail: WheelRailSpec,
    /// The obstacle.
    pub obstacle: ObstacleSpec,
    /// Inter-car couplers.
    pub couplers: CouplerSpec,
    /// Contact between the facing end walls of coupled cars (absent: none).
    #[serde(default)]
    pub end_contact: Option<EndContactSpec>,
    /// Derailment thresholds.
    #[serde(default)]
    pub criteria: CriteriaSpec,
    /// Integration and output settings.
    #[serde(default)]
    pub run: RunSpec,
}

/// Name, description, train.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioInfo {
    /// Short name.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Consist (or vehicle) file, relative to the scenario file.
    pub train: String,
    /// The head car's front end (`spec::nose` file), relative to the scenario file.
    pub nose: String,
}

/// The deformable obstacle: a box-shaped rigid body whose impacted face crushes
/// locally and permanently (a crush field over the face), with a solid core
/// behind its crushable depth.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Size `[depth along the face normal, width along the face, height]`, m. The
    /// box stands on the ground; its obstacle frame has x along the face normal
    /// (away from the train at θ0 = 0), y along the face, z up, origin at the
    /// centre of the impacted face on the ground.
    pub size_m: [f64; 3],
    /// Initial clearance between the nose and the obstacle, m.
    pub approach_gap_m: f64,
    /// Lateral offset of the obstacle reference point from the track centre line, m.
    #[serde(default)]
    pub lateral_offset_m: f64,
    /// Whole-face crush characteristic: force against crush `[[m, N], …]` of a
    /// rigid flat plate covering the impacted face, from [0, 0].
    pub crush_curve_m_n: Vec<[f64; 2]>,
    /// Depth that can be crushed before the solid core, m (default: the last
    /// crush of the curve).
    #[serde(default)]
    pub crushable_depth_m: Option<f64>,
    /// Crush pressure of the solid core behind the crushable depth, Pa.
    pub core_pressure_pa: f64,
    /// Cell size of the crush field over the face, m.
    #[serde(default = "d_cell")]
    pub cell_size_m: f64,
    /// Friction between train and obstacle.
    pub friction: f64,
    /// Ground contact under the obstacle.
    pub ground: GroundSpec,
}

fn d_cell() -> f64 {
    0.1
}

/// Ground contact under the obstacle.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroundSpec {
    /// Ground level (road surface) above rail top, m.
    #[serde(default)]
    pub level_m: f64,
    /// Penalty stiffness per box corner, N/m.
    pub stiffness_n_per_m: f64,
    /// Damping per box corner, N·s/m.
    pub damping_n_s_per_m: f64,
    /// Friction coefficient obstacle–ground.
    pub friction: f64,
}

/// Couplers between the cars (semi-permanent, gas–liquid buffer plus crush tube).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CouplerSpec {
    /// Coupler height above rail top, m.
    pub height_m: f64,
    /// How far each coupler's pivot (the universal joint at its base) sits
    /// inside its car body's end, m; 0 (the default) puts it at the end face, so
    /// the bar is as long as the gap between the cars.
    #[serde(default)]
    pub pivot_setback_m: f64,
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
    /// Fraction of the elastic force lost on unloading (hysteresis), 0…1.
    pub hysteresis: f64,
    /// Crush tube: plateau force, N.
    pub tube_force_n: f64,
    /// Crush tube: stroke, m.
    pub tube_stroke_m: f64,
    /// Horizontal swing limit, degrees.
    pub swing_horizontal_deg: f64,
    /// Vertical swing limit, degrees.
    pub swing_vertical_deg: f64,
    /// Stiffness of the swing stops, N·m/rad.
    pub swing_stop_stiffness_n_m_per_rad: f64,
}

/// Contact between the facing end walls of each coupled pair of car bodies
/// (`elements::end_contact`): every corner of one wall against the other wall.
/// Each wall spans its car's `geometry.carbody_width_m` and reaches from
/// `wall_bottom_m` up to its car's `geometry.carbody_height_m` above rail top.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EndContactSpec {
    /// Penalty stiffness per wall corner, N/m.
    pub stiffness_n_per_m: f64,
    /// Damping per wall corner along the wall normal, N·s/m (it only ever adds to
    /// the push).
    pub damping_n_s_per_m: f64,
    /// Lower edge of the end walls above rail top, m.
    pub wall_bottom_m: f64,
    /// Enlargement of the facing wall's outline on every side, m: corners that far
    /// outside it still bear.
    pub edge_margin_m: f64,
}

/// Run settings.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Simulated time after the start, s.
    #[serde(default = "d_duration")]
    pub duration_s: f64,
    /// Integration step, s (0: the step rule's default).
    #[serde(default)]
    pub dt_s: f64,
    /// Output sample interval for logs and MCAP, s.
    #[serde(default = "d_output")]
    pub output_interval_s: f64,
    /// ω·h to which a step is divided where a wheel contact impacts (normal speed
    /// above 0.1 m/s): the integration tolerance of impacts, 0 < x ≤ 1.39 (the
    /// step rule's own margin). Default 0.5: RK4 then loses about 0.14 % of an
    /// impact's energy. Halve it to check that a result does not depend on it.
    /// Absent: the integrator's own default (`dynamics::integrator::IMPACT_OMEGA_H`),
    /// which [`RunSpec::impact_omega_h_or`] supplies.
    #[serde(default)]
    pub impact_omega_h: Option<f64>,
}

impl RunSpec {
    /// The impact tolerance given, or `default` (the integrator's) when absent.
    pub fn impact_omega_h_or(&self, default: f64) -> f64 {
        self.impact_omega_h.unwrap_or(default)
    }
}

fn d_duration() -> f64 {
    3.0
}
fn d_output() -> f64 {
    0.002
}

impl Default for RunSpec {
    fn default() -> Self {
        RunSpec {
            duration_s: d_duration(),
            dt_s: 0.0,
            output_interval_s: d_output(),
            impact_omega_h: None,
        }
    }
}
