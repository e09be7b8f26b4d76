//! The residual train as one moving body: compiled model (SI) and its ride-down
//! integration until it stops.
//!
//! ref: [FRA-SEV] (docs/references.md), the forces on the residual train.
//! The body's mass on the rails shrinks as cars pass the POD. Cars leave the
//! body at the body's own speed, so there is no thrust term: m(x)·dv/dt = −ΣF.
//! Cars past the POD no longer brake, resist or feel the grade (they are in the
//! pile-up, whose push is the blockage force). The count of cars past the POD is
//! continuous (x/L_c) for the mass; the severity is ⌈x_stop/L_c⌉ (a car is
//! derailed once its leading end passed the POD), capped at the cars available.

use super::brake::{BrakeCurve, CurveShape};
use super::forces::{blockage_force, grade_force, Davis, DavisC};
use crate::error::{Error, Result};
use crate::units::{FT_M, KIP_KG, KIP_N, LBF_N, LB_KG};
use crate::util::table::PiecewiseLinear;

/// Blockage force at the POD: zero during `delay_s`, linear ramp over `ramp_s`, then `force_n`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Blockage {
    /// δ_block, s.
    pub delay_s: f64,
    /// Ramp duration, s (0 = step).
    pub ramp_s: f64,
    /// Steady value BF, N.
    pub force_n: f64,
}

/// Compiled, immutable model of one ride-down (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Speed at derailment, m/s.
    pub v0_ms: f64,
    /// Cars in the modelled train part (residual train: cars behind the POD).
    pub n_cars: f64,
    /// Car length, m.
    pub car_length_m: f64,
    /// Mass of one car on the rails, kg.
    pub car_mass_kg: f64,
    /// Total mass of the trailing locomotives, kg.
    pub loco_mass_kg: f64,
    /// Brake force of one car at full cylinder pressure, N.
    pub car_brake_n: f64,
    /// Total brake force of the locomotives at full pressure, N.
    pub loco_brake_n: f64,
    /// Brake-cylinder pressure curve (with delay).
    pub brake: BrakeCurve,
    /// Blockage at the POD (`None` in the braking-only validation mode).
    pub blockage: Option<Blockage>,
    /// Davis resistance of one car (`None` = resistance off).
    pub car_davis: Option<Davis>,
    /// Davis resistance of all locomotives together.
    pub loco_davis: Option<Davis>,
    /// Grade, rise/run, uphill positive.
    pub grade: f64,
    /// Whether cars leave the body as they pass the POD (false in braking-only mode).
    pub shrinking: bool,
    /// Fixed integration step, s.
    pub dt_s: f64,
    /// The run ends here if the train has not stopped, s.
    pub max_time_s: f64,
}

/// Documented defaults shared by case files and data-set rows.
/// ref: [FRA-SEV] (docs/references.md): braking, and its typical fixed settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Car brake force at full pressure, lbf (7800 lbf, ref).
    pub car_brake_lbf: f64,
    /// Locomotive brake force as a fraction of its weight (0.09, ref).
    pub loco_brake_ratio: f64,
    /// Axles per car (4: standard freight car; documented default).
    pub car_axles: f64,
    /// Axles per locomotive (6: road freight locomotive; documented default).
    pub loco_axles: f64,
    /// Davis C rule; `None` switches train resistance off.
    pub davis_c: Option<DavisC>,
    /// Onset T_0 of the baseline brake curve, s.
    pub onset_s: f64,
    /// Rise time of the baseline brake curve, s.
    pub rise_s: f64,
    /// Baseline train length L_0, ft.
    pub baseline_length_ft: f64,
    /// Brake-pipe propagation speed, ft/s.
    pub pipe_speed_ft_per_s: f64,
    /// Blockage ramp time, s (4 s, ref).
    pub ramp_s: f64,
    /// Integration step, s.
    pub dt_s: f64,
    /// Maximum simulated time, s.
    pub max_time_s: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            car_brake_lbf: 7800.0,
            loco_brake_ratio: 0.09,
            car_axles: 4.0,
            loco_axles: 6.0,
            davis_c: Some(DavisC::Classical {
                frontal_area_ft2: super::forces::DEFAULT_FRONTAL_AREA_FT2,
            }),
            onset_s: super::brake::DEFAULT_ONSET_S,
            rise_s: super::brake::DEFAULT_RISE_S,
            baseline_length_ft: super::brake::BASELINE_LENGTH_FT,
            pipe_speed_ft_per_s: super::brake::PROPAGATION_FT_PER_S,
            ramp_s: 4.0,
            dt_s: 0.01,
            max_time_s: 600.0,
        }
    }
}

