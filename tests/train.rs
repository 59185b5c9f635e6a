//! `griplimit train` end to end on a tiny state-vector run: logs, TensorBoard, test episodes,
//! checkpoints, resume without lost or repeated steps, reproducibility, eval.

use griplimit::telemetry::CsvF64;
use griplimit::train::logs::{ProgressRow, read_episodes, read_progress};
use std::path::{Path, PathBuf};

mod common;
use common::{bin, tiny_oval_state};

fn tiny_config(dir: &Path, seed: u64) -> PathBuf {
    let text = tiny_oval_state(60, 256)
        .replace("checkpoint_every_updates = 10", "checkpoint_every_updates = 1")
        .replace("seed = 1", &format!("seed = {seed}"));
    let p = dir.join(format!("tiny_{seed}.toml"));
    std::fs::write(&p, text).unwrap();
    p
}

/// [`tiny_config`] with `total_steps` steps, the reward scaling on and the pedal noise correlated
/// in time (their state, the return statistics and each instance's noise, is what an exact resume
/// or branch must carry); the file and its text.
fn tiny_scaled_config(dir: &Path, seed: u64, total_steps: u64) -> (PathBuf, String) {
    let cfg = tiny_config(dir, seed);
    let text = std::fs::read_to_string(&cfg)
        .unwrap()
        .replace("total_steps = 256", &format!("total_steps = {total_steps}"))
        .replace("reward_scaling = \"none\"", "reward_scaling = \"return_std\"")
        .replace("init_log_std", "action_noise_correlation = [0.9, 0.0]\ninit_log_std");
    assert!(text.contains("return_std") && text.contains("[0.9, 0.0]"));
    assert!(text.contains(&format!("total_steps = {total_steps}")));
    std::fs::write(&cfg, &text).unwrap();
    (cfg, text)
}

/// Two runs' rows are the same bits but for their timings.
fn assert_same_rows(a: &[ProgressRow], b: &[ProgressRow]) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert_eq!(untimed(x), untimed(y), "update {}", x.update);
    }
}

fn rows(run: &Path) -> Vec<ProgressRow> {
    read_progress(&run.join("progress.csv")).unwrap()
}

/// A row without its timings (wall_s, steps_per_s, env_s, policy_s, learn_s, test_s), as text:
/// two rows that print the same hold the same bits (NaN included).
fn untimed(r: &ProgressRow) -> String {
    let z = CsvF64(0.0);
    format!(
        "{:?}",
        ProgressRow {
            wall_s: z,
            steps_per_s: z,
            env_s: z,
            policy_s: z,
            learn_s: z,
            test_s: z,
            ..*r
        }
    )
}

/// `griplimit train` (with `--resume`, and `--max-steps` when given) into `out`; asserts it succeeded.
fn train_ok(cfg: &Path, out: &Path, resume: bool, max_steps: Option<u64>) {
    train_ok_with(cfg, out, resume, max_steps, &[]);
}

/// [`train_ok`] with more arguments.
fn train_ok_with(cfg: &Path, out: &Path, resume: bool, max_steps: Option<u64>, extra: &[&str]) {
    let mut cmd = bin();
    cmd.arg("train").args(extra);
    if resume {
        cmd.arg("--resume");
    }
    cmd.arg("--config").arg(cfg).arg("--out").arg(out);
    if let Some(n) = max_steps {
        cmd.args(["--max-steps", &n.to_string()]);
    }
    let o = cmd.output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// `griplimit train` into `out` that must fail; its stderr.
fn train_err(cfg: &Path, out: &Path) -> String {
    let o = bin().args(["train", "--config"]).arg(cfg).arg("--out").arg(out).output().unwrap();
    assert!(!o.status.success(), "expected a failure");
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A resumed run's rows against an uninterrupted one's: bit for bit on flex; on libtorch to float
/// rounding (after a checkpoint is loaded its CPU kernels round the last bit differently, so the two
/// drift apart by ~1e-7 per update; docs/limitations.md), every number within 1e-4 relative.
fn assert_resumed_rows(a: &[ProgressRow], b: &[ProgressRow], libtorch: bool) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        let (x, y) = (untimed(x), untimed(y));
        if !libtorch {
            assert_eq!(x, y, "the resumed run diverged");
            continue;
        }
        let nums = |t: &str| -> Vec<f64> {
            t.split(|c: char| !(c.is_ascii_digit() || ".-eNa".contains(c)))
                .filter_map(|w| w.parse::<f64>().ok())
                .collect()
        };
        let (nx, ny) = (nums(&x), nums(&y));
        assert_eq!(nx.len(), ny.len(), "{x}\n{y}");
        for (p, q) in nx.iter().zip(&ny) {
            let close = (p.is_nan() && q.is_nan())
                || (p - q).abs() <= 1e-4 * p.abs().max(q.abs()).max(1e-3);
            assert!(close, "{p} vs {q}:\n{x}\n{y}");
        }
    }
}

/// The final checkpoints of two runs hold the same model, byte for byte. (The optimiser's file is
/// not compared: burn writes its entries in hash-map order, which changes from process to process;
/// the updates after a resume give the same model only if its Adam moments came back the same.)
fn assert_same_model(a: &Path, b: &Path) {
    let (x, y) = (a.join("checkpoint/model.bpk"), b.join("checkpoint/model.bpk"));
    assert!(std::fs::read(&x).unwrap() == std::fs::read(&y).unwrap(), "{x:?} differs from {y:?}");
}

