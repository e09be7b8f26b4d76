//! The case list: cases from mutations of the shipped files.

use super::*;

use std::path::Path;

pub(crate) fn read(root: &Path, rel: &str) -> String {
    std::fs::read_to_string(root.join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// Cases from mutations of the file `rel`, run as `cmd` (one of `cmds`, in turn).
pub(crate) fn file_cases<M: Into<Mutation>>(
    target: &str,
    rel: &str,
    muts: Vec<M>,
    cmds: &[Vec<String>],
    timeout: Duration,
) -> Vec<Case> {
    muts.into_iter()
        .enumerate()
        .map(|(k, m)| {
            let m: Mutation = m.into();
            let a = cmds[k % cmds.len()].clone();
            let mut names = vec![file_name(rel)];
            names.extend(m.also);
            Case {
                target: format!("{target} {rel}"),
                mutation: m.desc,
                files: vec![(rel.to_string(), m.bytes)],
                args: a,
                names,
                key: m.key,
                expect: m.expect,
                timeout,
            }
        })
        .collect()
}

pub(crate) fn all_cases(root: &Path, base: &Path) -> Vec<Case> {
    let mut cases = Vec::new();

    // Severity cases: `derail severity --case`, sometimes writing CSV or MCAP.
    for f in [
        "aliceville",
        "brainerd-braking-only",
        "brainerd",
        "casselton",
        "graettinger",
        "wagner",
    ] {
        let rel = format!("scenarios/severity/{f}.toml");
        let mut rng = Rng::for_target(&rel);
        let muts = toml_mutations(&read(root, &rel), 85, &mut rng);
        let cmds = [
            args(&["severity", "--case", &rel]),
            args(&["severity", "--case", &rel, "--out", "out/ride.csv"]),
            args(&[
                "severity",
                "--case",
                &rel,
                "--json",
                "--out",
                "out/ride.mcap",
            ]),
        ];
        cases.extend(file_cases("severity", &rel, muts, &cmds, TIMEOUT));
    }

    // The 1-D crash test: its scenario, and the nose file it reads.
    let crash = "scenarios/train-to-train.toml";
    let crash_cmds = [
        args(&["crash-test", "--scenario", crash]),
        args(&["crash-test", "--scenario", crash, "--json"]),
        args(&[
            "crash-test",
            "--scenario",
            crash,
            "--out",
            "out/crash.mcap",
            "--json-out",
            "out/crash.json",
        ]),
    ];
    {
        let mut rng = Rng::for_target(crash);
        let muts = toml_mutations(&read(root, crash), 230, &mut rng);
        cases.extend(file_cases("crash-test", crash, muts, &crash_cmds, TIMEOUT));
        let nose = "vehicles/hst-head-nose.toml";
        let mut rng = Rng::for_target(&format!("crash-test {nose}"));
        let muts = toml_mutations(&read(root, nose), 120, &mut rng);
        cases.extend(file_cases("crash-test", nose, muts, &crash_cmds, TIMEOUT));
    }

    // The 3-D collision run (loading settles the train: about 0.6 s a case).
    let obstacle = "scenarios/en15227-obstacle.toml";
    let run_cmds = [
        args(&[
            "run",
            "--scenario",
            obstacle,
            "--angle-deg",
            "10",
            "--speed-kmh",
            "120",
            "--duration-s",
            "0.004",
        ]),
        args(&[
            "run",
            "--scenario",
            obstacle,
            "--angle-deg",
            "10",
            "--speed-kmh",
            "120",
            "--duration-s",
            "0.004",
            "--json",
            "--out",
            "out/run.mcap",
        ]),
    ];
    {
        let mut rng = Rng::for_target(obstacle);
        let muts = toml_mutations(&read(root, obstacle), 40, &mut rng);
        cases.extend(file_cases("run", obstacle, muts, &run_cmds, TIMEOUT_SLOW));
        let nose = "vehicles/hst-head-nose.toml";
        let mut rng = Rng::for_target(&format!("run {nose}"));
        let muts = toml_mutations(&read(root, nose), 12, &mut rng);
        cases.extend(file_cases("run", nose, muts, &run_cmds, TIMEOUT_SLOW));
    }

    // Planar pile-ups (the variants of a shipped case with fewer mutations). The
    // 100-car pile-up may run 9 s with a mutation that removes on-track braking
    // (a long pile-up at short steps), hence the slow timeout there.
    for (f, n_mut) in [
        ("emu320-double", 70),
        ("tank-100", 70),
        ("tank-30-lumped", 70),
        ("tank-30", 70),
        ("emu320-yulchon", 20),
        ("emu260-6car", 20),
    ] {
        let rel = format!("scenarios/planar/{f}.toml");
        let mut rng = Rng::for_target(&rel);
        let muts = toml_mutations(&read(root, &rel), n_mut, &mut rng);
        let cmds = [
            args(&["planar", "--scenario", &rel]),
            args(&["planar", "--scenario", &rel, "--json"]),
            args(&[
                "planar",
                "--scenario",
                &rel,
                "--out",
                "out/planar.mcap",
                "--svg",
                "out/planar.svg",
            ]),
        ];
        let timeout = if f == "tank-100" {
            TIMEOUT_SLOW
        } else {
            TIMEOUT
        };
        cases.extend(file_cases("planar", &rel, muts, &cmds, timeout));
    }

    // Vehicles: equilibrium and modes; the consist through its car files.
    for f in ["hst-head", "hst-middle", "hst-tail", "manchester-1"] {
        let rel = format!("vehicles/{f}.toml");
        let mut rng = Rng::for_target(&rel);
        let muts = toml_mutations(&read(root, &rel), 75, &mut rng);
        let cmds = [
            args(&["equilibrium", "--vehicle", &rel]),
            args(&["modes", "--vehicle", &rel]),
            args(&["equilibrium", "--vehicle", &rel, "--json"]),
            args(&["modes", "--vehicle", &rel, "--json"]),
        ];
        cases.extend(file_cases("vehicle", &rel, muts, &cmds, TIMEOUT));
    }
    // The bogie template, through a car that names it.
    {
        let rel = "vehicles/running-gear/hst-bogie.toml";
        let car = "vehicles/hst-head.toml";
        let mut rng = Rng::for_target(rel);
        let muts = toml_mutations(&read(root, rel), 60, &mut rng);
        let cmds = [
            args(&["equilibrium", "--vehicle", car]),
            args(&["modes", "--vehicle", car, "--json"]),
        ];
        cases.extend(file_cases("vehicle", rel, muts, &cmds, TIMEOUT));
    }
    {
        let rel = "vehicles/hst-3car.toml";
        let mut rng = Rng::for_target(rel);
        let muts = toml_mutations(&read(root, rel), 40, &mut rng);
        let cmds = [
            args(&["equilibrium", "--vehicle", rel]),
            args(&["modes", "--vehicle", rel, "--json"]),
        ];
        cases.extend(file_cases("vehicle", rel, muts, &cmds, TIMEOUT));
    }

    // Profiles, through `derail contact`.
    let wheel = "profiles/s1002.txt";
    let rail = "profiles/60e1.txt";
    let contact = [
        "contact",
        "--wheel",
        wheel,
        "--rail",
        rail,
        "--lateral-mm",
        "3",
        "--load-n",
        "10000",
    ];
    {
        let contact_cmds = [
            args(&contact),
            [args(&contact), args(&["--json"])].concat(),
            [args(&contact), args(&["--speed-kmh", "80"])].concat(),
        ];
        for (rel, other) in [(wheel, rail), (rail, wheel)] {
            let mut rng = Rng::for_target(rel);
            let muts = profile_mutations(&read(root, rel), &read(root, other), 120, &mut rng);
            cases.extend(file_cases("contact", rel, muts, &contact_cmds, TIMEOUT));
        }
        // Wrong files where a profile belongs.
        for (flag, value, what, expect) in [
            (
                "--rail",
                wheel,
                "the wheel profile as the rail",
                Expect::Reject,
            ),
            (
                "--wheel",
                rail,
                "the rail profile as the wheel",
                Expect::Reject,
            ),
            (
                "--wheel",
                "vehicles/manchester-1.toml",
                "a TOML file",
                Expect::Input,
            ),
            (
                "--rail",
                "profiles/missing.txt",
                "a missing file",
                Expect::Input,
            ),
            ("--wheel", "profiles", "a directory", Expect::Input),
            ("--rail", "profiles/README.md", "the README", Expect::Input),
        ] {
            let mut a = args(&contact);
            let p = a.iter().position(|x| x == flag).unwrap();
            a[p + 1] = value.to_string();
            cases.push(Case {
                target: s("contact profiles"),
                mutation: format!("{flag} {value} ({what})"),
                files: vec![],
                args: a,
                names: vec![file_name(value)],
                key: None,
                expect,
                timeout: TIMEOUT,
            });
        }
        for flag in [
            "--lateral-mm",
            "--yaw-mrad",
            "--load-n",
            "--radius-mm",
            "--mu",
            "--speed-kmh",
            "--traction-n",
        ] {
            cases.extend(cli_cases("contact", &contact, flag, CLI_NUMBERS, TIMEOUT));
        }
        cases.extend(cli_cases(
            "contact",
            &contact,
            "--creep-law",
            &[
                ("", Expect::Input),
                ("garbage", Expect::Input),
                ("polach", Expect::Any),
                ("fastsim", Expect::Any),
                ("coulomb", Expect::Any),
                ("POLACH", Expect::Any),
            ],
            TIMEOUT,
        ));
        let no_lateral: Vec<&str> = contact
            .iter()
            .copied()
            .filter(|&x| x != "--lateral-mm" && x != "3")
            .collect();
        let mut sweep_ranges: Vec<(&str, Expect)> = CLI_RANGES.to_vec();
        // Lateral sweeps in mm: keep them short (1e-300 steps are refused, or crawl).
        sweep_ranges.retain(|(v, _)| *v != "0:45:5:5");
        cases.extend(cli_cases(
            "contact",
            &no_lateral,
            "--sweep-lateral",
            &sweep_ranges,
            TIMEOUT,
        ));
    }

    // The severity data set: severity-tg, severity-fit, rsm.
    let data = "scenarios/severity/synthetic-manifest.csv";
    {
        let text = read(root, data);
        let is_numeric = |c: &str| c != "id" && c != "train_type";
        let mut rng = Rng::for_target(&format!("severity-tg {data}"));
        let muts = csv_mutations(&text, &is_numeric, 90, &mut rng);
        let cmds = [
            args(&["severity-tg", "--data", data, "--out", "out/tg"]),
            args(&["severity-tg", "--data", data, "--json", "--out", "out/tg"]),
            args(&[
                "severity-tg",
                "--data",
                data,
                "--train-type",
                "manifest",
                "--out",
                "out/tg",
            ]),
        ];
        cases.extend(file_cases("severity-tg", data, muts, &cmds, TIMEOUT));
        let mut rng = Rng::for_target(&format!("severity-fit {data}"));
        let muts = csv_mutations(&text, &is_numeric, 10, &mut rng);
        let cmds = [args(&[
            "severity-fit",
            "--data",
            data,
            "--train-type",
            "manifest",
            "--iterations",
            "30",
            "--out",
            "out/fit",
        ])];
        cases.extend(file_cases("severity-fit", data, muts, &cmds, TIMEOUT_SLOW));
        let used = [
            "speed_mph",
            "cars_in_train",
            "car_weight_kip",
            "cars_derailed",
        ];
        let rsm_numeric = |c: &str| used.contains(&c);
        let mut rng = Rng::for_target(&format!("rsm {data}"));
        let muts = csv_mutations(&text, &rsm_numeric, 50, &mut rng);
        let rsm = [
            "rsm",
            "--data",
            data,
            "--inputs",
            "speed_mph,cars_in_train,car_weight_kip",
            "--output",
            "cars_derailed",
            "--order",
            "2",
        ];
        let cmds = [
            args(&rsm),
            [args(&rsm), args(&["--stepwise", "0.05", "--json"])].concat(),
        ];
        cases.extend(file_cases("rsm", data, muts, &cmds, TIMEOUT));
        for (flag, values) in [
            (
                "--order",
                &[
                    ("0", Expect::Input),
                    ("1", Expect::Any),
                    ("6", Expect::Any),
                    ("7", Expect::Input),
                    ("-1", Expect::Input),
                    ("nan", Expect::Input),
                    ("", Expect::Input),
                    ("2.5", Expect::Input),
                ][..],
            ),
            (
                "--stepwise",
                &[
                    ("0", Expect::Any),
                    ("1", Expect::Any),
                    ("-1", Expect::Reject),
                    ("nan", Expect::Reject),
                    ("inf", Expect::Reject),
                    ("1e-300", Expect::Any),
                    ("2", Expect::Reject),
                    ("", Expect::Input),
                ][..],
            ),
            (
                "--holdout",
                &[
                    ("0", Expect::Any),
                    ("0.9", Expect::Any),
                    ("0.95", Expect::Input),
                    ("1", Expect::Input),
                    ("-0.1", Expect::Input),
                    ("nan", Expect::Input),
                    ("1e-300", Expect::Any),
                    ("", Expect::Input),
                ][..],
            ),
            (
                "--inputs",
                &[
                    ("", Expect::Input),
                    ("speed_mph,speed_mph", Expect::Reject),
                    ("nonexistent", Expect::Input),
                    ("cars_derailed", Expect::Reject),
                    ("id", Expect::Input),
                    ("speed_mph,", Expect::Input),
                ][..],
            ),
            (
                "--output",
                &[
                    ("", Expect::Input),
                    ("nonexistent", Expect::Input),
                    ("speed_mph", Expect::Reject),
                    ("train_type", Expect::Input),
                ][..],
            ),
        ] {
            let mut cs = cli_cases("rsm", &rsm, flag, values, TIMEOUT);
            if flag == "--inputs" || flag == "--output" {
                // A column error names the data file and the column.
                for c in &mut cs {
                    let p = c.args.iter().position(|x| x == flag).unwrap();
                    let v = c.args[p + 1].clone();
                    c.names
                        .extend(v.split(',').filter(|x| !x.is_empty()).map(s));
                }
            }
            cases.extend(cs);
        }
        let fit = [
            "severity-fit",
            "--data",
            data,
            "--train-type",
            "manifest",
            "--iterations",
            "30",
            "--out",
            "out/fit",
        ];
        cases.extend(cli_cases(
            "severity-fit",
            &fit,
            "--iterations",
            &[
                ("0", Expect::Any),
                ("1", Expect::Any),
                ("-1", Expect::Input),
                ("garbage", Expect::Input),
                ("1e3", Expect::Input),
            ],
            TIMEOUT_SLOW,
        ));
        cases.extend(cli_cases(
            "severity-fit",
            &fit,
            "--seed",
            &[
                ("0", Expect::Any),
                ("18446744073709551615", Expect::Any),
                ("-1", Expect::Input),
            ],
            TIMEOUT_SLOW,
        ));
        cases.extend(cli_cases(
            "severity-fit",
            &fit,
            "--time-step-s",
            &[
                ("0", Expect::Reject),
                ("-1", Expect::Reject),
                ("nan", Expect::Reject),
                ("inf", Expect::Reject),
                ("1e-300", Expect::Reject),
                ("1e308", Expect::Any),
                ("10", Expect::Any),
            ],
            TIMEOUT_SLOW,
        ));
        cases.extend(cli_cases(
            "severity-tg",
            &["severity-tg", "--data", data, "--out", "out/tg"],
            "--train-type",
            &[
                ("", Expect::Input),
                ("garbage", Expect::Input),
                ("empty-unit", Expect::Any),
            ],
            TIMEOUT,
        ));
    }

    // MCAP logs made by the binary (in the base directory at set-up), through replay.
    for (mcap, n) in [("logs/severity.mcap", 45), ("logs/run.mcap", 35)] {
        let bytes = std::fs::read(base.join(mcap)).unwrap();
        let mut rng = Rng::for_target(mcap);
        let muts = mcap_mutations(&bytes, n, &mut rng);
        let cmds = [
            args(&["replay", mcap]),
            args(&["replay", mcap, "--json"]),
            args(&["replay", mcap, "--recover", "out/recovered.mcap"]),
            args(&["replay", mcap, "--csv", "out/csv"]),
        ];
        let mut cs = file_cases("replay", mcap, muts, &cmds, TIMEOUT);
        for c in &mut cs {
            if c.args.iter().any(|a| a == "--recover") {
                // Recovery salvages what it can, then inspects (and names) the salvaged file.
                c.names.push(s("recovered.mcap"));
                c.expect = Expect::Any;
            }
        }
        cases.extend(cs);
    }

    // A design of experiments (made at set-up) for `crash-test --doe`.
    {
        let design = "logs/design.csv";
        let text = std::fs::read_to_string(base.join(design)).unwrap();
        let mut rng = Rng::for_target(design);
        let muts = csv_mutations(&text, &|_| true, 25, &mut rng);
        let cmds = [args(&[
            "crash-test",
            "--scenario",
            crash,
            "--doe",
            design,
            "--doe-out",
            "out/doe.csv",
        ])];
        cases.extend(file_cases("crash-test --doe", design, muts, &cmds, TIMEOUT));
    }

    option_cases(root, crash, &run_cmds, &mut cases);

    if let Ok(f) = std::env::var("FUZZ_FILTER") {
        cases.retain(|c| c.target.contains(&f) || c.mutation.contains(&f));
    }
    cases
}
