//! `griplimit train`, `griplimit imitate` and `griplimit eval`.

use anyhow::{Context, Result};
use clap::Args;
use griplimit::env::StartKind;
use griplimit::ppo::{BackendKind, TestAction};
use griplimit::study::manoeuvres::qss_laps;
use griplimit::telemetry::{corner_losses, driving_metrics, lap_between, lap_start_m};
use griplimit::train::{
    RunFile, branch_run, imitate as run_imitation, make_learner, test_episode, train_with_budget,
};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

#[derive(Args)]
pub struct TrainArgs {
    #[arg(long, default_value = "configs/train/paper.toml")]
    config: PathBuf,
    #[arg(long)]
    out: PathBuf,
    #[arg(long)]
    resume: bool,
    /// Stop after this many environment steps in this invocation (the run can be resumed).
    #[arg(long)]
    max_steps: Option<u64>,
    /// The learner's burn backend (docs/training.md, "Backends").
    #[arg(long, value_enum, default_value_t = BackendKind::Auto)]
    backend: BackendKind,
    /// Start a new run from the network in this policy folder (an imitation run's `checkpoint/`,
    /// a run's `best_lap/`); its optimiser state is not taken.
    #[arg(long)]
    init_from: Option<PathBuf>,
    /// Start a new run that continues another from its checkpoint folder (`runs/NAME/checkpoint`):
    /// its network, optimiser, reward scaler, environments, step count and logs to there, under
    /// this run file, which may change `[ppo]` and `[reward]` (docs/training.md, "Branches").
    #[arg(long, value_name = "CHECKPOINT", conflicts_with_all = ["resume", "init_from"])]
    branch_from: Option<PathBuf>,
}

#[derive(Args)]
pub struct ImitateArgs {
    /// A run file with an `[imitation]` table (configs/train/brondehach_pixels_imitation.toml).
    #[arg(long)]
    config: PathBuf,
    #[arg(long)]
    out: PathBuf,
    /// Continue an interrupted imitation run in `--out`.
    #[arg(long)]
    resume: bool,
    /// The learner's burn backend.
    #[arg(long, value_enum, default_value_t = BackendKind::Auto)]
    backend: BackendKind,
}

#[derive(Args)]
pub struct EvalArgs {
    /// A run folder's checkpoint (runs/NAME/checkpoint).
    #[arg(long)]
    checkpoint: PathBuf,
    #[arg(long, default_value_t = 1)]
    episodes: usize,
    /// Run the episodes on this track instead of the run file's `[env] track` (e.g. one the agent
    /// never trained on).
    #[arg(long)]
    track: Option<PathBuf>,
    /// The learner's burn backend.
    #[arg(long, value_enum, default_value_t = BackendKind::Auto)]
    backend: BackendKind,
    /// The episodes' action: the mean (the paper), the expected applied action under the
    /// policy's noise, or draws as in training (docs/training.md, "Test episodes"); default: the
    /// run file's `ppo.test_action`.
    #[arg(long, value_enum)]
    action: Option<TestAction>,
    /// Start every episode from rest on the centreline at this lap distance, m (a standing
    /// start), instead of as the run file's `[env]` says; the telemetry goes to a folder ending
    /// in `_standing`.
    #[arg(long, value_name = "S_M", allow_negative_numbers = true)]
    standing_start: Option<f64>,
    /// Drive each episode two laps (`env.laps = 2`, twice the steps) and time the second, a
    /// flying lap from where the first finished; the telemetry goes to a folder ending in
    /// `_flying`.
    #[arg(long)]
    flying: bool,
}

pub fn train(a: TrainArgs) -> Result<()> {
    let (run, text) = RunFile::load_with_text(&a.config)?;
    let mut learner = make_learner(&run, a.backend)?;
    eprintln!(
        "train: learner on burn backend {} ({} threads)",
        learner.backend().name(),
        learner.backend().threads()
    );
    if let Some(note) = learner.backend().thread_policy_note() {
        eprintln!("note: {note}");
    }
    if let Some(dir) = &a.init_from {
        anyhow::ensure!(!a.resume, "--init-from starts a new run: not with --resume");
        learner.load_model(dir).context("--init-from")?;
    }
    if let Some(source) = &a.branch_from {
        branch_run(source, &a.out, &run, &text)?;
        eprintln!("train: branched {} into {}", source.display(), a.out.display());
    }
    let resume = a.resume || a.branch_from.is_some();
    let stop = stop_on_ctrl_c()?;
    let state =
        train_with_budget(&run, &text, learner.as_mut(), &a.out, resume, &stop, a.max_steps)?;
    griplimit::plot::laps::learning(&a.out, &a.out.join("learning.png"))?;
    println!(
        "{} steps in {} updates, {:.0} s; best test distance {:.0} m; first full lap: {}; fastest: {}; fastest clean: {}",
        state.global_step,
        state.update,
        state.wall_s,
        state.best_test_distance_m,
        state.first_lap_step.map(|s| format!("at {s} steps")).unwrap_or_else(|| "not yet".into()),
        match (state.best_lap_s, state.best_lap_step) {
            (Some(t), Some(s)) => format!("{t:.2} s at {s} steps (policy in best_lap/)"),
            _ => "none".into(),
        },
        match (state.best_clean_lap_s, state.best_clean_lap_step) {
            (Some(t), Some(s)) => format!("{t:.2} s at {s} steps (policy in best_clean_lap/)"),
            _ => "none".into(),
        }
    );
    println!("wrote {} (progress.csv, events, tests/, checkpoint/, learning.png)", a.out.display());
    Ok(())
}

