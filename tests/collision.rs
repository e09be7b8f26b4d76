//! Collision verification on the shipped scenario (three-car unit, 15 t
//! obstacle): energy balance, momentum and the 1-D plastic loss at 0°, the
//! symmetric impact, no pass-through, determinism, MCAP round trip, bad input.
//! Expected values come from conservation laws and the input data.

use derail::body::BodyKin;
use derail::collision::forces::CollisionForces;
use derail::collision::interface::FaceTransform;
use derail::collision::mcap_log::McapObserver;
use derail::collision::run::{run_with, NoObserver, Observer, RunOptions, RunSummary};
use derail::collision::{run, Scenario};
use derail::criteria::{Monitor, WheelSample};
use derail::output::reader::McapFile;
use derail::state::{State, Workspace};
use std::path::Path;

#[path = "support/scratch.rs"]
mod scratch;
use scratch::Scratch;
use std::sync::OnceLock;

fn scenario() -> &'static Scenario {
    static SC: OnceLock<Scenario> = OnceLock::new();
    SC.get_or_init(|| {
        Scenario::load(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/en15227-obstacle.toml"),
        )
        .unwrap()
    })
}

fn opts(angle: f64, speed: f64, duration: f64) -> RunOptions {
    RunOptions {
        angle_deg: angle,
        speed_kmh: speed,
        duration_s: Some(duration),
        early_stop: false,
    }
}

/// Train and obstacle masses, kg.
fn masses(sc: &Scenario) -> (f64, f64) {
    let m_t = sc
        .model
        .bodies
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != sc.obstacle)
        .map(|(_, b)| b.mass)
        .sum();
    (m_t, sc.model.bodies[sc.obstacle].mass)
}

/// Contract: at t = 0 no nose sample is inside the obstacle's box, and the
/// nearest one, moving along +x, meets the box after exactly
/// `obstacle.approach_gap_m` (0°, 20°, 45°). The gap is found here by the slab
/// method on the box in its own frame, not by the placement's ray cast.
#[test]
fn the_obstacle_starts_the_approach_gap_ahead_of_the_nose() {
    let sc = scenario();
    let forces = CollisionForces::new(sc);
    for angle in [0.0, 20.0, 45.0] {
        let s = derail::collision::run::initial_state(sc, &forces, angle, 110.0).unwrap();
        let (head, obs) = (&s.bodies[sc.head], &s.bodies[sc.obstacle]);
        let centre = obs.r + obs.q * sc.obstacle_box.centre;
        let half = sc.obstacle_box.half;
        let d = obs.q.inverse() * nalgebra::Vector3::x();
        let mut gap = f64::INFINITY;
        for n in &forces.nose.samples {
            let l = obs.q.inverse() * (head.r + head.q * n.p - centre);
            let inside = (0..3).all(|a| l[a].abs() < half[a] - 1e-9);
            assert!(
                !inside,
                "{angle}°: nose sample {:?} starts inside the obstacle",
                n.p
            );
            // Slab method: the ray l + t·d enters the box at max of the
            // per-axis entry times, if that is before the least exit time.
            let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
            for a in 0..3 {
                if d[a].abs() < 1e-12 {
                    if l[a].abs() > half[a] {
                        t0 = f64::INFINITY;
                    }
                    continue;
                }
                let (ta, tb) = ((-half[a] - l[a]) / d[a], (half[a] - l[a]) / d[a]);
                t0 = t0.max(ta.min(tb));
                t1 = t1.min(ta.max(tb));
            }
            if t0 <= t1 && t0 >= 0.0 {
                gap = gap.min(t0);
            }
        }
        assert!(
            (gap - sc.approach_gap).abs() < 1e-9,
            "{angle}°: nearest nose sample {gap} m from the obstacle, expected {}",
            sc.approach_gap
        );
    }
}

