//! The `griplimit` command line.

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand, ValueEnum};
use griplimit::config::Validate;
use griplimit::driver::{BaselineConfig, BaselineDriver, Driver};
use griplimit::ppo::BackendKind;
use griplimit::sim::{Sim, SimConfig, StartState};
use griplimit::telemetry::{EpisodeSummary, Recorder};
use griplimit::track::Track;
use griplimit::vehicle::CarSpec;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::sync::Arc;

#[derive(Parser)]
#[command(name = "griplimit", version, about = "A racing sandbox: Rapier multibody car, Pacejka tires, TORCS-style tracks")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Drive laps with a driver; prints each lap time, exits non-zero if a lap is not completed.
    Drive {
        #[command(flatten)]
        files: Files,
        #[arg(long, value_enum, default_value_t = DriverKind::Baseline)]
        driver: DriverKind,
        #[arg(long, default_value_t = 1)]
        laps: usize,
        /// Telemetry CSV to write (one row per control step).
        #[arg(long)]
        telemetry: Option<PathBuf>,
        /// Give up after this much simulated time per lap, s.
        #[arg(long, default_value_t = 300.0)]
        max_lap_time_s: f64,
    },
    /// Print facts about a track file (length, corners, closure, mesh).
    Track {
        #[arg(long)]
        track: PathBuf,
    },
    /// Render the camera views at given distances along the track, or a recorded drive.
    Render {
        #[command(flatten)]
        files: Files,
        /// Lap distances to render, m (repeatable).
        #[arg(long)]
        at: Vec<f64>,
        /// A telemetry CSV (from `drive --telemetry`) to render as a sequence and an animated GIF.
        #[arg(long)]
        episode: Option<PathBuf>,
        /// Render every N-th step of the episode.
        #[arg(long, default_value_t = 2)]
        every: usize,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
    },
    /// Physics-fidelity studies: CSV, PNG plots and a Markdown summary in --out.
    Study {
        /// tire, skidpad, braking, acceleration, step-steer, bumps, qss, lap
        name: String,
        #[arg(long, default_value = "configs/cars/155-dtm.toml")]
        car: PathBuf,
        /// Track (default: the study's own: skidpad, dragstrip or brondehach).
        #[arg(long)]
        track: Option<PathBuf>,
        #[arg(long, default_value = "configs/sim.toml")]
        sim: PathBuf,
        #[arg(long)]
        out: PathBuf,
    },
    /// Plots in the paper's layout (PNG or SVG by the file extension).
    Plot {
        #[command(subcommand)]
        what: PlotKind,
    },
    /// Train the PPO agent of a run file into a run folder (progress.csv, TensorBoard events, test
    /// episodes, checkpoints, plots). Ctrl-C checkpoints and stops; --resume continues.
    Train {
        #[arg(long, default_value = "configs/train/paper.toml")]
        config: PathBuf,
        #[arg(long)]
        out: PathBuf,
        #[arg(long)]
        resume: bool,
        /// Stop after this many environment steps in this invocation (the run can be resumed).
        #[arg(long)]
        max_steps: Option<u64>,
        /// The learner's burn backend (README "Choosing the backend").
        #[arg(long, value_enum, default_value_t = BackendKind::Auto)]
        backend: BackendKind,
    },
    /// Run test episodes with the mean action of a checkpoint; prints distance and lap times and
    /// records telemetry next to the checkpoint (eval_NNNNN.csv/json).
    Eval {
        /// A run folder's checkpoint (runs/NAME/checkpoint).
        #[arg(long)]
        checkpoint: PathBuf,
        #[arg(long, default_value_t = 1)]
        episodes: usize,
        /// The learner's burn backend.
        #[arg(long, value_enum, default_value_t = BackendKind::Auto)]
        backend: BackendKind,
    },
    /// Benchmarks.
    Bench {
        #[command(subcommand)]
        what: BenchKind,
    },
}

