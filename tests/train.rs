//! `griplimit train` end to end on a tiny state-vector run: logs, TensorBoard, test episodes,
//! checkpoints, resume without lost or repeated steps, reproducibility, eval.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_griplimit"));
    c.current_dir(env!("CARGO_MANIFEST_DIR")).env("XDG_RUNTIME_DIR", std::env::temp_dir());
    c
}

fn tiny_config(dir: &Path, seed: u64) -> PathBuf {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/configs/train/oval_state.toml")).unwrap();
    let text = text
        .replace("instances = 8", "instances = 2")
        .replace("max_steps = 1000", "max_steps = 60")
        .replace("total_steps = 400_000", "total_steps = 256")
        .replace("n_steps = 256", "n_steps = 32")
        .replace("minibatch_size = 512", "minibatch_size = 32")
        .replace("epochs = 10", "epochs = 1")
        .replace("test_every_steps = 10_000", "test_every_steps = 64")
        .replace("test_max_steps = 1000", "test_max_steps = 60")
        .replace("checkpoint_every_updates = 10", "checkpoint_every_updates = 1")
        .replace("seed = 1", &format!("seed = {seed}"));
    let p = dir.join(format!("tiny_{seed}.toml"));
    std::fs::write(&p, text).unwrap();
    p
}

/// Columns of progress.csv that are timings: wall_s, steps_per_s, env_s, policy_s, learn_s, test_s.
fn timing(c: usize) -> bool {
    c == 2 || c == 3 || (17..=20).contains(&c)
}

fn rows(run: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(run.join("progress.csv")).unwrap().lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect()
}