/// Contract: the per-region vertical impulses of the run summary add up to the
/// total vertical impulse (every sample belongs to one region), 0° and 30° at
/// 110 km/h, 0.4 s; at 0° the pilot's swept-back underside (the lower region)
/// pushes the train up and the sloping cab pushes it down.
#[test]
fn region_impulses_add_up_to_the_total() {
    for angle in [0.0, 30.0] {
        let s = run(scenario(), &opts(angle, 110.0, 0.4), &mut NoObserver).unwrap();
        let sum: f64 = s
            .impact
            .regions
            .iter()
            .map(|r| r.vertical_impulse_n_s)
            .sum();
        let total = s.impact.vertical_impulse_n_s;
        let scale = s
            .impact
            .regions
            .iter()
            .map(|r| r.vertical_impulse_n_s.abs())
            .sum::<f64>();
        assert!(
            (sum - total).abs() <= 1e-9 * scale.max(1.0),
            "{angle}°: {sum} vs {total}"
        );
        if angle == 0.0 {
            assert!(s.impact.regions[0].vertical_impulse_n_s > 0.0);
            assert!(s.impact.regions[2].vertical_impulse_n_s < 0.0);
        }
    }
}

/// Contract: through the impact (0° and 30° at 110 km/h, 0.6 s) the energy ledger
/// — kinetic + gravitational + elastic + everything dissipated or absorbed —
/// stays within 1 % of the initial kinetic energy; the front end, the obstacle
/// and friction did take up energy.
#[test]
fn energy_balance_through_the_collision() {
    for angle in [0.0, 30.0] {
        let s = run(scenario(), &opts(angle, 110.0, 0.6), &mut NoObserver).unwrap();
        assert!(
            s.energy.balance_error_rel < 0.01,
            "{angle}°: balance error {}",
            s.energy.balance_error_rel
        );
        assert!(
            s.energy.absorbed_train_j > 1e5 && s.energy.absorbed_obstacle_j > 1e5,
            "{angle}°: {:?}",
            s.energy
        );
    }
}

/// Contract (the 1-D impact, 0°, 50:250:50 km/h, 1.5 s): after the impact the
/// obstacle moves at least as fast as the train (pushed ahead or carried, never
/// left behind: from 0.5 s on it stays within 0.3 m of where it was relative to
/// the train, rocking on the nose); the train's speed is within 3 % of the
/// momentum common speed `(m_t·v0 + J)/(m_t + m_o)`, J the x impulse the ground
/// and rails gave (ground friction on the obstacle, rolling), computed by the
/// run; the energy the impact dissipated (crush of both sides and the friction
/// between them) is within 10 % of the 1-D plastic loss
/// `m_t·m_o·v0²/(2(m_t + m_o))`.
#[test]
fn zero_degree_impacts_follow_momentum_and_the_plastic_loss() {
    let sc = scenario();
    let (m_t, m_o) = masses(sc);
    assert!((m_t - 167_000.0).abs() < 1.0 && m_o == 15_000.0);
    for kmh in [50.0, 100.0, 150.0, 200.0, 250.0] {
        let mut w = Watch::default();
        let s = run(sc, &opts(0.0, kmh, 1.5), &mut w).unwrap();
        let v0 = kmh / 3.6;
        let vt = s.final_speed_train_m_s;
        // Never left behind: from 0.5 s on, the obstacle's position relative to
        // the train's centre of mass (it rocks on the nose) never falls more
        // than 0.3 m below where it was at 0.5 s.
        let rel0 = w.track[0].2 - w.track[0].1;
        let worst = w.track.iter().map(|t| t.2 - t.1).fold(f64::MAX, f64::min);
        assert!(
            worst > rel0 - 0.3,
            "{kmh}: the obstacle fell back from {rel0} to {worst} m ahead of the train's centre"
        );
        let j = s.impact.ground_impulse_x_n_s + s.impact.rail_impulse_x_n_s;
        let v_common = (m_t * v0 + j) / (m_t + m_o);
        assert!(
            (vt - v_common).abs() < 0.03 * v_common,
            "{kmh}: train {vt} vs common speed {v_common}"
        );
        let loss = m_t * m_o * v0 * v0 / (2.0 * (m_t + m_o));
        let e = &s.energy;
        let dissipated = e.absorbed_train_j + e.absorbed_obstacle_j + e.interface_friction_j;
        assert!(
            (dissipated - loss).abs() < 0.1 * loss,
            "{kmh}: impact dissipated {dissipated} vs plastic loss {loss}: {e:?}"
        );
        assert!(!s.derailed, "{kmh}: derailed at 0°");
    }
}

