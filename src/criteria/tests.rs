//! Contracts of the derailment criteria and the monitor (see the parent module).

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
fn feed(spec: CriteriaSpec, ids: &[&str], steps: usize, f: impl Fn(usize) -> Vec<W>) -> Monitor {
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
