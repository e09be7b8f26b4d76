//! `derail ensemble` end to end on the shipped scenario (one angle, two speeds,
//! 1 s runs): its members are exactly the sweeps they name, its tables count
//! their files, a finished directory is refused unless resumed or forced, a
//! resume reuses every run, and bad input is refused before anything is written.

#[path = "support/scratch.rs"]
mod scratch;
use scratch::Scratch;
use std::path::Path;
use std::process::{Command, Output};

const EXE: &str = env!("CARGO_BIN_EXE_derail");
const SCENARIO: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/scenarios/en15227-obstacle.toml"
);
/// One angle, two speeds either side of its critical speed (about 67 km/h), 1 s
/// runs, no refinement (the bracket is the grid step).
const GRID: [&str; 8] = [
    "--angles",
    "20:20:5",
    "--speeds",
    "60:80:20",
    "--refine-kmh",
    "20",
    "--set",
    "run.duration_s=1.0",
];
const VARY: &str = "obstacle.lateral_offset_m=0,0.005";

fn derail(args: &[&str]) -> Output {
    Command::new(EXE).args(args).output().unwrap()
}

fn ensemble(out: &Path, extra: &[&str]) -> Output {
    let mut a = vec![
        "ensemble",
        "--scenario",
        SCENARIO,
        "--vary",
        VARY,
        "--out-dir",
        out.to_str().unwrap(),
    ];
    a.extend_from_slice(&GRID);
    a.extend_from_slice(extra);
    derail(&a)
}

fn ok(o: &Output) {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Every file of a sweep directory but timing.csv (wall times), by name.
fn sweep_files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .filter(|e| e.path().is_file())
        .map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            (name, std::fs::read(e.path()).unwrap())
        })
        .filter(|(n, _)| n != "timing.csv")
        .collect();
    v.sort();
    v
}