/// One derailment's inputs in the source's units (already validated).
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    /// Derailment speed, mph.
    pub speed_mph: f64,
    /// Cars in the modelled part of the train.
    pub cars: f64,
    /// Car length, ft.
    pub car_length_ft: f64,
    /// Weight of one car on the rails, kip.
    pub car_weight_kip: f64,
    /// Trailing locomotives.
    pub locos: f64,
    /// Weight of one locomotive, kip.
    pub loco_weight_kip: f64,
    /// Grade, %, uphill positive.
    pub grade_pct: f64,
    /// Brake delay δ_brake, s.
    pub brake_delay_s: f64,
    /// Blockage (delay s, steady force kip); `None` = braking only.
    pub blockage: Option<(f64, f64)>,
}

impl Model {
    /// Build the SI model. `curve`: a recorded pressure curve (used as recorded,
    /// or shifted by the propagation formula when `shift_curve`); `None` = the
    /// parametric baseline shifted for this train. `shrinking`: cars leave the body
    /// as they pass the POD (the residual train); false for braking-only runs.
    pub fn build(
        inp: &Inputs,
        s: &Settings,
        curve: Option<PiecewiseLinear>,
        shift_curve: bool,
        shrinking: bool,
    ) -> Model {
        let car_mass_kg = inp.car_weight_kip * KIP_KG;
        let one_loco_kg = inp.loco_weight_kip * KIP_KG;
        let shift = super::brake::propagation_shift_s(
            inp.cars,
            inp.car_length_ft,
            s.baseline_length_ft,
            s.pipe_speed_ft_per_s,
        );
        let brake = match curve {
            None => BrakeCurve::parametric_shifted(
                s.onset_s,
                s.rise_s,
                inp.cars,
                inp.car_length_ft,
                s.baseline_length_ft,
                s.pipe_speed_ft_per_s,
                inp.brake_delay_s,
            ),
            Some(t) => {
                let shape = if shift_curve {
                    let xs: Vec<f64> = t.xs().iter().map(|x| x + shift).collect();
                    // Shifting keeps x strictly increasing, so this cannot fail.
                    PiecewiseLinear::new(
                        &crate::validate::Ctx::new("brake curve"),
                        "time_s",
                        xs,
                        t.ys().to_vec(),
                        crate::util::table::Extrapolation::Clamp,
                    )
                    .unwrap_or(t)
                } else {
                    t
                };
                BrakeCurve {
                    shape: CurveShape::Table(shape),
                    delay_s: inp.brake_delay_s,
                }
            }
        };
        let (car_davis, loco_davis) = match s.davis_c {
            Some(c) => (
                Some(Davis::for_vehicle(car_mass_kg, s.car_axles, c)),
                Some(Davis::default().combine(
                    0.0,
                    &Davis::for_vehicle(one_loco_kg, s.loco_axles, c),
                    inp.locos,
                )),
            ),
            None => (None, None),
        };
        Model {
            v0_ms: crate::units::mph_to_ms(inp.speed_mph),
            n_cars: inp.cars,
            car_length_m: inp.car_length_ft * FT_M,
            car_mass_kg,
            loco_mass_kg: inp.locos * one_loco_kg,
            car_brake_n: s.car_brake_lbf * LBF_N,
            loco_brake_n: s.loco_brake_ratio * inp.locos * inp.loco_weight_kip * KIP_N,
            brake,
            blockage: inp.blockage.map(|(d, f)| Blockage {
                delay_s: d,
                ramp_s: s.ramp_s,
                force_n: f * KIP_N,
            }),
            car_davis,
            loco_davis,
            grade: inp.grade_pct / 100.0,
            shrinking,
            dt_s: s.dt_s,
            max_time_s: s.max_time_s,
        }
    }

