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

    /// One wheel at one step: (lift m, lateral m, rail contact, flange contact).
    type W = (f64, f64, bool, bool);

    fn sample((lift, lateral, rc, fc): W) -> WheelSample {
        WheelSample {
            p: if rc { 50e3 } else { 0.0 },
            q: if fc { 40e3 } else { 5e3 },
            lift,
            lateral,
            rail_contact: rc,
            flange_contact: fc,
        }
    }

    /// Feed `steps` samples 1 ms apart to a monitor of wheelsets `ids`; `f(k)`
    /// gives every wheel at step k (left, right per wheelset). Also checks that
    /// `update` reports the train's verdict flipping exactly once if it derails.
    fn feed(
        spec: CriteriaSpec,
        ids: &[&str],
        steps: usize,
        f: impl Fn(usize) -> Vec<W>,
    ) -> Monitor {
        let mut m = Monitor::new(spec, ids.iter().map(|s| s.to_string()).collect());
        let mut buf = Vec::new();
        let mut flips = 0;
        for k in 0..steps {
            buf.clear();
            buf.extend(f(k).into_iter().map(sample));
            flips += usize::from(m.update(k as f64 * 1e-3, &buf));
        }
        assert_eq!(flips, usize::from(m.derailed));
        m
    }

    fn one(f: impl Fn(usize) -> [W; 2]) -> Monitor {
        feed(CriteriaSpec::default(), &["car1.ws1"], 200, |k| {
            f(k).to_vec()
        })
    }

    const REST: W = (0.0, 0.0, true, false);
    const MM: f64 = 1e-3;

    /// Time of step k, s.
    fn at(k: usize) -> f64 {
        k as f64 * 1e-3
    }

    /// The lateral drift of the wheelset used below: still at first, then 0.7 mm
    /// per step from step 10, past 55 mm at step 89.
    fn drift(k: usize) -> f64 {
        (k.saturating_sub(10) as f64 * 0.7) * MM
    }

    /// A climb like one seen in the default scenario (30°/80 km/h with the
    /// earlier box-shaped nose): from step 10 the
    /// left wheel's flange runs up the rail, chattering (3 of every 5 steps in
    /// flange contact), 2 → 25.6 mm over 60 ms, then the wheel sits on the rail
    /// top at 26 mm (tread-class contact) and never passes 28 mm. The unloaded
    /// right wheel lifts off without contact to 60 mm, passes 28 mm first, and
    /// meets the verdict when the drift passes 55 mm.
    fn climb_with_flying_partner(k: usize) -> [W; 2] {
        let y = drift(k);
        match k {
            0..=9 => [REST, REST],
            10..=69 => {
                let j = (k - 10) as f64;
                [
                    ((2.0 + 0.4 * j) * MM, y, true, (k - 10) % 5 < 3),
                    (j * MM, y, false, false),
                ]
            }
            _ => [(26.0 * MM, y, true, false), (60.0 * MM, y, false, false)],
        }
    }

    /// Contract: a wheelset whose flange wheel climbs to about flange height
    /// (never past 28 mm) while its unloaded partner lifts off and meets the
    /// verdict first is `climbing`, decided by the flange wheel: the verdict
    /// names the partner (`derail_wheel`), the mode the climber (`mode_wheel`,
    /// 36 ms of flange contact and 61 ms of any rail contact in its rise, up to
    /// its highest point at step 70), and the run takes that mode.
    #[test]
    fn climb_is_climbing_when_the_partner_meets_the_verdict() {
        let m = one(climb_with_flying_partner);
        let v = &m.verdicts[0];
        assert!(m.derailed);
        assert_eq!(v.derail_wheel.as_deref(), Some("car1.ws1.right"));
        assert_eq!(v.mode, Mode::Climbing);
        assert_eq!(v.mode_wheel.as_deref(), Some("car1.ws1.left"));
        assert_eq!(v.mode_flange_contact_ns, Some(36_000_000));
        assert_eq!(v.mode_rail_contact_ns, Some(61_000_000));
        assert_eq!(v.derail_time, Some(at(89)));
        assert_eq!((m.mode, m.derail_time), (Mode::Climbing, v.derail_time));
        let e = m.events.iter().find(|e| e.what == "derailed").unwrap();
        assert_eq!(e.wheel, "car1.ws1.right");
        let text = e.to_string();
        assert!(
            text.contains("car1.ws1 climbing") && text.contains("car1.ws1.left"),
            "{text}"
        );
    }

    /// Contract: both wheels rise without rail contact, the left one with one
    /// 4 ms flange touch on the way up (brief) to 20 mm, the right one to 60 mm:
    /// `jumping`, decided by the wheel that met the verdict. The left wheel then
    /// falls back to 10 mm in flange contact for 20 ms (a graze while falling,
    /// not part of its rise): still `jumping`. The same 20 ms of flange contact
    /// on its way up makes the wheelset `climbing`.
    #[test]
    fn jump_with_brief_touches_is_jumping() {
        let jump = |contact_rising: bool| {
            move |k: usize| -> [W; 2] {
                let y = drift(k);
                match k {
                    0..=9 => [REST, REST],
                    10..=28 => {
                        let j = k - 10;
                        let touch = if contact_rising {
                            j < 19
                        } else {
                            (5..9).contains(&j)
                        };
                        [
                            ((2.0 + j as f64) * MM, y, touch, touch),
                            ((2.0 + 3.0 * j as f64) * MM, y, false, false),
                        ]
                    }
                    29..=48 => {
                        let fall = (20.0 - 0.5 * (k - 28) as f64) * MM;
                        [
                            (fall, y, !contact_rising, !contact_rising),
                            (60.0 * MM, y, false, false),
                        ]
                    }
                    _ => [(10.0 * MM, y, false, false), (60.0 * MM, y, false, false)],
                }
            }
        };
        let m = one(jump(false));
        let v = &m.verdicts[0];
        assert!(m.derailed);
        assert_eq!(v.mode, Mode::Jumping);
        assert_eq!(v.derail_wheel.as_deref(), Some("car1.ws1.right"));
        assert_eq!(v.mode_wheel.as_deref(), Some("car1.ws1.right"));
        assert_eq!(v.mode_flange_contact_ns, Some(0));
        assert_eq!(m.mode, Mode::Jumping);
        let m = one(jump(true));
        assert_eq!(m.verdicts[0].mode, Mode::Climbing);
        assert_eq!(m.verdicts[0].mode_wheel.as_deref(), Some("car1.ws1.left"));
        assert_eq!(m.verdicts[0].mode_flange_contact_ns, Some(19_000_000));
    }

    /// The climb of [`climb_with_flying_partner`] with `n` steps of contact
    /// (flange contact if `flange`, else tread contact) at its start and none
    /// after, judged with a brief threshold of `brief_ms`.
    fn mode_with_contact(n: usize, flange: bool, brief_ms: f64) -> Mode {
        let spec = CriteriaSpec {
            brief_flange_contact_ms: brief_ms,
            ..CriteriaSpec::default()
        };
        let m = feed(spec, &["car1.ws1"], 200, |k| {
            let [mut l, r] = climb_with_flying_partner(k);
            let touching = (10..10 + n).contains(&k);
            (l.2, l.3) = (touching || k >= 70, touching && flange);
            vec![l, r]
        });
        assert!(m.derailed);
        m.verdicts[0].mode
    }

    /// Contract: flange contact counts as a climb only when it lasts longer than
    /// `brief_flange_contact_ms` (accumulated over the rise, default 10 ms):
    /// 10 ms is brief, 11 ms is a climb, and 11 ms is brief again with a 20 ms
    /// threshold. Tread-only contact during the rise, however long (40 ms here),
    /// is never a climb.
    #[test]
    fn longer_than_brief_flange_contact_is_climbing() {
        assert_eq!(mode_with_contact(10, true, 10.0), Mode::Jumping);
        assert_eq!(mode_with_contact(11, true, 10.0), Mode::Climbing);
        assert_eq!(mode_with_contact(11, true, 20.0), Mode::Jumping);
        assert_eq!(mode_with_contact(40, false, 10.0), Mode::Jumping);
        assert_eq!(mode_with_contact(40, true, 10.0), Mode::Climbing);
    }

    /// Contract: a flange pressed on the rail for 50 ms while its wheel stays low
    /// (flanging; the wheelset rolls about it while the partner flies and meets
    /// the verdict) is not a climb: `jumping` if the wheel peaks at 13.9 mm, below
    /// half the flange height; `climbing` if the same contact carries it to 14 mm.
    #[test]
    fn flanging_low_is_not_climbing() {
        let flanging = |peak_mm: f64| {
            move |k: usize| -> [W; 2] {
                let y = drift(k);
                match k {
                    0..=9 => [REST, REST],
                    10..=59 => {
                        let j = (k - 10) as f64;
                        let lift = 2.0 + (peak_mm - 2.0) * j / 49.0;
                        [(lift * MM, y, true, true), (j * 1.2 * MM, y, false, false)]
                    }
                    _ => [(5.0 * MM, y, false, false), (60.0 * MM, y, false, false)],
                }
            }
        };
        let m = one(flanging(13.9));
        assert_eq!(m.verdicts[0].mode, Mode::Jumping);
        assert_eq!(m.verdicts[0].mode_wheel.as_deref(), Some("car1.ws1.right"));
        assert_eq!(one(flanging(14.0)).verdicts[0].mode, Mode::Climbing);
    }

    /// Contract: the partner's rise counts while it is open or if it ended during
    /// the episode of the wheel that meets the verdict. The climb of
    /// [`climb_with_flying_partner`] whose flange wheel is back at running height
    /// in rail contact from step 70 (its rise closed) is still `climbing` when the
    /// partner, airborne since step 12, meets the verdict; the same climb followed
    /// by a partner that only lifts off from step 100, after the climb ended, is a
    /// separate event: `jumping`.
    #[test]
    fn partner_rise_counts_within_the_same_event() {
        let m = one(|k| {
            let [l, r] = climb_with_flying_partner(k);
            [
                if k >= 70 {
                    (0.5 * MM, l.1, true, false)
                } else {
                    l
                },
                r,
            ]
        });
        assert_eq!(m.verdicts[0].mode, Mode::Climbing);
        assert_eq!(m.verdicts[0].mode_wheel.as_deref(), Some("car1.ws1.left"));
        let m = one(|k| {
            let [l, _] = climb_with_flying_partner(k);
            let l = if k >= 70 {
                (0.5 * MM, l.1, true, false)
            } else {
                l
            };
            let r = if k < 100 {
                (0.0, l.1, true, false)
            } else {
                ((k - 100) as f64 * 2.0 * MM, l.1, false, false)
            };
            [l, r]
        });
        assert_eq!(m.verdicts[0].derail_time, Some(at(115)));
        assert_eq!(m.verdicts[0].mode, Mode::Jumping);
    }

    /// Contract: every wheelset gets its own verdict and mode, and the run's mode,
    /// time and first derailed wheelset are those of the wheelset that derailed
    /// first, here the second in wheel order: `car1.ws2` climbs (partner meets
    /// the verdict at step 89), `car1.ws1` jumps and derails later (step 95).
    #[test]
    fn run_mode_is_the_first_derailed_wheelsets() {
        let m = feed(
            CriteriaSpec::default(),
            &["car1.ws1", "car1.ws2"],
            200,
            |k| {
                let y = k.saturating_sub(50) as f64 * 1.25 * MM; // past 55 mm at step 95
                let jump: W = if k < 30 {
                    REST
                } else {
                    ((k - 30) as f64 * MM, y, false, false)
                };
                let [l, r] = climb_with_flying_partner(k);
                vec![jump, REST, l, r]
            },
        );
        assert_eq!(m.verdicts[1].mode, Mode::Climbing);
        assert_eq!(m.verdicts[1].derail_time, Some(at(89)));
        assert_eq!(m.verdicts[0].mode, Mode::Jumping);
        assert_eq!(m.verdicts[0].derail_time, Some(at(95)));
        assert_eq!(m.verdicts[0].mode_wheel.as_deref(), Some("car1.ws1.left"));
        assert_eq!(m.first_derailed.as_deref(), Some("car1.ws2"));
        assert_eq!((m.mode, m.derail_time), (Mode::Climbing, Some(at(89))));
        assert_eq!(m.events.iter().filter(|e| e.what == "derailed").count(), 2);
    }

    /// Contract: `brief_flange_contact_ms` defaults to 10 ms in a `[criteria]`
    /// table without it (and in a replayed log's `criteria` metadata without it);
    /// a negative or non-finite value is an input error naming the key.
    #[test]
    fn brief_threshold_key() {
        let s: CriteriaSpec =
            crate::spec::load::parse_toml("lift_threshold_mm = 28.0", "c.toml").unwrap();
        assert_eq!(s.brief_flange_contact_ms, 10.0);
        let s: CriteriaSpec = serde_json::from_str(r#"{"lift_threshold_mm": 28.0}"#).unwrap();
        assert_eq!(s.brief_flange_contact_ms, 10.0);
        let s: CriteriaSpec =
            crate::spec::load::parse_toml("brief_flange_contact_ms = 0", "c.toml").unwrap();
        assert_eq!(s.brief_flange_contact_ms, 0.0);
        for bad in ["-1.0", "nan", "inf"] {
            let e = crate::spec::load::parse_toml::<CriteriaSpec>(
                &format!("brief_flange_contact_ms = {bad}"),
                "c.toml",
            )
            .unwrap_err()
            .to_string();
            assert!(
                e.contains("c.toml: brief_flange_contact_ms:") && e.contains(">= 0 ms"),
                "{e}"
            );
        }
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