/// Contract: member NN's directory holds byte for byte the files `derail sweep`
/// with the same grid and the member's `--set` writes (timing.csv aside); the
/// cells table's counts are the number of member grid rows that derail, by
/// mode, read from the members' grid.csv; the boundary table's lowest and
/// highest are the extremes of the members' boundary.csv. A second run into the
/// same directory is refused (exit 2) and changes nothing; `--resume` reuses
/// every run and rewrites the same tables; `--resume` with other `--vary`
/// values is refused.
#[test]
fn an_ensemble_is_its_members_sweeps_counted() {
    let root = Scratch::new("ensemble-e2e");
    let out = root.join("ens");
    ok(&ensemble(&out, &[]));
    let offsets = ["0", "0.005"];
    let mut grids = Vec::new();
    let mut boundaries = Vec::new();
    for (i, off) in offsets.iter().enumerate() {
        let member = out.join(format!("members/{:02}", i + 1));
        let plain = root.join(format!("plain-{i}"));
        let set = format!("obstacle.lateral_offset_m={off}");
        let mut a = vec![
            "sweep",
            "--scenario",
            SCENARIO,
            "--out-dir",
            plain.to_str().unwrap(),
        ];
        a.extend_from_slice(&GRID);
        a.extend_from_slice(&["--set", &set]);
        ok(&derail(&a));
        let (m, p) = (sweep_files(&member), sweep_files(&plain));
        let names: Vec<&str> = m.iter().map(|f| f.0.as_str()).collect();
        assert!(names.contains(&"grid.csv") && names.contains(&"boundary.csv"));
        for (x, y) in m.iter().zip(&p) {
            // sweep.json names the output's --set list, equal too.
            assert!(
                x == y,
                "member {} differs from the plain sweep in {}",
                i + 1,
                x.0
            );
        }
        assert_eq!(m.len(), p.len());
        grids.push(read(&member.join("grid.csv")));
        boundaries.push(read(&member.join("boundary.csv")));
    }
    // Count the members' grid rows by hand: columns angle, speed, derailed, mode.
    let cells = read(&out.join("ensemble-cells.csv"));
    let mut lines = cells.lines();
    assert_eq!(
        lines.next(),
        Some("angle_deg,speed_kmh,members,derailed,jumping,climbing,fraction_derailed")
    );
    let mut rows = 0;
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        let (mut d, mut j, mut c) = (0, 0, 0);
        for g in &grids {
            let r: Vec<&str> = g
                .lines()
                .map(|l| l.split(',').collect::<Vec<_>>())
                .find(|r| r[0] == f[0] && r[1] == f[1])
                .expect("cell in every member")
                .into_iter()
                .take(4)
                .collect();
            if r[2] == "true" {
                d += 1;
                if r[3] == "climbing" {
                    c += 1;
                } else {
                    j += 1;
                }
            }
        }
        assert_eq!(f[2], "2", "{line}");
        assert_eq!(
            (f[3], f[4], f[5]),
            (&*d.to_string(), &*j.to_string(), &*c.to_string())
        );
        assert_eq!(f[6].parse::<f64>().unwrap(), d as f64 / 2.0);
        rows += 1;
    }
    assert_eq!(rows, 2);
    let crit: Vec<Option<f64>> = boundaries
        .iter()
        .map(|b| {
            let f: Vec<&str> = b.lines().nth(1).unwrap().split(',').collect();
            (f[2] != "none_up_to").then(|| f[1].parse().unwrap())
        })
        .collect();
    let b = read(&out.join("ensemble-boundary.csv"));
    let f: Vec<&str> = b.lines().nth(1).unwrap().split(',').collect();
    let speeds: Vec<f64> = crit.iter().flatten().copied().collect();
    assert_eq!(f[2], speeds.len().to_string());
    let num = |s: &str| (!s.is_empty()).then(|| s.parse::<f64>().unwrap());
    assert_eq!(num(f[3]), speeds.iter().copied().reduce(f64::min));
    assert_eq!(num(f[6]), speeds.iter().copied().reduce(f64::max));

    // A finished ensemble is refused, and nothing in it changes.
    let before = read(&out.join("ensemble.json"));
    let o = ensemble(&out, &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("ensemble-plan.json"));
    assert_eq!(read(&out.join("ensemble.json")), before);
    // A resume runs nothing again: a value edited in a member's grid.csv (its
    // first row's max_dc) survives it, and the tables come out the same.
    let g1 = out.join("members/01/grid.csv");
    let mut rows1: Vec<String> = grids[0].lines().map(String::from).collect();
    let mut f1: Vec<&str> = rows1[1].split(',').collect();
    f1[4] = "1.5";
    rows1[1] = f1.join(",");
    let edited = rows1.join("\n") + "\n";
    std::fs::write(&g1, &edited).unwrap();
    ok(&ensemble(&out, &["--resume"]));
    assert_eq!(read(&g1), edited);
    assert_eq!(read(&out.join("members/02/grid.csv")), grids[1]);
    assert_eq!(read(&out.join("ensemble.json")), before);
    assert_eq!(read(&out.join("ensemble-cells.csv")), cells);
    let mut a = vec![
        "ensemble",
        "--scenario",
        SCENARIO,
        "--vary",
        "obstacle.lateral_offset_m=0,0.001",
        "--out-dir",
        out.to_str().unwrap(),
        "--resume",
    ];
    a.extend_from_slice(&GRID);
    let o = derail(&a);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("different ensemble"));
}

/// Contract: a bad value in any member (here the last), a single member, more
/// members than the limit, a key
/// varied twice, or a key both varied and `--set`, is an input error (exit 2)
/// naming the key, and the output directory is never created.
#[test]
fn bad_ensembles_are_refused_before_anything_is_written() {
    let root = Scratch::new("ensemble-bad");
    let out = root.join("never");
    let cases: [(&[&str], &str); 5] = [
        (&["--vary", "obstacle.mass_kg=15000,-5"], "obstacle.mass_kg"),
        (
            &["--vary", "obstacle.mass_kg=15000"],
            "at least two members",
        ),
        (
            &[
                "--vary",
                "obstacle.mass_kg=1:40:1",
                "--vary",
                "obstacle.friction=0:0.3:0.01",
            ],
            "1240 members",
        ),
        (
            &[
                "--vary",
                "obstacle.mass_kg=1,2",
                "--vary",
                "obstacle.mass_kg=3,4",
            ],
            "varied twice",
        ),
        (
            &[
                "--vary",
                "obstacle.mass_kg=1,2",
                "--set",
                "obstacle.mass_kg=3",
            ],
            "also varied",
        ),
    ];
    for (extra, needle) in cases {
        let mut a = vec![
            "ensemble",
            "--scenario",
            SCENARIO,
            "--out-dir",
            out.to_str().unwrap(),
        ];
        a.extend_from_slice(extra);
        let o = derail(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(needle), "{extra:?}: {err}");
        assert!(!out.exists(), "{extra:?} created the directory");
    }
}