/// A flag that Ctrl-C sets.
fn stop_on_ctrl_c() -> Result<Arc<AtomicBool>> {
    let stop = Arc::new(AtomicBool::new(false));
    let s2 = stop.clone();
    ctrlc::set_handler(move || s2.store(true, Ordering::SeqCst))
        .context("cannot install the Ctrl-C handler")?;
    Ok(stop)
}

pub fn imitate(a: ImitateArgs) -> Result<()> {
    let (run, text) = RunFile::load_with_text(&a.config)?;
    anyhow::ensure!(
        run.imitation.is_some(),
        "{}: no [imitation] table (DAgger's rounds, steps and fit; docs/training.md, \"Imitation\")",
        a.config.display()
    );
    let mut learner = make_learner(&run, a.backend)?;
    eprintln!("imitate: learner on burn backend {}", learner.backend().name());
    let stop = stop_on_ctrl_c()?;
    let rows = run_imitation(&run, &text, learner.as_mut(), &a.out, a.resume, &stop)?;
    griplimit::plot::laps::imitation(&a.out, &a.out.join("imitation.png"))?;
    let laps: Vec<(usize, f64)> =
        rows.iter().filter_map(|r| r.test_lap_time_s.map(|t| (r.round, t))).collect();
    let best = laps.iter().cloned().min_by(|x, y| x.1.total_cmp(&y.1));
    println!(
        "{} rounds; test laps after {} of them{}",
        rows.len(),
        laps.len(),
        best.map_or(String::new(), |(k, t)| format!(
            ", fastest {t:.2} s after round {k} (round_{k:02}/)"
        ))
    );
    println!(
        "wrote {} (imitation.csv, imitation.png, round_NN/, checkpoint/, tests/)",
        a.out.display()
    );
    Ok(())
}

