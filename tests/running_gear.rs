//! Running gear from bogie templates: a vehicle file names its bogie template(s)
//! in `[running_gear]` instead of giving the bogie frame, wheelsets and stages
//! inline. Expected results come from the inline form (which the rest of the
//! suite verifies against theory) and from statics (m·g), never from the
//! template code itself.

use derail::body::{BodyKin, ElementReport, Loads};
use derail::dynamics::kinematics;
use derail::model::compile::load_model;
use derail::model::Model;
use derail::state::State;
use std::path::Path;

#[path = "support/scratch.rs"]
mod scratch;
use scratch::Scratch;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn read(rel: &str) -> String {
    std::fs::read_to_string(root().join(rel)).unwrap()
}

/// A fresh directory for one test's files (with its `running-gear/`), removed
/// when the test ends.
fn tmp_dir(test: &str) -> Scratch {
    let d = Scratch::new(&format!("gear-{test}"));
    std::fs::create_dir_all(d.join("running-gear")).unwrap();
    d
}

/// The four bogie keys of `[geometry]`.
const BOGIE_KEYS: [&str; 4] = [
    "half_wheelbase_m",
    "wheel_radius_m",
    "contact_half_spacing_m",
    "bogie_cg_height_m",
];

fn key_of(line: &str) -> &str {
    line.split('=').next().unwrap().trim()
}

/// Split an inline vehicle file into a vehicle file naming `template` and the
/// template's text (its `[geometry]` bogie keys and every section from
/// `[bogie]` on).
fn split_inline(text: &str, template: &str) -> (String, String) {
    let at = text.find("\n[bogie]").expect("inline file with [bogie]");
    let (car, gear) = text.split_at(at + 1);
    let mut vehicle = String::new();
    let mut keys = String::new();
    for line in car.lines() {
        if BOGIE_KEYS.contains(&key_of(line)) {
            keys.push_str(line);
            keys.push('\n');
        } else {
            vehicle.push_str(line);
            vehicle.push('\n');
        }
    }
    vehicle.push_str(&format!("[running_gear]\nbogie = \"{template}\"\n"));
    let tmpl = format!("[template]\nname = \"split\"\n\n[geometry]\n{keys}\n{gear}");
    (vehicle, tmpl)
}

/// Join a vehicle file that names a template and the template's text into one
/// inline vehicle file.
fn join_inline(vehicle: &str, template: &str) -> String {
    let mut keys = String::new();
    let mut in_geometry = false;
    let mut gear = String::new();
    let mut past_header = false;
    for line in template.lines() {
        if line.starts_with('[') {
            in_geometry = line.starts_with("[geometry]");
            past_header |= !in_geometry && !line.starts_with("[template]");
        }
        if in_geometry && BOGIE_KEYS.contains(&key_of(line)) {
            keys.push_str(line);
            keys.push('\n');
        } else if past_header {
            gear.push_str(line);
            gear.push('\n');
        }
    }
    let mut out = String::new();
    for line in vehicle.lines() {
        if line.starts_with("[running_gear]") || line.starts_with("bogie = ") {
            continue;
        }
        out.push_str(line);
        out.push('\n');
        if line.starts_with("[geometry]") {
            out.push_str(&keys);
        }
    }
    out.push_str(&gear);
    out
}

fn model_text(m: &Model) -> String {
    // Debug prints every f64 in its shortest round-trip form, so equal text
    // means bit-equal values.
    format!("{m:?}")
}

/// Contract: a vehicle whose running gear comes from a template compiles to the
/// same model, bit for bit (every body, element, attachment, preload and name),
/// as the same data given inline; checked on the Manchester vehicle split into
/// vehicle + template.
#[test]
fn a_template_compiles_like_the_same_data_inline() {
    let d = tmp_dir("split");
    let inline = read("vehicles/manchester-1.toml");
    let (vehicle, tmpl) = split_inline(&inline, "running-gear/m1-bogie.toml");
    std::fs::write(d.join("running-gear/m1-bogie.toml"), &tmpl).unwrap();
    std::fs::write(d.join("m1-split.toml"), &vehicle).unwrap();
    let a = load_model(&root().join("vehicles/manchester-1.toml")).unwrap();
    let b = load_model(&d.join("m1-split.toml")).unwrap();
    assert_eq!(model_text(&a), model_text(&b));
    // Naming the same template as the rear bogie changes nothing either.
    std::fs::write(
        d.join("m1-both.toml"),
        vehicle.replace(
            "bogie = \"running-gear/m1-bogie.toml\"",
            "bogie = \"running-gear/m1-bogie.toml\"\nrear_bogie = \"running-gear/m1-bogie.toml\"",
        ),
    )
    .unwrap();
    let c = load_model(&d.join("m1-both.toml")).unwrap();
    assert_eq!(model_text(&a), model_text(&c));
}

