//! Sweep and merge: boundary search against closed-form synthetic outcome
//! functions, determinism across thread counts, shards merged equal to the
//! unsharded result, resume after a kill, plots, compare. (`derail replay` of
//! run logs: tests/replay.rs.)

#[path = "support/scratch.rs"]
mod scratch;
use scratch::Scratch;
#[path = "support/shipped.rs"]
mod shipped;
use derail::criteria::Mode;
use derail::sweep::store::{self, Cache, Manifest, SweepResult};
use derail::sweep::synthetic::{
    monotone_critical_kmh, non_monotone_bands_kmh, SyntheticKind, SyntheticRunner,
};
use derail::sweep::{execute, Context, Plan};
use indicatif::ProgressBar;
use std::path::Path;
use std::process::Command;

const EXE: &str = env!("CARGO_BIN_EXE_derail");

/// A fresh scratch directory for test `name`, removed when dropped.
fn tmp(name: &str) -> Scratch {
    Scratch::new(&format!("sweep-{name}"))
}

fn manifest(kind: SyntheticKind) -> Manifest {
    Manifest {
        format: 1,
        runner: format!("synthetic:{}", kind.name()),
        angles: "0:45:5".into(),
        speeds: "50:250:10".into(),
        refine_kmh: 1.0,
        start_kmh: 110.0,
        mcap: "none".into(),
        early_stop: true,
        shard: None,
        sets: vec![],
        inputs: vec![],
    }
}

fn sweep(kind: SyntheticKind, threads: usize, dir: &Path) -> SweepResult {
    let plan = Plan::from_manifest(&manifest(kind)).unwrap();
    let runner = SyntheticRunner::new(kind);
    let cache = Cache::new();
    let pb = ProgressBar::hidden();
    let ctx = Context {
        runner: &runner,
        cache: &cache,
        journal: None,
        progress: &pb,
        dir,
    };
    execute(&plan, &ctx, threads).unwrap()
}

/// Contract: for a monotone outcome with critical speed vc(θ) = 97.3 + 2.9θ, every
/// angle's refined critical speed v satisfies vc ≤ v ≤ vc + 1 km/h (the refine
/// bracket), the safe end of the bracket lies below vc, the classic procedure and
/// the lowest derailing grid speed agree, nothing is flagged non-monotone, and the
/// mode is the one of the run at the critical speed (jumping below 20°).
#[test]
fn boundary_of_monotone_outcome() {
    let r = sweep(SyntheticKind::Monotone, 2, &tmp("mono"));
    assert_eq!(r.grid.len(), 210);
    assert_eq!(r.boundaries.len(), 10);
    for b in &r.boundaries {
        let vc = monotone_critical_kmh(b.angle_deg);
        let v = b.critical_speed_kmh.unwrap();
        assert!(v >= vc && v <= vc + 1.0, "θ {} v {v} vc {vc}", b.angle_deg);
        let lo = b.safe_below_kmh.unwrap();
        assert!(lo < vc && v - lo <= 1.0);
        let grid_vc = (vc / 10.0).ceil() * 10.0;
        assert_eq!(b.grid_critical_kmh, Some(grid_vc));
        assert_eq!(b.classic_kmh, b.grid_critical_kmh);
        assert!(!b.non_monotone);
        // 10 km/h bracket halved to ≤ 1 km/h: 4 runs.
        assert_eq!(b.refinement_speeds_kmh.len(), 4);
        let want = if b.angle_deg < 20.0 {
            Mode::Jumping
        } else {
            Mode::Climbing
        };
        assert_eq!(b.mode, want);
        assert_eq!(b.censored, derail::sweep::boundary::Censoring::Exact);
    }
    assert_eq!(r.refine.len(), 40);
}

