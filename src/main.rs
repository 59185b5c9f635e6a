//! The `griplimit` command line: parses the arguments and hands each subcommand to its function in
//! [`cli`].

mod cli;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "griplimit",
    version,
    about = "A racing sandbox: Rapier multibody car, Pacejka tires, TORCS-style tracks"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Drive laps with a driver; prints each lap time, exits non-zero if a lap is not completed.
    Drive(cli::drive::DriveArgs),
    /// Print facts about a track file (length, corners, closure, mesh); generate, import and
    /// export tracks.
    Track(cli::track::TrackArgs),
    /// Render the camera views at given distances along the track, or a recorded drive.
    Render(cli::render::RenderArgs),
    /// Physics-fidelity studies: CSV, PNG plots and a Markdown summary in --out.
    Study(cli::study::StudyArgs),
    /// Plots in the paper's layout (PNG or SVG by the file extension).
    Plot {
        #[command(subcommand)]
        what: cli::plot::PlotKind,
    },
    /// Train the PPO agent of a run file into a run folder (progress.csv, TensorBoard events, test
    /// episodes, checkpoints, plots). Ctrl-C checkpoints and stops; --resume continues.
    Train(cli::train::TrainArgs),
    /// Pre-train the policy by imitating a classical driver (DAgger; the run file's `[imitation]`)
    /// into a folder (imitation.csv and its plot, round_NN/, checkpoint/); `train --init-from` goes on with PPO.
    Imitate(cli::train::ImitateArgs),
    /// Run test episodes of a checkpoint (the mean action unless --action says otherwise); prints
    /// distance and lap times and records telemetry next to the checkpoint (eval/test_NNNNNNNNNN.csv/json for the run's
    /// checkpoint/, eval_best_lap/ for best_lap/).
    Eval(cli::train::EvalArgs),
    /// Serve the SCR protocol (TORCS's scr_server) over UDP: gym_torcs and the championship's
    /// clients drive the cars.
    ServeScr(cli::serve_scr::ServeScrArgs),
    /// The track studio: a local web page to edit a track, see its QSS lap times and camera views,
    /// test-drive it and save it.
    #[cfg(feature = "studio")]
    Studio(cli::studio::StudioArgs),
    /// Benchmarks.
    Bench {
        #[command(subcommand)]
        what: cli::bench::BenchKind,
    },
}

fn main() {
    cli::set_process_defaults();
    let result = match Cli::parse().command {
        Command::Drive(a) => cli::drive::run(a),
        Command::Track(a) => cli::track::run(a),
        Command::Render(a) => cli::render::run(a),
        Command::Study(a) => cli::study::run(a),
        Command::Plot { what } => cli::plot::run(what),
        Command::Train(a) => cli::train::train(a),
        Command::Imitate(a) => cli::train::imitate(a),
        Command::Eval(a) => cli::train::eval(a),
        Command::ServeScr(a) => cli::serve_scr::run(a),
        #[cfg(feature = "studio")]
        Command::Studio(a) => cli::studio::run(a),
        Command::Bench { what } => cli::bench::run(what),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
