//! The benchmarks behind `griplimit bench`: physics (control steps per second, one car and many
//! across the cores), the camera (views per second and per CPU-second), the environment (steps
//! per second) and the learner (update samples, inference frames and end-to-end training steps per
//! second).

use crate::driver::{BaselineConfig, BaselineDriver, Driver};
use crate::sim::{Sim, SimConfig, StartState};
use crate::track::Track;
use crate::train::RunFile;
use crate::vehicle::CarSpec;
use std::sync::Arc;
use std::time::Instant;

/// One row of the benchmark table.
#[derive(Debug, Clone)]
pub struct PhysicsBenchRow {
    pub cars: usize,
    pub threads: usize,
    pub control_steps: u64,
    pub wall_s: f64,
}

impl PhysicsBenchRow {
    pub fn steps_per_s(&self) -> f64 {
        self.control_steps as f64 / self.wall_s
    }
    pub fn steps_per_s_per_core(&self) -> f64 {
        self.steps_per_s() / self.threads as f64
    }
}

/// Drives `cars` cars for `steps` control steps each on `threads` threads (the cars are dealt out
/// round-robin). Cars that leave the track are put back at the start.
pub fn physics(
    track: Arc<Track>,
    car: &CarSpec,
    sim: &SimConfig,
    cars: usize,
    threads: usize,
    steps: u64,
) -> PhysicsBenchRow {
    let threads = threads.clamp(1, cars.max(1));
    // build outside the timed part
    let mut groups: Vec<Vec<(Sim, BaselineDriver)>> = (0..threads).map(|_| Vec::new()).collect();
    for k in 0..cars {
        let start = StartState::at((k as f64 * 97.0) % track.length_m);
        let s = Sim::new(track.clone(), car, sim.clone(), start);
        let d = BaselineDriver::new(&track, car, BaselineConfig::default(), sim.gravity_mps2);
        groups[k % threads].push((s, d));
    }
    let t0 = Instant::now();
    std::thread::scope(|scope| {
        for group in groups.iter_mut() {
            scope.spawn(move || {
                for _ in 0..steps {
                    for (s, d) in group.iter_mut() {
                        let c = d.act(s);
                        s.step(c);
                        if s.coord().track_pos.abs() > 1.5 {
                            let start = StartState::at(s.odometer.s_m);
                            s.reset(start);
                        }
                    }
                }
            });
        }
    });
    PhysicsBenchRow {
        cars,
        threads,
        control_steps: steps * cars as u64,
        wall_s: t0.elapsed().as_secs_f64(),
    }
}

/// CPU time of this process (all threads, the software rasteriser's included, finished ones
/// too), s, to the microsecond (`getrusage`); `None` if the call fails.
pub fn process_cpu_time_s() -> Option<f64> {
    // SAFETY: getrusage only writes the struct it is given
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    if unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) } != 0 {
        return None;
    }
    let t = |v: libc::timeval| v.tv_sec as f64 + v.tv_usec as f64 * 1e-6;
    Some(t(u.ru_utime) + t(u.ru_stime))
}

/// What a view costs the rasteriser: [`view_cost`].
#[derive(Debug, Clone)]
pub struct ViewCost {
    /// The graphics adapter, as wgpu names it.
    pub adapter: String,
    /// Views measured along the centreline.
    pub views: usize,
    /// Draw calls and triangles per view after culling, means.
    pub mean_draws: f64,
    pub mean_triangles: f64,
}

/// Draws and triangles per view after culling, over `views` cameras along the centreline.
pub fn view_cost(
    track: &Track,
    cam: &crate::vehicle::spec::CameraSpec,
    views: usize,
) -> Result<ViewCost, crate::render::RenderError> {
    let r = crate::render::Renderer::new(track, crate::render::RenderConfig::agent(1))?;
    let poses = centreline_cameras(track, cam, views, 3.7);
    let (mut draws, mut tris) = (0usize, 0usize);
    for p in &poses {
        let v = r.visible(p);
        draws += v.len();
        tris += v.iter().map(|d| d.1 as usize / 3).sum::<usize>();
    }
    let n = poses.len().max(1) as f64;
    Ok(ViewCost {
        adapter: r.adapter(),
        views: poses.len(),
        mean_draws: draws as f64 / n,
        mean_triangles: tris as f64 / n,
    })
}

/// One row of `bench render`.
#[derive(Debug, Clone)]
pub struct RenderBenchRow {
    pub renderers: usize,
    pub batch: usize,
    pub views: u64,
    pub wall_s: f64,
    pub cpu_s: Option<f64>,
}