#[derive(Subcommand)]
enum PlotKind {
    /// One recorded episode: inputs, speeds, track position, g-g diagram, trajectory.
    Episode {
        #[arg(long)]
        telemetry: PathBuf,
        #[arg(long, default_value = "tracks/brondehach.toml")]
        track: PathBuf,
        /// For the wheel radius (wheel speeds in km/h).
        #[arg(long, default_value = "configs/cars/155-dtm.toml")]
        car: PathBuf,
        #[arg(long)]
        out: PathBuf,
    },
    /// A training run's learning curves (test distance and lap time against steps, returns, losses).
    Learning {
        /// The run folder (with progress.csv).
        #[arg(long)]
        run: PathBuf,
        #[arg(long)]
        out: PathBuf,
    },
    /// Two or more laps overlaid, with the time difference to the first.
    Compare {
        /// Telemetry files (repeat; at least two).
        #[arg(long, required = true)]
        telemetry: Vec<PathBuf>,
        /// Names for the legend, in the same order (default: the file names).
        #[arg(long)]
        name: Vec<String>,
        #[arg(long)]
        out: PathBuf,
    },
}

#[derive(Subcommand)]
enum BenchKind {
    /// Control steps per second (25 substeps each) for one car and for many cars across the cores.
    Physics {
        #[command(flatten)]
        files: Files,
        /// Control steps per car.
        #[arg(long, default_value_t = 2000)]
        steps: u64,
        /// Number of cars of the many-car row.
        #[arg(long, default_value_t = 32)]
        cars: usize,
        /// Threads of the many-car row (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Environment steps per second (physics + camera + reward) for 1 and for N instances.
    Env {
        /// Run file with `[env]` and `[reward]`.
        #[arg(long, default_value = "configs/train/paper.toml")]
        config: PathBuf,
        /// Vector steps per row.
        #[arg(long, default_value_t = 200)]
        steps: u64,
        /// Instances of the second row (default: the run file's `env.instances`).
        #[arg(long)]
        instances: Option<usize>,
        /// Workers of the second row (default: one per core); per core divides by the cores used.
        #[arg(long)]
        threads: Option<usize>,
    },
    /// PPO update samples per second (CNN on pixels, MLP on state vectors) and end-to-end training
    /// steps per second with the run file's settings.
    Ppo {
        #[arg(long, default_value = "configs/train/paper.toml")]
        config: PathBuf,
        /// Gradient steps per update row.
        #[arg(long, default_value_t = 5)]
        steps: usize,
        /// Training updates for the end-to-end row.
        #[arg(long, default_value_t = 4)]
        updates: u64,
        /// Backends to measure (default: every one compiled in that works here).
        #[arg(long, value_enum)]
        backend: Vec<BackendKind>,
    },
    /// Views per second and per CPU-second of the 84x84 grayscale camera, single and batched.
    Render {
        #[command(flatten)]
        files: Files,
        /// Views per row.
        #[arg(long, default_value_t = 960)]
        views: usize,
    },
}

/// The track, car and physics-stepping files of a run.
#[derive(clap::Args)]
struct Files {
    #[arg(long, default_value = "tracks/brondehach.toml")]
    track: PathBuf,
    #[arg(long, default_value = "configs/cars/155-dtm.toml")]
    car: PathBuf,
    /// Physics stepping file.
    #[arg(long, default_value = "configs/sim.toml")]
    sim: PathBuf,
}

impl Files {
    fn load(&self) -> Result<(Arc<Track>, CarSpec, SimConfig)> {
        Ok((Arc::new(Track::load(&self.track)?), CarSpec::load(&self.car)?, SimConfig::load(&self.sim)?))
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum DriverKind {
    /// Pure pursuit on the centreline with a grip-limited speed profile.
    Baseline,
}

fn main() {
    // lavapipe: rasterising in the thread that submits (no rasteriser threads) is fastest with one
    // renderer per core, as the environments use it (measured: `bench env`, README "Measured")
    if std::env::var_os("LP_NUM_THREADS").is_none() {
        // SAFETY: no other thread exists yet
        unsafe { std::env::set_var("LP_NUM_THREADS", "0") };
    }
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        // SAFETY: as above; silences Mesa's harmless warning on headless machines
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir()) };
    }
    if let Err(e) = run(Cli::parse()) {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

/// libtorch's OpenMP threads: with `OMP_WAIT_POLICY=ACTIVE` idle ones spin without end, through the
/// rollout too, and take the cores from the environments' workers; with `PASSIVE` they are woken for
/// every operation. libgomp's default (a short spin, then sleep) is what the trainer is tuned for.
fn warn_spinning_threads(backend: BackendKind) {
    let policy = std::env::var("OMP_WAIT_POLICY").unwrap_or_default().to_ascii_uppercase();
    if backend == BackendKind::TchCpu && !policy.is_empty() {
        eprintln!(
            "note: OMP_WAIT_POLICY={policy}: {} (unset it for libgomp's default; README \"Choosing the backend\")",
            if policy == "ACTIVE" { "libtorch's idle threads spin through the rollout and slow the environments" } else { "libtorch's threads sleep between operations and the gradient steps are slower" }
        );
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Drive { files, driver, laps, telemetry, max_lap_time_s } => {
            let (track, car, sim_cfg) = files.load()?;
            if laps == 0 {
                bail!("--laps: expected at least 1");
            }
            let mut driver: Box<dyn Driver> = match driver {
                DriverKind::Baseline => Box::new(BaselineDriver::new(&track, &car, BaselineConfig::default(), sim_cfg.gravity_mps2)),
            };
            let mut sim = Sim::new(track.clone(), &car, sim_cfg, StartState::at(0.0));
            let mut recorder = match &telemetry {
                Some(p) => Some(Recorder::create(&p.with_extension("")).with_context(|| format!("cannot write telemetry to {}", p.display()))?),
                None => None,
            };
            let total = track.length_m * laps as f64;
            let bar = ProgressBar::new(total as u64);
            bar.set_style(ProgressStyle::with_template("{bar:40} {pos}/{len} m  {msg}").expect("valid template"));
            let mut max_track_pos = 0.0f64;
            let mut lap_start = 0.0;
            let mut completed = 0usize;
            let mut failure = None;
            while completed < laps {
                let c = driver.act(&sim);
                let d0 = sim.distance_m;
                let lap = sim.step(c);
                let s = sim.sample();
                max_track_pos = max_track_pos.max(s.track_pos.abs());
                if let Some(r) = recorder.as_mut() {
                    // a drive has no reward: the column holds the paper's progress signal
                    r.record(&s, [c.throttle_brake, c.steer], sim.distance_m - d0)?;
                }
                bar.set_position(s.distance_m.clamp(0.0, total) as u64);
                bar.set_message(format!("{:5.1} km/h  gear {}", s.speed_mps * 3.6, s.gear));
                if let Some(l) = lap {
                    completed = l.lap;
                    lap_start = s.time_s;
                    bar.println(format!("lap {} {:.3} s", l.lap, l.lap_time_s));
                }
                if s.track_pos.abs() > 3.0 {
                    failure = Some(format!("the car left the track at s = {:.0} m (track_pos {:.2})", s.s_m, s.track_pos));
                } else if s.damage >= car.damage.max_damage {
                    failure = Some(format!("the car is destroyed (damage {:.0})", s.damage));
                } else if s.time_s - lap_start > max_lap_time_s {
                    failure = Some(format!("lap {} not finished within {max_lap_time_s} s", completed + 1));
                }
                if failure.is_some() {
                    break;
                }
            }
            bar.finish_and_clear();
            if let Some(r) = recorder {
                let summary = EpisodeSummary {
                    steps: sim.steps,
                    distance_m: sim.distance_m,
                    lap_time_s: sim.laps.first().copied(),
                    termination: failure.clone().unwrap_or_else(|| "laps_done".into()),
                    episode_return: sim.distance_m,
                    max_abs_track_pos: max_track_pos,
                    damage: sim.car.damage,
                };
                let p = r.finish(&summary)?;
                println!("telemetry: {} (+ .json summary)", p.display());
            }
            for (i, t) in sim.laps.iter().enumerate() {
                println!("lap {} time {:.3} s", i + 1, t);
            }
            let clean = max_track_pos <= 1.0 && sim.car.damage == 0.0;
            println!(
                "max |track_pos| {:.2}, damage {:.0}, impacts {}: {}",
                max_track_pos,
                sim.car.damage,
                sim.car.impacts,
                if clean { "clean" } else { "not clean" }
            );
            if let Some(f) = failure {
                bail!("{f}");
            }
            Ok(())
        }
        Command::Track { track } => {
            let t = Track::load(&track)?;
            let chunks = t.mesh_chunks();
            let zs: Vec<f64> = t.samples.iter().map(|s| s.pos_m[2]).collect();
            let (zmin, zmax) = zs.iter().fold((f64::MAX, f64::MIN), |(a, b), &z| (a.min(z), b.max(z)));
            let rmin = t.samples.iter().map(|s| s.curvature_1pm.abs()).fold(0.0, f64::max);
            println!("{}: {:.2} m, {} segments, {}", t.name, t.length_m, t.segments.len(), if t.direction < 0.0 { "clockwise" } else { "counter-clockwise" });
            println!("corners (runs of same-direction curves): {}", t.corner_sequence());
            println!("tightest radius {:.1} m, elevation {:.1} .. {:.1} m", 1.0 / rmin, zmin, zmax);
            println!("closure corrected: heading {:.4}°, position {:.3} m", t.closure_heading_error_rad.to_degrees(), t.closure_position_error_m);
            println!(
                "mesh: {} chunks, {} triangles",
                chunks.len(),
                chunks.iter().map(|c| c.triangles.len()).sum::<usize>()
            );
            Ok(())
        }
        Command::Render { files, at, episode, every, out } => {
            use griplimit::render::{ImageFormat, RenderConfig, Renderer, camera_pose, camera_pose_from_sample, output};
            let (track, car, sim_cfg) = files.load()?;
            if at.is_empty() && episode.is_none() {
                bail!("nothing to render: give --at S (repeatable) and/or --episode FILE.csv");
            }
            std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
            let mut agent = Renderer::new(&track, RenderConfig::agent(1))?;
            let people_cfg = RenderConfig { width: 336, height: 336, format: ImageFormat::Rgb, ..RenderConfig::agent(1) };
            let mut people = Renderer::new(&track, people_cfg)?;
            println!("adapter: {}", agent.adapter());
            let write = |name: &str, agent_img: &[u8], rgb: &[u8]| -> Result<()> {
                output::write_png(&out.join(format!("{name}_agent.png")), 84, 84, 1, agent_img)?;
                output::write_png(&out.join(format!("{name}_agent_x4.png")), 336, 336, 1, &output::upscale(84, 84, 1, agent_img, 4))?;
                output::write_png(&out.join(format!("{name}_view.png")), 336, 336, 3, rgb)?;
                Ok(())
            };
            for s in &at {
                let sim = Sim::new(track.clone(), &car, sim_cfg.clone(), StartState::at(*s));
                let pose = camera_pose(&sim, &car.camera);
                let name = format!("s{:05.0}", s.rem_euclid(track.length_m));
                write(&name, &agent.render(&[pose])?, &people.render(&[pose])?)?;
                println!("wrote {}/{name}_{{agent,agent_x4,view}}.png", out.display());
            }
            if let Some(ep) = episode {
                let samples = griplimit::telemetry::read_csv(&ep)?;
                let every = every.max(1);
                let dir = out.join("episode");
                std::fs::create_dir_all(&dir)?;
                let gif_cfg = RenderConfig { width: 168, height: 168, format: ImageFormat::Rgb, ..RenderConfig::agent(1) };
                let mut gif_r = Renderer::new(&track, gif_cfg)?;
                let mut gif = output::GifWriter::create(&out.join("episode.gif"), 168, 168, sim_cfg.control_dt_s() * every as f64)?;
                let bar = ProgressBar::new(samples.len().div_ceil(every) as u64);
                for (k, smp) in samples.iter().step_by(every).enumerate() {
                    let pose = camera_pose_from_sample(smp, &car.camera);
                    output::write_png(&dir.join(format!("agent_{k:05}.png")), 84, 84, 1, &agent.render(&[pose])?)?;
                    gif.push_rgb(&gif_r.render(&[pose])?)?;
                    bar.inc(1);
                }
                bar.finish_and_clear();
                println!("wrote {} frames to {} and {}", samples.len().div_ceil(every), dir.display(), out.join("episode.gif").display());
            }
            Ok(())
        }
        Command::Bench { what: BenchKind::Render { files, views } } => {
            let (track, car, _) = files.load()?;
            let probe = griplimit::render::Renderer::new(&track, griplimit::render::RenderConfig::agent(1))?;
            let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
            println!("bench render: {} 84x84 grayscale, adapter {}, {} cores, LP_NUM_THREADS={}", track.name, probe.adapter(), cores, std::env::var("LP_NUM_THREADS").unwrap_or_default());
            // what a view costs the rasteriser: draws and triangles after culling, over the bench's cameras
            let poses = griplimit::bench::centreline_cameras(&track, &car.camera, views.max(32), 3.7);
            let (mut draws, mut tris) = (0usize, 0usize);
            for p in &poses {
                let v = probe.visible(p);
                draws += v.len();
                tris += v.iter().map(|d| d.1 as usize / 3).sum::<usize>();
            }
            println!("per view after culling: {:.1} draws, {:.0} triangles (mean of {} views along the centreline)", draws as f64 / poses.len() as f64, tris as f64 / poses.len() as f64, poses.len());
            drop(probe);
            println!("{:>9} {:>6} {:>7} {:>11} {:>15} {:>13}", "renderers", "batch", "views", "views/s", "views/CPU-s", "ms/view");
            let mut rows = vec![(1usize, 1usize), (1, 2), (1, 4), (1, 8), (1, 16), (1, 32)];
            if cores > 1 {
                rows.push((cores, 16));
            }
            for (r, b) in rows {
                let row = griplimit::bench::render(&track, &car.camera, r, b, views)?;
                let per_cpu = row.cpu_s.map(|c| format!("{:.0}", row.views as f64 / c)).unwrap_or_else(|| "n/a".into());
                println!("{:>9} {:>6} {:>7} {:>11.0} {:>15} {:>13.3}", row.renderers, row.batch, row.views, row.views as f64 / row.wall_s, per_cpu, 1000.0 * row.wall_s * row.renderers as f64 / row.views as f64);
            }
            Ok(())
        }
        Command::Study { name, car, track, sim, out } => {
            let car = CarSpec::load(&car)?;
            let sim_cfg = SimConfig::load(&sim)?;
            let track = match track {
                Some(t) => Some(Arc::new(Track::load(&t)?)),
                None => None,
            };
            if !griplimit::study::STUDIES.contains(&name.as_str()) {
                bail!("unknown study {name:?}; expected one of {}", griplimit::study::STUDIES.join(", "));
            }
            let summary = griplimit::study::manoeuvres::run(&name, &car, track, &sim_cfg, &out)?;
            println!("{}", std::fs::read_to_string(&summary)?);
            println!("wrote {}", out.display());
            Ok(())
        }
        Command::Plot { what: PlotKind::Episode { telemetry, track, car, out } } => {
            let samples = griplimit::telemetry::read_csv(&telemetry)?;
            let track = Track::load(&track)?;
            let car = CarSpec::load(&car)?;
            griplimit::plot::laps::episode(&samples, &track, car.tire.radius_m, &out).with_context(|| format!("cannot write {}", out.display()))?;
            println!("wrote {}", out.display());
            Ok(())
        }
        Command::Plot { what: PlotKind::Learning { run, out } } => {
            griplimit::plot::laps::learning(&run, &out).map_err(|e| anyhow::anyhow!("{e}"))?;
            println!("wrote {}", out.display());
            Ok(())
        }
        Command::Plot { what: PlotKind::Compare { telemetry, name, out } } => {
            if telemetry.len() < 2 {
                bail!("--telemetry: expected at least two files to compare, got {}", telemetry.len());
            }
            if !name.is_empty() && name.len() != telemetry.len() {
                bail!("--name: expected one name per --telemetry file ({}), got {}", telemetry.len(), name.len());
            }
            let mut laps = Vec::new();
            for (i, t) in telemetry.iter().enumerate() {
                let n = name.get(i).cloned().unwrap_or_else(|| t.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default());
                laps.push((n, griplimit::telemetry::read_csv(t)?));
            }
            griplimit::plot::laps::compare(&laps, &out).with_context(|| format!("cannot write {}", out.display()))?;
            println!("wrote {}", out.display());
            Ok(())
        }
        Command::Train { config, out, resume, max_steps, backend } => {
            let text = std::fs::read_to_string(&config).with_context(|| format!("cannot read {}", config.display()))?;
            let run = griplimit::env::RunFile::from_toml_str(&text, &config)?;
            let mut learner = griplimit::ppo::make_learner(&run, backend)?;
            eprintln!("train: learner on burn backend {} ({} threads)", learner.backend().name(), learner.backend().threads());
            warn_spinning_threads(learner.backend());
            let stop = Arc::new(std::sync::atomic::AtomicBool::new(false));
            let s2 = stop.clone();
            ctrlc::set_handler(move || s2.store(true, std::sync::atomic::Ordering::SeqCst)).context("cannot install the Ctrl-C handler")?;
            let state = griplimit::ppo::trainer::train_with_budget(&run, &text, learner.as_mut(), &out, resume, &stop, max_steps)?;
            griplimit::plot::laps::learning(&out, &out.join("learning.png")).map_err(|e| anyhow::anyhow!("{e}"))?;
            println!(
                "{} steps in {} updates, {:.0} s; best test distance {:.0} m; first full lap: {}",
                state.global_step,
                state.update,
                state.wall_s,
                state.best_test_distance_m,
                state.first_lap_step.map(|s| format!("at {s} steps")).unwrap_or_else(|| "not yet".into())
            );
            println!("wrote {} (progress.csv, events, tests/, checkpoint/, learning.png)", out.display());
            Ok(())
        }
        Command::Eval { checkpoint, episodes, backend } => {
            let run_dir = checkpoint.parent().context("--checkpoint: expected runs/NAME/checkpoint")?;
            let cfg_path = run_dir.join("config.toml");
            let run = griplimit::env::RunFile::load(&cfg_path)?;
            let mut learner = griplimit::ppo::make_learner(&run, backend)?;
            learner.load(&checkpoint)?;
            let shared = run.shared()?;
            for k in 0..episodes {
                let dir = run_dir.join("eval");
                let ep = griplimit::ppo::trainer::test_episode(learner.as_mut(), shared.clone(), run.ppo.test_max_steps, &dir, k as u64, run.ppo.seed + k as u64)?;
                println!(
                    "episode {k}: distance {:.1} m, {}, {} steps, termination {}",
                    ep.distance_m,
                    ep.lap_time_s.map(|t| format!("lap time {t:.2} s")).unwrap_or_else(|| "no lap".into()),
                    ep.steps,
                    ep.termination
                );
            }
            println!("telemetry in {}", run_dir.join("eval").display());
            Ok(())
        }
        Command::Bench { what: BenchKind::Ppo { config, steps, updates, backend } } => {
            let text = std::fs::read_to_string(&config).with_context(|| format!("cannot read {}", config.display()))?;
            let run = griplimit::env::RunFile::from_toml_str(&text, &config)?;
            let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
            let backends: Vec<BackendKind> = if backend.is_empty() {
                BackendKind::compiled().iter().copied().filter(|b| b.resolve().is_ok()).collect()
            } else {
                backend
            };
            println!("bench ppo: burn 0.22.1, {} cores, minibatch {}, {} ({} instances, {} epochs of {} steps)", cores, run.ppo.minibatch_size, config.display(), run.env.instances, run.ppo.epochs, run.ppo.n_steps);
            println!("{:<10} {:>8} {:<50} {:>12}", "backend", "threads", "row", "per second");
            for b in backends {
                let rb = b.resolve()?;
                warn_spinning_threads(rb);
                let row_on = |threads: usize, name: &str, v: f64| println!("{:<10} {:>8} {name:<50} {v:>12.0}", rb.name(), threads);
                let row = |name: &str, v: f64| row_on(rb.threads(), name, v);
                for (name, obs) in [("update, CNN (Mnih 2013) on 4x84x84: samples", griplimit::env::ObservationKind::Pixels), ("update, MLP on the state vector: samples", griplimit::env::ObservationKind::State)] {
                    let mut r = run.clone();
                    r.env.observation = obs;
                    row(name, griplimit::bench::ppo_update(&r, rb, run.ppo.minibatch_size, steps)?);
                }
                row_on(rb.rollout_threads(), &format!("inference, CNN, batch {} (as in a rollout): frames", run.env.instances), griplimit::bench::ppo_inference(&run, rb, run.env.instances, steps * 10)?);
                let e2e = griplimit::bench::ppo_end_to_end(&run, &text, rb, updates)?;
                row(&format!("end to end, {:?}, {} updates: env steps", run.env.observation, updates), e2e.overall_steps_per_s);
                if let Some(v) = e2e.steady_steps_per_s {
                    row(&format!("end to end, updates 2..{updates} (no start-up): env steps"), v);
                }
            }
            Ok(())
        }
        Command::Bench { what: BenchKind::Env { config, steps, instances, threads } } => {
            let file = griplimit::env::EnvFile::load(&config)?;
            let shared = file.shared()?;
            let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
            let n = instances.unwrap_or(file.env.instances);
            println!("bench env: {} ({:?} observations, {} frames of {}x{}), {}, {} cores", shared.track.name, file.env.observation, file.env.frame_stack, file.env.width, file.env.height, shared.car.name, cores);
            println!("{:>9} {:>8} {:>8} {:>10} {:>16} {:>15}", "instances", "threads", "steps", "steps/s", "steps/s/core", "steps/CPU-s");
            for (n, t) in [(1usize, 1usize), (n, threads.unwrap_or(cores).max(1))] {
                let row = griplimit::bench::env(shared.clone(), n, t, if n == 1 { steps * 4 } else { steps })?;
                let per_cpu = row.cpu_s.map(|c| format!("{:.0}", row.steps as f64 / c)).unwrap_or_else(|| "n/a".into());
                let used_cores = row.threads.min(cores) as f64;
                println!("{:>9} {:>8} {:>8} {:>10.0} {:>16.0} {:>15}", row.instances, row.threads, row.steps, row.steps as f64 / row.wall_s, row.steps as f64 / row.wall_s / used_cores, per_cpu);
            }
            Ok(())
        }
        Command::Bench { what: BenchKind::Physics { files, steps, cars, threads } } => {
            let (track, car, sim_cfg) = files.load()?;
            let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
            let threads = threads.unwrap_or(cores);
            println!("bench physics: {} ({:.0} m), {}, {} substeps of {} s, {} solver iteration(s), {} cores", track.name, track.length_m, car.name, sim_cfg.substeps, sim_cfg.physics_dt_s, sim_cfg.solver_iterations, cores);
            println!("{:>5} {:>8} {:>14} {:>18} {:>22}", "cars", "threads", "control steps", "control steps/s", "control steps/s/core");
            for (n, t) in [(1usize, 1usize), (cars, threads)] {
                let row = griplimit::bench::physics(track.clone(), &car, &sim_cfg, n, t, steps);
                println!("{:>5} {:>8} {:>14} {:>18.0} {:>22.0}", row.cars, row.threads, row.control_steps, row.steps_per_s(), row.steps_per_s_per_core());
            }
            Ok(())
        }
    }
}
