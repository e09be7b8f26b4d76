//! Derailment evaluation, every step, every wheel: Nadal's derailment coefficient
//! DC = Q/P, the wheel-load reduction rate WLRR per wheelset, wheel lift and
//! lateral displacement relative to the rail, the derailment verdict and its mode.
//!
//! Verdict (shared/reference/hst-collision.md): a wheelset has derailed when one of
//! its wheels has lifted more than the flange height (28 mm by default) and moved
//! laterally more than 55 mm relative to its rail. Lift alone is not derailment.
//! Here the lift is the largest lift of the wheel's current rise episode (a rise
//! starts when the wheel leaves its running height by more than 1 mm and ends when
//! it is back in rail contact at running height), so a wheel that lifted over the rail and then dropped beside it
//! counts. Mode: `climbing` if the wheel had flange contact during its rise to
//! flange height, `jumping` if it rose without rail contact in that phase.
//! DC > 1.2 and WLRR > 0.65 are reported as exceedances, never as the verdict.

use serde::{Deserialize, Serialize};

/// Lift that starts a rise episode, m.
const EPISODE_START: f64 = 0.001;

/// Thresholds (scenario file `[criteria]`).
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CriteriaSpec {
    /// Lift threshold (flange height), mm.
    #[serde(default = "d_lift")]
    pub lift_threshold_mm: f64,
    /// Lateral displacement threshold, mm.
    #[serde(default = "d_lat")]
    pub lateral_threshold_mm: f64,
    /// Derailment-coefficient limit for exceedance reports.
    #[serde(default = "d_dc")]
    pub dc_limit: f64,
    /// Wheel-load reduction-rate limit for exceedance reports.
    #[serde(default = "d_wlrr")]
    pub wlrr_limit: f64,
}

fn d_lift() -> f64 {
    28.0
}
fn d_lat() -> f64 {
    55.0
}
fn d_dc() -> f64 {
    1.2
}
fn d_wlrr() -> f64 {
    0.65
}

impl Default for CriteriaSpec {
    fn default() -> Self {
        CriteriaSpec {
            lift_threshold_mm: d_lift(),
            lateral_threshold_mm: d_lat(),
            dc_limit: d_dc(),
            wlrr_limit: d_wlrr(),
        }
    }
}

/// One wheel at one instant.
#[derive(Debug, Clone, Copy, Default)]
pub struct WheelSample {
    /// Vertical wheel–rail force P, N (≥ 0).
    pub p: f64,
    /// Lateral wheel–rail force Q on the wheel, N.
    pub q: f64,
    /// Lift above the nominal running position, m.
    pub lift: f64,
    /// Lateral displacement relative to its rail, m (signed, track frame).
    pub lateral: f64,
    /// Any wheel–rail contact.
    pub rail_contact: bool,
    /// Contact on the flange.
    pub flange_contact: bool,
}

/// Derailment mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Nothing derailed.
    #[default]
    None,
    /// Rose without (or with only brief) rail contact.
    Jumping,
    /// Flange climbed the rail head.
    Climbing,
}

impl Mode {
    /// The JSON/CSV spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::None => "none",
            Mode::Jumping => "jumping",
            Mode::Climbing => "climbing",
        }
    }
}

/// Events for the run log.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Event {
    /// Time, s.
    pub t: f64,
    /// Wheel id.
    pub wheel: String,
    /// What happened: `contact lost`, `contact regained`, `flange climb`, `derailed`.
    pub what: String,
}

/// Running maxima and state of one wheel.
#[derive(Debug, Clone, Default, Serialize)]
pub struct WheelMonitor {
    /// `car1.ws1.left`.
    pub id: String,
    /// Largest DC (None until P > 0 once).
    pub max_dc: Option<f64>,
    /// Largest lift, m.
    pub max_lift: f64,
    /// Largest |lateral|, m.
    pub max_lateral: f64,
    #[serde(skip)]
    episode_max_lift: f64,
    #[serde(skip)]
    flange_in_rise: bool,
    #[serde(skip)]
    contact_in_rise: bool,
    #[serde(skip)]
    mode_at_threshold: Mode,
    #[serde(skip)]
    had_contact: bool,
    #[serde(skip)]
    climbing_reported: bool,
}