/// Camera poses along the centreline of `track` at the driver's eye height, every `step_m`.
pub fn centreline_cameras(
    track: &Track,
    cam: &crate::vehicle::spec::CameraSpec,
    count: usize,
    step_m: f64,
) -> Vec<crate::render::CameraPose> {
    (0..count)
        .map(|i| {
            let s = (i as f64 * step_m) % track.length_m;
            let f = track.frame(s);
            let h = 0.8;
            let pitch = cam.pitch_deg.to_radians();
            let fwd = [
                f.tangent[0] * pitch.cos() - f.up[0] * pitch.sin(),
                f.tangent[1] * pitch.cos() - f.up[1] * pitch.sin(),
                f.tangent[2] * pitch.cos() - f.up[2] * pitch.sin(),
            ];
            let up = [
                f.up[0] * pitch.cos() + f.tangent[0] * pitch.sin(),
                f.up[1] * pitch.cos() + f.tangent[1] * pitch.sin(),
                f.up[2] * pitch.cos() + f.tangent[2] * pitch.sin(),
            ];
            let c = |a: [f64; 3]| [a[0] as f32, a[1] as f32, a[2] as f32];
            crate::render::CameraPose {
                eye_m: c([
                    f.pos_m[0] + h * f.up[0],
                    f.pos_m[1] + h * f.up[1],
                    f.pos_m[2] + h * f.up[2],
                ]),
                forward: c(fwd),
                left: c(f.left),
                up: c(up),
                fov_rad: cam.fov_deg.to_radians() as f32,
            }
        })
        .collect()
}

/// Renders `views` views with `renderers` renderers on as many threads, `batch` views per call.
pub fn render(
    track: &Track,
    cam: &crate::vehicle::spec::CameraSpec,
    renderers: usize,
    batch: usize,
    views: usize,
) -> Result<RenderBenchRow, crate::render::RenderError> {
    use crate::render::{RenderConfig, Renderer};
    let mut rs: Vec<Renderer> = (0..renderers)
        .map(|_| Renderer::new(track, RenderConfig::agent(batch as u32)))
        .collect::<Result<_, _>>()?;
    let poses = centreline_cameras(track, cam, views.max(batch), 3.7);
    // warm up (shader compilation, first upload)
    for r in rs.iter_mut() {
        r.render(&poses[..batch])?;
    }
    let per = views / renderers;
    let cpu0 = process_cpu_time_s();
    let t0 = Instant::now();
    let result: Result<(), crate::render::RenderError> = std::thread::scope(|scope| {
        let handles: Vec<_> = rs
            .iter_mut()
            .enumerate()
            .map(|(k, r)| {
                let poses = &poses;
                scope.spawn(move || {
                    let mut done = 0;
                    let mut i = k * 7;
                    while done < per {
                        let n = batch.min(per - done);
                        let start = i % (poses.len() - n + 1);
                        r.render(&poses[start..start + n])?;
                        done += n;
                        i += n;
                    }
                    Ok(())
                })
            })
            .collect();
        for h in handles {
            h.join().expect("render thread")?;
        }
        Ok(())
    });
    result?;
    let wall = t0.elapsed().as_secs_f64();
    let cpu = match (cpu0, process_cpu_time_s()) {
        (Some(a), Some(b)) => Some(b - a),
        _ => None,
    };
    Ok(RenderBenchRow {
        renderers,
        batch,
        views: (per * renderers) as u64,
        wall_s: wall,
        cpu_s: cpu,
    })
}

/// One row of `bench env`.
#[derive(Debug, Clone)]
pub struct EnvBenchRow {
    pub instances: usize,
    pub threads: usize,
    pub steps: u64,
    pub wall_s: f64,
    pub cpu_s: Option<f64>,
}

/// Steps a VecEnv of `instances` for `steps` vector steps with a fixed scripted policy (throttle
/// with a slow steering sweep; episodes end and auto-reset as they would in training).
pub fn env(
    shared: std::sync::Arc<crate::env::Shared>,
    instances: usize,
    threads: usize,
    steps: u64,
) -> anyhow::Result<EnvBenchRow> {
    let mut v = crate::env::VecEnv::new(shared, instances, threads)?;
    v.reset(0)?;
    let cpu0 = process_cpu_time_s();
    let t0 = Instant::now();
    for k in 0..steps {
        let acts: Vec<[f64; 2]> =
            (0..instances).map(|i| [0.6, 0.15 * ((k as f64) * 0.05 + i as f64).sin()]).collect();
        v.step(&acts)?;
    }
    let wall_s = t0.elapsed().as_secs_f64();
    let cpu_s = match (cpu0, process_cpu_time_s()) {
        (Some(a), Some(b)) => Some(b - a),
        _ => None,
    };
    Ok(EnvBenchRow {
        instances,
        threads: threads.min(instances),
        steps: steps * instances as u64,
        wall_s,
        cpu_s,
    })
}

