//! Replay of a collision run's MCAP log: recompute the run summary (max DC, WLRR,
//! lift, lateral, verdict, mode) from the logged series with the same
//! [`Monitor`] the run used, and compare it with the summary stored in the file.
//!
//! Log contract (what the collision run writes; both `/wheels/` and the older
//! `/wheel/` prefix are accepted):
//! - `/wheels/<id>` (`car1.ws1.left`), **every step**: `{"p_n", "q_n", "lift_m",
//!   "lateral_m", "rail_contact", "flange_contact"}` — the [`WheelSample`] the
//!   monitor saw, numbers written round-trip exact;
//! - `/wheelsets/<id>` (`car1.ws1`): `{"wlrr": number|null}`;
//! - metadata `summary`: the run summary JSON (`derailed`, `mode`,
//!   `derail_time_s`, `first_derailed`, `wheels[{id, max_dc, max_lift_mm,
//!   max_lateral_mm}]`, `wheelsets[{id, max_wlrr, derail_time_s, derail_wheel,
//!   mode, mode_wheel, mode_flange_contact_ms, mode_rail_contact_ms}]`,
//!   `dc_exceedances`, `wlrr_exceedances`);
//! - optional metadata `criteria`: the [`CriteriaSpec`] (defaults otherwise).
//!
//! Every wheel topic must carry the same timestamps (one sample per step). Values
//! are compared exactly (the same f64 operations on the same inputs), except the
//! derailment times, which the log holds in whole nanoseconds (the monitor
//! accumulates contact durations in those same whole nanoseconds, so they agree
//! exactly). A summary written before the per-wheelset verdict has only `id` and
//! `max_wlrr` per wheelset: the missing keys are not compared, and a `mode`
//! mismatch is marked as coming from the older rule (the mode of whichever wheel
//! first passed both thresholds).

use crate::collision::run::{WheelSummary, WheelsetSummary};
use crate::criteria::{CriteriaSpec, Mode, Monitor, WheelSample};
use crate::error::{Error, Result};
use crate::output::mcap::ns_to_secs;
use crate::output::McapFile;
use serde::Serialize;
use serde_json::Value;
use std::collections::{BTreeMap, HashMap, HashSet};

/// Tolerance on the derailment time: log times are whole nanoseconds, s.
const TIME_TOLERANCE_S: f64 = 1e-9;

/// A summary recomputed from the log.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Recomputed {
    /// Samples (steps) replayed.
    pub samples: usize,
    /// The log ended mid-step (a salvaged file); that step was left out.
    pub incomplete_last_step: bool,
    /// Steps before the last replayed one that some wheel topics lack (a file
    /// recovered past a corrupt chunk): left out, so the maxima and the
    /// verdict cover only the steps every wheel has.
    pub steps_missing_on_some_wheels: usize,
    /// Verdict.
    pub derailed: bool,
    /// Mode.
    pub mode: Mode,
    /// First derailment time, s.
    pub derail_time_s: Option<f64>,
    /// First derailed wheelset.
    pub first_derailed: Option<String>,
    /// Per wheel, as `derail run --json` gives it: id, max DC, max lift mm,
    /// max lateral mm.
    pub wheels: Vec<WheelSummary>,
    /// Per wheelset: the run's summary of it (WLRR from the wheel loads, verdict,
    /// mode) and the max of the logged `wlrr`.
    pub wheelsets: Vec<RecomputedWheelset>,
    /// DC exceedance samples.
    pub dc_exceedances: usize,
    /// WLRR exceedance samples.
    pub wlrr_exceedances: usize,
}

/// One wheelset of a [`Recomputed`] summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RecomputedWheelset {
    /// The fields the run stores, computed by the same function.
    #[serde(flatten)]
    pub summary: WheelsetSummary,
    /// Largest value of the logged `/wheelsets/<id>` `wlrr` series.
    pub logged_max_wlrr: Option<f64>,
}