/// Records the interface force extremes and checks pass-through every step.
#[derive(Default)]
struct Watch {
    max_lateral_ratio: f64,
    max_yaw_ratio: f64,
    passed_through: Option<String>,
    /// Deepest a nose point inside the obstacle's footprint got behind the
    /// solid core's start, m.
    max_core_depth: f64,
    /// (t, train centre-of-mass x, obstacle x) from 0.5 s on.
    track: Vec<(f64, f64, f64)>,
}

impl Observer for Watch {
    fn sample(
        &mut self,
        sc: &Scenario,
        state: &State,
        _: &Workspace,
        f: &CollisionForces,
        _: &[WheelSample],
        _: &Monitor,
        _: bool,
    ) -> derail::Result<()> {
        let i = &f.interface;
        if i.touching() && i.force_on_train.x.abs() > 1e5 {
            let fx = i.force_on_train.x.abs();
            self.max_lateral_ratio = self.max_lateral_ratio.max(i.force_on_train.y.abs() / fx);
            self.max_yaw_ratio = self
                .max_yaw_ratio
                .max(i.torque_on_train.z.abs() / (fx * 13.0));
        }
        // Pass-through: a point of the nose beyond the obstacle's back face inside
        // its footprint (the train has gone through it).
        let z = &state.z[sc.model.n_internal..];
        let l = f.layout;
        let kin = |b: usize| {
            let st = &state.bodies[b];
            let rot = *st.q.to_rotation_matrix().matrix();
            BodyKin {
                r: st.r,
                v: st.v,
                rot,
                q: st.q,
                w: rot * st.w,
                frame: rot,
                frame_w: rot * st.w,
                axle: nalgebra::Vector3::zeros(),
            }
        };
        let tf = FaceTransform::new(&kin(sc.head), &kin(sc.obstacle), &sc.obstacle_cg_in_face);
        if self.passed_through.is_none() {
            for smp in &sc.nose.samples {
                let (p, _, _) = sc
                    .nose
                    .deformed(smp, z[l.absorber(smp.region)], z[l.structure()]);
                let q = tf.point(&p);
                let fd = &f.field;
                let e = fd.penetration(q.x, q.y, q.z).min(q.x - fd.core_start);
                self.max_core_depth = self.max_core_depth.max(e);
                if q.x > fd.depth && q.y.abs() < 0.5 * fd.width && q.z > 0.0 && q.z < fd.height {
                    self.passed_through = Some(format!(
                        "t = {}: nose point {q:?} beyond the obstacle's back face",
                        state.t
                    ));
                    break;
                }
            }
        }
        if state.t >= 0.5 - 1e-9 {
            let (mut p, mut m) = (0.0, 0.0);
            for (i, (b, s)) in sc.model.bodies.iter().zip(&state.bodies).enumerate() {
                if i != sc.obstacle {
                    p += b.mass * s.r.x;
                    m += b.mass;
                }
            }
            self.track
                .push((state.t, p / m, state.bodies[sc.obstacle].r.x));
        }
        Ok(())
    }
}

/// What the interface's candidate list did in a run.
#[derive(Default)]
struct CandidateWatch {
    misses: usize,
    /// Fewest front samples kept while the nose touched the obstacle.
    fewest_kept: Option<usize>,
}