/// Contract: each shipped HST car (which names `running-gear/hst-bogie.toml`)
/// compiles bit for bit like its file with the template's data pasted inline.
#[test]
fn shipped_hst_cars_equal_their_inline_form() {
    let d = tmp_dir("hst");
    let tmpl = read("vehicles/running-gear/hst-bogie.toml");
    for car in ["hst-head", "hst-middle", "hst-tail"] {
        let vehicle = read(&format!("vehicles/{car}.toml"));
        assert!(vehicle.contains("[running_gear]"), "{car} names a template");
        let inline = join_inline(&vehicle, &tmpl);
        let p = d.join(format!("{car}-inline.toml"));
        std::fs::write(&p, inline).unwrap();
        let shipped = load_model(&root().join(format!("vehicles/{car}.toml"))).unwrap();
        let pasted = load_model(&p).unwrap();
        assert_eq!(model_text(&shipped), model_text(&pasted), "{car}");
    }
}

/// Vertical element force on each body at the nominal pose, N.
fn element_fz(m: &Model) -> Vec<f64> {
    let state = State::nominal(m);
    let mut kin = vec![BodyKin::default(); m.bodies.len()];
    kinematics::update(m, &state, &mut kin);
    let mut loads = Loads::new(m.bodies.len());
    let mut reports = vec![ElementReport::default(); m.elements.len()];
    let mut dz = vec![0.0; m.n_internal];
    m.elements
        .evaluate(&kin, &state.z, &mut loads, &mut reports, &mut dz);
    loads.force.iter().map(|f| f.z).collect()
}

/// Contract: a car with a different rear bogie (a heavier frame, 4 000 kg
/// against 2 615 kg, and a stiffer secondary) keeps the front bogie's bodies and
/// elements and gives the rear its own; with levelled stages the nominal pose
/// is a static equilibrium of every sprung body: the suspension carries the car
/// body's weight m·g and each bogie frame's own m·g (statics, not the code's
/// preload formula); the rear wheelsets carry the heavier frame, each wheelset
/// pair half the car body plus its frame.
#[test]
fn a_different_rear_bogie_gets_its_own_mass_stiffness_and_load() {
    let d = tmp_dir("rear");
    let inline = read("vehicles/manchester-1.toml");
    let (vehicle, tmpl) = split_inline(&inline, "running-gear/front.toml");
    let heavy = tmpl
        .replace("mass_kg = 2615.0", "mass_kg = 4000.0")
        .replace("kz_n_per_m = 430e3", "kz_n_per_m = 860e3");
    assert_ne!(heavy, tmpl);
    std::fs::write(d.join("running-gear/front.toml"), &tmpl).unwrap();
    std::fs::write(d.join("running-gear/rear.toml"), &heavy).unwrap();
    let two = vehicle.replace(
        "bogie = \"running-gear/front.toml\"",
        "bogie = \"running-gear/front.toml\"\nrear_bogie = \"running-gear/rear.toml\"",
    );
    std::fs::write(d.join("two.toml"), two).unwrap();
    let m = load_model(&d.join("two.toml")).unwrap();
    let base = load_model(&root().join("vehicles/manchester-1.toml")).unwrap();
    let v = &m.vehicles[0];
    assert_eq!(m.bodies[v.bogies[0]].mass, 2615.0);
    assert_eq!(m.bodies[v.bogies[1]].mass, 4000.0);
    for i in 0..m.bodies.len() {
        if i != v.bogies[1] {
            assert_eq!(
                format!("{:?}", m.bodies[i]),
                format!("{:?}", base.bodies[i])
            );
        }
    }
    // Secondary vertical stiffness: front as the base, rear doubled.
    for (n, e) in m.elements.spring_dampers.iter().enumerate() {
        let name = &m.elements.names[n];
        let kz = base.elements.spring_dampers[n].k.z;
        let want = if name.contains(".secondary.bogie2.") {
            2.0 * kz
        } else {
            kz
        };
        assert_eq!(e.k.z, want, "{name}");
    }
    let g = -m.gravity.z;
    let fz = element_fz(&m);
    let mass = |i: usize| m.bodies[i].mass;
    let tol = 1e-9 * mass(v.carbody) * g;
    assert!(
        (fz[v.carbody] - mass(v.carbody) * g).abs() < tol,
        "car body"
    );
    for &b in &v.bogies {
        assert!((fz[b] - mass(b) * g).abs() < tol, "bogie {b}: {}", fz[b]);
    }
    // Each wheelset pair is pushed down by half the car body plus its frame.
    for j in 0..2 {
        let down: f64 = v.bogie_wheelsets(j).iter().map(|&w| -fz[w]).sum();
        let want = (0.5 * mass(v.carbody) + mass(v.bogies[j])) * g;
        assert!((down - want).abs() < tol, "pair {j}: {down} vs {want}");
    }
}

