//! `griplimit bench physics | env | ppo | render`: the library's benchmarks as tables.

use super::Files;
use anyhow::Result;
use clap::Subcommand;
use griplimit::bench;
use griplimit::env::ObservationKind;
use griplimit::env::workers::available_cores;
use griplimit::ppo::BackendKind;
use griplimit::train::RunFile;
use std::path::PathBuf;

#[derive(Subcommand)]
pub enum BenchKind {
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

pub fn run(what: BenchKind) -> Result<()> {
    match what {
        BenchKind::Physics { files, steps, cars, threads } => physics(files, steps, cars, threads),
        BenchKind::Env { config, steps, instances, threads } => {
            env(config, steps, instances, threads)
        }
        BenchKind::Ppo { config, steps, updates, backend } => ppo(config, steps, updates, backend),
        BenchKind::Render { files, views } => render(files, views),
    }
}

/// `a / b` as a whole number, or `n/a` when the CPU time could not be read.
fn per_cpu(count: f64, cpu_s: Option<f64>) -> String {
    cpu_s.map(|c| format!("{:.0}", count / c)).unwrap_or_else(|| "n/a".into())
}

fn physics(files: Files, steps: u64, cars: usize, threads: Option<usize>) -> Result<()> {
    let (track, car, sim_cfg) = files.load()?;
    let cores = available_cores();
    println!(
        "bench physics: {} ({:.0} m), {}, {} substeps of {} s, {} solver iteration(s), {} cores",
        track.name,
        track.length_m,
        car.name,
        sim_cfg.substeps,
        sim_cfg.physics_dt_s,
        sim_cfg.solver_iterations,
        cores
    );
    println!(
        "{:>5} {:>8} {:>14} {:>18} {:>22}",
        "cars", "threads", "control steps", "control steps/s", "control steps/s/core"
    );
    for (n, t) in [(1usize, 1usize), (cars, threads.unwrap_or(cores))] {
        let row = bench::physics(track.clone(), &car, &sim_cfg, n, t, steps);
        println!(
            "{:>5} {:>8} {:>14} {:>18.0} {:>22.0}",
            row.cars,
            row.threads,
            row.control_steps,
            row.steps_per_s(),
            row.steps_per_s_per_core()
        );
    }
    Ok(())
}

fn env(
    config: PathBuf,
    steps: u64,
    instances: Option<usize>,
    threads: Option<usize>,
) -> Result<()> {
    let (file, _) = RunFile::load_with_text(&config)?;
    let shared = file.shared()?;
    let cores = available_cores();
    let n = instances.unwrap_or(file.env.instances);
    println!(
        "bench env: {} ({:?} observations, {} frames of {}x{}), {}, {} cores",
        shared.track.name,
        file.env.observation,
        file.env.frame_stack,
        file.env.width,
        file.env.height,
        shared.car.name,
        cores
    );
    println!(
        "{:>9} {:>8} {:>8} {:>10} {:>16} {:>15}",
        "instances", "threads", "steps", "steps/s", "steps/s/core", "steps/CPU-s"
    );
    for (n, t) in [(1usize, 1usize), (n, threads.unwrap_or(cores).max(1))] {
        let row = bench::env(shared.clone(), n, t, if n == 1 { steps * 4 } else { steps })?;
        let used_cores = row.threads.min(cores) as f64;
        let sps = row.steps as f64 / row.wall_s;
        println!(
            "{:>9} {:>8} {:>8} {:>10.0} {:>16.0} {:>15}",
            row.instances,
            row.threads,
            row.steps,
            sps,
            sps / used_cores,
            per_cpu(row.steps as f64, row.cpu_s)
        );
    }
    Ok(())
}

fn ppo(config: PathBuf, steps: usize, updates: u64, backend: Vec<BackendKind>) -> Result<()> {
    let (run, text) = RunFile::load_with_text(&config)?;
    let backends: Vec<BackendKind> = if backend.is_empty() {
        BackendKind::compiled().iter().copied().filter(|b| b.resolve().is_ok()).collect()
    } else {
        backend
    };
    println!(
        "bench ppo: burn 0.22.1, {} cores, minibatch {}, {} ({} instances, {} epochs of {} steps)",
        available_cores(),
        run.ppo.minibatch_size,
        config.display(),
        run.env.instances,
        run.ppo.epochs,
        run.ppo.n_steps
    );
    println!("{:<10} {:>8} {:<50} {:>12}", "backend", "threads", "row", "per second");
    for b in backends {
        let rb = b.resolve()?;
        if let Some(note) = rb.thread_policy_note() {
            eprintln!("note: {note}");
        }
        let row_on = |threads: usize, name: &str, v: f64| {
            println!("{:<10} {:>8} {name:<50} {v:>12.0}", rb.name(), threads)
        };
        let row = |name: &str, v: f64| row_on(rb.threads(), name, v);
        for (name, obs) in [
            ("update, CNN (Mnih 2013) on 4x84x84: samples", ObservationKind::Pixels),
            ("update, MLP on the state vector: samples", ObservationKind::State),
        ] {
            let mut r = run.clone();
            r.env.observation = obs;
            row(name, bench::ppo_update(&r, rb, run.ppo.minibatch_size, steps)?);
        }
        row_on(
            rb.rollout_threads(),
            &format!("inference, CNN, batch {} (as in a rollout): frames", run.env.instances),
            bench::ppo_inference(&run, rb, run.env.instances, steps * 10)?,
        );
        let e2e = bench::ppo_end_to_end(&run, &text, rb, updates)?;
        row(
            &format!("end to end, {:?}, {} updates: env steps", run.env.observation, updates),
            e2e.overall_steps_per_s,
        );
        if let Some(v) = e2e.steady_steps_per_s {
            row(&format!("end to end, updates 2..{updates} (no start-up): env steps"), v);
        }
    }
    Ok(())
}

fn render(files: Files, views: usize) -> Result<()> {
    let (track, car, _) = files.load()?;
    let cores = available_cores();
    let cost = bench::view_cost(&track, &car.camera, views.max(32))?;
    println!(
        "bench render: {} 84x84 grayscale, adapter {}, {} cores, LP_NUM_THREADS={}",
        track.name,
        cost.adapter,
        cores,
        std::env::var("LP_NUM_THREADS").unwrap_or_default()
    );
    println!(
        "per view after culling: {:.1} draws, {:.0} triangles (mean of {} views along the centreline)",
        cost.mean_draws, cost.mean_triangles, cost.views
    );
    println!(
        "{:>9} {:>6} {:>7} {:>11} {:>15} {:>13}",
        "renderers", "batch", "views", "views/s", "views/CPU-s", "ms/view"
    );
    let mut rows = vec![(1usize, 1usize), (1, 2), (1, 4), (1, 8), (1, 16), (1, 32)];
    if cores > 1 {
        rows.push((cores, 16));
    }
    for (r, b) in rows {
        let row = bench::render(&track, &car.camera, r, b, views)?;
        println!(
            "{:>9} {:>6} {:>7} {:>11.0} {:>15} {:>13.3}",
            row.renderers,
            row.batch,
            row.views,
            row.views as f64 / row.wall_s,
            per_cpu(row.views as f64, row.cpu_s),
            1000.0 * row.wall_s * row.renderers as f64 / row.views as f64
        );
    }
    Ok(())
}
