//! Derailment evaluation, every step, every wheel: Nadal's derailment coefficient
//! DC = Q/P, the wheel-load reduction rate WLRR per wheelset, wheel lift and
//! lateral displacement relative to the rail, the derailment verdict and its mode
//! per wheelset.
//!
//! **Verdict** (reference "Derailment evaluation"): a wheelset has derailed when
//! one of its wheels has lifted more than the flange height (28 mm by default) and
//! moved laterally more than 55 mm relative to its rail. Lift alone is not
//! derailment. The lift is the largest lift of the wheel's current rise episode (a
//! rise starts when the wheel leaves its running height by more than 1 mm and ends
//! when it is back in rail contact at running height), so a wheel that lifted over
//! the rail and then dropped beside it counts.
//!
//! **Mode**, per wheelset, fixed when the wheelset meets the verdict. A wheel's
//! *rise* is its episode from leaving running height up to its highest point, and
//! at most up to flange height (contact while falling back from that point is not
//! rising). The wheelset is `climbing` if one of its wheels reached at least half
//! the flange height in its rise and was in flange contact (contact angle ≥ 30°)
//! for more than `brief_flange_contact_ms` (10 ms by default), accumulated, during
//! that rise; otherwise `jumping`. The wheels looked at: the one that met the
//! verdict, and its partner if the partner's latest rise is still open or ended
//! during the first one's episode. So a climb whose flange wheel sits at about
//! flange height while the unloaded partner lifts off and meets the verdict first
//! is `climbing`. Tread-only contact (angle < 30°) never makes a climb: a wheel
//! carried up while touching the rail on its tread or flange tip did not get there
//! by its flange running up the gauge face. A wheel pressing its flange on the rail
//! at a few mm of lift while the wheelset rolls about it and the partner flies
//! (flanging, not climbing) stays below half the flange height.
//!
//! The run's mode is the mode of the first wheelset that derailed. DC > 1.2 and
//! WLRR > 0.65 are reported as exceedances, never as the verdict.

use crate::output::mcap::secs_to_ns;
pub use crate::spec::criteria::CriteriaSpec;
use serde::{Deserialize, Serialize};

/// Lift that starts a rise episode, m.
const EPISODE_START: f64 = 0.001;

/// Share of the flange height a wheel must reach in its rise for its flange
/// contact to count as a climb. A flange pressed on the gauge face while the
/// wheelset rolls about it lifts its wheel a few mm (6 mm, with 23 ms of flange
/// contact, in the default scenario at 20°/200 km/h while the partner flew to
/// 150 mm); a flange that climbs carries its wheel to about flange height
/// (25–28 mm there).
const CLIMB_MIN_RISE: f64 = 0.5;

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
    /// Rose to flange height with no, or only brief, flange contact.
    Jumping,
    /// A flange climbed the rail head: flange contact longer than brief while its
    /// wheel rose to about flange height.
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
    /// Wheel id (for `derailed`: the wheel that met the verdict).
    pub wheel: String,
    /// What happened: `contact lost`, `contact regained`, `flange climb`, `derailed`.
    pub what: String,
    /// For `derailed`: the wheelset, its mode and the rise that decided it; empty
    /// otherwise.
    pub detail: String,
}

impl std::fmt::Display for Event {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {} (t = {:.4} s)", self.wheel, self.what, self.t)?;
        if !self.detail.is_empty() {
            write!(f, "; {}", self.detail)?;
        }
        Ok(())
    }
}