/// Gradient steps per second of the learner on `backend` on random minibatches: returns samples
/// per second.
pub fn ppo_update(
    run: &RunFile,
    backend: crate::ppo::BackendKind,
    minibatch: usize,
    steps: usize,
) -> anyhow::Result<f64> {
    use rand::{RngExt, SeedableRng};
    let mut learner = crate::train::make_learner(run, backend)?;
    let obs_dim = crate::train::obs_dim(run);
    let mut rng = chacha20::ChaCha8Rng::seed_from_u64(0);
    let obs: Vec<f32> = (0..minibatch * obs_dim).map(|_| rng.random::<f32>()).collect();
    let acts: Vec<[f32; 2]> = (0..minibatch)
        .map(|_| [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)])
        .collect();
    let v: Vec<f32> = (0..minibatch).map(|_| rng.random::<f32>()).collect();
    let logp = vec![-2.0f32; minibatch];
    let mb = crate::ppo::Minibatch {
        obs: &obs,
        n: minibatch,
        actions: &acts,
        old_logp: &logp,
        advantages: &v,
        returns: &v,
        old_values: &v,
        next_of: &[],
    };
    learner.set_phase(crate::ppo::Phase::Learn);
    learner.update(&mb, 1e-4); // warm-up
    let t0 = Instant::now();
    for _ in 0..steps {
        learner.update(&mb, 1e-4);
    }
    Ok((minibatch * steps) as f64 / t0.elapsed().as_secs_f64())
}

/// Training speed with a run file's settings: [`ppo_end_to_end`].
#[derive(Debug, Clone, Copy)]
pub struct EndToEnd {
    /// Environment steps per second over the whole run (building the environments and the first
    /// update's warm-up included; the learner's construction is not).
    pub overall_steps_per_s: f64,
    /// Environment steps per second from the end of the first update to the end of the last (the
    /// steady rate of a long run; `None` with fewer than 2 updates).
    pub steady_steps_per_s: Option<f64>,
}

/// Trains `updates` updates of `run` (no test episodes) into a temporary folder and times them.
pub fn ppo_end_to_end(
    run: &RunFile,
    run_text: &str,
    backend: crate::ppo::BackendKind,
    updates: u64,
) -> anyhow::Result<EndToEnd> {
    let dir = std::env::temp_dir().join(format!("griplimit-bench-ppo-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    let batch = run.ppo.n_steps * run.env.instances;
    let mut r = run.clone();
    r.ppo.total_steps = updates.max(1) * batch as u64;
    r.ppo.test_every_steps = u64::MAX / 2;
    let mut learner = crate::train::make_learner(&r, backend)?;
    let stop = std::sync::atomic::AtomicBool::new(false);
    let t0 = Instant::now();
    let st = crate::train::train(
        &r,
        &format!("{run_text}\n# bench"),
        learner.as_mut(),
        &dir,
        false,
        &stop,
    )?;
    let overall_steps_per_s = st.global_step as f64 / t0.elapsed().as_secs_f64();
    let rows = crate::train::logs::read_progress(&dir.join("progress.csv"))?;
    std::fs::remove_dir_all(&dir).ok();
    let steady_steps_per_s = match (rows.first(), rows.last()) {
        (Some(a), Some(b)) if rows.len() >= 2 => {
            Some((b.global_step - a.global_step) as f64 / (b.wall_s.0 - a.wall_s.0))
        }
        _ => None,
    };
    Ok(EndToEnd { overall_steps_per_s, steady_steps_per_s })
}

/// Policy evaluations per second (the rollout's forward pass, no gradients, with the backend set up
/// as in a rollout) on batches of `batch` stacked frames: returns frames per second.
pub fn ppo_inference(
    run: &RunFile,
    backend: crate::ppo::BackendKind,
    batch: usize,
    calls: usize,
) -> anyhow::Result<f64> {
    use rand::{RngExt, SeedableRng};
    let mut r = run.clone();
    r.env.observation = crate::env::ObservationKind::Pixels;
    let mut learner = crate::train::make_learner(&r, backend)?;
    let obs_dim = crate::train::obs_dim(&r);
    let mut rng = chacha20::ChaCha8Rng::seed_from_u64(0);
    let obs: Vec<f32> = (0..batch * obs_dim).map(|_| rng.random::<f32>()).collect();
    learner.set_phase(crate::ppo::Phase::Rollout);
    learner.act(&obs, batch, &mut rng, false); // warm-up
    let t0 = Instant::now();
    for _ in 0..calls {
        learner.act(&obs, batch, &mut rng, false);
    }
    Ok((batch * calls) as f64 / t0.elapsed().as_secs_f64())
}
