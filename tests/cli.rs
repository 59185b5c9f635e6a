//! The `griplimit` binary: drive prints lap times and writes telemetry; track tools write files that
//! load; bad files fail clearly.

use std::path::Path;
use std::process::Command;

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_griplimit"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

#[test]
fn drive_oval_prints_the_lap_and_writes_telemetry() {
    let dir = std::env::temp_dir().join(format!("griplimit-cli-{}", std::process::id()));
    // a name with a dot before the extension is kept as given (the summary beside it)
    let csv = dir.join("oval.0.8.csv");
    let out = bin()
        .args([
            "drive",
            "--track",
            "tracks/oval.toml",
            "--car",
            "configs/cars/155-dtm.toml",
            "--driver",
            "baseline",
            "--laps",
            "1",
            "--telemetry",
        ])
        .arg(&csv)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("lap 1 time") && stdout.contains("clean"), "{stdout}");
    // stderr is not a terminal here: progress comes as plain lines, the first at the start and the
    // last at the end
    let stderr = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> =
        stderr.lines().filter(|l| l.starts_with("drive: ") && l.contains(" m (")).collect();
    assert!(
        lines.len() >= 2 && lines[0].contains("(0 %)") && lines.last().unwrap().ends_with(" done"),
        "{stderr}"
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    // the telemetry file format (docs/environment.md, "Telemetry")
    let want = "time_s,lap,s_m,distance_m,track_pos,lateral_m,heading_error_rad,speed_mps,vx_mps,vy_mps,wheel_fl_radps,wheel_fr_radps,wheel_rl_radps,wheel_rr_radps,ax_mps2,ay_mps2,steer,steer_rad,throttle,brake,gear,rpm,damage,x_m,y_m,z_m,yaw_rad,load_fl_n,load_fr_n,load_rl_n,load_rr_n,throttle_brake,pitch_rad,roll_rad,action_0,action_1,reward";
    assert_eq!(header, want.split(',').collect::<Vec<_>>());
    for col in [
        "time_s",
        "s_m",
        "distance_m",
        "track_pos",
        "heading_error_rad",
        "speed_mps",
        "wheel_fl_radps",
        "wheel_rr_radps",
        "ax_mps2",
        "ay_mps2",
        "steer",
        "throttle",
        "brake",
        "gear",
        "rpm",
        "damage",
        "x_m",
        "y_m",
        "z_m",
    ] {
        assert!(header.contains(&col), "missing {col}");
    }
    let rows: Vec<Vec<f64>> =
        lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert!(rows.len() > 300, "{} rows", rows.len());
    assert!(rows.iter().all(|r| r.len() == header.len()));
    // time advances by the control period
    assert!((rows[1][0] - rows[0][0] - 0.05).abs() < 1e-9);
    assert!(!dir.join("oval.0.8.csv.tmp").exists(), "the temporary file is renamed away");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("oval.0.8.json")).unwrap()).unwrap();
    assert_eq!(summary["end"], "laps_done");
    assert!(summary["lap_times_s"][0].as_f64().unwrap() > 15.0);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn drive_with_a_bad_track_file_fails_with_its_name() {
    let dir = std::env::temp_dir().join(format!("griplimit-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tracks/oval.toml"))
        .unwrap()
        .replace("radius_start_m = 60.0", "radius_start_m = -60.0");
    std::fs::write(&bad, text).unwrap();
    let out = bin().args(["drive", "--track"]).arg(&bad).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.toml") && err.contains("turn1") && err.contains("radius_start_m"),
        "{err}"
    );
    let out = bin()
        .args(["drive", "--track", "tracks/oval.toml", "--car", "configs/cars/missing.toml"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing.toml"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn track_info_reports_length_and_corners() {
    let out = bin().args(["track", "--track", "tracks/brondehach.toml"]).output().unwrap();
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success());
    assert!(
        s.contains("3919.3") && s.contains("clockwise") && s.contains("RRRRLLLLRRRRRRLRLR"),
        "{s}"
    );
}