    /// Total mass at the start, kg.
    pub fn initial_mass_kg(&self) -> f64 {
        self.loco_mass_kg + self.n_cars * self.car_mass_kg
    }

    /// Cars still on the rails after the body travelled `x_m`.
    #[inline]
    fn cars_on(&self, x_m: f64) -> f64 {
        if self.shrinking {
            (self.n_cars - x_m / self.car_length_m).max(0.0)
        } else {
            self.n_cars
        }
    }

    /// Force components and acceleration at (t, x, v).
    #[inline]
    pub fn forces(&self, t: f64, x: f64, v: f64) -> Forces {
        let on = self.cars_on(x);
        // The car passing the POD keeps its inertia until it is past: without this
        // floor a train without locomotives would reach zero mass under a finite
        // blockage force at the last car.
        let mass_kg = self.loco_mass_kg + on.max(self.n_cars.min(1.0)) * self.car_mass_kg;
        let brake_n = self.brake.fraction(t) * (on * self.car_brake_n + self.loco_brake_n);
        let blockage_n = match &self.blockage {
            Some(b) => blockage_force(t, b.delay_s, b.ramp_s, b.force_n),
            None => 0.0,
        };
        let resistance_n = match (&self.car_davis, &self.loco_davis) {
            (Some(c), Some(l)) => on * c.force(v) + l.force(v),
            _ => 0.0,
        };
        let grade_n = grade_force(mass_kg, self.grade);
        let accel = -(brake_n + blockage_n + resistance_n + grade_n) / mass_kg;
        Forces {
            brake_n,
            blockage_n,
            resistance_n,
            grade_n,
            mass_kg,
            accel,
        }
    }