impl Observer for CandidateWatch {
    fn sample(
        &mut self,
        _: &Scenario,
        _: &State,
        _: &Workspace,
        f: &CollisionForces,
        _: &[WheelSample],
        _: &Monitor,
        _: bool,
    ) -> derail::Result<()> {
        self.misses = f.candidate_misses;
        if f.interface.touching() {
            let kept = f.candidate_count().0;
            self.fewest_kept = Some(self.fewest_kept.map_or(kept, |k| k.min(kept)));
        }
        Ok(())
    }
}

/// Contract: the interface's broad phase (the candidate samples refreshed once
/// per step) changes no evaluation: with `verify_candidates` every evaluation of
/// every stage and sub-step is repeated over all samples and compared to the
/// bit, at 0°/250, 15°/110, 20°/110, 30°/50, 30°/200 and 45°/250 km/h over
/// 0.8 s (the impact, the nose digging in, the obstacle turning and sliding off
/// along the car's side). And it
/// does cull: while in contact, fewer than half of the front samples are kept.
#[test]
fn the_interface_broad_phase_changes_no_evaluation() {
    let sc = scenario();
    for (angle, speed) in [
        (0.0, 250.0),
        (15.0, 110.0),
        (20.0, 110.0),
        (30.0, 50.0),
        (30.0, 200.0),
        (45.0, 250.0),
    ] {
        let mut forces = CollisionForces::new(sc);
        forces.verify_candidates = true;
        let mut watch = CandidateWatch::default();
        run_with(sc, &opts(angle, speed, 0.8), &mut watch, forces).unwrap();
        assert_eq!(
            watch.misses, 0,
            "{angle}°/{speed} km/h: evaluations changed by the list"
        );
        let kept = watch.fewest_kept.expect("the nose touched the obstacle");
        assert!(
            kept < sc.nose.samples.len() / 2,
            "{angle}°/{speed} km/h: {kept} of {} front samples kept",
            sc.nose.samples.len()
        );
    }
}

/// Contract: the symmetric 0° impact (110 km/h) has no net lateral force and no
/// yaw moment on the train: below 1e-3 of the longitudinal force (and of its
/// moment arm, the 13 m from the car's CG to its front) at every step with
/// contact.
#[test]
fn symmetric_impact_has_no_lateral_force_or_yaw_moment() {
    let mut w = Watch::default();
    run(scenario(), &opts(0.0, 110.0, 0.4), &mut w).unwrap();
    assert!(
        w.max_lateral_ratio < 1e-3,
        "F_y/F_x up to {}",
        w.max_lateral_ratio
    );
    assert!(
        w.max_yaw_ratio < 1e-3,
        "M_z/(F_x·13 m) up to {}",
        w.max_yaw_ratio
    );
}

