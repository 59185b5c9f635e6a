//! `griplimit imitate` (DAgger from the racing driver) end to end on a tiny state-vector run on the
//! oval: the fit moves the policy towards the expert, the expert's share falls by round, a resumed
//! run ends with the same policy, eval reads its checkpoint, `train --init-from` starts from it, and
//! bad settings are refused by name.

use std::path::{Path, PathBuf};

mod common;
use common::{bin, tiny_oval_state};

/// configs/train/oval_state.toml made tiny, with an `[imitation]` table of `rounds` rounds.
fn tiny_config(dir: &Path, name: &str, imitation: &str) -> PathBuf {
    let text = tiny_oval_state(200, 128);
    let p = dir.join(format!("{name}.toml"));
    std::fs::write(&p, format!("{text}\n{imitation}\n")).unwrap();
    p
}

const IMITATION: &str = "[imitation]
expert = \"racing\"
rounds = 3
steps_per_round = 400
beta_decay = 0.5
epochs = 4
minibatch_size = 64
lr = 1e-3";

fn imitate(cfg: &Path, out: &Path, resume: bool) -> std::process::Output {
    let mut c = bin();
    c.args(["imitate", "--backend", "flex", "--config"]).arg(cfg).arg("--out").arg(out);
    if resume {
        c.arg("--resume");
    }
    c.output().unwrap()
}