    /// One classical RK4 step of size `h` from (t, x, v): returns (x, v).
    #[inline]
    fn rk4(&self, t: f64, x: f64, v: f64, h: f64) -> (f64, f64) {
        let a1 = self.forces(t, x, v).accel;
        let (x2, v2) = (x + 0.5 * h * v, v + 0.5 * h * a1);
        let a2 = self.forces(t + 0.5 * h, x2, v2).accel;
        let (x3, v3) = (x + 0.5 * h * v2, v + 0.5 * h * a2);
        let a3 = self.forces(t + 0.5 * h, x3, v3).accel;
        let (x4, v4) = (x + h * v3, v + h * a3);
        let a4 = self.forces(t + h, x4, v4).accel;
        (
            x + h / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4),
            v + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4),
        )
    }

    /// Root in h ∈ (0, h_max] of g(h) by the Illinois false-position method; g(0) > 0 ≥ g(h_max).
    fn event_step(&self, t: f64, x: f64, v: f64, h_max: f64, g: impl Fn(f64, f64) -> f64) -> f64 {
        let (mut lo, mut hi) = (0.0, h_max);
        let (mut glo, mut ghi) = (g(x, v), {
            let (x1, v1) = self.rk4(t, x, v, h_max);
            g(x1, v1)
        });
        let mut side = 0;
        for _ in 0..60 {
            let h = if glo != ghi {
                (lo * ghi - hi * glo) / (ghi - glo)
            } else {
                0.5 * (lo + hi)
            };
            let h = if h > lo && h < hi { h } else { 0.5 * (lo + hi) };
            let (x1, v1) = self.rk4(t, x, v, h);
            let gh = g(x1, v1);
            if gh > 0.0 {
                lo = h;
                glo = gh;
                if side == -1 {
                    ghi *= 0.5;
                }
                side = -1;
            } else {
                hi = h;
                ghi = gh;
                if side == 1 {
                    glo *= 0.5;
                }
                side = 1;
            }
            if hi - lo < 1e-12 * h_max.max(1.0) || gh.abs() < 1e-12 {
                break;
            }
        }
        hi
    }

    /// Integrate the ride-down until the train stops, all cars have passed the
    /// POD, or `max_time_s`. Allocates nothing unless `rec` is given; `rec`
    /// receives every `every`-th step plus the first and last states.
    pub fn run(&self, mut rec: Option<(&mut RideDown, usize)>) -> Result<Outcome> {
        let (mut t, mut x, mut v) = (0.0, 0.0, self.v0_ms);
        let x_all = self.n_cars * self.car_length_m;
        let mut end = End::MaxTime;
        if let Some((r, _)) = rec.as_mut() {
            r.push(self, t, x, v);
        }
        if v <= 0.0 {
            end = End::Stopped;
        }
        let mut step = 0usize;
        while end == End::MaxTime && t < self.max_time_s - 1e-12 {
            let h = self.dt_s.min(self.max_time_s - t);
            let (x1, v1) = self.rk4(t, x, v, h);
            if !v1.is_finite() || !x1.is_finite() {
                let dof = if v1.is_finite() { "x" } else { "v" };
                return Err(Error::NonFinite {
                    time_s: t + h,
                    body: "residual_train".into(),
                    dof: dof.into(),
                });
            }
            let stop = v1 <= 0.0;
            let all_past = self.shrinking && x1 >= x_all;
            if stop || all_past {
                // Locate the event inside the step (stop: v = 0; all cars past: x = x_all),
                // whichever comes first.
                let hs = if stop {
                    self.event_step(t, x, v, h, |_, v| v)
                } else {
                    h
                };
                let ha = if all_past {
                    self.event_step(t, x, v, h, |x, _| x_all - x)
                } else {
                    h
                };
                let (he, kind) = if all_past && (!stop || ha < hs) {
                    (ha, End::AllCarsPast)
                } else {
                    (hs, End::Stopped)
                };
                let (xe, ve) = self.rk4(t, x, v, he);
                t += he;
                x = if kind == End::AllCarsPast { x_all } else { xe };
                v = if kind == End::Stopped {
                    0.0
                } else {
                    ve.max(0.0)
                };
                end = kind;
            } else {
                t += h;
                x = x1;
                v = v1;
            }
            step += 1;
            if let Some((r, every)) = rec.as_mut() {
                if end != End::MaxTime || step % (*every).max(1) == 0 {
                    r.push(self, t, x, v);
                }
            }
        }
        if let Some((r, _)) = rec.as_mut() {
            if r.time_s.last() != Some(&t) {
                r.push(self, t, x, v);
            }
        }
        let past = (x / self.car_length_m).min(self.n_cars);
        // Round-off guard: a stop 1e-9 car past a car boundary is on that boundary.
        let derailed = ((past - 1e-9).ceil().max(0.0) as u32).min(self.n_cars as u32);
        Ok(Outcome {
            cars_derailed: derailed,
            cars_past_pod: past,
            stop_time_s: t,
            stop_distance_m: x,
            final_speed_ms: v,
            end,
        })
    }
}

/// Force components at one instant (N; positive opposes forward motion).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Forces {
    /// Braking force, N.
    pub brake_n: f64,
    /// Blockage force at the POD, N.
    pub blockage_n: f64,
    /// Davis train resistance, N.
    pub resistance_n: f64,
    /// Grade force (uphill positive), N.
    pub grade_n: f64,
    /// Mass on the rails, kg.
    pub mass_kg: f64,
    /// Acceleration along x, m/s².
    pub accel: f64,
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum End {
    /// The residual train stopped (v = 0).
    Stopped,
    /// Every car passed the POD before the train stopped.
    AllCarsPast,
    /// `max_time_s` reached while still moving.
    MaxTime,
}

