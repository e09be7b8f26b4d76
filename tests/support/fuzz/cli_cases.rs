//! Command-line values, and the cases mutating the commands' options.

use super::*;

use std::path::Path;

pub(crate) const CLI_NUMBERS: &[(&str, Expect)] = &[
    ("0", Expect::Any),
    ("-1", Expect::Any),
    ("nan", Expect::Reject),
    ("inf", Expect::Reject),
    ("-inf", Expect::Reject),
    ("1e308", Expect::Any),
    ("1e-300", Expect::Any),
    ("", Expect::Input),
    ("garbage", Expect::Input),
    ("-0", Expect::Any),
    ("1e309", Expect::Reject),
    ("0x10", Expect::Input),
    ("1_000", Expect::Input),
    (" 5", Expect::Input),
];

/// Values of a FROM:TO:STEP option: (text, expectation).
pub(crate) const CLI_RANGES: &[(&str, Expect)] = &[
    ("100:100:5", Expect::Any),
    ("0:45:1e-300", Expect::Reject),
    ("45:0:5", Expect::Any),
    ("0:45:0", Expect::Reject),
    ("0:45:-5", Expect::Any),
    ("nan:45:5", Expect::Reject),
    ("0:nan:5", Expect::Reject),
    ("0:45:nan", Expect::Reject),
    ("0:inf:5", Expect::Reject),
    ("0:45", Expect::Input),
    ("0:45:5:5", Expect::Input),
    ("", Expect::Input),
    ("a:b:c", Expect::Input),
    ("0:1e308:1", Expect::Reject),
    ("-1e308:1e308:1e300", Expect::Any),
    ("5:5:5", Expect::Any),
    ("1e-300:2e-300:1e-300", Expect::Any),
    ("0:45:45", Expect::Any),
    ("0:45:100", Expect::Any),
    ("0::5", Expect::Input),
];

/// Cases mutating one option of `base` (which holds `flag VALUE` or not).
pub(crate) fn cli_cases(
    target: &str,
    base: &[&str],
    flag: &str,
    values: &[(&str, Expect)],
    timeout: Duration,
) -> Vec<Case> {
    values
        .iter()
        .map(|&(v, expect)| {
            let mut a = args(base);
            match a.iter().position(|x| x == flag) {
                Some(p) => a[p + 1] = v.to_string(),
                None => {
                    a.push(flag.to_string());
                    a.push(v.to_string());
                }
            }
            Case {
                target: target.to_string(),
                mutation: format!("{flag} {v:?}"),
                files: vec![],
                args: a,
                names: vec![flag.to_string()],
                key: None,
                expect,
                timeout,
            }
        })
        .collect()
}