/// Contract (mirror symmetry): the obstacle 5 mm to the left and 5 mm to the
/// right of the centre line at 0° (240 km/h, where the front bogie is lifted
/// ~100 mm and the offset decides where it lands) give mirror-image runs. Over
/// the first 0.15 s (the impact, before anything lifts off) the energies
/// absorbed by train and obstacle agree within 1e-12 relative: only the order
/// of the arithmetic differs. Over 0.4 s (a wheel lifted above 50 mm), where the
/// impact's contact switches have amplified that rounding to about 1e-6, each
/// wheel's largest lift and lateral displacement equal those of its mirror wheel
/// (left ↔ right) within 1e-3 relative + 1 µm. Any handedness of the model
/// (contact per side, crush field, nose samples, suspension) would show as
/// differences of order one.
#[test]
fn offsets_to_either_side_give_mirror_image_runs() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/en15227-obstacle.toml");
    let side = |offset: &str| {
        Scenario::load_with_sets(&path, &[format!("obstacle.lateral_offset_m={offset}")]).unwrap()
    };
    let (sc_left, sc_right) = (side("0.005"), side("-0.005"));
    let pair = |duration: f64| {
        (
            run(&sc_left, &opts(0.0, 240.0, duration), &mut NoObserver).unwrap(),
            run(&sc_right, &opts(0.0, 240.0, duration), &mut NoObserver).unwrap(),
        )
    };
    let rel = |a: f64, b: f64| (a - b).abs() / a.abs().max(b.abs());
    let (left, right) = pair(0.15);
    let (a, b) = (&left.energy, &right.energy);
    assert!(a.absorbed_train_j > 1e6, "{}", a.absorbed_train_j);
    assert!(rel(a.absorbed_train_j, b.absorbed_train_j) < 1e-12);
    assert!(rel(a.absorbed_obstacle_j, b.absorbed_obstacle_j) < 1e-12);
    let (left, right) = pair(0.4);
    let mirror = |id: &str| {
        if let Some(p) = id.strip_suffix(".left") {
            format!("{p}.right")
        } else {
            format!("{}.left", id.strip_suffix(".right").unwrap())
        }
    };
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-3 * a.abs().max(b.abs()) + 1e-3;
    let mut lifted = 0.0f64;
    for w in &left.wheels {
        let m = right.wheels.iter().find(|r| r.id == mirror(&w.id)).unwrap();
        assert!(
            close(w.max_lift_mm, m.max_lift_mm) && close(w.max_lateral_mm, m.max_lateral_mm),
            "{} lift {} lateral {} against {} lift {} lateral {}",
            w.id,
            w.max_lift_mm,
            w.max_lateral_mm,
            m.id,
            m.max_lift_mm,
            m.max_lateral_mm
        );
        lifted = lifted.max(w.max_lift_mm);
    }
    // The case is the one it is meant to be: a wheel well above flange height.
    assert!(lifted > 50.0, "largest lift {lifted} mm");
}

/// Contract (no pass-through): at 0°, 15°, 30° and 45°, at 110 and 250 km/h,
/// no point of the nose ever gets beyond the obstacle's back face inside its
/// footprint: the obstacle is pushed ahead, carried, or deflected clear of the
/// car. And the solid core holds: no nose point is ever more than 0.25 m (a
/// quarter of the 1 m core) inside intact core material, where it is held
/// elastically until the core yields at its pressure (before the core pushed
/// back by depth, the nose crept 0.85 m into the core at 45°/250 km/h).
#[test]
fn the_nose_never_passes_through_the_obstacle() {
    for angle in [0.0, 15.0, 30.0, 45.0] {
        for kmh in [110.0, 250.0] {
            let mut w = Watch::default();
            run(scenario(), &opts(angle, kmh, 1.0), &mut w).unwrap();
            assert!(
                w.passed_through.is_none(),
                "{angle}°, {kmh} km/h: {:?}",
                w.passed_through
            );
            assert!(
                w.max_core_depth < 0.25,
                "{angle}°, {kmh} km/h: {} m into the core",
                w.max_core_depth
            );
        }
    }
}

/// Contract: the same input gives bit-identical results (every summary field but
/// the wall-clock time).
#[test]
fn runs_are_bit_identical() {
    let a = run(scenario(), &opts(25.0, 150.0, 0.3), &mut NoObserver).unwrap();
    let b = run(scenario(), &opts(25.0, 150.0, 0.3), &mut NoObserver).unwrap();
    let strip = |s: &RunSummary| {
        let mut j = serde_json::to_value(s).unwrap();
        j["wall_s"] = 0.into();
        j
    };
    assert_eq!(strip(&a), strip(&b));
}