/// The whole train's derailment monitor.
#[derive(Debug, Clone, Serialize)]
pub struct Monitor {
    /// Thresholds.
    pub spec: CriteriaSpec,
    /// Per wheel, in order car → wheelset → left, right.
    pub wheels: Vec<WheelMonitor>,
    /// Largest WLRR per wheelset (None until defined).
    pub max_wlrr: Vec<Option<f64>>,
    /// Wheelset ids.
    pub wheelset_ids: Vec<String>,
    /// Verdict.
    pub derailed: bool,
    /// Mode of the first derailment.
    pub mode: Mode,
    /// Time of the first derailment, s.
    pub derail_time: Option<f64>,
    /// First derailed wheelset id.
    pub first_derailed: Option<String>,
    /// DC exceedances (count of samples above the limit).
    pub dc_exceedances: usize,
    /// WLRR exceedances (count of samples above the limit).
    pub wlrr_exceedances: usize,
    /// Event log.
    pub events: Vec<Event>,
}

impl Monitor {
    /// Monitor for wheelsets named `wheelset_ids` (two wheels each).
    pub fn new(spec: CriteriaSpec, wheelset_ids: Vec<String>) -> Self {
        let wheels = wheelset_ids
            .iter()
            .flat_map(|w| {
                ["left", "right"].map(|s| WheelMonitor {
                    id: format!("{w}.{s}"),
                    had_contact: true,
                    ..Default::default()
                })
            })
            .collect();
        Monitor {
            spec,
            max_wlrr: vec![None; wheelset_ids.len()],
            wheels,
            wheelset_ids,
            derailed: false,
            mode: Mode::None,
            derail_time: None,
            first_derailed: None,
            dc_exceedances: 0,
            wlrr_exceedances: 0,
            events: Vec::new(),
        }
    }

    /// DC = Q/P, None when P = 0.
    pub fn dc(s: &WheelSample) -> Option<f64> {
        (s.p > 0.0).then(|| s.q.abs() / s.p)
    }

    /// WLRR = |P_L − P_R|/(P_L + P_R); None when both wheels are unloaded.
    pub fn wlrr(l: &WheelSample, r: &WheelSample) -> Option<f64> {
        let sum = l.p.max(0.0) + r.p.max(0.0);
        (sum > 0.0).then(|| (l.p.max(0.0) - r.p.max(0.0)).abs() / sum)
    }