#[test]
fn drive_exits_non_zero_when_the_lap_is_not_completed() {
    let out = bin()
        .args(["drive", "--track", "tracks/oval.toml", "--max-lap-time-s", "5"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("lap 1 not finished within 5 s"), "{err}");
}

#[test]
fn render_writes_the_agent_and_people_views_and_an_episode_gif() {
    let dir = std::env::temp_dir().join(format!("griplimit-render-{}", std::process::id()));
    let out = bin()
        .args(["render", "--track", "tracks/oval.toml", "--at", "30", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for f in ["s00030_agent.png", "s00030_agent_x4.png", "s00030_view.png"] {
        let bytes = std::fs::read(dir.join(f)).unwrap();
        assert_eq!(&bytes[1..4], b"PNG", "{f}");
    }
    // a recorded drive, rendered every 40th step
    let csv = dir.join("drive.csv");
    let out = bin()
        .args(["drive", "--track", "tracks/oval.toml", "--telemetry"])
        .arg(&csv)
        .output()
        .unwrap();
    assert!(out.status.success());
    let out = bin()
        .args(["render", "--track", "tracks/oval.toml", "--every", "40", "--episode"])
        .arg(&csv)
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let gif = std::fs::read(dir.join("episode.gif")).unwrap();
    assert_eq!(&gif[..6], b"GIF89a");
    assert!(
        dir.join("episode/agent_00000.png").exists()
            && dir.join("episode/agent_00005.png").exists()
    );
    // a telemetry file without the pose columns is refused with the column's name
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "time_s,s_m\n0.0,1.0\n").unwrap();
    let out = bin()
        .args(["render", "--track", "tracks/oval.toml", "--episode"])
        .arg(&bad)
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.csv") && err.contains("missing column"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn plot_episode_and_compare_from_recorded_drives() {
    let dir = std::env::temp_dir().join(format!("griplimit-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let a = dir.join("a.csv");
    let out = bin()
        .args(["drive", "--track", "tracks/oval.toml", "--telemetry"])
        .arg(&a)
        .output()
        .unwrap();
    assert!(out.status.success());
    // a second record to compare with: a two-lap drive
    let b = dir.join("b.csv");
    let out = bin()
        .args(["drive", "--track", "tracks/oval.toml", "--laps", "2", "--telemetry"])
        .arg(&b)
        .output()
        .unwrap();
    assert!(out.status.success());
    for ext in ["png", "svg"] {
        let p = dir.join(format!("lap.{ext}"));
        let out = bin()
            .args(["plot", "episode", "--track", "tracks/oval.toml", "--telemetry"])
            .arg(&a)
            .arg("--out")
            .arg(&p)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let bytes = std::fs::read(&p).unwrap();
        if ext == "png" {
            assert_eq!(&bytes[1..4], b"PNG");
            assert!(bytes.len() > 20_000, "a real plot, not an empty image");
        } else {
            let text = String::from_utf8(bytes).unwrap();
            assert!(
                text.contains("<svg")
                    && text.contains("Track position")
                    && text.contains("g-g diagram")
            );
        }
    }
    let cmp = dir.join("cmp.svg");
    let out = bin()
        .args(["plot", "compare", "--telemetry"])
        .arg(&a)
        .arg("--telemetry")
        .arg(&b)
        .args(["--name", "one lap", "--name", "two laps", "--out"])
        .arg(&cmp)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&cmp).unwrap();
    assert!(text.contains("Time difference to one lap") && text.contains("two laps − one lap"));
    assert!(text.contains("g-g diagram") && !text.contains("QSS"));
    // with the QSS lap of the oval's minimum-curvature line beside them
    let out = bin()
        .args(["plot", "compare", "--qss", "--track", "tracks/oval.toml", "--telemetry"])
        .arg(&a)
        .arg("--telemetry")
        .arg(&b)
        .arg("--out")
        .arg(&cmp)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&cmp).unwrap();
    assert!(text.contains("QSS, min-curvature line ("), "the reference lap is in the legend");
    // bad input: missing columns and an empty file name the problem
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "time_s,speed_mps\n0,1\n").unwrap();
    let out = bin()
        .args(["plot", "episode", "--track", "tracks/oval.toml", "--telemetry"])
        .arg(&bad)
        .arg("--out")
        .arg(dir.join("x.png"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.csv") && err.contains("missing column") && err.contains("lap"),
        "{err}"
    );
    std::fs::write(&bad, "").unwrap();
    let out = bin()
        .args(["plot", "episode", "--track", "tracks/oval.toml", "--telemetry"])
        .arg(&bad)
        .arg("--out")
        .arg(dir.join("x.png"))
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("empty file"));
    let out = bin()
        .args(["plot", "compare", "--telemetry"])
        .arg(&a)
        .arg("--out")
        .arg(dir.join("x.png"))
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("at least two"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn track_generate_import_and_export_write_files_that_load() {
    let dir = std::env::temp_dir().join(format!("griplimit-cli-track-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = |name: &str| dir.join(name).to_string_lossy().into_owned();
    let run = |args: &[&str]| {
        let out = bin().arg("track").args(args).output().unwrap();
        let text = format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        (out.status.success(), text)
    };
    let generated = path("gen.toml");
    let generate = ["generate", "--seed", "7", "--length-m", "2500", "--out", &generated];
    let (ok, text) = run(&generate);
    assert!(ok && text.contains("wrote") && text.contains("corners"), "{text}");
    let first = std::fs::read_to_string(&generated).unwrap();
    assert!(first.starts_with("# Generated by `griplimit track generate --seed 7"), "{first}");
    let (ok, text) = run(&["--track", &generated]);
    assert!(ok && text.contains(" segments, "), "{text}");
    // the same seed writes the same file
    run(&generate);
    assert_eq!(std::fs::read_to_string(&generated).unwrap(), first);
    // our format to TORCS and back
    let xml = path("oval.xml");
    let (ok, text) = run(&["export-torcs", "--track", "tracks/oval.toml", "--out", &xml]);
    assert!(ok && text.contains("not exported: grades"), "{text}");
    let (ok, text) = run(&["import-torcs", &xml, "--out", &path("oval_back.toml")]);
    assert!(
        ok && text.contains("676.99 m") && text.contains("same-direction curves): LL"),
        "{text}"
    );
    // bad options fail with the option's name, and write nothing
    let bad = path("bad.toml");
    let (ok, text) = run(&["generate", "--seed", "1", "--difficulty", "2", "--out", &bad]);
    assert!(!ok && text.contains("--difficulty") && !Path::new(&bad).exists(), "{text}");
    let (ok, text) = run(&[]);
    assert!(!ok && text.contains("expected --track FILE or a subcommand"), "{text}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn drive_racing_practises_saves_its_margins_and_drives_them_again() {
    let dir = std::env::temp_dir().join(format!("griplimit-cli-practice-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let margins = dir.join("margins.csv");
    let run = |extra: &[&str]| {
        let out = bin()
            .args(["drive", "--track", "tracks/oval.toml", "--driver", "racing", "--laps", "2"])
            .args(extra)
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout).to_string();
        (out.status.success(), text, String::from_utf8_lossy(&out.stderr).to_string())
    };
    let m = margins.to_str().unwrap();
    let (ok, out, err) = run(&["--practice", "6", "--save-margins", m]);
    assert!(ok, "{out}\n{err}");
    assert!(out.contains("practice: ") && out.contains("kept run"), "{out}");
    assert!(err.contains("practice: run 1: laps ["), "{err}");
    let lap2 = |out: &str| out.lines().find(|l| l.starts_with("lap 2 time")).unwrap().to_string();
    // the saved margins drive the same laps
    let (ok, again, err) = run(&["--corner-margins", m]);
    assert!(ok, "{again}\n{err}");
    assert_eq!(lap2(&out), lap2(&again));
    // the baseline driver has no margins; practice and a margins file exclude each other
    let out = bin()
        .args(["drive", "--track", "tracks/oval.toml", "--driver", "baseline", "--practice", "3"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--practice: only the racing driver"));
    let (ok, _, err) = run(&["--practice", "3", "--corner-margins", m]);
    assert!(!ok && err.contains("give one of them"), "{err}");
    // margins of another track are refused with the file's name
    let other = bin()
        .args([
            "drive",
            "--track",
            "tracks/brondehach.toml",
            "--driver",
            "racing",
            "--corner-margins",
        ])
        .arg(&margins)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&other.stderr);
    assert!(
        !other.status.success()
            && e.contains("margins.csv")
            && e.contains("expected one per corner"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn drive_racing_reads_its_tuning_from_a_file_and_names_a_bad_key() {
    let dir = std::env::temp_dir().join(format!("griplimit-cli-racing-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run = |toml: Option<&str>, driver: &str| {
        let mut c = bin();
        c.args(["drive", "--track", "tracks/oval.toml", "--driver", driver, "--laps", "2"]);
        if let Some(text) = toml {
            let f = dir.join("racing.toml");
            std::fs::write(&f, text).unwrap();
            c.arg("--racing-config").arg(f);
        }
        let out = c.output().unwrap();
        let lap2 = String::from_utf8_lossy(&out.stdout)
            .lines()
            .find_map(|l| l.strip_prefix("lap 2 time ")?.strip_suffix(" s")?.parse::<f64>().ok());
        (out.status.success(), lap2, String::from_utf8_lossy(&out.stderr).to_string())
    };
    let (ok, default_lap, err) = run(None, "racing");
    assert!(ok, "{err}");
    // a smaller cornering margin on the minimum-curvature line: a slower lap, still completed
    let (ok, slow_lap, err) =
        run(Some("line = \"min_curvature\"\ngrip_fraction = 0.7\n"), "racing");
    assert!(ok, "{err}");
    assert!(slow_lap.unwrap() > default_lap.unwrap() + 0.5, "{slow_lap:?} vs {default_lap:?}");
    // bad keys and values are refused with the file, the field and what was expected
    for (text, field, expected) in [
        ("lookahed_s = 0.4\n", "lookahed_s", "unknown field"),
        ("grip_fraction = 2.0\n", "grip_fraction", "expected a fraction in (0, 1.5]"),
        ("line = \"fastest\"\n", "line", "expected `min_curvature` or `min_time`"),
        ("speed_gain = -1.0\n", "speed_gain", "expected a finite value >= 0"),
        (
            "steering = \"stanley\"\n",
            "steering",
            "expected `pure_pursuit` or `feedback_feedforward`",
        ),
        ("path_gain_radpm = -0.1\n", "path_gain_radpm", "expected a finite value >= 0"),
    ] {
        let (ok, _, err) = run(Some(text), "racing");
        assert!(
            !ok && err.contains("racing.toml")
                && err.contains(&format!("field `{field}`"))
                && err.contains(expected),
            "{text}: {err}"
        );
    }
    let (ok, _, err) = run(Some("line = \"min_time\"\n"), "baseline");
    assert!(!ok && err.contains("--racing-config: only the racing driver"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}