/// One disagreement between the stored and the recomputed summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mismatch {
    /// Field path (`wheels[car1.ws1.left].max_dc`).
    pub field: String,
    /// Stored value.
    pub stored: Value,
    /// Recomputed value.
    pub recomputed: Value,
}

fn wheel_id(topic: &str) -> Option<&str> {
    topic
        .strip_prefix("/wheels/")
        .or_else(|| topic.strip_prefix("/wheel/"))
}

fn wheelset_id(topic: &str) -> Option<&str> {
    topic
        .strip_prefix("/wheelsets/")
        .or_else(|| topic.strip_prefix("/wheelset/"))
}

fn field<'a>(file: &str, topic: &str, v: &'a Value, name: &str) -> Result<&'a Value> {
    v.get(name)
        .ok_or_else(|| Error::input(file, format!("{topic}.{name}"), "missing field"))
}

fn number(file: &str, topic: &str, v: &Value, name: &str) -> Result<f64> {
    field(file, topic, v, name)?
        .as_f64()
        .ok_or_else(|| Error::input(file, format!("{topic}.{name}"), "not a number"))
}

fn boolean(file: &str, topic: &str, v: &Value, name: &str) -> Result<bool> {
    field(file, topic, v, name)?
        .as_bool()
        .ok_or_else(|| Error::input(file, format!("{topic}.{name}"), "not a boolean"))
}