/// A wheel's latest rise (kept after it ended, until the next one starts).
/// Times in whole ns of simulation time, as the MCAP log holds them, so a replay
/// of the log accumulates the same durations bit for bit.
#[derive(Debug, Clone, Copy, Default)]
struct Rise {
    /// Start, ns (None before the wheel's first rise).
    start_ns: Option<u64>,
    /// End (back at running height in rail contact), ns; None while open.
    end_ns: Option<u64>,
    /// Highest lift reached, up to and including the sample that passed flange
    /// height, m.
    peak: f64,
    /// Flange / any rail contact so far in the rise (up to flange height), ns.
    flange_ns: u64,
    contact_ns: u64,
    /// The same up to the highest point: the contact of the rise itself.
    flange_at_peak_ns: u64,
    contact_at_peak_ns: u64,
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
    rise: Rise,
    #[serde(skip)]
    had_contact: bool,
    #[serde(skip)]
    climbing_reported: bool,
}

/// The verdict of one wheelset; all None / `none` until it derails.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct WheelsetVerdict {
    /// Time the wheelset met the verdict, s.
    pub derail_time: Option<f64>,
    /// The wheel that met it (`car1.ws1.right`).
    pub derail_wheel: Option<String>,
    /// Mode.
    pub mode: Mode,
    /// The wheel whose rise decided the mode: the climbing wheel, or for a jump
    /// the wheel that met the verdict.
    pub mode_wheel: Option<String>,
    /// Flange contact of `mode_wheel` during its rise, whole ns (as accumulated).
    pub mode_flange_contact_ns: Option<u64>,
    /// Any rail contact (flange or tread) of `mode_wheel` during its rise, ns.
    pub mode_rail_contact_ns: Option<u64>,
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
    /// Per wheelset (order of `wheelset_ids`): verdict and mode.
    pub verdicts: Vec<WheelsetVerdict>,
    /// Verdict: some wheelset has derailed.
    pub derailed: bool,
    /// Mode of the first derailed wheelset.
    pub mode: Mode,
    /// Time of the first derailment, s.
    pub derail_time: Option<f64>,
    /// First derailed wheelset id (the first in wheelset order if several
    /// derail at the same sample).
    pub first_derailed: Option<String>,
    /// DC exceedances (count of samples above the limit).
    pub dc_exceedances: usize,
    /// WLRR exceedances (count of samples above the limit).
    pub wlrr_exceedances: usize,
    /// Event log.
    pub events: Vec<Event>,
    /// Time of the previous sample, ns.
    #[serde(skip)]
    last_t_ns: Option<u64>,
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
            verdicts: vec![WheelsetVerdict::default(); wheelset_ids.len()],
            wheels,
            wheelset_ids,
            derailed: false,
            mode: Mode::None,
            derail_time: None,
            first_derailed: None,
            dc_exceedances: 0,
            wlrr_exceedances: 0,
            events: Vec::new(),
            last_t_ns: None,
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

    /// Feed one instant: `samples` in wheel order, `t` in s (not decreasing).
    /// A sample's contact counts for the interval since the previous sample.
    /// Returns true if the verdict changed to derailed at this sample.
    pub fn update(&mut self, t: f64, samples: &[WheelSample]) -> bool {
        let lift_th = self.spec.lift_threshold_mm * 1e-3;
        let lat_th = self.spec.lateral_threshold_mm * 1e-3;
        let t_ns = secs_to_ns(t).unwrap_or(0);
        let dt_ns = self.last_t_ns.map_or(0, |p| t_ns.saturating_sub(p));
        self.last_t_ns = Some(t_ns);
        for (m, s) in self.wheels.iter_mut().zip(samples) {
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
                    detail: String::new(),
                });
                m.had_contact = s.rail_contact;
            }
            // Rise episodes: start above 1 mm lift, end when the wheel is back at
            // running height in rail contact (a wheel dropped beside the rail has
            // no rail contact and stays in its episode, so its lift is kept).
            if s.lift > EPISODE_START {
                if m.episode_max_lift <= EPISODE_START {
                    m.rise = Rise {
                        start_ns: Some(t_ns),
                        ..Rise::default()
                    };
                }
                if m.episode_max_lift < lift_th {
                    let r = &mut m.rise;
                    if s.flange_contact {
                        r.flange_ns += dt_ns;
                    }
                    if s.rail_contact {
                        r.contact_ns += dt_ns;
                    }
                    if s.lift > r.peak {
                        r.peak = s.lift;
                        r.flange_at_peak_ns = r.flange_ns;
                        r.contact_at_peak_ns = r.contact_ns;
                    }
                }
                if s.flange_contact && !m.climbing_reported && s.lift > 0.005 {
                    self.events.push(Event {
                        t,
                        wheel: m.id.clone(),
                        what: "flange climb".into(),
                        detail: String::new(),
                    });
                    m.climbing_reported = true;
                }
                m.episode_max_lift = m.episode_max_lift.max(s.lift);
            } else if s.rail_contact {
                if m.rise.start_ns.is_some() && m.rise.end_ns.is_none() {
                    m.rise.end_ns = Some(t_ns);
                }
                m.episode_max_lift = 0.0;
                m.climbing_reported = false;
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
        let mut newly = false;
        for k in 0..self.verdicts.len() {
            if self.verdicts[k].derail_time.is_some() {
                continue;
            }
            let met = (2 * k..2 * k + 2).find(|&i| {
                samples.get(i).is_some_and(|s| {
                    self.wheels[i].episode_max_lift > lift_th && s.lateral.abs() > lat_th
                })
            });
            if let Some(i) = met {
                self.derail_wheelset(k, i, t);
                if !self.derailed {
                    self.derailed = true;
                    self.mode = self.verdicts[k].mode;
                    self.derail_time = Some(t);
                    self.first_derailed = Some(self.wheelset_ids[k].clone());
                    newly = true;
                }
            }
        }
        newly
    }

    /// Wheelset `k` met the verdict through wheel `i` at `t`: fix its mode (see
    /// the module docs) and log it.
    fn derail_wheelset(&mut self, k: usize, i: usize, t: f64) {
        let brief_ns = (self.spec.brief_flange_contact_ms * 1e6).round() as u64;
        let min_rise = CLIMB_MIN_RISE * self.spec.lift_threshold_mm * 1e-3;
        let start = self.wheels[i].rise.start_ns.unwrap_or(0);
        // The wheel that met the verdict first, so that it wins a tie.
        let mut climber: Option<usize> = None;
        for j in [i, i ^ 1] {
            let r = &self.wheels[j].rise;
            let same_event = j == i || r.start_ns.is_some() && r.end_ns.is_none_or(|e| e >= start);
            let climbed = r.peak >= min_rise && r.flange_at_peak_ns > brief_ns;
            let longer =
                climber.is_none_or(|c| r.flange_at_peak_ns > self.wheels[c].rise.flange_at_peak_ns);
            if same_event && climbed && longer {
                climber = Some(j);
            }
        }
        let (mode, w) = match climber {
            Some(j) => (Mode::Climbing, j),
            None => (Mode::Jumping, i),
        };
        let r = self.wheels[w].rise;
        let v = WheelsetVerdict {
            derail_time: Some(t),
            derail_wheel: Some(self.wheels[i].id.clone()),
            mode,
            mode_wheel: Some(self.wheels[w].id.clone()),
            mode_flange_contact_ns: Some(r.flange_at_peak_ns),
            mode_rail_contact_ns: Some(r.contact_at_peak_ns),
        };
        self.events.push(Event {
            t,
            wheel: self.wheels[i].id.clone(),
            what: "derailed".into(),
            detail: format!(
                "{} {}: {} rose to {:.1} mm with flange contact {:.1} ms (brief: up to {} ms), rail contact {:.1} ms",
                self.wheelset_ids[k],
                mode.as_str(),
                self.wheels[w].id,
                r.peak * 1e3,
                r.flange_at_peak_ns as f64 / 1e6,
                self.spec.brief_flange_contact_ms,
                r.contact_at_peak_ns as f64 / 1e6,
            ),
        });
        self.verdicts[k] = v;
    }
}

#[cfg(test)]
mod tests;