pub fn eval(a: EvalArgs) -> Result<()> {
    let run_dir = a.checkpoint.parent().context("--checkpoint: expected runs/NAME/checkpoint")?;
    let mut run = RunFile::load_with_text(&run_dir.join("config.toml"))?.0;
    if let Some(t) = &a.track {
        run.env.track = t.clone();
    }
    if let Some(s) = a.standing_start {
        anyhow::ensure!(
            s.is_finite() && s >= 0.0,
            "--standing-start: expected a lap distance >= 0 m, got {s}"
        );
        // a line start from rest; the options of random starts do not apply to it
        run.env.start = StartKind::Line;
        run.env.start_s_m = s;
        run.env.failure_start_fraction = 0.0;
        run.env.start_speed_qss_fraction = 0.0;
    }
    if a.flying {
        run.env.laps = 2;
        run.env.max_steps *= 2;
        run.ppo.test_max_steps *= 2;
    }
    let mut learner = make_learner(&run, a.backend)?;
    learner.load(&a.checkpoint)?;
    let shared = run.shared()?;
    // eval/ for the run's checkpoint/, eval_NAME/ for another policy folder (best_lap/), so one
    // policy's episodes never overwrite another's; _ACTION appended for an action other than the
    // mean, then _TRACK for --track, then _standing for --standing-start
    let folder =
        a.checkpoint.file_name().map(|x| x.to_string_lossy().into_owned()).unwrap_or_default();
    let mut name = match folder {
        c if c == "checkpoint" => "eval".to_string(),
        c => format!("eval_{c}"),
    };
    let action = a.action.unwrap_or(run.ppo.test_action);
    if action != TestAction::Mean {
        name.push('_');
        // the name clap takes on the command line (the run file's, too)
        if let Some(v) = clap::ValueEnum::to_possible_value(&action) {
            name.push_str(v.get_name());
        }
    }
    if let Some(t) = &a.track {
        name.push('_');
        name.push_str(&t.file_stem().map(|x| x.to_string_lossy().into_owned()).unwrap_or_default());
    }
    if a.standing_start.is_some() {
        name.push_str("_standing");
    }
    if a.flying {
        name.push_str("_flying");
    }
    let dir = run_dir.join(name);
    // the reference of the time lost per corner: the QSS lap on the minimum-curvature line
    let qss = qss_laps(&shared.track, &shared.car, shared.sim.gravity_mps2);
    let reference = qss.line_trace(&shared.track);
    let (mut laps, mut ends, mut flying) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..a.episodes {
        let test = test_episode(
            learner.as_mut(),
            shared.clone(),
            run.ppo.test_max_steps,
            action,
            &dir,
            k as u64,
            run.ppo.seed + k as u64,
        )?;
        let (ep, m) = (&test.summary, &test.metrics);
        println!(
            "episode {k}: distance {:.1} m, {}, {} steps, termination {}",
            ep.distance_m,
            match ep.lap_time_s {
                Some(t) if a.flying => format!("two laps in {t:.2} s"),
                Some(t) => format!("lap time {t:.2} s"),
                None => "no lap".into(),
            },
            ep.steps,
            ep.end_name()
        );
        match ep.lap_time_s {
            Some(t) => laps.push(t),
            None => ends.push(test.samples.last().map_or(f64::NAN, |x| x.s_m)),
        }
        // the lap the measures are of: the episode's, or with --flying its second lap
        // and the odometer reading at which that lap began
        let (mut lap_samples, mut lap_from_m) = (&test.samples[..], 0.0);
        if a.flying && ep.lap_time_s.is_some() {
            let length_m = shared.track.length_m;
            let first_m = length_m - shared.env.finish_margin_m;
            let Some(lap) = lap_between(&test.samples, first_m, length_m) else {
                anyhow::bail!("episode {k} finished two laps but its second lap has no split");
            };
            let clean = lap.clean();
            println!(
                "  flying lap {:.2} s (the second, from {first_m:.0} m of the episode), max |track_pos| {:.2}, damage {:.0}{}",
                lap.lap_time_s,
                lap.max_abs_track_pos,
                lap.damage_added,
                if clean { ", clean" } else { "" }
            );
            flying.push((lap.lap_time_s, clean));
            lap_samples = &test.samples[lap.steps.clone()];
            lap_from_m = first_m;
            let road = shared.track.spec.surfaces.road.friction;
            let fm = driving_metrics(lap_samples, &shared.car, road, shared.sim.gravity_mps2);
            println!("  {fm}");
        } else {
            println!("  {m}");
        }
        if ep.lap_time_s.is_some() {
            let losses = corner_losses(lap_samples, lap_from_m, &shared.track, &reference);
            let cells: Vec<String> =
                losses.iter().map(|c| format!("{} {:+.2} s", c.corner, c.loss_s)).collect();
            let start_m =
                lap_start_m(lap_samples, lap_from_m, shared.track.length_m).unwrap_or(0.0);
            println!(
                "  time lost per corner against the QSS lap on the line ({:.2} s, flying; this lap starts at {start_m:.0} m, {:.1} m/s after its first step): {}",
                qss.line_lap.lap_time_s,
                lap_samples.first().map_or(0.0, |x| x.speed_mps),
                cells.join(", ")
            );
        }
    }
    let fastest = laps.iter().cloned().fold(f64::INFINITY, f64::min);
    println!(
        "finished {} of {} episodes{}{}",
        laps.len(),
        a.episodes,
        match (laps.is_empty(), a.flying) {
            (true, _) => String::new(),
            (false, true) => format!(", fastest two laps {fastest:.2} s"),
            (false, false) => format!(", fastest lap {fastest:.2} s"),
        },
        if ends.is_empty() {
            String::new()
        } else {
            let at: Vec<String> = ends.iter().map(|s| format!("{s:.0}")).collect();
            format!("; the others ended at lap distance {} m", at.join(", "))
        }
    );
    if a.flying && !flying.is_empty() {
        let all_s = flying.iter().map(|f| f.0).fold(f64::INFINITY, f64::min);
        let clean_s = flying.iter().filter(|f| f.1).map(|f| f.0).fold(f64::INFINITY, f64::min);
        let n_clean = flying.iter().filter(|f| f.1).count();
        println!(
            "flying laps: {} (fastest {all_s:.2} s), {n_clean} clean{}",
            flying.len(),
            if n_clean == 0 { String::new() } else { format!(" (fastest {clean_s:.2} s)") }
        );
    }
    println!("telemetry in {}", dir.display());
    Ok(())
}