/// Result of one ride-down.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// Predicted severity: cars whose leading end passed the POD.
    pub cars_derailed: u32,
    /// Continuous x/L_c at the end (capped at the cars available).
    pub cars_past_pod: f64,
    /// Time of the end of the run, s.
    pub stop_time_s: f64,
    /// Distance travelled by the residual train, m.
    pub stop_distance_m: f64,
    /// Speed at the end, m/s (0 when stopped).
    pub final_speed_ms: f64,
    /// Why the run ended.
    pub end: End,
}

/// Recorded ride-down profile, one entry per sample (track frame: x forward).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct RideDown {
    /// Time since the first wheel derailed, s.
    pub time_s: Vec<f64>,
    /// Speed, m/s.
    pub speed_m_per_s: Vec<f64>,
    /// Distance travelled past the POD, m.
    pub distance_m: Vec<f64>,
    /// Braking force, N.
    pub brake_force_n: Vec<f64>,
    /// Blockage force, N.
    pub blockage_force_n: Vec<f64>,
    /// Davis resistance, N.
    pub resistance_force_n: Vec<f64>,
    /// Grade force (positive decelerates), N.
    pub grade_force_n: Vec<f64>,
    /// Cars past the POD (continuous, x/L_c).
    pub cars_past_pod: Vec<f64>,
    /// Mass on the rails, kg.
    pub mass_kg: Vec<f64>,
    /// Acceleration, m/s².
    pub accel_m_per_s2: Vec<f64>,
}

impl RideDown {
    /// Empty profile with room for `n` samples.
    pub fn with_capacity(n: usize) -> Self {
        let v = || Vec::with_capacity(n);
        RideDown {
            time_s: v(),
            speed_m_per_s: v(),
            distance_m: v(),
            brake_force_n: v(),
            blockage_force_n: v(),
            resistance_force_n: v(),
            grade_force_n: v(),
            cars_past_pod: v(),
            mass_kg: v(),
            accel_m_per_s2: v(),
        }
    }

    fn push(&mut self, m: &Model, t: f64, x: f64, v: f64) {
        let f = m.forces(t, x, v);
        self.time_s.push(t);
        self.speed_m_per_s.push(v);
        self.distance_m.push(x);
        self.brake_force_n.push(f.brake_n);
        self.blockage_force_n.push(f.blockage_n);
        self.resistance_force_n.push(f.resistance_n);
        self.grade_force_n.push(f.grade_n);
        self.cars_past_pod.push((x / m.car_length_m).min(m.n_cars));
        self.mass_kg.push(f.mass_kg);
        self.accel_m_per_s2.push(f.accel);
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    /// True when nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    /// CSV text: header with units, one row per sample.
    pub fn to_csv(&self) -> String {
        let mut s = String::from("time_s,speed_m_per_s,distance_m,brake_force_n,blockage_force_n,resistance_force_n,grade_force_n,cars_past_pod,mass_kg,accel_m_per_s2\n");
        for i in 0..self.len() {
            use std::fmt::Write;
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{},{},{},{}",
                self.time_s[i],
                self.speed_m_per_s[i],
                self.distance_m[i],
                self.brake_force_n[i],
                self.blockage_force_n[i],
                self.resistance_force_n[i],
                self.grade_force_n[i],
                self.cars_past_pod[i],
                self.mass_kg[i],
                self.accel_m_per_s2[i]
            );
        }
        s
    }
}

/// Mass of `lb` pounds, kg (helper for callers converting a total mass).
pub fn lb_to_kg(lb: f64) -> f64 {
    lb * LB_KG
}
