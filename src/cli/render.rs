//! `griplimit render`.

use super::Files;
use anyhow::{Context, Result, bail};
use clap::Args;
use griplimit::progress::Progress;
use griplimit::render::{RenderConfig, Renderer, camera_pose, camera_pose_from_sample, output};
use griplimit::sim::{Sim, StartState};
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct RenderArgs {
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
}

/// The agent's 84x84 gray view, the same upscaled 4x, and the people's 336x336 RGB view.
fn write_views(out: &Path, name: &str, agent_img: &[u8], rgb: &[u8]) -> Result<()> {
    output::write_png(&out.join(format!("{name}_agent.png")), 84, 84, 1, agent_img)?;
    output::write_png(
        &out.join(format!("{name}_agent_x4.png")),
        336,
        336,
        1,
        &output::upscale(84, 84, 1, agent_img, 4),
    )?;
    output::write_png(&out.join(format!("{name}_view.png")), 336, 336, 3, rgb)?;
    Ok(())
}

pub fn run(a: RenderArgs) -> Result<()> {
    let (track, car, sim_cfg) = a.files.load()?;
    if a.at.is_empty() && a.episode.is_none() {
        bail!("nothing to render: give --at S (repeatable) and/or --episode FILE.csv");
    }
    let out = &a.out;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let mut agent = Renderer::new(&track, RenderConfig::agent(1))?;
    let mut people = Renderer::new(&track, RenderConfig::people(336, 336))?;
    println!("adapter: {}", agent.adapter());
    for s in &a.at {
        let sim = Sim::new(track.clone(), &car, sim_cfg.clone(), StartState::at(*s));
        let pose = camera_pose(sim.view(), &car.camera);
        let name = format!("s{:05.0}", s.rem_euclid(track.length_m));
        write_views(out, &name, &agent.render(&[pose])?, &people.render(&[pose])?)?;
        println!("wrote {}/{name}_{{agent,agent_x4,view}}.png", out.display());
    }
    if let Some(ep) = &a.episode {
        let samples = griplimit::telemetry::read_csv(ep)?;
        let every = a.every.max(1);
        let dir = out.join("episode");
        std::fs::create_dir_all(&dir)?;
        let mut gif_r = Renderer::new(&track, RenderConfig::people(168, 168))?;
        let mut gif = output::GifWriter::create(
            &out.join("episode.gif"),
            168,
            168,
            sim_cfg.control_dt_s() * every as f64,
        )?;
        let frames = samples.len().div_ceil(every);
        let mut progress = Progress::new("render", frames as u64, "frames");
        for (k, smp) in samples.iter().step_by(every).enumerate() {
            let pose = camera_pose_from_sample(smp, &car.camera);
            output::write_png(
                &dir.join(format!("agent_{k:05}.png")),
                84,
                84,
                1,
                &agent.render(&[pose])?,
            )?;
            gif.push_rgb(&gif_r.render(&[pose])?)?;
            progress.inc(1);
        }
        progress.finish();
        println!(
            "wrote {frames} frames to {} and {}",
            dir.display(),
            out.join("episode.gif").display()
        );
    }
    Ok(())
}