/// Contract: an outcome that never derails reports no critical speed, and in
/// boundary.csv the top of the range censored as `none_up_to` with mode
/// `none`, with no refinement runs.
#[test]
fn boundary_of_never_derailing_outcome() {
    let r = sweep(SyntheticKind::Never, 1, &tmp("never"));
    assert!(r
        .boundaries
        .iter()
        .all(|b| b.critical_speed_kmh.is_none() && b.mode == Mode::None));
    assert!(r.refine.is_empty());
    let csv = store::boundary_csv(&r.boundaries);
    assert!(
        csv.starts_with("angle_deg,critical_speed_kmh,censored,mode\n0,250,none_up_to,none\n"),
        "{csv}"
    );
    assert_eq!(csv.lines().count(), 11);
}

/// Contract: an outcome that always derails has its critical speed at the bottom
/// of the range (50 km/h), nothing to bisect below it, and says so: censored
/// `at_or_below` in boundary.csv, the mode alone in the mode column, and an
/// open downward triangle per angle in the plot.
#[test]
fn boundary_of_always_derailing_outcome() {
    let r = sweep(SyntheticKind::Always, 2, &tmp("always"));
    for b in &r.boundaries {
        assert_eq!(b.critical_speed_kmh, Some(50.0));
        assert_eq!(b.safe_below_kmh, None);
        assert!(b.refinement_speeds_kmh.is_empty());
        assert!(b.note.contains("at or below 50"), "{}", b.note);
        assert!(!b.non_monotone);
    }
    let csv = store::boundary_csv(&r.boundaries);
    let row = csv.lines().nth(1).unwrap();
    assert!(
        row == "0,50,at_or_below,jumping" || row == "0,50,at_or_below,climbing",
        "{row}"
    );
    // The plot marks them as censored (open downward triangles), never with
    // the exact critical speed's mode markers.
    let svg = derail::sweep::plot::svg(&r);
    assert!(svg.contains("at or below the lowest speed (censored)"));
    assert_eq!(
        svg.matches(r#"fill="white" stroke="#).count(),
        10 + 1,
        "10 angles + legend"
    );
}

/// Contract: for an outcome derailing in [lo, lo + 25) and again from hi, the
/// critical speed is the lowest derailing one (lo ≤ v ≤ lo + 1), the safe grid
/// speeds above it and the derailing ones above those are reported, the angle is
/// flagged non-monotone, and the classic procedure's different answer (first
/// derailing grid speed ≥ hi where 110 km/h is safe) is kept and noted.
#[test]
fn boundary_of_non_monotone_outcome() {
    let r = sweep(SyntheticKind::NonMonotone, 2, &tmp("nonmono"));
    for b in &r.boundaries {
        let (lo, up, hi) = non_monotone_bands_kmh(b.angle_deg);
        let v = b.critical_speed_kmh.unwrap();
        assert!(v >= lo && v <= lo + 1.0, "θ {} v {v}", b.angle_deg);
        assert!(b.non_monotone);
        let grid: Vec<f64> = (0..21).map(|i| 50.0 + 10.0 * i as f64).collect();
        let safe_above: Vec<f64> = grid
            .iter()
            .copied()
            .filter(|&s| s > lo && s >= up && s < hi)
            .collect();
        let again: Vec<f64> = grid.iter().copied().filter(|&s| s >= hi).collect();
        assert_eq!(b.safe_above_critical_kmh, safe_above);
        assert_eq!(b.derail_again_kmh, again);
        if SyntheticKind::NonMonotone.derails(b.angle_deg, 110.0) {
            // Stepping down from 110 km/h stays inside the low band.
            assert_eq!(b.classic_kmh, b.grid_critical_kmh);
        } else {
            assert_eq!(b.classic_kmh, Some(again[0]));
            assert!(b.note.contains("classic procedure"), "{}", b.note);
        }
        assert!(b.note.contains("NOT MONOTONE"), "{}", b.note);
    }
    let json = store::boundary_json(&r).unwrap();
    assert!(json.contains("\"non_monotone_angles_deg\""));
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .filter(|e| e.path().is_file())
        .map(|e| {
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .filter(|(n, _)| n != store::TIMING)
        .collect();
    v.sort();
    v
}

fn assert_same_files(a: &Path, b: &Path) {
    let (fa, fb) = (files(a), files(b));
    let names = |f: &[(String, Vec<u8>)]| f.iter().map(|x| x.0.clone()).collect::<Vec<_>>();
    assert_eq!(names(&fa), names(&fb));
    for ((n, x), (_, y)) in fa.iter().zip(&fb) {
        assert!(
            x == y,
            "{n} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

/// Contract: the files written for 1 and 2 threads are bit-identical (all but
/// timing.csv), and contain the eight expected outputs.
#[test]
fn thread_count_does_not_change_files() {
    let (a, b) = (tmp("t1"), tmp("t2"));
    for (dir, threads) in [(&a, 1), (&b, 2)] {
        let r = sweep(SyntheticKind::NonMonotone, threads, dir);
        store::write_manifest(dir, &r.manifest).unwrap();
        derail::sweep::write_results(dir, &r).unwrap();
    }
    assert_same_files(&a, &b);
    let names: Vec<String> = files(&a).into_iter().map(|f| f.0).collect();
    assert_eq!(
        names,
        [
            "boundary.csv",
            "boundary.json",
            "boundary.png",
            "boundary.svg",
            "grid.csv",
            "refine.csv",
            "sweep.json"
        ]
    );
    assert!(a.join(store::TIMING).exists());
}

fn derail(args: &[&str]) -> std::process::Output {
    Command::new(EXE).args(args).output().unwrap()
}

fn sweep_cli(out: &Path, extra: &[&str]) -> std::process::Output {
    let mut a = vec![
        "sweep",
        "--synthetic",
        "non-monotone",
        "--angles",
        "0:45:5",
        "--out",
        out.to_str().unwrap(),
    ];
    a.extend_from_slice(extra);
    derail(&a)
}

/// Contract: three shards (0/3, 1/3, 2/3, on different thread counts) merged with
/// `derail merge` give the same files as one unsharded run; a merge missing a
/// shard, or mixing sweeps, is an input error (exit 2).
#[test]
fn shards_merged_equal_unsharded() {
    let root = tmp("shards");
    let whole = root.join("whole");
    assert!(sweep_cli(&whole, &["--threads", "2"]).status.success());
    let mut dirs = Vec::new();
    for i in 0..3 {
        let d = root.join(format!("s{i}"));
        let threads = (i + 1).to_string();
        let o = sweep_cli(&d, &["--shard", &format!("{i}/3"), "--threads", &threads]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        dirs.push(d.to_str().unwrap().to_string());
    }
    let merged = root.join("merged");
    let mut a = vec!["merge", "--out", merged.to_str().unwrap()];
    a.extend(dirs.iter().map(String::as_str));
    let o = derail(&a);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_same_files(&whole, &merged);
    // A missing shard.
    let o = derail(&[
        "merge",
        "--out",
        root.join("bad").to_str().unwrap(),
        &dirs[0],
        &dirs[2],
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing shards 1/3"));
    // A shard of another sweep.
    let other = root.join("other");
    assert!(derail(&[
        "sweep",
        "--synthetic",
        "monotone",
        "--shard",
        "1/3",
        "--out",
        other.to_str().unwrap()
    ])
    .status
    .success());
    let o = derail(&[
        "merge",
        "--out",
        root.join("bad2").to_str().unwrap(),
        &dirs[0],
        other.to_str().unwrap(),
        &dirs[2],
    ]);
    assert_eq!(o.status.code(), Some(2));
}

/// Contract: a sweep killed mid-way keeps its finished runs in journal.csv; a
/// torn last line is tolerated; `--resume` finishes with files identical to an
/// uninterrupted run and removes the journal; without `--resume` the interrupted
/// directory is refused (exit 2).
#[test]
fn resume_after_kill_gives_same_files() {
    let root = tmp("resume");
    let whole = root.join("whole");
    assert!(sweep_cli(&whole, &[]).status.success());
    let dir = root.join("killed");
    let mut child = Command::new(EXE)
        .args([
            "sweep",
            "--synthetic",
            "non-monotone",
            "--synthetic-delay-ms",
            "20",
            "--threads",
            "2",
            "--out",
        ])
        .arg(&dir)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let journal = dir.join(store::JOURNAL);
    let t0 = std::time::Instant::now();
    loop {
        let n = std::fs::read_to_string(&journal).map_or(0, |s| s.lines().count());
        if n >= 40 || t0.elapsed().as_secs() > 20 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!dir.join(store::GRID).exists(), "killed before the end");
    let done = std::fs::read_to_string(&journal).unwrap().lines().count();
    assert!((40..250).contains(&done), "{done} runs journaled");
    // A run killed mid-write leaves a torn line.
    use std::io::Write;
    std::fs::OpenOptions::new()
        .append(true)
        .open(&journal)
        .unwrap()
        .write_all(b"grid,45,2")
        .unwrap();
    let o = sweep_cli(&dir, &[]);
    assert_eq!(o.status.code(), Some(2), "refused without --resume");
    let o = sweep_cli(&dir, &["--resume"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains(&format!("{done} from the journal")));
    assert!(!journal.exists());
    assert_same_files(&whole, &dir);
    // Resuming with other parameters is refused.
    let o = sweep_cli(&dir, &["--resume", "--refine-kmh", "2"]);
    assert_eq!(o.status.code(), Some(2));
}

/// Contract: bad sweep options are one-line input errors (exit 2) naming the flag.
#[test]
fn bad_sweep_options_are_input_errors() {
    let out = tmp("badopts");
    for (flag, value) in [
        ("--angles", "0:45"),
        ("--speeds", "250:50:10"),
        ("--shard", "3/3"),
        ("--mcap", "some"),
        ("--refine-kmh", "0"),
    ] {
        let o = sweep_cli(&out.join("x"), &[flag, value]);
        assert_eq!(o.status.code(), Some(2), "{flag} {value}");
        assert!(String::from_utf8_lossy(&o.stderr).contains(flag), "{flag}");
    }
}

/// Contract: out-of-range grids and options are refused (exit 2, naming the
/// flag) before the output directory is created, so nothing is half-written
/// and the corrected command is not blocked by a journal: speeds beyond the
/// 500 km/h a run accepts, angles beyond ±90°, a step that gives more than
/// 100 000 values, a refinement bracket below 0.001 km/h, zero threads.
#[test]
fn options_are_checked_before_the_directory_is_touched() {
    let root = tmp("precheck");
    for (flag, value) in [
        ("--speeds", "90:600:100"),
        ("--angles", "100:100:5"),
        ("--angles", "0:45:1e-300"),
        ("--refine-kmh", "1e-300"),
        ("--threads", "0"),
    ] {
        let out = root.join("x");
        let arg = format!("{flag}={value}");
        let o = derail(&[
            "sweep",
            "--synthetic",
            "monotone",
            "--out",
            out.to_str().unwrap(),
            &arg,
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{flag} {value}: {err}");
        assert!(err.contains(flag), "{flag}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(!out.exists(), "{flag} {value} created the directory");
    }
}

/// Contract: a directory holding a finished sweep is refused (exit 2, files
/// untouched); `--force` clears what the sweep owns (results, plots, mcap/,
/// including a stale log of the earlier sweep) and leaves other files alone,
/// and gives the same files as a sweep into a fresh directory.
#[test]
fn a_finished_directory_is_refused_unless_forced() {
    let root = tmp("force");
    let (dir, fresh) = (root.join("d"), root.join("fresh"));
    assert!(sweep_cli(&dir, &[]).status.success());
    assert!(sweep_cli(&fresh, &[]).status.success());
    let stale = dir.join("mcap").join("stale.mcap");
    std::fs::create_dir_all(stale.parent().unwrap()).unwrap();
    std::fs::write(&stale, b"old").unwrap();
    let grid_before = std::fs::read(dir.join(store::GRID)).unwrap();
    let o = sweep_cli(&dir, &["--speeds", "50:250:20"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--force") && err.contains("finished"), "{err}");
    assert_eq!(std::fs::read(dir.join(store::GRID)).unwrap(), grid_before);
    assert!(stale.exists());
    let mine = root.join("d").join("notes.txt");
    std::fs::write(&mine, b"mine").unwrap();
    let o = sweep_cli(&dir, &["--force"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!stale.exists() && mine.exists());
    std::fs::remove_file(&mine).unwrap();
    assert_same_files(&fresh, &dir);
}

/// Contract: `sweep.json` lists the scenario and every file it reads with a
/// content hash; `--resume` after one of them changed (here the nose file, two
/// levels below the scenario) is refused, naming that file. Runs the real
/// scenario on one cell (0°, 50 km/h) from a copy of the shipped files.
#[test]
fn resume_refuses_a_changed_input_file() {
    let root = tmp("inputs");
    shipped::copy_shipped(&root);
    let scenario = root.join("scenarios/en15227-obstacle.toml");
    let out = root.join("out");
    let args = |extra: &[&str]| {
        let mut a = vec![
            "sweep",
            "--scenario",
            scenario.to_str().unwrap(),
            "--angles",
            "0:0:5",
            "--speeds",
            "50:50:10",
            "--out",
            out.to_str().unwrap(),
        ];
        a.extend_from_slice(extra);
        derail(&a)
    };
    assert!(args(&[]).status.success());
    let manifest = std::fs::read_to_string(out.join(store::MANIFEST)).unwrap();
    assert!(manifest.contains("hst-head-nose.toml") && manifest.contains("fnv1a64"));
    assert!(
        args(&["--resume"]).status.success(),
        "unchanged inputs resume"
    );
    let nose = root.join("vehicles/hst-head-nose.toml");
    let mut text = std::fs::read_to_string(&nose).unwrap();
    text.push_str("\n# edited\n");
    std::fs::write(&nose, text).unwrap();
    let o = args(&["--resume"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("hst-head-nose.toml") && err.contains("changed"),
        "{err}"
    );
}

/// Pixel regions of a boundary plot, from its SVG: the image size, the plot
/// area (the clip rectangle) and the legend box, as (x0, y0, x1, y1) px.
struct Layout {
    size: (u32, u32),
    plot: (u32, u32, u32, u32),
    legend: (u32, u32, u32, u32),
}

fn layout(svg: &str) -> Layout {
    let attr = |tag: &str, name: &str| -> u32 {
        // The attributes of the last element named in `tag`.
        let at = svg.find(tag).unwrap_or_else(|| panic!("no {tag}")) + tag.rfind('<').unwrap();
        let rest = &svg[at..];
        let rest = &rest[..rest.find('>').unwrap()];
        let key = format!(" {name}=\"");
        let v = &rest[rest.find(&key).unwrap() + key.len()..];
        v[..v.find('"').unwrap()].parse::<f64>().unwrap().round() as u32
    };
    let rect = |tag: &str| {
        let (x, y) = (attr(tag, "x"), attr(tag, "y"));
        (x, y, x + attr(tag, "width"), y + attr(tag, "height"))
    };
    Layout {
        size: (attr("<svg", "width"), attr("<svg", "height")),
        plot: rect(r#"<clipPath id="plot"><rect"#),
        legend: rect("<g><rect"),
    }
}

/// Pixels of `p` inside `(x0, y0, x1, y1)` for which `keep` holds.
fn count(
    p: &resvg::tiny_skia::Pixmap,
    (x0, y0, x1, y1): (u32, u32, u32, u32),
    keep: impl Fn([u8; 3]) -> bool,
) -> usize {
    (y0..y1)
        .flat_map(|y| (x0..x1).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let c = p.pixel(x, y).unwrap();
            keep([c.red(), c.green(), c.blue()])
        })
        .count()
}

fn near(rgb: u32) -> impl Fn([u8; 3]) -> bool {
    let want = rgb.to_be_bytes();
    move |c: [u8; 3]| (0..3).all(|i| c[i].abs_diff(want[i + 1]) <= 6)
}

fn dark(c: [u8; 3]) -> bool {
    c.iter().all(|&v| v < 110)
}

/// Contract: boundary.png is boundary.svg rendered: a PNG that decodes, at the
/// SVG's own size (800 × 500 px), white where nothing is drawn (the corners);
/// text is drawn, not missing: the title band above the plot area and the
/// legend hold dark text pixels, and so do the margins left of and under the
/// plot area (axis titles, tick labels); the legend's column of marks holds a
/// mark in each colour of the plot: the three outcome cells (safe, jumping, climbing), the line and
/// mode markers' blue, the non-monotone diamonds' violet and the crosses'
/// grey. An all-derailing sweep's censored marks (open triangles, white
/// inside) show as white pixels inside the plot area, which the non-monotone
/// sweep (nothing censored, cells cover the area) has none of. boundary.svg
/// carries the legend entries for outcomes, line and markers.
#[test]
fn plots_are_well_formed() {
    use resvg::tiny_skia::Pixmap;
    let white = |c: [u8; 3]| c == [255; 3];
    let dir = tmp("plots");
    let r = sweep(SyntheticKind::NonMonotone, 2, &dir);
    derail::sweep::write_results(&dir, &r).unwrap();
    let svg = std::fs::read_to_string(dir.join("boundary.svg")).unwrap();
    let png = std::fs::read(dir.join("boundary.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let p = Pixmap::decode_png(&png).unwrap();
    let l = layout(&svg);
    assert_eq!(l.size, (800, 500));
    assert_eq!((p.width(), p.height()), l.size);
    let (w, h) = l.size;
    for (x, y) in [(0, 0), (w - 1, 0), (0, h - 1), (w - 1, h - 1)] {
        let c = p.pixel(x, y).unwrap();
        assert_eq!([c.red(), c.green(), c.blue(), c.alpha()], [255; 4]);
    }
    let title_band = (0, 0, w, l.plot.1);
    assert!(count(&p, title_band, dark) > 150, "no title");
    assert!(count(&p, l.legend, dark) > 1000, "no legend text");
    assert!(count(&p, (0, 0, l.plot.0, h), dark) > 150, "no y-axis text");
    assert!(count(&p, (0, l.plot.3, w, h), dark) > 200, "no x-axis text");
    // The legend's marks stand in a column left of its text (34 px wide).
    let marks = (l.legend.0, l.legend.1, l.legend.0 + 34, l.legend.3);
    for (name, rgb, least) in [
        ("safe", 0xcfe8cf, 100),
        ("jumping", 0xf4b183, 100),
        ("climbing", 0xe06666, 100),
        ("line and markers", 0x1f4e9c, 100),
        ("non-monotone", 0x8e44ad, 20),
        ("no derailment", 0x555555, 5),
    ] {
        let n = count(&p, marks, near(rgb));
        assert!(n >= least, "legend mark of {name}: {n} px of #{rgb:06x}");
    }
    assert_eq!(count(&p, l.plot, white), 0);
    for name in [
        "safe",
        "derailed: jumping",
        "derailed: climbing",
        "critical speed",
        "non-monotone",
    ] {
        assert!(svg.contains(name), "{name}");
    }

    let all = tmp("plots-always");
    let r = sweep(SyntheticKind::Always, 2, &all);
    derail::sweep::write_results(&all, &r).unwrap();
    let p = Pixmap::decode_png(&std::fs::read(all.join("boundary.png")).unwrap()).unwrap();
    let l = layout(&std::fs::read_to_string(all.join("boundary.svg")).unwrap());
    let censored = count(&p, l.plot, white);
    assert!(censored >= 10 * 3, "censored marks: {censored} white px");
}

/// A runner that panics at one cell (a stand-in for a bug in the physics) and
/// answers like the monotone synthetic outcome everywhere else.
struct PanickingRunner(SyntheticRunner);

impl derail::sweep::CellRunner for PanickingRunner {
    fn run_cell(
        &self,
        angle_deg: f64,
        speed_kmh: f64,
        mcap: Option<&Path>,
    ) -> derail::Result<derail::sweep::CellOutcome> {
        if angle_deg == 20.0 && speed_kmh == 150.0 {
            panic!("synthetic bug");
        }
        self.0.run_cell(angle_deg, speed_kmh, mcap)
    }
}

/// Contract: a panic inside one run ends the sweep with an `Error::Run` that names
/// the cell (angle, speed) and the panic message — it does not tear down the
/// process — and the journal keeps the runs finished before it (resume material).
#[test]
fn a_panicking_run_is_a_named_run_error_and_the_journal_survives() {
    let dir = tmp("panic");
    let plan = Plan::from_manifest(&manifest(SyntheticKind::Monotone)).unwrap();
    let runner = PanickingRunner(SyntheticRunner::new(SyntheticKind::Monotone));
    let cache = Cache::new();
    let pb = ProgressBar::hidden();
    let journal = store::Journal::open(&dir).unwrap();
    let ctx = Context {
        runner: &runner,
        cache: &cache,
        journal: Some(&journal),
        progress: &pb,
        dir: &dir,
    };
    let err = execute(&plan, &ctx, 1).expect_err("the panic must fail the sweep");
    let msg = err.to_string();
    assert_eq!(err.exit_code(), 1, "{msg}");
    assert!(msg.contains("20°") && msg.contains("150 km/h"), "{msg}");
    assert!(msg.contains("synthetic bug"), "{msg}");
    drop(journal);
    let mut resumed = Cache::new();
    let n = store::load_journal(&dir, &mut resumed).unwrap();
    assert!(n > 0, "no finished run kept in the journal");
}

/// Contract (`derail compare`): two sweeps of the same synthetic function compare
/// equal (no differing cell, no spread); a monotone and a non-monotone sweep
/// differ in exactly the cells run in both where the closed-form verdicts
/// differ, each angle's critical speeds are those of the sweeps' own
/// `boundary.csv`, and the spread is their range, the text naming the lowest
/// where they differ; each sweep's grid row per
/// angle marks exactly the closed-form derailing speeds; a sweep that derails at its
/// lowest speed reports its speeds as `at_or_below`. A directory without
/// `grid.csv` is an input error (exit 2) that names the file.
#[test]
fn compare_reports_the_cells_that_differ() {
    let root = tmp("compare");
    let (a, b, c, d) = (
        root.join("a"),
        root.join("b"),
        root.join("c"),
        root.join("d"),
    );
    for (dir, kind) in [
        (&a, "monotone"),
        (&b, "monotone"),
        (&c, "non-monotone"),
        (&d, "always"),
    ] {
        let o = derail(&[
            "sweep",
            "--synthetic",
            kind,
            "--angles",
            "0:45:15",
            "--out-dir",
            dir.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let json = |x: &Path, y: &Path| -> serde_json::Value {
        let o = derail(&[
            "compare",
            x.to_str().unwrap(),
            y.to_str().unwrap(),
            "--json",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let same = json(&a, &b);
    assert_eq!(same["differing_cells"].as_array().unwrap().len(), 0);
    assert!(same["common_cells"].as_u64().unwrap() > 4 * 21);
    for ang in same["angles"].as_array().unwrap() {
        let r = &ang["range_kmh"];
        assert_eq!(r[0], r[1], "{ang}");
    }

    let diff = json(&a, &c);
    let rows = |d: &Path| -> Vec<(f64, f64)> {
        let mut v = Vec::new();
        for f in ["grid.csv", "refine.csv"] {
            for r in store::read_rows(&d.join(f)).unwrap() {
                v.push((r.angle_deg, r.speed_kmh));
            }
        }
        v
    };
    let in_c = rows(&c);
    let mut expected: Vec<(f64, f64)> = rows(&a)
        .into_iter()
        .filter(|p| in_c.contains(p))
        .filter(|&(t, v)| {
            SyntheticKind::Monotone.derails(t, v) != SyntheticKind::NonMonotone.derails(t, v)
        })
        .collect();
    expected.sort_by(|x, y| x.partial_cmp(y).unwrap());
    expected.dedup();
    let got: Vec<(f64, f64)> = diff["differing_cells"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| {
            (
                d["angle_deg"].as_f64().unwrap(),
                d["speed_kmh"].as_f64().unwrap(),
            )
        })
        .collect();
    assert!(!expected.is_empty());
    assert_eq!(got, expected);
    let boundary = |d: &Path| -> Vec<f64> {
        std::fs::read_to_string(d.join("boundary.csv"))
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
            .collect()
    };
    let (ba, bc) = (boundary(&a), boundary(&c));
    for (i, ang) in diff["angles"].as_array().unwrap().iter().enumerate() {
        let v = |k: usize| ang["critical"][k]["critical_speed_kmh"].as_f64().unwrap();
        assert_eq!((v(0), v(1)), (ba[i], bc[i]));
        assert_eq!(ang["range_kmh"][0].as_f64().unwrap(), ba[i].min(bc[i]));
        assert_eq!(ang["range_kmh"][1].as_f64().unwrap(), ba[i].max(bc[i]));
    }

    // Each grid row, one character per grid speed, is the closed-form verdict.
    for ang in diff["angles"].as_array().unwrap() {
        let theta = ang["angle_deg"].as_f64().unwrap();
        let speeds: Vec<f64> = ang["grid_speeds_kmh"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert_eq!(speeds.len(), 21, "{ang}");
        for (k, kind) in [SyntheticKind::Monotone, SyntheticKind::NonMonotone]
            .into_iter()
            .enumerate()
        {
            let row = ang["grid_outcomes"][k].as_str().unwrap();
            let derails: Vec<bool> = row.chars().map(|c| c != '.').collect();
            let expected: Vec<bool> = speeds.iter().map(|&v| kind.derails(theta, v)).collect();
            assert_eq!(derails, expected, "{theta}° {kind:?}: {row}");
        }
    }

    // The text names, on each angle's line where the sweeps differ, the lowest
    // of their critical speeds (and says nothing of it where they agree).
    let o = derail(&["compare", a.to_str().unwrap(), c.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&o.stdout).to_string();
    for (i, ang) in diff["angles"].as_array().unwrap().iter().enumerate() {
        let line = text
            .lines()
            .find(|l| {
                l.trim_start()
                    .starts_with(&format!("{}°", ang["angle_deg"].as_f64().unwrap()))
            })
            .unwrap_or_else(|| panic!("no line for {ang} in {text}"));
        let lowest = format!("lowest {}", ba[i].min(bc[i]));
        assert_eq!(line.contains(&lowest), ba[i] != bc[i], "{line}");
    }

    // A sweep whose lowest speed derails already: its speeds are bounds.
    let always = json(&a, &d);
    for ang in always["angles"].as_array().unwrap() {
        assert_eq!(ang["critical"][0]["censored"], "exact", "{ang}");
        assert_eq!(ang["critical"][1]["censored"], "at_or_below", "{ang}");
    }

    let empty = root.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let o = derail(&["compare", a.to_str().unwrap(), empty.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("grid.csv"));
}