/// Contract: an MCAP written by a run reads back through the validating reader:
/// Foxglove topics, per-wheel topics and the interface topics (per nose region
/// and total, with force vector, centroid and area) present, one wheel message
/// per step plus t = 0, the obstacle's deformed face and the nose as triangle
/// lists in `/scene` (redrawn as they crush), the stored summary equals the
/// returned one, and no `.partial` file is left.
#[test]
fn mcap_round_trip() {
    let sc = scenario();
    let dir = Scratch::new("collision-mcap");
    let path = dir.join("run.mcap");
    let forces = CollisionForces::new(sc);
    let mut obs = McapObserver::create(&path, sc, &forces).unwrap();
    let s = run(sc, &opts(10.0, 120.0, 0.1), &mut obs).unwrap();
    obs.finish(&s).unwrap();
    assert!(!dir.join("run.mcap.partial").exists());
    let f = McapFile::open(&path).unwrap();
    for t in [
        "/tf",
        "/scene",
        "/log",
        "/energy",
        "/wheels/car1.ws1.left",
        "/wheelsets/car3.ws4",
        "/interface/lower",
        "/interface/upper",
        "/interface/cab",
        "/interface/total",
        "/couplers/coupler1",
    ] {
        assert!(f.topic(t).is_some(), "missing topic {t}");
    }
    let w = f.topic("/wheels/car1.ws1.left").unwrap();
    assert_eq!(w.message_count as usize, s.steps + 1);
    let (t0, t1) = w.time_range_s().unwrap();
    assert!(t0 == 0.0 && (t1 - s.simulated_s).abs() < 1e-6);
    let stored = f.metadata_json("summary").unwrap();
    assert_eq!(stored["derailed"], serde_json::json!(s.derailed));
    assert_eq!(stored["steps"], serde_json::json!(s.steps));
    assert_eq!(
        stored["energy"]["balance_error_rel"],
        serde_json::json!(s.energy.balance_error_rel)
    );
    let first = f
        .messages("/wheels/car1.ws1.left")
        .unwrap()
        .next()
        .unwrap()
        .unwrap();
    assert!(
        first.value["p_n"].as_f64().unwrap() > 30e3,
        "static wheel load {:?}",
        first.value
    );
    // The total interface force during the impact: a backward force with a
    // centroid on the nose and a contact area.
    let peak = f
        .messages("/interface/total")
        .unwrap()
        .map(|m| m.unwrap().value)
        .max_by(|a, b| {
            let fa = -a["force_x_n"].as_f64().unwrap();
            let fb = -b["force_x_n"].as_f64().unwrap();
            fa.partial_cmp(&fb).unwrap()
        })
        .unwrap();
    assert!(peak["force_x_n"].as_f64().unwrap() < -1e6, "{peak}");
    assert!(peak["area_m2"].as_f64().unwrap() > 0.5, "{peak}");
    // Scene updates carry the deformed face: later faces are crushed deeper.
    let faces: Vec<f64> = f
        .messages("/scene")
        .unwrap()
        .filter_map(|m| {
            let v = m.unwrap().value;
            v["entities"].as_array().unwrap().iter().find_map(|e| {
                (e["id"] == "obstacle.face").then(|| {
                    e["triangles"][0]["points"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|p| p["x"].as_f64().unwrap())
                        .fold(f64::MIN, f64::max)
                })
            })
        })
        .collect();
    assert!(faces.len() >= 2, "{} face drawings", faces.len());
    assert!(faces.last().unwrap() > &(faces[0] + 0.3), "{faces:?}");
}

/// Writes `text` as a scratch file next to the shipped data (so relative paths
/// resolve) and loads it as a scenario; the file is removed again.
fn load_variant(name: &str, text: &str) -> derail::Error {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let bad = dir.join(format!("bad-{}-{name}.toml", std::process::id()));
    std::fs::write(&bad, text).unwrap();
    let e = Scenario::load(&bad).unwrap_err();
    std::fs::remove_file(&bad).unwrap();
    e
}