/// Recompute the summary of `file`. Wheelset order: the stored summary's, else
/// the wheelset ids of the wheel topics in sorted order. None if the file has no
/// wheel topics (not a collision run log).
pub fn recompute(file: &McapFile) -> Result<Option<Recomputed>> {
    let name = file.path().display().to_string();
    let stored = file.metadata_json("summary");
    let mut ws_ids: Vec<String> = stored
        .as_ref()
        .and_then(|s| s.get("wheelsets"))
        .and_then(Value::as_array)
        .map(|a| {
            a.iter()
                .filter_map(|w| w.get("id").and_then(Value::as_str).map(String::from))
                .collect()
        })
        .unwrap_or_default();
    if ws_ids.is_empty() {
        for t in file.topics() {
            if let Some(id) = wheel_id(&t.topic) {
                let ws = id.rsplit_once('.').map_or(id, |(w, _)| w).to_string();
                if !ws_ids.contains(&ws) {
                    ws_ids.push(ws);
                }
            }
        }
        ws_ids.sort();
    }
    if ws_ids.is_empty() {
        return Ok(None);
    }
    let spec: CriteriaSpec = match file.metadata_json("criteria") {
        Some(v) => serde_json::from_value(v)
            .map_err(|e| Error::input(&name, "metadata.criteria", e.to_string()))?,
        None => CriteriaSpec::default(),
    };
    let mut monitor = Monitor::new(spec, ws_ids.clone());
    let index: HashMap<String, usize> = monitor
        .wheels
        .iter()
        .enumerate()
        .map(|(i, w)| (w.id.clone(), i))
        .collect();
    let ws_index: HashMap<&str, usize> = ws_ids
        .iter()
        .enumerate()
        .map(|(i, w)| (w.as_str(), i))
        .collect();
    for id in index.keys() {
        let found = file
            .topics()
            .iter()
            .any(|t| wheel_id(&t.topic) == Some(id.as_str()));
        if !found {
            return Err(Error::input(
                &name,
                format!("/wheels/{id}"),
                "missing wheel topic",
            ));
        }
    }
    let mut series: Vec<Vec<(u64, WheelSample)>> = vec![Vec::new(); index.len()];
    let mut logged_wlrr: Vec<Option<f64>> = vec![None; ws_ids.len()];
    for m in file.all_messages()? {
        let m = m?;
        if let Some(id) = wheel_id(&m.topic) {
            let Some(&i) = index.get(id) else { continue };
            let (t, v) = (&*m.topic, &m.value);
            let s = WheelSample {
                p: number(&name, t, v, "p_n")?,
                q: number(&name, t, v, "q_n")?,
                lift: number(&name, t, v, "lift_m")?,
                lateral: number(&name, t, v, "lateral_m")?,
                rail_contact: boolean(&name, t, v, "rail_contact")?,
                flange_contact: boolean(&name, t, v, "flange_contact")?,
            };
            series[i].push((m.log_time_ns, s));
        } else if let Some(id) = wheelset_id(&m.topic) {
            if let (Some(&k), Some(w)) = (
                ws_index.get(id),
                m.value.get("wlrr").and_then(Value::as_f64),
            ) {
                logged_wlrr[k] = Some(logged_wlrr[k].map_or(w, |x: f64| x.max(w)));
            }
        }
    }
    // A salvaged log may end mid-step, or miss a corrupt chunk's steps on some
    // wheels: replay the steps every wheel topic has, and say how many others
    // were left out.
    let mut count: BTreeMap<u64, usize> = BTreeMap::new();
    for s in &mut series {
        s.sort_by_key(|x| x.0);
        for (t, _) in s.iter() {
            *count.entry(*t).or_default() += 1;
        }
    }
    let common: HashSet<u64> = count
        .iter()
        .filter(|(_, &c)| c == series.len())
        .map(|(&t, _)| t)
        .collect();
    let last_common = common.iter().copied().max();
    let partial_before = count
        .iter()
        .filter(|(t, &c)| c < series.len() && Some(**t) < last_common)
        .count();
    let partial_after = count
        .iter()
        .filter(|(t, &c)| c < series.len() && last_common.is_none_or(|l| **t > l))
        .count();
    for (i, s) in series.iter_mut().enumerate() {
        let before = s.len();
        s.retain(|x| common.contains(&x.0));
        if s.len() != common.len() {
            let id = &monitor.wheels[i].id;
            return Err(Error::input(
                &name,
                format!("/wheels/{id}"),
                format!(
                    "a wheel topic repeats a sample time ({before} samples, {} distinct steps); one sample per step expected",
                    common.len()
                ),
            ));
        }
    }
    if partial_after > 1 {
        return Err(Error::input(
            &name,
            "/wheels",
            format!(
                "wheel topics do not share the same sample times: {partial_after} steps after the last common one (one sample per step expected)"
            ),
        ));
    }
    let n = common.len();
    let mut samples = vec![WheelSample::default(); series.len()];
    for k in 0..n {
        for (slot, s) in samples.iter_mut().zip(&series) {
            *slot = s[k].1;
        }
        monitor.update(ns_to_secs(series[0][k].0), &samples);
    }
    Ok(Some(Recomputed {
        samples: n,
        incomplete_last_step: partial_after > 0,
        steps_missing_on_some_wheels: partial_before,
        derailed: monitor.derailed,
        mode: monitor.mode,
        derail_time_s: monitor.derail_time,
        first_derailed: monitor.first_derailed.clone(),
        wheels: monitor
            .wheels
            .iter()
            .map(|w| WheelSummary {
                id: w.id.clone(),
                max_dc: w.max_dc,
                max_lift_mm: w.max_lift * 1e3,
                max_lateral_mm: w.max_lateral * 1e3,
            })
            .collect(),
        wheelsets: WheelsetSummary::from_monitor(&monitor)
            .into_iter()
            .zip(&logged_wlrr)
            .map(|(summary, l)| RecomputedWheelset {
                summary,
                logged_max_wlrr: *l,
            })
            .collect(),
        dc_exceedances: monitor.dc_exceedances,
        wlrr_exceedances: monitor.wlrr_exceedances,
    }))
}

fn opt(x: Option<f64>) -> Value {
    x.map_or(Value::Null, Value::from)
}