/// Contract: a bogie template with `axles = 3` gives each bogie three
/// wheelsets, numbered front to rear over the car (`ws1`–`ws6`), at +a, 0 and −a
/// from the bogie centre (a = `half_wheelbase_m`), each with its own primary
/// stage. Statics, not the code's preload formula: with levelled stages the
/// nominal pose is a static equilibrium of car body and both frames (m·g), and
/// since the frame is symmetric about its centre on equal springs, each of a
/// bogie's three wheelsets is pushed down by a third of half the car body plus
/// the frame. Settled on the test support (`derail equilibrium`), the wheel
/// loads add up to the whole vehicle's weight, equal across each bogie.
#[test]
fn three_axle_bogies_carry_the_car_on_six_wheelsets() {
    let d = tmp_dir("three");
    let inline = read("vehicles/manchester-1.toml");
    let (vehicle, tmpl) = split_inline(&inline, "running-gear/three.toml");
    let three = tmpl.replacen("[geometry]\n", "[geometry]\naxles = 3\n", 1);
    assert_ne!(three, tmpl);
    std::fs::write(d.join("running-gear/three.toml"), &three).unwrap();
    std::fs::write(d.join("car.toml"), &vehicle).unwrap();
    let m = load_model(&d.join("car.toml")).unwrap();
    let v = &m.vehicles[0];
    assert_eq!(v.wheelsets.len(), 6);
    assert_eq!(v.axles, [3, 3]);
    let a = 1.28;
    for (k, &w) in v.wheelsets.iter().enumerate() {
        assert_eq!(m.bodies[w].name, format!("car1.ws{}", k + 1));
        let bogie = m.bodies[v.bogies[k / 3]].nominal_position.x;
        let want = bogie + a * [1.0, 0.0, -1.0][k % 3];
        let x = m.bodies[w].nominal_position.x;
        assert!((x - want).abs() < 1e-12, "ws{}: x {x} vs {want}", k + 1);
        let primaries = m
            .elements
            .names
            .iter()
            .filter(|n| {
                ["left", "right"]
                    .iter()
                    .any(|side| **n == format!("car1.primary.ws{}.{side}", k + 1))
            })
            .count();
        assert_eq!(primaries, 2, "ws{}: one primary spring per axle box", k + 1);
    }
    let g = -m.gravity.z;
    let fz = element_fz(&m);
    let mass = |i: usize| m.bodies[i].mass;
    let tol = 1e-9 * mass(v.carbody) * g;
    assert!((fz[v.carbody] - mass(v.carbody) * g).abs() < tol);
    for &b in &v.bogies {
        assert!((fz[b] - mass(b) * g).abs() < tol, "bogie {b}: {}", fz[b]);
    }
    for j in 0..2 {
        let want = (0.5 * mass(v.carbody) + mass(v.bogies[j])) * g / 3.0;
        for &w in v.bogie_wheelsets(j) {
            assert!(
                (-fz[w] - want).abs() < tol,
                "{}: {}",
                m.bodies[w].name,
                -fz[w]
            );
        }
    }

    let out = std::process::Command::new(env!("CARGO_BIN_EXE_derail"))
        .args(["equilibrium", "--json", "--vehicle"])
        .arg(d.join("car.toml"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let loads = j["cars"][0]["wheel_loads_n"].as_array().unwrap();
    assert_eq!(loads.len(), 6);
    let wheel = |k: usize, side: usize| loads[k][side].as_f64().unwrap();
    let total: f64 = (0..6).map(|k| wheel(k, 0) + wheel(k, 1)).sum();
    let weight: f64 = m.bodies.iter().map(|b| b.mass).sum::<f64>() * g;
    assert!(
        (total - weight).abs() < 1e-6 * weight,
        "{total} vs {weight}"
    );
    for k in 0..6 {
        for side in 0..2 {
            let first = wheel(3 * (k / 3), 0);
            assert!(
                (wheel(k, side) - first).abs() < 1e-6 * first,
                "ws{} side {side}: {} vs {first}",
                k + 1,
                wheel(k, side)
            );
        }
    }
}

/// Contract: bad running-gear input is an input error (exit code 2) naming the
/// file, the key and the reason: the template's own file for a bad value or
/// unknown key inside it (a one-axle bogie among them), the vehicle file for a missing template, for running
/// gear given twice and for running gear given not at all.
#[test]
fn bad_running_gear_names_file_key_and_reason() {
    let d = tmp_dir("bad");
    let inline = read("vehicles/manchester-1.toml");
    let (vehicle, tmpl) = split_inline(&inline, "running-gear/t.toml");
    std::fs::write(d.join("running-gear/t.toml"), &tmpl).unwrap();
    let write = |name: &str, text: &str| {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    write(
        "running-gear/nan.toml",
        &tmpl.replace("kz_n_per_m = 430e3", "kz_n_per_m = nan"),
    );
    write(
        "running-gear/unknown.toml",
        &tmpl.replace("[bogie_yaw]", "[bogie_yaw]\nspeed_of_light = 1.0"),
    );
    write(
        "running-gear/radius.toml",
        &tmpl.replace("wheel_radius_m = 0.46", "wheel_radius_m = 0.45"),
    );
    write(
        "running-gear/one-axle.toml",
        &tmpl.replacen("[geometry]\n", "[geometry]\naxles = 1\n", 1),
    );
    let to = |t: &str| vehicle.replace("running-gear/t.toml", t);
    let cases: Vec<(String, &str, &str)> = vec![
        (
            to("running-gear/one-axle.toml"),
            "one-axle.toml",
            "geometry.axles",
        ),
        (
            to("running-gear/nan.toml"),
            "nan.toml",
            "secondary.kz_n_per_m",
        ),
        (to("running-gear/unknown.toml"), "unknown.toml", "bogie_yaw"),
        (to("running-gear/none.toml"), "", "running_gear.bogie"),
        (
            vehicle.replace(
                "bogie = \"running-gear/t.toml\"",
                "bogie = \"running-gear/t.toml\"\nrear_bogie = \"running-gear/radius.toml\"",
            ),
            "radius.toml",
            "geometry.wheel_radius_m",
        ),
        (
            format!("{vehicle}\n[bogie_yaw]\nk_n_m_per_rad = 1.0\n"),
            "",
            "bogie_yaw",
        ),
        (
            vehicle.replace("[running_gear]\nbogie = \"running-gear/t.toml\"\n", ""),
            "",
            "geometry.half_wheelbase_m",
        ),
    ];
    // An empty file name in a case means the vehicle file itself.
    for (n, (text, file, key)) in cases.into_iter().enumerate() {
        let vehicle_file = format!("vehicle{n}.toml");
        let file = if file.is_empty() { &vehicle_file } else { file };
        let p = write(&vehicle_file, &text);
        let e = load_model(&p).expect_err(file);
        let msg = e.to_string();
        assert_eq!(e.exit_code(), 2, "{msg}");
        assert!(msg.contains(file), "{file}: expected the file in: {msg}");
        assert!(msg.contains(key), "{file}: expected key {key} in: {msg}");
    }
}