#[test]
fn train_logs_checkpoints_resumes_and_reproduces() {
    let dir = std::env::temp_dir().join(format!("griplimit-train-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = tiny_config(&dir, 5);
    let run = dir.join("run");
    // first half: stop after 128 steps (2 updates of 2 × 32)
    let out = bin()
        .args(["train", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&run)
        .args(["--max-steps", "128"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(rows(&run).len(), 2);
    // the first rollout drew its actions with the initial noise, sigma = exp(-1) per component
    let r0 = rows(&run)[0];
    for s in [r0.action_std_throttle_brake.0, r0.action_std_steer.0] {
        assert!((s - (-1.0f64).exp()).abs() < 1e-6, "{s}");
    }
    // the action-bound columns: a share of the components, a penalty that is 0 with none beyond
    for r in rows(&run) {
        let (share, pen) = (r.action_out_of_bound_share.0, r.action_penalty_per_step.0);
        assert!((0.0..=1.0).contains(&share) && pen >= 0.0 && (share > 0.0 || pen == 0.0), "{r:?}");
    }
    // a progress.csv from a build before the sigma and action-bound columns reads with NaN in them
    let text = std::fs::read_to_string(run.join("progress.csv")).unwrap();
    let old: String =
        text.lines().map(|l| l.rsplitn(5, ',').nth(4).unwrap().to_string() + "\n").collect();
    let old_file = dir.join("old_progress.csv");
    std::fs::write(&old_file, old).unwrap();
    let read = read_progress(&old_file).unwrap();
    assert!(read[1].action_std_steer.0.is_nan() && read[1].global_step == 128);
    assert!(read[1].action_penalty_per_step.0.is_nan());
    // a log (stderr not a terminal) shows the run moving in plain lines
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.lines().any(|l| l.starts_with("train: 0/256 steps (0 %)")), "{stderr}");
    assert!(
        stderr
            .lines()
            .any(|l| l.starts_with("train: 128/256 steps (50 %)") && l.ends_with(" done")),
        "{stderr}"
    );
    // a second `train` into the same folder without --resume is refused
    let out = bin().args(["train", "--config"]).arg(&cfg).arg("--out").arg(&run).output().unwrap();
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("--resume"));
    // a changed run file cannot resume this run
    let other = tiny_config(&dir, 6);
    let out = bin()
        .args(["train", "--resume", "--config"])
        .arg(&other)
        .arg("--out")
        .arg(&run)
        .output()
        .unwrap();
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("differs"));
    // resume to the end
    let out = bin()
        .args(["train", "--resume", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&run)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r = rows(&run);
    assert_eq!(r.len(), 4);
    // update numbers 1..4 and steps 64, 128, 192, 256: nothing lost, nothing repeated
    for (k, row) in r.iter().enumerate() {
        assert_eq!(row.update, k as u64 + 1);
        assert_eq!(row.global_step, 64 * (k as u64 + 1));
    }
    // every diagnostic column is logged
    let header = std::fs::read_to_string(run.join("progress.csv"))
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .to_string();
    for c in [
        "mean_return",
        "policy_loss",
        "value_loss",
        "entropy",
        "approx_kl",
        "clip_frac",
        "explained_variance",
        "steps_per_s",
        "learning_rate",
        "test_distance_m",
        "test_full_throttle_share",
        "test_at_limit_share",
        "grad_steps",
        "ends_off_track",
    ] {
        assert!(header.contains(c), "{c}");
    }
    // every training episode that ended is counted under one reason
    for row in &r {
        let ends = row.ends_finished
            + row.ends_off_track
            + row.ends_turned_back
            + row.ends_damaged
            + row.ends_backwards
            + row.ends_low_progress
            + row.ends_truncated;
        assert_eq!(ends, row.episodes, "episodes vs their ends: {row:?}");
        // each test episode's driving measures are shares of its time, and a test ran every 64 steps
        for share in
            [row.test_full_throttle_share.0, row.test_at_limit_share.0, row.test_braking_share.0]
        {
            assert!((0.0..=1.0).contains(&share), "{row:?}");
        }
        assert!(row.test_peak_lateral_mps2.0 >= 0.0 && row.test_peak_braking_of_bound.0 >= 0.0);
    }
    // episodes.csv: one row per ended episode, in the update that counted it, at its place on the
    // oval, across the resume above
    let eps = read_episodes(&run.join("episodes.csv")).unwrap();
    assert!(!eps.is_empty());
    assert_eq!(eps.len() as u64, r.iter().map(|x| x.episodes).sum::<u64>());
    for row in &r {
        let of: Vec<_> = eps
            .iter()
            .filter(|e| e.global_step > row.global_step - 64 && e.global_step <= row.global_step)
            .collect();
        let count = |end: &str| of.iter().filter(|e| e.end == end).count() as u64;
        assert_eq!(of.len() as u64, row.episodes, "{row:?}");
        assert_eq!(count("off_track"), row.ends_off_track, "{row:?}");
        assert_eq!(count("truncated"), row.ends_truncated, "{row:?}");
    }
    let oval = griplimit::track::Track::load(Path::new(&common::root("tracks/oval.toml"))).unwrap();
    for e in &eps {
        assert!(e.instance < 2 && (0.0..oval.length_m).contains(&e.end_s_m.0), "{e:?}");
        // max_steps = 60: truncated at 60 steps, terminated before; off the road past its limit
        assert!(if e.end == "truncated" { e.steps == 60 } else { e.steps <= 60 }, "{e:?}");
        assert!(e.end != "off_track" || e.max_abs_track_pos.0 > 1.2, "{e:?}");
    }
    let state: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("checkpoint/state.json")).unwrap())
            .unwrap();
    assert_eq!(state["global_step"], 256);
    assert!(run.join("checkpoint/model.bpk").exists() && run.join("checkpoint/optim.bpk").exists());
    assert!(!run.join("checkpoint.tmp").exists());
    // TensorBoard scalars
    let ev = std::fs::read_dir(&run)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.to_string_lossy().contains("tfevents"))
        .unwrap();
    let sc = griplimit::train::tensorboard::read_scalars(&ev).unwrap();
    let kl: Vec<u64> = sc.iter().filter(|s| s.1 == "losses/approx_kl").map(|s| s.0).collect();
    assert_eq!(kl, vec![64, 128, 192, 256]);
    // test episodes every 64 steps, recorded, and the learning plot
    let tests = std::fs::read_dir(run.join("tests")).unwrap().count();
    assert!(tests >= 8, "{tests} test files");
    assert!(run.join("learning.png").exists() && run.join("test_lap.png").exists());
    // no test lap finished in this run, so there is no fastest lap to plot
    assert!(rows(&run).iter().all(|r| !r.test_lap_time_s.0.is_finite()));
    assert!(!run.join("best_test_lap.png").exists());
    // the learning plot from the recorded run, as SVG; and a run folder without progress is refused
    let svg = dir.join("learning.svg");
    let out = bin()
        .args(["plot", "learning", "--run"])
        .arg(&run)
        .arg("--out")
        .arg(&svg)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.contains("Distance reached by the test episode") && text.contains("training steps")
    );
    let out = bin()
        .args(["plot", "learning", "--run"])
        .arg(&dir)
        .arg("--out")
        .arg(&svg)
        .output()
        .unwrap();
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("progress.csv"));
    // eval of the checkpoint
    let out = bin()
        .args(["eval", "--checkpoint"])
        .arg(run.join("checkpoint"))
        .args(["--episodes", "1"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("episode 0: distance"), "{text}");
    assert!(text.contains("full throttle") && text.contains("of the friction ellipse"), "{text}");
    assert!(text.contains("finished 0 of 1 episodes; the others ended at lap distance "), "{text}");
    // with the expected or a sampled action the episodes go into their own folders and drive
    // otherwise (the mean's telemetry stays); an unknown action is refused by clap
    for action in ["expected", "sampled"] {
        let out = bin()
            .args(["eval", "--action", action, "--checkpoint"])
            .arg(run.join("checkpoint"))
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let a = std::fs::read(run.join(format!("eval_{action}/test_0000000000.csv"))).unwrap();
        assert_ne!(a, std::fs::read(run.join("eval/test_0000000000.csv")).unwrap(), "{action}");
    }
    // a standing start at 100 m goes into its own folder and starts there from rest; a negative
    // lap distance is refused, naming the option
    let out = bin()
        .args(["eval", "--standing-start", "100", "--checkpoint"])
        .arg(run.join("checkpoint"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let first =
        griplimit::telemetry::read_csv(&run.join("eval_standing/test_0000000000.csv")).unwrap()[0];
    assert!((first.s_m - 100.0).abs() < 1.0 && first.speed_mps < 1.0, "{first:?}");
    // episodes of two laps go into their own folder
    let out = bin()
        .args(["eval", "--flying", "--checkpoint"])
        .arg(run.join("checkpoint"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("episode 0: distance"));
    assert!(run.join("eval_flying/test_0000000000.json").exists());
    let out = bin()
        .args(["eval", "--standing-start", "-5", "--checkpoint"])
        .arg(run.join("checkpoint"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("--standing-start") && err.contains("-5"),
        "{err}"
    );
    let out = bin()
        .args(["eval", "--action", "median", "--checkpoint"])
        .arg(run.join("checkpoint"))
        .output()
        .unwrap();
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("median"));

    // the same seed and config give the same training: two uninterrupted runs agree bit for bit,
    // and with the interrupted one throughout (the resume goes on with the episodes that were in
    // flight), which ends with the same model (on flex; to rounding on libtorch)
    let mut straight = Vec::new();
    for name in ["run2", "run3"] {
        train_ok(&cfg, &dir.join(name), false, None);
        straight.push(rows(&dir.join(name)));
    }
    // (a tch build trains these on libtorch: the resumed run agrees to rounding there)
    let libtorch = cfg!(feature = "tch");
    assert_resumed_rows(&r, &straight[0], libtorch);
    if !libtorch {
        assert_same_model(&run, &dir.join("run2"));
    }
    let (r, r2) = (&straight[0], &straight[1]);
    for (a, b) in r.iter().zip(r2) {
        assert_eq!(untimed(a), untimed(b));
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A crash after the last checkpoint leaves logs ahead of it: `--resume` cuts them back, so the
/// updates that are redone appear once in progress.csv and in the TensorBoard events.
#[test]
fn resume_after_a_crash_logs_each_update_once() {
    let dir = std::env::temp_dir().join(format!("griplimit-crash-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = tiny_config(&dir, 8);
    let run = dir.join("run");
    let out = bin()
        .args(["train", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&run)
        .args(["--max-steps", "128"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // keep the checkpoint of update 2, train update 3, then put the old checkpoint back: the state
    // a crash between two checkpoints leaves
    let copy = dir.join("checkpoint-2");
    std::fs::create_dir_all(&copy).unwrap();
    for f in std::fs::read_dir(run.join("checkpoint")).unwrap() {
        let f = f.unwrap().path();
        std::fs::copy(&f, copy.join(f.file_name().unwrap())).unwrap();
    }
    let out = bin()
        .args(["train", "--resume", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&run)
        .args(["--max-steps", "64"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(rows(&run).len(), 3);
    std::fs::remove_dir_all(run.join("checkpoint")).unwrap();
    std::fs::rename(&copy, run.join("checkpoint")).unwrap();
    let out = bin()
        .args(["train", "--resume", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&run)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let updates: Vec<u64> = rows(&run).iter().map(|r| r.update).collect();
    assert_eq!(updates, vec![1, 2, 3, 4]);
    let ev = std::fs::read_dir(&run)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.to_string_lossy().contains("tfevents"))
        .unwrap();
    let kl: Vec<u64> = griplimit::train::tensorboard::read_scalars(&ev)
        .unwrap()
        .into_iter()
        .filter(|s| s.1 == "losses/approx_kl")
        .map(|s| s.0)
        .collect();
    assert_eq!(kl, vec![64, 128, 192, 256]);
    // each (re)start is logged with its backend
    let sessions = std::fs::read_to_string(run.join("sessions.csv")).unwrap();
    assert_eq!(sessions.lines().count(), 4, "{sessions}");
    let backend = if cfg!(feature = "tch") { ",tch-cpu," } else { ",flex," };
    assert!(sessions.lines().skip(1).all(|l| l.contains(backend)), "{sessions}");
    // an attempt that crashed before its first checkpoint leaves logs but no run: a new `train`
    // starts them anew
    std::fs::remove_dir_all(run.join("checkpoint")).unwrap();
    let out = bin()
        .args(["train", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&run)
        .args(["--max-steps", "64"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(rows(&run).iter().map(|r| r.update).collect::<Vec<_>>(), vec![1]);
    assert_eq!(std::fs::read_to_string(run.join("sessions.csv")).unwrap().lines().count(), 2);
    std::fs::remove_dir_all(&dir).ok();
}

/// `target_kl` stops an update's gradient steps early; `grad_steps` logs how many were taken.
#[test]
fn target_kl_stops_the_update_early() {
    let dir = std::env::temp_dir().join(format!("griplimit-kl-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let base =
        std::fs::read_to_string(tiny_config(&dir, 9)).unwrap().replace("epochs = 1", "epochs = 4");
    let mut steps = Vec::new();
    for (name, kl) in [("off", "0.0"), ("tight", "1e-9")] {
        let cfg = dir.join(format!("{name}.toml"));
        std::fs::write(&cfg, base.replace("target_kl = 0.0", &format!("target_kl = {kl}")))
            .unwrap();
        let run = dir.join(name);
        let out = bin()
            .args(["train", "--config"])
            .arg(&cfg)
            .arg("--out")
            .arg(&run)
            .args(["--max-steps", "128"])
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        steps.push(rows(&run).iter().map(|r| r.grad_steps).collect::<Vec<_>>());
    }
    // 64 samples a rollout in minibatches of 32, 4 epochs: 8 steps; a tight target stops after the
    // first minibatch whose policy has moved
    assert_eq!(steps[0], vec![8, 8]);
    assert!(steps[1].iter().all(|&n| (1..=2).contains(&n)), "{:?}", steps[1]);
    std::fs::remove_dir_all(&dir).ok();
}

/// A fresh temporary folder named `prefix`-PID, the tiny run file of seed 4 in it (its text) and
/// that file's `init_log_std`.
fn tiny_with_init_log_std(prefix: &str) -> (PathBuf, String, f64) {
    let dir = std::env::temp_dir().join(format!("{prefix}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let base = std::fs::read_to_string(tiny_config(&dir, 4)).unwrap();
    let init: f64 = base
        .lines()
        .find_map(|l| l.strip_prefix("init_log_std = "))
        .and_then(|v| v.trim().parse().ok())
        .expect("the tiny run file sets init_log_std");
    (dir, base, init)
}

#[test]
fn a_log_std_schedule_sets_the_action_noise_of_every_update() {
    let (dir, base, init) = tiny_with_init_log_std("griplimit-logstd");
    let cfg = dir.join("sched.toml");
    std::fs::write(&cfg, base.replace("init_log_std", "log_std_end = -2.0\ninit_log_std")).unwrap();
    train_ok(&cfg, &dir.join("run"), false, None);
    // 256 steps in rollouts of 64: the log-std before update k is init + (k − 1)/4 · (−2 − init),
    // so the logged entropy (of the diagonal Gaussian, 2 · (0.5 + 0.5 ln 2π + log σ)) follows it
    // (to the few optimiser steps within an update)
    let r = rows(&dir.join("run"));
    assert_eq!(r.len(), 4);
    for (k, row) in r.iter().enumerate() {
        let ls = init + k as f64 / 4.0 * (-2.0 - init);
        let h = 2.0 * (0.5 + 0.5 * (2.0 * std::f64::consts::PI).ln() + ls);
        let e = row.entropy.0;
        assert!((e - h).abs() < 0.02, "update {}: entropy {e} vs {h}", k + 1);
    }
    // a schedule outside the log-std's range is refused by name
    std::fs::write(&cfg, base.replace("init_log_std", "log_std_end = -9.0\ninit_log_std")).unwrap();
    let err = train_err(&cfg, &dir.join("bad"));
    assert!(err.contains("ppo.log_std_end"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A critic warm-up (`ppo.critic_warmup_steps`): the updates that begin before it leave the policy
/// as it was (the same log-std, so the same entropy, and the same test episode), the later ones
/// train it; the run reproduces.
#[test]
fn a_critic_warmup_trains_the_critic_alone_first() {
    let (dir, base, init) = tiny_with_init_log_std("griplimit-warmup");
    let cfg = dir.join("warmup.toml");
    std::fs::write(&cfg, base.replace("init_log_std", "critic_warmup_steps = 128\ninit_log_std"))
        .unwrap();
    train_ok(&cfg, &dir.join("run"), false, None);
    // 256 steps in rollouts of 64: updates 1 and 2 begin at steps 0 and 64, inside the warm-up
    let r = rows(&dir.join("run"));
    assert_eq!(r.len(), 4);
    let h0 = 2.0 * (0.5 + 0.5 * (2.0 * std::f64::consts::PI).ln() + init);
    for row in &r[..2] {
        assert!(
            (row.entropy.0 - h0).abs() < 1e-5,
            "update {}: entropy {}",
            row.update,
            row.entropy.0
        );
        assert!(
            row.approx_kl.0.abs() < 1e-6,
            "update {}: approx_kl {}",
            row.update,
            row.approx_kl.0
        );
    }
    assert_eq!(r[0].test_distance_m.0.to_bits(), r[1].test_distance_m.0.to_bits());
    assert_ne!(r[0].value_loss.0, r[1].value_loss.0);
    assert!((r[3].entropy.0 - h0).abs() > 1e-5, "the policy did not learn after the warm-up");
    assert!(r[3].approx_kl.0 > 1e-6, "approx_kl {} after the warm-up", r[3].approx_kl.0);
    train_ok(&cfg, &dir.join("again"), false, None);
    let a: Vec<String> = r.iter().map(untimed).collect();
    let b: Vec<String> = rows(&dir.join("again")).iter().map(untimed).collect();
    assert_eq!(a, b);
    std::fs::remove_dir_all(&dir).ok();
}

/// A floor under the learnt log-std (`ppo.log_std_min`) holds the policy's noise up where it
/// would shrink, leaves a run whose log-std stays above it bit for bit as it was, and is refused
/// with a schedule or above the initial log-std.
#[test]
fn a_log_std_floor_holds_the_learnt_noise_up() {
    let (dir, base, init) = tiny_with_init_log_std("griplimit-logstdmin");
    let with =
        |floor: f64| base.replace("init_log_std", &format!("log_std_min = {floor}\ninit_log_std"));
    let mut logs = Vec::new();
    for (name, text) in [("free", base.clone()), ("floor", with(init)), ("deep", with(-5.0))] {
        let cfg = dir.join(format!("{name}.toml"));
        std::fs::write(&cfg, text).unwrap();
        train_ok(&cfg, &dir.join(name), false, None);
        logs.push(rows(&dir.join(name)));
    }
    // the entropy of the diagonal Gaussian, 2 · (0.5 + 0.5 ln 2π + log σ), averaged over an
    // update's gradient steps: without the floor the learnt log-std falls below its start, with
    // the floor at the start no step's is below it
    let h = |ls: f64| 2.0 * (0.5 + 0.5 * (2.0 * std::f64::consts::PI).ln() + ls);
    let free: Vec<f64> = logs[0].iter().map(|r| r.entropy.0).collect();
    let floor: Vec<f64> = logs[1].iter().map(|r| r.entropy.0).collect();
    assert!(free.iter().any(|&e| e < h(init) - 1e-3), "{free:?} vs {}", h(init));
    assert!(floor.iter().all(|&e| e >= h(init) - 1e-5), "{floor:?} vs {}", h(init));
    assert_ne!(free, floor);
    // a floor the log-std never reaches changes nothing
    assert_eq!(
        logs[0].iter().map(untimed).collect::<Vec<_>>(),
        logs[2].iter().map(untimed).collect::<Vec<_>>()
    );
    // with a schedule, or above the initial log-std, it is refused by name
    let cfg = dir.join("bad.toml");
    std::fs::write(&cfg, with(init).replace("init_log_std", "log_std_end = -2.0\ninit_log_std"))
        .unwrap();
    let err = train_err(&cfg, &dir.join("bad"));
    assert!(err.contains("ppo.log_std_min") && err.contains("log_std_end"), "{err}");
    std::fs::write(&cfg, with(init + 0.5)).unwrap();
    let err = train_err(&cfg, &dir.join("bad2"));
    assert!(err.contains("ppo.log_std_min") && err.contains("at most"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// The smoothness term (`ppo.smoothness_coef`) changes what a run learns, reproduces, and is
/// refused by name when negative.
#[test]
fn a_smoothness_term_changes_training_and_reproduces() {
    let dir = std::env::temp_dir().join(format!("griplimit-smooth-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let base = std::fs::read_to_string(tiny_config(&dir, 6)).unwrap();
    let with = |coef: &str| {
        base.replace("init_log_std", &format!("smoothness_coef = {coef}\ninit_log_std"))
    };
    let mut logs = Vec::new();
    for (name, text) in [("off", base.clone()), ("on", with("1.0")), ("on_again", with("1.0"))] {
        let cfg = dir.join(format!("{name}.toml"));
        std::fs::write(&cfg, text).unwrap();
        train_ok(&cfg, &dir.join(name), false, Some(192));
        logs.push(rows(&dir.join(name)).iter().map(untimed).collect::<Vec<_>>());
    }
    assert_eq!(logs[0].len(), 3);
    assert_ne!(logs[0], logs[1], "the term changed nothing");
    assert_eq!(logs[1], logs[2], "the same run file gave another run");
    let cfg = dir.join("bad.toml");
    std::fs::write(&cfg, with("-0.5")).unwrap();
    let err = train_err(&cfg, &dir.join("bad"));
    assert!(err.contains("ppo.smoothness_coef"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A pixel run (camera frames, the paper's CNN, frames kept as bytes in the rollout) trains and
/// reproduces itself bit for bit.
#[test]
fn a_pixel_run_trains_and_reproduces() {
    let dir = std::env::temp_dir().join(format!("griplimit-train-px-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/configs/train/oval_pixels.toml"
    ))
    .unwrap();
    let text = text
        .replace("instances = 16", "instances = 2")
        .replace("total_steps = 2_000_000", "total_steps = 32")
        .replace("n_steps = 128", "n_steps = 8")
        .replace("minibatch_size = 512", "minibatch_size = 8")
        .replace("epochs = 4", "epochs = 2")
        .replace("test_every_steps = 10_000", "test_every_steps = 1_000_000");
    assert!(
        text.contains("instances = 2")
            && text.contains("n_steps = 8")
            && text.contains("minibatch_size = 8")
    );
    let cfg = dir.join("tiny_pixels.toml");
    std::fs::write(&cfg, text).unwrap();
    let mut runs = Vec::new();
    for name in ["a", "b"] {
        let p = dir.join(name);
        let out =
            bin().args(["train", "--config"]).arg(&cfg).arg("--out").arg(&p).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        runs.push(rows(&p));
    }
    assert_eq!(runs[0].len(), 2);
    // 2 updates of 2 epochs of 2 minibatches, and the policy moved
    assert!(runs[0].iter().all(|r| r.grad_steps == 4), "{:?}", runs[0]);
    assert!(runs[0][1].approx_kl.0.abs() > 0.0, "approx_kl is zero: the network did not change");
    for (a, b) in runs[0].iter().zip(&runs[1]) {
        assert_eq!(untimed(a), untimed(b));
    }
    // the asymmetric critic: the same run with the value from the state vector trains, is another
    // run, and reproduces
    let asym = dir.join("asym.toml");
    std::fs::write(
        &asym,
        format!(
            "{}\n",
            std::fs::read_to_string(&cfg).unwrap().replace("[ppo]", "[ppo]\ncritic = \"state\"")
        ),
    )
    .unwrap();
    let mut arows = Vec::new();
    for name in ["c", "d"] {
        train_ok(&asym, &dir.join(name), false, None);
        arows.push(rows(&dir.join(name)));
    }
    assert_eq!(arows[0].len(), 2);
    assert_ne!(arows[0][0].value_loss.0, runs[0][0].value_loss.0);
    assert_eq!(
        arows[0].iter().map(untimed).collect::<Vec<_>>(),
        arows[1].iter().map(untimed).collect::<Vec<_>>()
    );
    // and is refused for a state-vector policy, naming the field
    let bad = dir.join("bad.toml");
    let text = std::fs::read_to_string(&asym)
        .unwrap()
        .replace("observation = \"pixels\"", "observation = \"state\"");
    std::fs::write(&bad, text).unwrap();
    let err = train_err(&bad, &dir.join("e"));
    assert!(err.contains("ppo.critic"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn training_on_generated_tracks_changes_track_every_few_updates_and_reproduces() {
    let dir = std::env::temp_dir().join(format!("griplimit-train-gen-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // with reward scaling: a resume at a track change drops the abandoned episodes' returns too
    let base = std::fs::read_to_string(tiny_config(&dir, 3))
        .unwrap()
        .replace("reward_scaling = \"none\"", "reward_scaling = \"return_std\"");
    assert!(base.contains("return_std"));
    let text = format!(
        "{base}\n[tracks]\nkind = \"generated\"\nseed = 40\nlength_m = 1500.0\ndifficulty = 0.3\nevery_updates = 2\n"
    );
    let cfg = dir.join("gen.toml");
    std::fs::write(&cfg, &text).unwrap();
    let train = |name: &str| {
        let run = dir.join(name);
        let out =
            bin().args(["train", "--config"]).arg(&cfg).arg("--out").arg(&run).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        run
    };
    let a = train("a");
    // 4 updates, a track every 2: the run folder keeps the two generated tracks
    let tracks: Vec<String> = {
        let mut v: Vec<String> = std::fs::read_dir(a.join("tracks"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    assert_eq!(tracks, ["train_00000.toml", "train_00001.toml"]);
    let t0 = std::fs::read_to_string(a.join("tracks/train_00000.toml")).unwrap();
    let t1 = std::fs::read_to_string(a.join("tracks/train_00001.toml")).unwrap();
    assert!(t0.contains("--seed 40") && t1.contains("--seed 41") && t0 != t1);
    // the test episodes ran (on [env] track, the oval, which the agent did not train on)
    assert!(std::fs::read_dir(a.join("tests")).unwrap().count() > 0);
    // the same run file, the same numbers
    let b = train("b");
    let (ra, rb) = (rows(&a), rows(&b));
    assert_eq!(ra.len(), 4);
    assert_eq!(
        ra.iter().map(untimed).collect::<Vec<_>>(),
        rb.iter().map(untimed).collect::<Vec<_>>()
    );
    // stopped after updates 1 and 2 (mid-track, then just before a track change) and resumed:
    // the same numbers again
    let c = dir.join("c");
    train_ok(&cfg, &c, false, Some(64));
    train_ok(&cfg, &c, true, Some(64));
    train_ok(&cfg, &c, true, None);
    assert_resumed_rows(&ra, &rows(&c), cfg!(feature = "tch"));
    // eval on a track given on the command line
    let out = bin()
        .args(["eval", "--checkpoint"])
        .arg(a.join("checkpoint"))
        .args(["--track", "tracks/skidpad.toml"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(a.join("eval_skidpad").is_dir());
    // a bad schedule names its field
    std::fs::write(&cfg, text.replace("every_updates = 2", "every_updates = 0")).unwrap();
    let err = train_err(&cfg, &dir.join("bad"));
    assert!(err.contains("tracks.every_updates"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// `kill -9` at a moment nobody chose, then `--resume`: the run logs the same numbers and ends with
/// the same model as one never interrupted (the checkpoint holds the environments' state).
#[test]
fn a_run_killed_and_resumed_matches_an_uninterrupted_one() {
    let dir = std::env::temp_dir().join(format!("griplimit-kill-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // with the reward scaling on and the pedal noise correlated in time: their state (the
    // return statistics, each instance's noise) must come back bit for bit too
    let (cfg, text) = tiny_scaled_config(&dir, 9, 1024);
    let run = dir.join("run");
    // on flex, whatever the build: bit for bit (libtorch rounds differently after a load)
    let mut child = bin()
        .args(["train", "--backend", "flex", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&run)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // wait for the checkpoint of update 3, then SIGKILL
    let state = run.join("checkpoint/state.json");
    let t0 = std::time::Instant::now();
    loop {
        let step = std::fs::read_to_string(&state)
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .and_then(|v| v["global_step"].as_u64())
            .unwrap_or(0);
        if step >= 192 {
            break;
        }
        assert!(child.try_wait().unwrap().is_none(), "the run ended before it was killed");
        assert!(t0.elapsed().as_secs() < 300, "no checkpoint after 300 s");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let before = rows(&run).len();
    assert!(before < 16, "killed before the end: {before} rows");
    train_ok_with(&cfg, &run, true, None, &["--backend", "flex"]);
    let straight = dir.join("straight");
    train_ok_with(&cfg, &straight, false, None, &["--backend", "flex"]);
    let (a, b) = (rows(&run), rows(&straight));
    assert_eq!(a.len(), 16);
    assert_same_rows(&a, &b);
    assert_same_model(&run, &straight);
    // the episodes the killed run logged after its checkpoint were cut, then logged again once
    assert!(!read_episodes(&straight.join("episodes.csv")).unwrap().is_empty());
    let (x, y) = (run.join("episodes.csv"), straight.join("episodes.csv"));
    assert!(std::fs::read(&x).unwrap() == std::fs::read(&y).unwrap(), "{x:?} differs from {y:?}");
    // and the scaling is on: without it the first update's value loss is another
    let plain = dir.join("plain.toml");
    std::fs::write(&plain, text.replace("\"return_std\"", "\"none\"")).unwrap();
    let p = dir.join("unscaled");
    train_ok_with(&plain, &p, false, Some(64), &["--backend", "flex"]);
    assert_ne!(rows(&p)[0].value_loss.0, b[0].value_loss.0);
    assert_eq!(
        rows(&p)[0].mean_return.0.to_bits(),
        b[0].mean_return.0.to_bits(),
        "logged returns are the env's"
    );
    // and the noise is correlated: with independent draws the first update learns otherwise
    let white = dir.join("white.toml");
    std::fs::write(&white, text.replace("[0.9, 0.0]", "[0.0, 0.0]")).unwrap();
    let w = dir.join("white");
    train_ok_with(&white, &w, false, Some(64), &["--backend", "flex"]);
    assert_ne!(rows(&w)[0].policy_loss.0, b[0].policy_loss.0);
    // a correlation of 1 (noise that never changes) is refused by name
    std::fs::write(&white, text.replace("[0.9, 0.0]", "[1.0, 0.0]")).unwrap();
    let err = train_err(&white, &dir.join("bad"));
    assert!(err.contains("ppo.action_noise_correlation[0]"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// `env.finish_truncates` changes what the critic learns at a finish (a bootstrap instead of a
/// terminal value), not the first update's episodes: the same finishes, another value loss.
#[test]
fn finishes_as_truncations_bootstrap_the_critic() {
    let dir = std::env::temp_dir().join(format!("griplimit-fintrunc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let base = std::fs::read_to_string(tiny_config(&dir, 2))
        .unwrap()
        // a "lap" of 5 m of the 677 m oval, so training episodes finish
        .replace("finish_margin_m = 5.0", "finish_margin_m = 672.0");
    let mut runs = Vec::new();
    for (name, text) in [
        ("terminal", base.clone()),
        ("truncated", base.replace("instances = 2", "instances = 2\nfinish_truncates = true")),
    ] {
        assert!(
            text.contains("672.0") && (name == "terminal") != text.contains("finish_truncates")
        );
        let cfg = dir.join(format!("{name}.toml"));
        std::fs::write(&cfg, text).unwrap();
        train_ok(&cfg, &dir.join(name), false, None);
        runs.push(rows(&dir.join(name)));
    }
    let finished = |r: &[ProgressRow]| r.iter().map(|x| x.ends_finished).collect::<Vec<_>>();
    assert!(finished(&runs[0]).iter().sum::<u64>() > 0, "no training episode finished");
    // the first update's episodes are the same, and a finish is still counted as one
    assert_eq!(finished(&runs[0])[0], finished(&runs[1])[0]);
    assert_eq!(runs[0][0].ends_truncated, runs[1][0].ends_truncated);
    let vloss = |r: &[ProgressRow]| r.iter().map(|x| x.value_loss.0).collect::<Vec<_>>();
    assert_ne!(vloss(&runs[0])[0], vloss(&runs[1])[0], "the value targets did not change");
    std::fs::remove_dir_all(&dir).ok();
}

/// The fastest test lap's policy is kept in `best_lap/`, which `eval --checkpoint` reads, and the
/// fastest clean lap's in `best_clean_lap/`.
#[test]
fn the_fastest_test_lap_keeps_its_policy() {
    let dir = std::env::temp_dir().join(format!("griplimit-best-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = tiny_config(&dir, 4);
    // a "lap" of 5 m of the 677 m oval, so the tiny run's test episodes finish; and from the
    // first one, the learning rate of `ppo.lr_after_first_lap`
    let text = std::fs::read_to_string(&cfg)
        .unwrap()
        .replace("finish_margin_m = 5.0", "finish_margin_m = 672.0");
    assert!(text.contains("672.0"));
    let text = format!(
        "{text}\n[ppo.lr_after_first_lap]\nlr_start = 3e-5\nlr_end = 1e-5\ndecay_steps = 128\n"
    );
    std::fs::write(&cfg, text).unwrap();
    let run = dir.join("run");
    train_ok(&cfg, &run, false, None);
    let laps: Vec<f64> =
        rows(&run).iter().map(|r| r.test_lap_time_s.0).filter(|t| t.is_finite()).collect();
    assert!(!laps.is_empty(), "no test lap finished");
    let all = rows(&run);
    let lap_row = all.iter().position(|r| r.test_lap_time_s.0.is_finite()).unwrap();
    assert!(lap_row + 1 < all.len(), "no update after the first lap");
    let first_lap_step = all[lap_row].global_step;
    for (i, r) in all.iter().enumerate() {
        let lr = r.learning_rate.0;
        if i <= lap_row {
            assert!(lr > 3e-5, "update {}: {lr} before the first lap", r.update);
        } else {
            let from = all[i - 1].global_step - first_lap_step;
            let want = 3e-5 + (from as f64 / 128.0).min(1.0) * (1e-5 - 3e-5);
            assert!((lr - want).abs() < 1e-12, "update {}: {lr}, expected {want}", r.update);
        }
    }
    let best = laps.iter().cloned().fold(f64::INFINITY, f64::min);
    let state: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("checkpoint/state.json")).unwrap())
            .unwrap();
    assert_eq!(state["best_lap_s"].as_f64(), Some(best));
    assert!(run.join("best_lap/model.bpk").exists());
    // the fastest lap plotted beside the latest test
    assert!(run.join("best_test_lap.png").is_file() && run.join("test_lap.png").is_file());
    // every finished test lap has its time lost per corner, against the QSS lap on the line
    let (mut finished, mut fastest_clean) = (0, None);
    for e in std::fs::read_dir(run.join("tests")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|x| x != "json") {
            continue;
        }
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
        let corners =
            p.with_file_name(format!("{}_corners.csv", p.file_stem().unwrap().to_string_lossy()));
        if summary["termination"] != "finished" {
            assert!(!corners.exists(), "{}", corners.display());
            continue;
        }
        finished += 1;
        let (pos, damage) =
            (summary["max_abs_track_pos"].as_f64().unwrap(), summary["damage"].as_f64().unwrap());
        if pos <= 1.0 && damage == 0.0 {
            let t = summary["lap_time_s"].as_f64().unwrap();
            fastest_clean = Some(fastest_clean.map_or(t, |b: f64| b.min(t)));
        }
        let mut rd = csv::Reader::from_path(&corners).unwrap();
        let rows: Vec<(String, f64, f64, f64)> = rd
            .records()
            .map(|r| {
                let r = r.unwrap();
                let f = |i: usize| r[i].parse::<f64>().unwrap();
                (r[0].to_string(), f(3), f(4), f(5))
            })
            .collect();
        assert_eq!(
            rows.iter().map(|r| r.0.as_str()).collect::<Vec<_>>(),
            ["turn1", "turn2"],
            "{}",
            corners.display()
        );
        let reference: f64 = rows.iter().map(|r| r.2).sum();
        assert!((8.0..30.0).contains(&reference), "the oval's QSS line lap: {reference} s");
        for (name, time_s, reference_s, loss_s) in &rows {
            assert!(time_s.is_finite() && *time_s > 0.0, "{name}: {time_s}");
            assert!((loss_s - (time_s - reference_s)).abs() < 1e-9, "{name}");
        }
    }
    assert!(finished >= 1);
    // the fastest clean lap (|track_pos| <= 1, no damage) and its policy, kept apart
    assert_eq!(state["best_clean_lap_s"].as_f64(), fastest_clean);
    assert_eq!(run.join("best_clean_lap/model.bpk").exists(), fastest_clean.is_some());
    // a policy folder's first eval episode is the test episode's start and seed: its lap again
    let eval_lap = |folder: &str, lap_s: f64| {
        let out = bin()
            .args(["eval", "--checkpoint"])
            .arg(run.join(folder))
            .args(["--episodes", "1"])
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(text.contains(&format!("lap time {lap_s:.2} s")), "{folder}: {text}");
    };
    eval_lap("best_lap", best);
    // recorded beside the run's own eval/, not over it
    assert!(run.join("eval_best_lap/test_0000000000.json").is_file());
    // and the fastest clean lap's (whether its folder was written or linked from best_lap/, when
    // that lap was also the fastest)
    if let Some(clean) = fastest_clean {
        let state: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(run.join("best_clean_lap/state.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(state["best_clean_lap_s"].as_f64(), Some(clean));
        eval_lap("best_clean_lap", clean);
    }
    // a best_lap/ folder is a snapshot between checkpoints: no branch starts from it
    let o = bin()
        .args(["train", "--backend", "flex", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(dir.join("from_best"))
        .arg("--branch-from")
        .arg(run.join("best_lap"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("best_lap/"), "{err}");
    assert!(!dir.join("from_best").exists(), "a refused branch wrote its folder");
    std::fs::remove_dir_all(&dir).ok();
}

/// `train --branch-from`: with the run file unchanged, a branch from a checkpoint trains exactly as
/// the source run went on (network, optimiser, reward scaler, environments and noise carried
/// over); with another rate it holds the source's rows to the checkpoint and its own after.
#[test]
fn a_branch_continues_a_run_from_its_checkpoint() {
    let dir = std::env::temp_dir().join(format!("griplimit-branch-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (cfg, text) = tiny_scaled_config(&dir, 5, 512);
    let flex = ["--backend", "flex"];
    let straight = dir.join("straight");
    train_ok_with(&cfg, &straight, false, None, &flex);
    let source = dir.join("source");
    train_ok_with(&cfg, &source, false, Some(256), &flex);
    let checkpoint = source.join("checkpoint");
    let from = ["--backend", "flex", "--branch-from", checkpoint.to_str().unwrap()];
    // unchanged: the uninterrupted run's rows, episodes and model, bit for bit
    let same = dir.join("same");
    train_ok_with(&cfg, &same, false, None, &from);
    let (a, b) = (rows(&same), rows(&straight));
    assert_eq!(a.len(), 8);
    assert_same_rows(&a, &b);
    assert_same_model(&same, &straight);
    let (x, y) = (same.join("episodes.csv"), straight.join("episodes.csv"));
    assert!(std::fs::read(&x).unwrap() == std::fs::read(&y).unwrap(), "{x:?} differs from {y:?}");
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(same.join("branched_from.json")).unwrap())
            .unwrap();
    assert_eq!(record["global_step"].as_u64(), Some(256));
    // the source's tests to the checkpoint are there, and the branch's own after it
    let tests = |run: &Path| {
        let mut v: Vec<String> = std::fs::read_dir(run.join("tests"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    assert_eq!(tests(&same), tests(&straight));
    // another rate: the same rows to the checkpoint, then the branch's rate
    let lr_cfg = dir.join("lr.toml");
    std::fs::write(&lr_cfg, text.replace("lr_start = 1e-3", "lr_start = 2e-3")).unwrap();
    let other = dir.join("other");
    train_ok_with(&lr_cfg, &other, false, None, &from);
    let c = rows(&other);
    assert_eq!(c.len(), 8);
    assert_same_rows(&c[..4], &b[..4]);
    for (x, y) in c[4..].iter().zip(&b[4..]) {
        assert!(x.learning_rate.0 > y.learning_rate.0, "update {}: {x:?}", x.update);
    }
    assert!(std::fs::read_to_string(other.join("config.toml")).unwrap().contains("2e-3"));
    assert_eq!(c.last().unwrap().global_step, 512);
    // the source is untouched by its branches: resumed, it ends as the uninterrupted run too
    train_ok_with(&cfg, &source, true, None, &flex);
    assert_same_model(&source, &straight);
    // refused: a changed [env], an --out that holds a run, a folder that is not a run's
    let env_cfg = dir.join("env.toml");
    std::fs::write(&env_cfg, text.replace("instances = 2", "instances = 3")).unwrap();
    let fail = |cfg: &Path, out: &Path, src: &Path| {
        let o = bin()
            .args(["train", "--backend", "flex", "--config"])
            .arg(cfg)
            .arg("--out")
            .arg(out)
            .arg("--branch-from")
            .arg(src)
            .output()
            .unwrap();
        assert!(!o.status.success(), "expected a failure");
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let err = fail(&env_cfg, &dir.join("bad_env"), &checkpoint);
    assert!(err.contains("[env]") && err.contains("--branch-from"), "{err}");
    let err = fail(&cfg, &same, &checkpoint);
    assert!(err.contains("already holds a run"), "{err}");
    let err = fail(&cfg, &dir.join("bad_src"), &dir);
    assert!(err.contains("config.toml"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}