#[test]
fn train_logs_checkpoints_resumes_and_reproduces() {
    let dir = std::env::temp_dir().join(format!("griplimit-train-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = tiny_config(&dir, 5);
    let run = dir.join("run");
    // first half: stop after 128 steps (2 updates of 2 × 32)
    let out = bin().args(["train", "--config"]).arg(&cfg).arg("--out").arg(&run).args(["--max-steps", "128"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(rows(&run).len(), 2);
    // a second `train` into the same folder without --resume is refused
    let out = bin().args(["train", "--config"]).arg(&cfg).arg("--out").arg(&run).output().unwrap();
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("--resume"));
    // a changed run file cannot resume this run
    let other = tiny_config(&dir, 6);
    let out = bin().args(["train", "--resume", "--config"]).arg(&other).arg("--out").arg(&run).output().unwrap();
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("differs"));
    // resume to the end
    let out = bin().args(["train", "--resume", "--config"]).arg(&cfg).arg("--out").arg(&run).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r = rows(&run);
    assert_eq!(r.len(), 4);
    // update numbers 1..4 and steps 64, 128, 192, 256: nothing lost, nothing repeated
    for (k, row) in r.iter().enumerate() {
        assert_eq!(row[0] as usize, k + 1);
        assert_eq!(row[1] as u64, 64 * (k as u64 + 1));
    }
    // every diagnostic column is logged
    let header = std::fs::read_to_string(run.join("progress.csv")).unwrap().lines().next().unwrap().to_string();
    for c in ["mean_return", "policy_loss", "value_loss", "entropy", "approx_kl", "clip_frac", "explained_variance", "steps_per_s", "learning_rate", "test_distance_m", "grad_steps", "ends_off_track"] {
        assert!(header.contains(c), "{c}");
    }
    // every training episode that ended is counted under one reason
    for row in &r {
        assert_eq!(row[22..29].iter().sum::<f64>(), row[5], "episodes vs their ends: {row:?}");
    }
    let state: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(run.join("checkpoint/state.json")).unwrap()).unwrap();
    assert_eq!(state["global_step"], 256);
    assert!(run.join("checkpoint/model.bpk").exists() && run.join("checkpoint/optim.bpk").exists());
    assert!(!run.join("checkpoint.tmp").exists());
    // TensorBoard scalars
    let ev = std::fs::read_dir(&run).unwrap().map(|e| e.unwrap().path()).find(|p| p.to_string_lossy().contains("tfevents")).unwrap();
    let sc = griplimit::ppo::tensorboard::read_scalars(&ev).unwrap();
    let kl: Vec<u64> = sc.iter().filter(|s| s.1 == "losses/approx_kl").map(|s| s.0).collect();
    assert_eq!(kl, vec![64, 128, 192, 256]);
    // test episodes every 64 steps, recorded, and the learning plot
    let tests = std::fs::read_dir(run.join("tests")).unwrap().count();
    assert!(tests >= 8, "{tests} test files");
    assert!(run.join("learning.png").exists() && run.join("test_lap.png").exists());
    // the learning plot from the recorded run, as SVG; and a run folder without progress is refused
    let svg = dir.join("learning.svg");
    let out = bin().args(["plot", "learning", "--run"]).arg(&run).arg("--out").arg(&svg).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("Distance reached by the test episode") && text.contains("training steps"));
    let out = bin().args(["plot", "learning", "--run"]).arg(&dir).arg("--out").arg(&svg).output().unwrap();
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("progress.csv"));
    // eval of the checkpoint
    let out = bin().args(["eval", "--checkpoint"]).arg(run.join("checkpoint")).args(["--episodes", "1"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("episode 0: distance"));

    // the same seed and config give the same training: two uninterrupted runs agree bit for bit,
    // and agree with the interrupted one up to the interruption (after it, the episodes that were in
    // flight restart as fresh episodes)
    let same = |a: &Vec<f64>, b: &Vec<f64>| (0..a.len()).filter(|&c| !timing(c)).all(|c| a[c].to_bits() == b[c].to_bits() || (a[c].is_nan() && b[c].is_nan()));
    let mut straight = Vec::new();
    for name in ["run2", "run3"] {
        let p = dir.join(name);
        let out = bin().args(["train", "--config"]).arg(&cfg).arg("--out").arg(&p).output().unwrap();
        assert!(out.status.success());
        straight.push(rows(&p));
    }
    assert!(r[..2].iter().zip(&straight[0][..2]).all(|(a, b)| same(a, b)), "the interrupted run diverged before the interruption");
    let (r, r2) = (&straight[0], &straight[1]);
    for (a, b) in r.iter().zip(r2) {
        for c in (0..a.len()).filter(|&c| !timing(c)) {
            assert!(a[c].to_bits() == b[c].to_bits() || (a[c].is_nan() && b[c].is_nan()), "column {c}: {} vs {}", a[c], b[c]);
        }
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
    let out = bin().args(["train", "--config"]).arg(&cfg).arg("--out").arg(&run).args(["--max-steps", "128"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // keep the checkpoint of update 2, train update 3, then put the old checkpoint back: the state
    // a crash between two checkpoints leaves
    let copy = dir.join("checkpoint-2");
    std::fs::create_dir_all(&copy).unwrap();
    for f in std::fs::read_dir(run.join("checkpoint")).unwrap() {
        let f = f.unwrap().path();
        std::fs::copy(&f, copy.join(f.file_name().unwrap())).unwrap();
    }
    let out = bin().args(["train", "--resume", "--config"]).arg(&cfg).arg("--out").arg(&run).args(["--max-steps", "64"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(rows(&run).len(), 3);
    std::fs::remove_dir_all(run.join("checkpoint")).unwrap();
    std::fs::rename(&copy, run.join("checkpoint")).unwrap();
    let out = bin().args(["train", "--resume", "--config"]).arg(&cfg).arg("--out").arg(&run).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let updates: Vec<u64> = rows(&run).iter().map(|r| r[0] as u64).collect();
    assert_eq!(updates, vec![1, 2, 3, 4]);
    let ev = std::fs::read_dir(&run).unwrap().map(|e| e.unwrap().path()).find(|p| p.to_string_lossy().contains("tfevents")).unwrap();
    let kl: Vec<u64> = griplimit::ppo::tensorboard::read_scalars(&ev).unwrap().into_iter().filter(|s| s.1 == "losses/approx_kl").map(|s| s.0).collect();
    assert_eq!(kl, vec![64, 128, 192, 256]);
    // a progress.csv of another layout cannot be continued
    let text = std::fs::read_to_string(run.join("progress.csv")).unwrap();
    std::fs::write(run.join("progress.csv"), text.replacen("update,", "update_old,", 1)).unwrap();
    let out = bin().args(["train", "--resume", "--config"]).arg(&cfg).arg("--out").arg(&run).output().unwrap();
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("other columns"), "{}", String::from_utf8_lossy(&out.stderr));
    // one written by an earlier version with fewer columns is extended and the run goes on
    let old: String = text.lines().map(|l| l.split(',').take(22).collect::<Vec<_>>().join(",") + "\n").collect();
    std::fs::write(run.join("progress.csv"), &old).unwrap();
    let st: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(run.join("checkpoint/state.json")).unwrap()).unwrap();
    let mut st = st.as_object().unwrap().clone();
    st.remove("progress_bytes"); // and its checkpoint predates the recorded log lengths
    std::fs::write(run.join("checkpoint/state.json"), serde_json::to_string(&st).unwrap()).unwrap();
    let out = bin().args(["train", "--resume", "--config"]).arg(&cfg).arg("--out").arg(&run).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let upgraded = rows(&run);
    assert!(upgraded.iter().all(|r| r.len() == 29));
    assert!(upgraded[..4].iter().all(|r| r[22].is_nan()) && upgraded[4..].iter().all(|r| !r[22].is_nan()));
    std::fs::write(run.join("progress.csv"), text).unwrap();
    // each (re)start is logged with its backend
    let sessions = std::fs::read_to_string(run.join("sessions.csv")).unwrap();
    assert_eq!(sessions.lines().count(), 5, "{sessions}");
    let backend = if cfg!(feature = "tch") { ",tch-cpu," } else { ",flex," };
    assert!(sessions.lines().skip(1).all(|l| l.contains(backend)), "{sessions}");
    // an attempt that crashed before its first checkpoint leaves logs but no run: a new `train`
    // starts them anew
    std::fs::remove_dir_all(run.join("checkpoint")).unwrap();
    let out = bin().args(["train", "--config"]).arg(&cfg).arg("--out").arg(&run).args(["--max-steps", "64"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(rows(&run).iter().map(|r| r[0] as u64).collect::<Vec<_>>(), vec![1]);
    assert_eq!(std::fs::read_to_string(run.join("sessions.csv")).unwrap().lines().count(), 2);
    std::fs::remove_dir_all(&dir).ok();
}

/// `target_kl` stops an update's gradient steps early; `grad_steps` logs how many were taken.
#[test]
fn target_kl_stops_the_update_early() {
    let dir = std::env::temp_dir().join(format!("griplimit-kl-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let base = std::fs::read_to_string(tiny_config(&dir, 9)).unwrap().replace("epochs = 1", "epochs = 4");
    let mut steps = Vec::new();
    for (name, kl) in [("off", "0.0"), ("tight", "1e-9")] {
        let cfg = dir.join(format!("{name}.toml"));
        std::fs::write(&cfg, base.replace("target_kl = 0.0", &format!("target_kl = {kl}"))).unwrap();
        let run = dir.join(name);
        let out = bin().args(["train", "--config"]).arg(&cfg).arg("--out").arg(&run).args(["--max-steps", "128"]).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        steps.push(rows(&run).iter().map(|r| r[21] as u64).collect::<Vec<_>>());
    }
    // 64 samples a rollout in minibatches of 32, 4 epochs: 8 steps; a tight target stops after the
    // first minibatch whose policy has moved
    assert_eq!(steps[0], vec![8, 8]);
    assert!(steps[1].iter().all(|&n| (1..=2).contains(&n)), "{:?}", steps[1]);
    std::fs::remove_dir_all(&dir).ok();
}

/// A pixel run (camera frames, the paper's CNN, frames kept as bytes in the rollout) trains and
/// reproduces itself bit for bit.
#[test]
fn a_pixel_run_trains_and_reproduces() {
    let dir = std::env::temp_dir().join(format!("griplimit-train-px-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/configs/train/oval_pixels.toml")).unwrap();
    let text = text
        .replace("instances = 16", "instances = 2")
        .replace("total_steps = 2_000_000", "total_steps = 32")
        .replace("n_steps = 128", "n_steps = 8")
        .replace("minibatch_size = 512", "minibatch_size = 8")
        .replace("epochs = 4", "epochs = 2")
        .replace("test_every_steps = 10_000", "test_every_steps = 1_000_000");
    assert!(text.contains("instances = 2") && text.contains("n_steps = 8") && text.contains("minibatch_size = 8"));
    let cfg = dir.join("tiny_pixels.toml");
    std::fs::write(&cfg, text).unwrap();
    let mut runs = Vec::new();
    for name in ["a", "b"] {
        let p = dir.join(name);
        let out = bin().args(["train", "--config"]).arg(&cfg).arg("--out").arg(&p).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        runs.push(rows(&p));
    }
    assert_eq!(runs[0].len(), 2);
    // 2 updates of 2 epochs of 2 minibatches, and the policy moved
    assert!(runs[0].iter().all(|r| r[21] == 4.0), "{:?}", runs[0]);
    assert!(runs[0][1][12].abs() > 0.0, "approx_kl is zero: the network did not change");
    for (a, b) in runs[0].iter().zip(&runs[1]) {
        for c in (0..a.len()).filter(|&c| !timing(c)) {
            assert!(a[c].to_bits() == b[c].to_bits() || (a[c].is_nan() && b[c].is_nan()), "column {c}: {} vs {}", a[c], b[c]);
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}