/// Contract: bad command-line values and bad scenario or nose-file keys are
/// input errors (exit code 2) naming the option or the file and key.
#[test]
fn bad_run_input() {
    let e = run(scenario(), &opts(120.0, 110.0, 0.1), &mut NoObserver).unwrap_err();
    assert_eq!(e.exit_code(), 2);
    assert!(e.to_string().contains("--angle-deg"), "{e}");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("scenarios/en15227-obstacle.toml")).unwrap();
    for (from, to, key) in [
        ("mass_kg = 15000.0", "mass_kg = -1.0", "obstacle.mass_kg"),
        (
            "core_pressure_pa = 5.0e7",
            "core_pressure_pa = 1.0e3",
            "obstacle.core_pressure_pa",
        ),
        (
            "size_m = [2.5, 3.0, 3.5]",
            "size_m = [1.0, 3.0, 3.5]",
            "obstacle.crushable_depth_m",
        ),
        (
            "cell_size_m = 0.1",
            "cell_size_m = 2.0",
            "obstacle.cell_size_m",
        ),
        ("lateral_offset_m = 0.0", "lateral_offset_m = 9.0", "-"),
    ] {
        assert!(text.contains(from), "{from}");
        let t = text.replace(from, to);
        if key == "-" {
            // Accepted file, but the run refuses an obstacle out of the path.
            let dir = root.join("scenarios");
            let p = dir.join(format!("off-{}.toml", std::process::id()));
            std::fs::write(&p, &t).unwrap();
            let sc = Scenario::load(&p).unwrap();
            std::fs::remove_file(&p).unwrap();
            let e = run(&sc, &opts(0.0, 110.0, 0.1), &mut NoObserver).unwrap_err();
            assert_eq!(e.exit_code(), 2);
            assert!(e.to_string().contains("obstacle.lateral_offset_m"), "{e}");
            continue;
        }
        let e = load_variant("s", &t);
        assert_eq!(e.exit_code(), 2, "{e}");
        assert!(e.to_string().contains(key), "{key}: {e}");
    }
    // A nose file whose side profile folds back is refused naming that file.
    let nose = std::fs::read_to_string(root.join("vehicles/hst-head-nose.toml")).unwrap();
    let bad_nose = root.join(format!("vehicles/bad-{}-nose.toml", std::process::id()));
    std::fs::write(&bad_nose, nose.replace("[1.10, 0.75]", "[0.50, 0.75]")).unwrap();
    let t = text.replace(
        "nose = \"../vehicles/hst-head-nose.toml\"",
        &format!(
            "nose = \"../vehicles/{}\"",
            bad_nose.file_name().unwrap().to_string_lossy()
        ),
    );
    let e = load_variant("n", &t);
    std::fs::remove_file(&bad_nose).unwrap();
    assert_eq!(e.exit_code(), 2);
    let msg = e.to_string();
    assert!(
        msg.contains("nose.side_profile_z_x_m[3]") && msg.contains("-nose.toml"),
        "{msg}"
    );
}

/// Contract: the energy ledger holds within 1 % of the initial kinetic energy
/// over the whole 3 s run, including after derailment, on a grid across the
/// sweep range (0°, 15°, 30°, 45° × 80, 150, 250 km/h, full duration, no early
/// stop); most of these cells derail (8 of 12 with the shipped scenario, 80 km/h
/// being above the critical speeds of 15–45°).
#[test]
fn energy_balance_holds_after_derailment() {
    use rayon::prelude::*;
    let cells: Vec<(f64, f64)> = [0.0, 15.0, 30.0, 45.0]
        .iter()
        .flat_map(|&a| [80.0, 150.0, 250.0].map(|v| (a, v)))
        .collect();
    let sc = scenario();
    let runs: Vec<(f64, f64, RunSummary)> = cells
        .par_iter()
        .map(|&(a, v)| (a, v, run(sc, &opts(a, v, 3.0), &mut NoObserver).unwrap()))
        .collect();
    let derailed = runs.iter().filter(|r| r.2.derailed).count();
    assert!(derailed >= 6, "only {derailed} of 12 cells derail");
    for (a, v, s) in &runs {
        assert!(
            s.energy.balance_error_rel < 0.01,
            "{a}°, {v} km/h (derailed {}): balance error {}",
            s.derailed,
            s.energy.balance_error_rel
        );
    }
}