fn imitate_ok(cfg: &Path, out: &Path, resume: bool) {
    let o = imitate(cfg, out, resume);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// `imitation.csv` as rows of cells, without the wall-time column.
fn untimed_rows(out: &Path) -> Vec<Vec<String>> {
    let mut r = csv::Reader::from_path(out.join("imitation.csv")).unwrap();
    let wall = r.headers().unwrap().iter().position(|h| h == "wall_s").unwrap();
    r.records()
        .map(|x| {
            let x = x.unwrap();
            x.iter().enumerate().filter(|(i, _)| *i != wall).map(|(_, c)| c.to_string()).collect()
        })
        .collect()
}

fn cell(rows: &[Vec<String>], out: &Path, row: usize, name: &str) -> f64 {
    let r = csv::Reader::from_path(out.join("imitation.csv")).unwrap().headers().unwrap().clone();
    let i = r.iter().filter(|h| *h != "wall_s").position(|h| h == name).unwrap();
    rows[row][i].parse().unwrap()
}

#[test]
fn dagger_fits_the_expert_resumes_and_starts_a_ppo_run() {
    let dir = std::env::temp_dir().join(format!("griplimit-imitate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = tiny_config(&dir, "tiny", IMITATION);
    let (a, b) = (dir.join("a"), dir.join("b"));
    imitate_ok(&cfg, &a, false);
    let rows = untimed_rows(&a);
    assert_eq!(rows.len(), 3);
    // round 0 is behaviour cloning: the expert drives every step; then about β = 0.5, 0.25
    assert_eq!(cell(&rows, &a, 0, "expert_share"), 1.0);
    let share1 = cell(&rows, &a, 1, "expert_share");
    assert!((0.35..0.65).contains(&share1), "expert share of round 1: {share1}");
    assert!(cell(&rows, &a, 2, "expert_share") < share1);
    // the data grows by a round's steps; the fit brings the untrained policy's error down
    assert_eq!(cell(&rows, &a, 2, "samples"), 1200.0);
    let (before, after) = (cell(&rows, &a, 0, "loss_new"), cell(&rows, &a, 0, "loss"));
    assert!(after < 0.5 * before, "round 0: loss {after} after the fit, {before} before");
    assert!(std::fs::metadata(a.join("imitation.png")).unwrap().len() > 10_000);
    for k in 0..3 {
        assert!(a.join(format!("round_{k:02}/model.bpk")).exists());
        assert!(a.join(format!("tests/test_{k:010}.csv")).exists());
    }
    // the same again, interrupted after round 1 and resumed: the same rows and the same policy
    imitate_ok(&cfg, &b, false);
    std::fs::remove_dir_all(b.join("round_02")).unwrap();
    std::fs::remove_dir_all(b.join("checkpoint")).unwrap();
    imitate_ok(&cfg, &b, true);
    assert_eq!(untimed_rows(&b), rows);
    for f in ["round_02/model.bpk", "checkpoint/model.bpk"] {
        assert!(std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap(), "{f}");
    }
    // a resumed run may be given more rounds, and round 3 follows; other changes are refused
    let more = tiny_config(&dir, "more", &IMITATION.replace("rounds = 3", "rounds = 4"));
    imitate_ok(&more, &b, true);
    let longer = untimed_rows(&b);
    assert_eq!(longer.len(), 4);
    assert_eq!(longer[..3], rows[..]);
    assert!(b.join("round_03/model.bpk").exists());
    let other = tiny_config(&dir, "other", &IMITATION.replace("epochs = 4", "epochs = 5"));
    let o = imitate(&other, &b, true);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("imitation.rounds"));
    let fewer = tiny_config(&dir, "fewer", &IMITATION.replace("rounds = 3", "rounds = 2"));
    let o = imitate(&fewer, &b, true);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("4 rounds are kept"));
    // a second start into the same folder is refused
    let o = imitate(&cfg, &a, false);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--resume"));
    // eval reads the imitation run's checkpoint: its test episode is round 2's
    let o = bin()
        .args(["eval", "--backend", "flex", "--checkpoint"])
        .arg(a.join("checkpoint"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    let d = cell(&rows, &a, 2, "test_distance_m");
    assert!(text.contains(&format!("distance {d:.1} m")), "eval: {text}\nround 2: {d}");
    // train --init-from starts PPO from that network: another run than from scratch, reproducible
    let train = |out: &Path, init: Option<&Path>| {
        let mut c = bin();
        c.args(["train", "--backend", "flex", "--config"]).arg(&cfg).arg("--out").arg(out);
        if let Some(p) = init {
            c.arg("--init-from").arg(p);
        }
        let o = c.output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read_to_string(out.join("progress.csv")).unwrap()
    };
    // progress.csv without its timings
    let untimed = |t: String| -> Vec<String> {
        let timed = ["wall_s", "steps_per_s", "env_s", "policy_s", "learn_s", "test_s"];
        let head: Vec<&str> = t.lines().next().unwrap().split(',').collect();
        t.lines()
            .map(|l| {
                let cells = l.split(',').zip(&head).filter(|(_, h)| !timed.contains(h));
                cells.map(|(c, _)| c).collect::<Vec<_>>().join(",")
            })
            .collect()
    };
    let scratch = untimed(train(&dir.join("s"), None));
    let init1 = untimed(train(&dir.join("i1"), Some(&a.join("checkpoint"))));
    let init2 = untimed(train(&dir.join("i2"), Some(&a.join("checkpoint"))));
    assert!(init1.len() > 2, "{init1:?}");
    assert_eq!(init1, init2);
    assert_ne!(init1, scratch);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_imitation_settings_are_refused_by_name() {
    let dir = std::env::temp_dir().join(format!("griplimit-imitate-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = tiny_config(&dir, "bad", &IMITATION.replace("beta_decay = 0.5", "beta_decay = 1.5"));
    let o = imitate(&bad, &dir.join("x"), false);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("imitation.beta_decay") && err.contains("bad.toml"), "{err}");
    let expert = tiny_config(&dir, "expert", &IMITATION.replace("\"racing\"", "\"rally\""));
    let err = String::from_utf8_lossy(&imitate(&expert, &dir.join("y"), false).stderr).into_owned();
    assert!(err.contains("imitation.expert") && err.contains("racing"), "{err}");
    let none = tiny_config(&dir, "none", "");
    let err = String::from_utf8_lossy(&imitate(&none, &dir.join("z"), false).stderr).into_owned();
    assert!(err.contains("[imitation]") && err.contains("none.toml"), "{err}");
    // --init-from a folder without a network names the file
    let o = bin()
        .args(["train", "--backend", "flex", "--config"])
        .arg(&none)
        .arg("--out")
        .arg(dir.join("w"))
        .arg("--init-from")
        .arg(dir.join("nothing"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("nothing") && err.contains("model.bpk"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}