/// Compare a stored summary with the recomputed one; empty = they agree.
pub fn compare(stored: &Value, r: &Recomputed) -> Vec<Mismatch> {
    let mut out = Vec::new();
    let mut check = |field: String, s: Option<&Value>, v: Value| {
        let s = s.cloned().unwrap_or(Value::Null);
        let same = match (s.as_f64(), v.as_f64()) {
            (Some(a), Some(b)) if field.ends_with("derail_time_s") => {
                (a - b).abs() <= TIME_TOLERANCE_S
            }
            (Some(a), Some(b)) => a == b,
            _ => s == v,
        };
        if !same {
            out.push(Mismatch {
                field,
                stored: s,
                recomputed: v,
            });
        }
    };
    let find = |list: &str, id: &str| -> Option<Value> {
        stored
            .get(list)?
            .as_array()?
            .iter()
            .find(|w| w.get("id").and_then(Value::as_str) == Some(id))
            .cloned()
    };
    // A summary from before the per-wheelset verdict: its `mode` followed the
    // older rule, so say so if it disagrees.
    let per_wheelset = stored
        .get("wheelsets")
        .and_then(Value::as_array)
        .is_some_and(|a| a.iter().any(|w| w.get("mode").is_some()));
    check("derailed".into(), stored.get("derailed"), r.derailed.into());
    check(
        if per_wheelset {
            "mode".into()
        } else {
            "mode (stored by the older per-wheel rule)".into()
        },
        stored.get("mode"),
        r.mode.as_str().into(),
    );
    check(
        "derail_time_s".into(),
        stored.get("derail_time_s"),
        opt(r.derail_time_s),
    );
    check(
        "first_derailed".into(),
        stored.get("first_derailed"),
        r.first_derailed.clone().map_or(Value::Null, Value::from),
    );
    check(
        "dc_exceedances".into(),
        stored.get("dc_exceedances"),
        r.dc_exceedances.into(),
    );
    check(
        "wlrr_exceedances".into(),
        stored.get("wlrr_exceedances"),
        r.wlrr_exceedances.into(),
    );
    for WheelSummary {
        id,
        max_dc: dc,
        max_lift_mm: lift,
        max_lateral_mm: lat,
    } in &r.wheels
    {
        let w = find("wheels", id);
        let g = |k: &str| w.as_ref().and_then(|w| w.get(k)).cloned();
        check(
            format!("wheels[{id}].max_dc"),
            g("max_dc").as_ref(),
            opt(*dc),
        );
        check(
            format!("wheels[{id}].max_lift_mm"),
            g("max_lift_mm").as_ref(),
            (*lift).into(),
        );
        check(
            format!("wheels[{id}].max_lateral_mm"),
            g("max_lateral_mm").as_ref(),
            (*lat).into(),
        );
    }
    for ws in &r.wheelsets {
        let id = &ws.summary.id;
        let w = find("wheelsets", id);
        let g = w.as_ref().and_then(|w| w.get("max_wlrr")).cloned();
        check(
            format!("wheelsets[{id}].max_wlrr"),
            g.as_ref(),
            opt(ws.summary.max_wlrr),
        );
        if ws.logged_max_wlrr.is_some() {
            check(
                format!("wheelsets[{id}].max_wlrr (logged series)"),
                g.as_ref(),
                opt(ws.logged_max_wlrr),
            );
        }
        // The per-wheelset verdict, key by key where the stored summary has it.
        let recomputed = serde_json::to_value(&ws.summary).unwrap_or(Value::Null);
        for key in [
            "derail_time_s",
            "derail_wheel",
            "mode",
            "mode_wheel",
            "mode_flange_contact_ms",
            "mode_rail_contact_ms",
        ] {
            if let Some(s) = w.as_ref().and_then(|w| w.get(key)) {
                check(
                    format!("wheelsets[{id}].{key}"),
                    Some(s),
                    recomputed.get(key).cloned().unwrap_or(Value::Null),
                );
            }
        }
    }
    out
}
