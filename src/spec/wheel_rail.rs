//! The wheel–rail section of vehicle and scenario files (`[wheel_rail]` with
//! `[wheel_rail.track]`, `[wheel_rail.wheel]`, `[wheel_rail.contact]`): the serde
//! types as users write them, in the file's units. `contact::track` compiles them
//! into the SI [`crate::contact::TrackGeometry`]; `contact::wheelset` into the
//! contact model.
//!
//! Defaults (ref: [WR-STD], the standard track and wheelset set-up, with
//! \[EN13715\] and \[Iwnicki1998\]; docs/references.md): gauge 1435 mm measured 14 mm
//! below the rail top, rails inclined 1:40 toward the track centre, flange-back
//! distance 1360 mm, taping line 70 mm from the flange back, r0 = 460 mm (S1002),
//! G = 82 GPa, ν = 0.28, μ = 0.3.

use serde::{Deserialize, Serialize};

/// Which saturation law turns creepages into forces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum CreepLawKind {
    /// Kalker linear forces scaled by Shen–Hedrick–Elkins (1983). Default.
    #[default]
    ShenHedrickElkins,
    /// Polach (1999/2000) with his spin correction.
    Polach,
    /// Regularised Coulomb: F = −μN·s/√(|s|² + s_reg²), spin ignored.
    Coulomb,
    /// Kalker's simplified theory, FASTSIM ([`crate::contact::fastsim`]).
    Fastsim,
}

/// Track section of a scenario or vehicle file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrackSpec {
    /// Rail profile: a file path (two-column or `.prr`) or `builtin:60E1`.
    pub rail_profile: String,
    /// Track gauge, mm.
    pub gauge_mm: f64,
    /// Depth below the rail top at which the gauge is measured, mm.
    pub gauge_depth_mm: f64,
    /// Rail inclination toward the track centre as 1:n; `0` means upright rails.
    pub rail_inclination_one_in: f64,
    /// Ground (sleeper/ballast top) depth below the rail top, mm. Default 182 =
    /// 172 mm rail height (ref) + 10 mm rail pad (assumed).
    pub ground_depth_mm: f64,
    /// Ground penalty stiffness per wheel, N/m (assumed: 2e8, sleeper/ballast order).
    pub ground_stiffness_n_per_m: f64,
    /// Ground penalty damping per wheel, N·s/m (assumed: 2e5, ≈ 17 % of critical
    /// for a 1.8 t wheelset).
    pub ground_damping_n_s_per_m: f64,
    /// Coulomb friction of a wheel on the ground (assumed 0.5).
    pub ground_friction: f64,
    /// Speed below which ground friction is regularised (linear), m/s.
    pub ground_friction_reg_speed_m_per_s: f64,
    /// Stiffness of the rail's side against a derailed wheel's rim, per metre of
    /// rim in contact, N/m per m (assumed: 2e9, so a rim bearing on ~0.1 m of the
    /// rail side meets 2e8 N/m, the order of the rail's lateral support and the
    /// ground's stiffness per wheel).
    pub rail_side_stiffness_n_per_m2: f64,
    /// Damping of the rail's side per metre of rim, N·s/m per m (assumed: 2e6, the
    /// ground's damping-to-stiffness ratio of 1 ms).
    pub rail_side_damping_n_s_per_m2: f64,
}

impl Default for TrackSpec {
    fn default() -> Self {
        TrackSpec {
            rail_profile: "builtin:60E1".into(),
            gauge_mm: 1435.0,
            gauge_depth_mm: 14.0,
            rail_inclination_one_in: 40.0,
            ground_depth_mm: 182.0,
            ground_stiffness_n_per_m: 2.0e8,
            ground_damping_n_s_per_m: 2.0e5,
            ground_friction: 0.5,
            ground_friction_reg_speed_m_per_s: 0.01,
            rail_side_stiffness_n_per_m2: 2.0e9,
            rail_side_damping_n_s_per_m2: 2.0e6,
        }
    }
}

/// Wheelset geometry seen by the contact.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WheelSpec {
    /// Wheel profile: a file path (two-column or `.prw`) or `builtin:S1002`.
    pub wheel_profile: String,
    /// Nominal rolling radius r0 at the taping line, mm (460 S1002 benchmarks; 430
    /// for the high-speed car).
    pub nominal_radius_mm: f64,
    /// Flange-back (back-to-back) distance, mm.
    pub flange_back_mm: f64,
    /// Taping line distance from the flange back, mm.
    pub taping_line_from_flange_back_mm: f64,
}

impl Default for WheelSpec {
    fn default() -> Self {
        WheelSpec {
            wheel_profile: "builtin:S1002".into(),
            nominal_radius_mm: 460.0,
            flange_back_mm: 1360.0,
            taping_line_from_flange_back_mm: 70.0,
        }
    }
}

/// Contact laws.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactLawSpec {
    /// Wheel–rail friction coefficient μ (per scenario).
    pub friction: f64,
    /// Tangential law: `shen_hedrick_elkins` (default), `polach`, `coulomb`,
    /// `fastsim` (Kalker's simplified theory).
    pub creep_law: CreepLawKind,
    /// Contact geometry: `table` (default; the tabulated geometry of
    /// `contact::table` where it covers the pose, the search elsewhere) or `search`
    /// (the search everywhere).
    pub geometry: ContactGeometryKind,
    /// Shear modulus of wheel and rail steel, GPa.
    pub shear_modulus_gpa: f64,
    /// Poisson ratio of steel (Hertz modulus; Kalker coefficients stay at ν = 0.25).
    pub poisson_ratio: f64,
    /// Hunt–Crossley contact damping χ: N = N_hertz·(1 + χ·dδ/dt), s/m. 0 = off.
    pub contact_damping_s_per_m: f64,
    /// Rolling speed floor for creepages (standstill regularisation), m/s.
    pub min_rolling_speed_m_per_s: f64,
    /// Regularisation creepage of the `coulomb` law.
    pub coulomb_reg_creepage: f64,
    /// Normal approach (mm) beyond which a rail patch's Hertz law continues linearly
    /// with its force and stiffness there (a continuous potential; no region is ever
    /// ignored). The rail's side stops derailed wheels and impacts are sub-stepped,
    /// so a resolved run stays far below it.
    pub max_penetration_mm: f64,
}

impl Default for ContactLawSpec {
    fn default() -> Self {
        ContactLawSpec {
            friction: 0.3,
            creep_law: CreepLawKind::ShenHedrickElkins,
            geometry: ContactGeometryKind::Table,
            shear_modulus_gpa: 82.0,
            poisson_ratio: 0.28,
            contact_damping_s_per_m: 0.0,
            min_rolling_speed_m_per_s: 0.1,
            coulomb_reg_creepage: 1e-3,
            max_penetration_mm: 10.0,
        }
    }
}

/// How the contact geometry of a wheel on its rail is found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactGeometryKind {
    /// Tabulated where the table covers the pose, the search elsewhere.
    #[default]
    Table,
    /// The search on the 3-D wheel surface for every pose.
    Search,
}

/// Everything the wheel–rail contact needs; embedded as `[wheel_rail]` (with
/// `[wheel_rail.track]`, `[wheel_rail.wheel]`, `[wheel_rail.contact]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct WheelRailSpec {
    /// Track and ground.
    pub track: TrackSpec,
    /// Wheelset geometry.
    pub wheel: WheelSpec,
    /// Contact laws.
    pub contact: ContactLawSpec,
}