    /// Feed one instant: `samples` in wheel order. Returns true if the verdict
    /// changed to derailed at this sample.
    pub fn update(&mut self, t: f64, samples: &[WheelSample]) -> bool {
        let lift_th = self.spec.lift_threshold_mm * 1e-3;
        let lat_th = self.spec.lateral_threshold_mm * 1e-3;
        let mut newly = false;
        for (i, (m, s)) in self.wheels.iter_mut().zip(samples).enumerate() {
            if let Some(dc) = Self::dc(s) {
                m.max_dc = Some(m.max_dc.map_or(dc, |x: f64| x.max(dc)));
                if dc > self.spec.dc_limit {
                    self.dc_exceedances += 1;
                }
            }
            m.max_lift = m.max_lift.max(s.lift);
            m.max_lateral = m.max_lateral.max(s.lateral.abs());
            if s.rail_contact != m.had_contact {
                self.events.push(Event {
                    t,
                    wheel: m.id.clone(),
                    what: if s.rail_contact {
                        "contact regained"
                    } else {
                        "contact lost"
                    }
                    .into(),
                });
                m.had_contact = s.rail_contact;
            }
            // Rise episodes: start above 1 mm lift, end when the wheel is back at
            // running height in rail contact (a wheel dropped beside the rail has
            // no rail contact and stays in its episode, so its lift is kept).
            if s.lift > EPISODE_START {
                if m.episode_max_lift <= EPISODE_START {
                    m.flange_in_rise = false;
                    m.contact_in_rise = false;
                }
                if m.episode_max_lift < lift_th {
                    m.flange_in_rise |= s.flange_contact;
                    m.contact_in_rise |= s.rail_contact;
                }
                if m.episode_max_lift < lift_th && s.lift >= lift_th {
                    m.mode_at_threshold = if m.flange_in_rise {
                        Mode::Climbing
                    } else {
                        Mode::Jumping
                    };
                }
                if s.flange_contact && !m.climbing_reported && s.lift > 0.005 {
                    self.events.push(Event {
                        t,
                        wheel: m.id.clone(),
                        what: "flange climb".into(),
                    });
                    m.climbing_reported = true;
                }
                m.episode_max_lift = m.episode_max_lift.max(s.lift);
            } else if s.rail_contact {
                m.episode_max_lift = 0.0;
                m.climbing_reported = false;
            }
            if !self.derailed && m.episode_max_lift > lift_th && s.lateral.abs() > lat_th {
                self.derailed = true;
                self.mode = m.mode_at_threshold;
                self.derail_time = Some(t);
                self.first_derailed = Some(self.wheelset_ids[i / 2].clone());
                self.events.push(Event {
                    t,
                    wheel: m.id.clone(),
                    what: "derailed".into(),
                });
                newly = true;
            }
        }
        for (k, pair) in samples.chunks(2).enumerate() {
            if let [l, r] = pair {
                if let Some(w) = Self::wlrr(l, r) {
                    self.max_wlrr[k] = Some(self.max_wlrr[k].map_or(w, |x: f64| x.max(w)));
                    if w > self.spec.wlrr_limit {
                        self.wlrr_exceedances += 1;
                    }
                }
            }
        }
        newly
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(series: &[(f64, f64, bool, bool)]) -> Monitor {
        // (lift m, lateral m, rail contact, flange contact) of the left wheel; the
        // right wheel stays put.
        let mut m = Monitor::new(CriteriaSpec::default(), vec!["car1.ws1".into()]);
        for (i, &(lift, lat, rc, fc)) in series.iter().enumerate() {
            let l = WheelSample {
                p: if rc { 50e3 } else { 0.0 },
                q: 20e3,
                lift,
                lateral: lat,
                rail_contact: rc,
                flange_contact: fc,
            };
            let r = WheelSample {
                p: 80e3,
                q: 0.0,
                lift: 0.0,
                lateral: lat,
                rail_contact: true,
                flange_contact: false,
            };
            m.update(i as f64 * 1e-3, &[l, r]);
        }
        m
    }

    /// Contract: DC = Q/P is undefined at P = 0; WLRR is 1 with one wheel unloaded,
    /// undefined with both, |P_L − P_R|/(P_L + P_R) otherwise.
    #[test]
    fn dc_and_wlrr_definitions() {
        let a = WheelSample {
            p: 60e3,
            q: 30e3,
            ..Default::default()
        };
        let z = WheelSample::default();
        assert_eq!(Monitor::dc(&a), Some(0.5));
        assert_eq!(Monitor::dc(&z), None);
        assert_eq!(Monitor::wlrr(&a, &z), Some(1.0));
        assert_eq!(Monitor::wlrr(&z, &z), None);
        let b = WheelSample {
            p: 20e3,
            ..Default::default()
        };
        assert_eq!(Monitor::wlrr(&a, &b), Some(0.5));
    }

    /// Contract: lift above 28 mm without 55 mm lateral displacement is not a
    /// derailment; the wheel lands back.
    #[test]
    fn lift_alone_is_not_derailment() {
        let mut s: Vec<_> = (0..50)
            .map(|i| (i as f64 * 1e-3, 0.01, false, false))
            .collect();
        s.extend(
            (0..50)
                .rev()
                .map(|i| (i as f64 * 1e-3, 0.01, i == 0, false)),
        );
        let m = run(&s);
        assert!(!m.derailed);
        assert!(m.wheels[0].max_lift > 0.028);
    }

    /// Contract: rising with the flange in contact, then moving 60 mm sideways and
    /// dropping beside the rail is `climbing`; rising with no rail contact is
    /// `jumping`; both derail when the lateral threshold is passed.
    #[test]
    fn climbing_and_jumping() {
        let mut s: Vec<_> = (0..40)
            .map(|i| (i as f64 * 1e-3, i as f64 * 1e-3, true, true))
            .collect();
        s.extend((0..30).map(|i| (0.04 - i as f64 * 3e-3, 0.04 + i as f64 * 1e-3, false, false)));
        let m = run(&s);
        assert!(m.derailed);
        assert_eq!(m.mode, Mode::Climbing);
        assert_eq!(m.first_derailed.as_deref(), Some("car1.ws1"));
        let mut s: Vec<_> = (0..40)
            .map(|i| (i as f64 * 1e-3, i as f64 * 2e-3, false, false))
            .collect();
        s.push((0.04, 0.08, false, false));
        let m = run(&s);
        assert!(m.derailed);
        assert_eq!(m.mode, Mode::Jumping);
        assert!(m.events.iter().any(|e| e.what == "contact lost"));
    }
}
