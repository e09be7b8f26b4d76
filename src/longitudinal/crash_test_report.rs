//! What a crash-test run reports: per phase, per link, and for the whole
//! test; its text form for the terminal and its JSON form (serde).

use serde::Serialize;
use std::fmt::Write as _;

/// One phase of the test.
#[derive(Debug, Clone, Serialize)]
pub struct PhaseReport {
    /// Phase name.
    pub name: String,
    /// Start time, s.
    pub start_s: f64,
    /// Duration, s.
    pub duration_s: f64,
    /// Largest distance any vehicle covered during the phase, m (x1…x5).
    pub max_displacement_m: f64,
    /// The vehicle that covered it.
    pub max_displacement_vehicle: String,
    /// Centre-of-mass speed at the phase end, km/h, of the vehicles moving
    /// together then: the moving train (phases 1, 2), both trains (3), both
    /// trains and the braking car (4, 5).
    pub end_speed_kmh: f64,
    /// Every vehicle's speed at the phase end, km/h, front first.
    pub vehicle_end_speeds_kmh: Vec<f64>,
    /// Every vehicle's displacement over the phase, m, front first.
    pub vehicle_displacements_m: Vec<f64>,
}

/// One link (coupler or the interface) over the whole test.
#[derive(Debug, Clone, Serialize)]
pub struct LinkReport {
    /// Which vehicles it joins.
    pub name: String,
    /// Largest compressive force, N.
    pub peak_compression_n: f64,
    /// Largest tensile force, N.
    pub peak_tension_n: f64,
    /// Energy it absorbed (hysteresis, crush tube, crush; a released coupler's
    /// stored energy), J.
    pub energy_j: f64,
    /// Permanent set at the end (crush-tube set or the fronts' crush), m.
    pub set_m: f64,
}

/// The whole test.
#[derive(Debug, Clone, Serialize)]
pub struct CrashTestResult {
    /// Scenario name.
    pub name: String,
    /// Vehicle names, front first.
    pub vehicles: Vec<String>,
    /// The five phases.
    pub phases: Vec<PhaseReport>,
    /// Distance the moving train's head car covered from the start to rest, m.
    pub total_distance_m: f64,
    /// Simulated time to rest, s.
    pub duration_s: f64,
    /// Every link, front first.
    pub links: Vec<LinkReport>,
    /// Index of the interface in `links`.
    pub interface: usize,
    /// Largest force at the train-to-train interface, N.
    pub peak_interface_force_n: f64,
    /// Largest coupler force (compression or tension, any coupler), N.
    pub peak_coupler_force_n: f64,
    /// Permanent crush of the two fronts together, m.
    pub interface_crush_m: f64,
    /// Work of the brakes, J.
    pub brake_energy_j: f64,
    /// Work of the traction car, J.
    pub traction_energy_j: f64,
    /// Time the traction car came to rest, s (NaN: it did not).
    pub traction_car_stop_s: f64,
    /// Its braking distance from the release, m.
    pub traction_car_braking_distance_m: f64,
    /// Largest deviation of the energy ledger from its start, J (with the
    /// co-simulation: of the 1-D phases, the 3-D phase's own losses taken out).
    pub ledger_error_j: f64,
    /// The 3-D windows of a co-simulated run (empty: pure 1-D).
    pub cosim: Vec<super::cosim::Cosim3dReport>,
    /// Energy at the start (kinetic plus stored), J.
    pub initial_energy_j: f64,
    /// Integration steps taken.
    pub steps: u64,
    /// Events: time (s), text.
    pub events: Vec<(f64, String)>,
}

impl CrashTestResult {
    /// The terminal summary.
    pub fn text(&self) -> String {
        let mut o = String::new();
        let _ = writeln!(
            o,
            "crash test `{}`: {} vehicles",
            self.name,
            self.vehicles.len()
        );
        let _ = writeln!(
            o,
            "{:<2} {:<28} {:>9} {:>10} {:>11} {:>12}  moved most",
            "#", "phase", "start s", "duration s", "x_max m", "end km/h"
        );
        for (k, p) in self.phases.iter().enumerate() {
            let _ = writeln!(
                o,
                "{:<2} {:<28} {:>9.3} {:>10.3} {:>11.3} {:>12.3}  {}",
                k + 1,
                p.name,
                p.start_s,
                p.duration_s,
                p.max_displacement_m,
                p.end_speed_kmh,
                p.max_displacement_vehicle
            );
        }
        let v = |k: usize| self.phases[k].end_speed_kmh;
        let _ = writeln!(
            o,
            "v1 {:.3}  v3 {:.3}  v4 {:.3}  v5 {:.3} km/h; total distance {:.3} m in {:.3} s",
            v(0),
            v(2),
            v(3),
            v(4),
            self.total_distance_m,
            self.duration_s
        );
        let _ = writeln!(
            o,
            "traction car at rest {:.3} s after the start, {:.3} m after the release",
            self.traction_car_stop_s, self.traction_car_braking_distance_m
        );
        let _ = writeln!(
            o,
            "peak interface force {:.1} kN, fronts crushed {:.3} m together; peak coupler force {:.1} kN",
            self.peak_interface_force_n / 1e3,
            self.interface_crush_m,
            self.peak_coupler_force_n / 1e3
        );
        let _ = writeln!(
            o,
            "{:<58} {:>12} {:>12} {:>10} {:>8}",
            "link", "peak comp kN", "peak tens kN", "energy kJ", "set m"
        );
        for l in &self.links {
            let _ = writeln!(
                o,
                "{:<58} {:>12.1} {:>12.1} {:>10.2} {:>8.4}",
                l.name,
                l.peak_compression_n / 1e3,
                l.peak_tension_n / 1e3,
                l.energy_j / 1e3,
                l.set_m
            );
        }
        for c in &self.cosim {
            let _ = writeln!(
                o,
                "3-D window (co-simulation): {:.3}-{:.3} s, {} vehicles of 42 DOF, dt {:.2e} s, {} steps; wheelset spin energy {:.1} kJ at the hand-over (not in the 1-D model), {:.1} kJ at the hand-back; 1-D ledger change over the phase {:.1} kJ; 3-D ledger error {:.1} kJ; largest wheel unloading {:.1} %, car-body pitch {:.3} mrad",
                c.window_s[0],
                c.window_s[1],
                c.vehicles_3d,
                c.dt_s,
                c.steps,
                c.spin_energy_j[0] / 1e3,
                c.spin_energy_j[1] / 1e3,
                -c.energy_other_j / 1e3,
                c.ledger_3d_error_j / 1e3,
                100.0 * c.max_wheel_unloading,
                1e3 * c.max_carbody_pitch_rad
            );
        }
        let _ = writeln!(
            o,
            "energy: traction {:.1} kJ, brakes {:.1} kJ, links {:.1} kJ; ledger error {:.3e} of the traction work",
            self.traction_energy_j / 1e3,
            self.brake_energy_j / 1e3,
            self.links.iter().map(|l| l.energy_j).sum::<f64>() / 1e3,
            self.ledger_error_j / self.traction_energy_j.max(1.0)
        );
        o
    }
}