/// Cases of the commands' options (after the file cases of [`all_cases`]).
pub(crate) fn option_cases(
    root: &Path,
    crash: &str,
    run_cmds: &[Vec<String>],
    cases: &mut Vec<Case>,
) {
    {
        let sweep = [
            "sweep",
            "--synthetic",
            "monotone",
            "--out",
            "out/sweep",
            "--angles",
            "0:20:5",
            "--speeds",
            "50:200:10",
            "--threads",
            "1",
        ];
        cases.extend(cli_cases("sweep", &sweep, "--angles", CLI_RANGES, TIMEOUT));
        cases.extend(cli_cases("sweep", &sweep, "--speeds", CLI_RANGES, TIMEOUT));
        cases.extend(cli_cases(
            "sweep",
            &sweep,
            "--refine-kmh",
            CLI_NUMBERS,
            TIMEOUT,
        ));
        cases.extend(cli_cases(
            "sweep",
            &sweep,
            "--start-kmh",
            CLI_NUMBERS,
            TIMEOUT,
        ));
        cases.extend(cli_cases(
            "sweep",
            &sweep,
            "--threads",
            &[
                ("0", Expect::Input),
                ("2", Expect::Any),
                ("64", Expect::Any),
                ("-1", Expect::Input),
                ("", Expect::Input),
                ("garbage", Expect::Input),
                ("1e3", Expect::Input),
                ("18446744073709551616", Expect::Input),
            ],
            TIMEOUT,
        ));
        cases.extend(cli_cases(
            "sweep",
            &sweep,
            "--shard",
            &[
                ("0/2", Expect::Any),
                ("1/2", Expect::Any),
                ("2/2", Expect::Input),
                ("0/0", Expect::Input),
                ("1/0", Expect::Input),
                ("a/b", Expect::Input),
                ("0:2", Expect::Input),
                ("-1/2", Expect::Input),
                ("0/1", Expect::Any),
                ("0/100", Expect::Any),
                ("", Expect::Input),
            ],
            TIMEOUT,
        ));
        cases.extend(cli_cases(
            "sweep",
            &sweep,
            "--mcap",
            &[
                ("none", Expect::Any),
                ("boundary", Expect::Any),
                ("all", Expect::Any),
                ("garbage", Expect::Input),
                ("", Expect::Input),
            ],
            TIMEOUT,
        ));
        cases.extend(cli_cases(
            "sweep",
            &sweep,
            "--synthetic",
            &[
                ("never", Expect::Any),
                ("always", Expect::Any),
                ("non-monotone", Expect::Any),
                ("garbage", Expect::Input),
                ("", Expect::Input),
            ],
            TIMEOUT,
        ));
        for (extra, files, what, expect) in [
            (
                vec!["--resume"],
                vec![],
                "--resume in an empty directory",
                Expect::Any,
            ),
            (
                vec!["--force"],
                vec![],
                "--force in an empty directory",
                Expect::Any,
            ),
            (
                vec!["--out", "out/file"],
                vec![("out/file", &b"not a directory\n"[..])],
                "--out names a regular file",
                Expect::Reject,
            ),
            (
                vec!["--resume"],
                vec![("out/sweep/sweep.json", &b"{ truncated"[..])],
                "--resume over a corrupt sweep.json",
                Expect::Input,
            ),
            (
                vec!["--resume"],
                vec![("out/sweep/sweep.json", &b""[..])],
                "--resume over an empty sweep.json",
                Expect::Input,
            ),
        ] {
            let mut a = args(&sweep);
            if extra[0] == "--out" {
                a[4] = extra[1].to_string();
            } else {
                a.extend(args(&extra));
            }
            cases.push(Case {
                target: s("sweep"),
                mutation: s(what),
                files: files
                    .iter()
                    .map(|(p, b)| (p.to_string(), b.to_vec()))
                    .collect(),
                args: a,
                names: vec![],
                key: None,
                expect,
                timeout: TIMEOUT,
            });
        }
        for (a, what, expect) in [
            (
                args(&[
                    "sweep",
                    "--scenario",
                    "scenarios/missing.toml",
                    "--out",
                    "out/sw",
                ]),
                "--scenario names a missing file",
                Expect::Input,
            ),
            (
                args(&[
                    "sweep",
                    "--scenario",
                    "scenarios/planar/tank-30.toml",
                    "--out",
                    "out/sw",
                ]),
                "--scenario names a planar scenario",
                Expect::Input,
            ),
            (
                args(&[
                    "merge",
                    "--out",
                    "out/merged",
                    "out/missing-a",
                    "out/missing-b",
                ]),
                "merge of missing directories",
                Expect::Input,
            ),
        ] {
            cases.push(Case {
                target: s("sweep"),
                mutation: s(what),
                files: vec![],
                args: a,
                names: vec![],
                key: None,
                expect,
                timeout: TIMEOUT_SLOW,
            });
        }
    }

    // doe.
    {
        let doe = [
            "doe",
            "--vars",
            "n=1:8,m=30:60",
            "--levels",
            "10",
            "--out",
            "out/design.csv",
        ];
        cases.extend(cli_cases(
            "doe",
            &doe,
            "--vars",
            &[
                ("", Expect::Input),
                ("n=1:8", Expect::Any),
                ("n=8:1", Expect::Any),
                ("n=1:1", Expect::Any),
                ("n=nan:1", Expect::Input),
                ("n=1:inf", Expect::Input),
                ("n=1:8,n=1:8", Expect::Input),
                ("=1:8", Expect::Input),
                ("n=1", Expect::Input),
                ("n=1:8,", Expect::Input),
                ("n=-1e308:1e308", Expect::Any),
                ("n=1:8:2", Expect::Input),
                ("n 1:8", Expect::Input),
                ("n=a:b", Expect::Input),
            ],
            TIMEOUT,
        ));
        cases.extend(cli_cases(
            "doe",
            &doe,
            "--levels",
            &[
                ("0", Expect::Input),
                ("1", Expect::Any),
                ("2", Expect::Any),
                ("-1", Expect::Input),
                ("nan", Expect::Input),
                ("", Expect::Input),
                ("garbage", Expect::Input),
                ("100000", Expect::Any),
                ("1e3", Expect::Input),
            ],
            TIMEOUT,
        ));
        cases.extend(cli_cases(
            "doe",
            &doe,
            "--method",
            &[
                ("", Expect::Input),
                ("random", Expect::Input),
                ("HAMMERSLEY", Expect::Any),
            ],
            TIMEOUT,
        ));
        cases.extend(cli_cases(
            "doe",
            &doe,
            "--out",
            &[
                ("out/missing-dir/design.csv", Expect::Any),
                ("out", Expect::Reject),
                ("", Expect::Input),
            ],
            TIMEOUT,
        ));
    }

    // modes and equilibrium.
    {
        let rel = "vehicles/manchester-1.toml";
        // An infinite --max-hz lists every mode: accepted.
        let max_hz: Vec<(&str, Expect)> = CLI_NUMBERS
            .iter()
            .map(|&(v, e)| match v {
                "inf" | "1e309" => (v, Expect::Any),
                _ => (v, e),
            })
            .collect();
        cases.extend(cli_cases(
            "modes",
            &["modes", "--vehicle", rel],
            "--max-hz",
            &max_hz,
            TIMEOUT,
        ));
        for (value, what) in [
            ("scenarios/train-to-train.toml", "a scenario file"),
            ("vehicles/hst-head-nose.toml", "a nose file"),
            ("profiles/s1002.txt", "a profile"),
            ("vehicles/missing.toml", "a missing file"),
            ("vehicles", "a directory"),
        ] {
            for cmd in ["equilibrium", "modes"] {
                cases.push(Case {
                    target: format!("{cmd} --vehicle"),
                    mutation: format!("--vehicle {value} ({what})"),
                    files: vec![],
                    args: args(&[cmd, "--vehicle", value]),
                    names: vec![file_name(value)],
                    key: None,
                    expect: Expect::Input,
                    timeout: TIMEOUT,
                });
            }
        }
    }

    // critical-speed (about 0.7 s a case).
    {
        let cs = [
            "critical-speed",
            "--vehicle",
            "vehicles/manchester-1.toml",
            "--duration-s",
            "1",
            "--min-kmh",
            "100",
            "--max-kmh",
            "101",
            "--tol-kmh",
            "3",
        ];
        let vals: &[(&str, Expect)] = &[
            ("0", Expect::Any),
            ("-1", Expect::Any),
            ("nan", Expect::Reject),
            ("inf", Expect::Reject),
            ("1e-300", Expect::Any),
        ];
        for flag in [
            "--kick-m-s",
            "--duration-s",
            "--min-kmh",
            "--max-kmh",
            "--tol-kmh",
            "--decay-ratio",
        ] {
            cases.extend(cli_cases("critical-speed", &cs, flag, vals, TIMEOUT_SLOW));
        }
        cases.extend(cli_cases(
            "critical-speed",
            &cs,
            "--duration-s",
            &[("1e308", Expect::Any)],
            TIMEOUT_SLOW,
        ));
    }

    // run: the collision's options.
    {
        let run = &run_cmds[0];
        let run: Vec<&str> = run.iter().map(|x| x.as_str()).collect();
        let vals: &[(&str, Expect)] = &[
            ("0", Expect::Any),
            ("-1", Expect::Any),
            ("nan", Expect::Reject),
            ("inf", Expect::Reject),
            ("1e308", Expect::Any),
            ("1e-300", Expect::Any),
            ("garbage", Expect::Input),
        ];
        for flag in ["--angle-deg", "--speed-kmh"] {
            cases.extend(cli_cases("run", &run, flag, vals, TIMEOUT_SLOW));
        }
        cases.extend(cli_cases(
            "run",
            &run,
            "--duration-s",
            &[
                ("0", Expect::Any),
                ("-1", Expect::Reject),
                ("nan", Expect::Reject),
                ("inf", Expect::Reject),
                ("1e-300", Expect::Any),
                ("1e308", Expect::Any),
            ],
            TIMEOUT_SLOW,
        ));
    }

    // crash-test --set and --vary.
    {
        let text = read(root, crash);
        let doc = parse_toml_doc(&text);
        let keys: Vec<String> = doc
            .entries
            .iter()
            .filter(|e| e.kind == ValKind::Number && !e.table.starts_with("cosim"))
            .map(|e| dotted(&e.table, &e.key))
            .collect();
        let mut rng = Rng::for_target("crash-test --set");
        let vals: &[(&str, Expect)] = &[
            ("0", Expect::Any),
            ("-1", Expect::Any),
            ("nan", Expect::Reject),
            ("inf", Expect::Reject),
            ("1e308", Expect::Any),
            ("1e-30", Expect::Any),
            ("\"text\"", Expect::Input),
            ("[1, 2]", Expect::Input),
        ];
        for _ in 0..70 {
            let k = rng.pick(&keys);
            let (v, expect) = *rng.pick(vals);
            cases.push(Case {
                target: s("crash-test --set"),
                mutation: format!("--set {k}={v}"),
                files: vec![],
                args: args(&[
                    "crash-test",
                    "--scenario",
                    crash,
                    "--set",
                    &format!("{k}={v}"),
                ]),
                names: vec![k.clone()],
                key: None,
                expect,
                timeout: TIMEOUT,
            });
        }
        for (set, expect) in [
            ("nonexistent.key=1", Expect::Input),
            ("trains.car_masses_t.9=1", Expect::Input),
            ("trains..car_length_m=1", Expect::Input),
            ("=1", Expect::Input),
            ("trains.car_length_m", Expect::Input),
            ("trains.car_length_m=", Expect::Input),
        ] {
            cases.push(Case {
                target: s("crash-test --set"),
                mutation: format!("--set {set}"),
                files: vec![],
                args: args(&["crash-test", "--scenario", crash, "--set", set]),
                names: vec![s("--set")],
                key: None,
                expect,
                timeout: TIMEOUT,
            });
        }
        let vary_ranges: Vec<(&str, Expect)> = CLI_RANGES
            .iter()
            .copied()
            .filter(|(v, _)| {
                ![
                    "0:45:45",
                    "0:45:100",
                    "5:5:5",
                    "0:45:-5",
                    "45:0:5",
                    "-1e308:1e308:1e300",
                    "0:nan:5",
                ]
                .contains(v)
            })
            .collect();
        for name in ["formation", "car-mass-t", "impact-kmh"] {
            for &(v, expect) in &vary_ranges {
                cases.push(Case {
                    target: s("crash-test --vary"),
                    mutation: format!("--vary {name}={v}"),
                    files: vec![],
                    args: args(&[
                        "crash-test",
                        "--scenario",
                        crash,
                        "--vary",
                        &format!("{name}={v}"),
                        "--vary-out",
                        "out/vary",
                    ]),
                    names: vec![s("--vary")],
                    key: None,
                    expect,
                    timeout: TIMEOUT,
                });
            }
        }
        for (spec, expect) in [
            ("unknown=1:2:1", Expect::Input),
            ("impact-kmh", Expect::Input),
            ("formation=2:3:1", Expect::Any),
            ("formation=0:1:1", Expect::Reject),
            ("formation=1.5:2.5:1", Expect::Any),
            ("car-mass-t=-10:0:5", Expect::Reject),
        ] {
            cases.push(Case {
                target: s("crash-test --vary"),
                mutation: format!("--vary {spec}"),
                files: vec![],
                args: args(&[
                    "crash-test",
                    "--scenario",
                    crash,
                    "--vary",
                    spec,
                    "--vary-out",
                    "out/vary",
                ]),
                names: vec![s("--vary")],
                key: None,
                expect,
                timeout: TIMEOUT,
            });
        }
    }

    // planar --set and --vary.
    {
        let rel = "scenarios/planar/tank-30.toml";
        let text = read(root, rel);
        let doc = parse_toml_doc(&text);
        let keys: Vec<String> = doc
            .entries
            .iter()
            .filter(|e| e.kind == ValKind::Number)
            .map(|e| dotted(&e.table, &e.key))
            .collect();
        let mut rng = Rng::for_target("planar --set");
        let vals: &[(&str, Expect)] = &[
            ("0", Expect::Any),
            ("-1", Expect::Any),
            ("nan", Expect::Reject),
            ("inf", Expect::Reject),
            ("1e308", Expect::Any),
            ("1e-30", Expect::Any),
            ("\"text\"", Expect::Input),
            ("[1, 2]", Expect::Input),
        ];
        for _ in 0..50 {
            let k = rng.pick(&keys);
            let (v, expect) = *rng.pick(vals);
            cases.push(Case {
                target: s("planar --set"),
                mutation: format!("--set {k}={v}"),
                files: vec![],
                args: args(&["planar", "--scenario", rel, "--set", &format!("{k}={v}")]),
                names: vec![k.clone()],
                key: None,
                expect,
                timeout: TIMEOUT,
            });
        }
        let vary_ranges: Vec<(&str, Expect)> = CLI_RANGES
            .iter()
            .copied()
            .filter(|(v, _)| {
                ![
                    "0:45:45",
                    "0:45:100",
                    "5:5:5",
                    "0:45:-5",
                    "45:0:5",
                    "-1e308:1e308:1e300",
                    "0:nan:5",
                    "0:45:5:5",
                    "0::5",
                ]
                .contains(v)
            })
            .collect();
        for key in ["coupler.dead_band_ft", "initial.speed_mph"] {
            for &(v, expect) in &vary_ranges {
                cases.push(Case {
                    target: s("planar --vary"),
                    mutation: format!("--vary {key}={v}"),
                    files: vec![],
                    args: args(&[
                        "planar",
                        "--scenario",
                        rel,
                        "--vary",
                        &format!("{key}={v}"),
                        "--vary-out",
                        "out/vary",
                    ]),
                    names: vec![s("--vary")],
                    key: None,
                    expect,
                    timeout: TIMEOUT,
                });
            }
        }
    }
}
