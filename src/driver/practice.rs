//! Practice: the racing driver learns its lateral margin corner by corner from laps it drives, as
//! a driver learns a track. A practice run is a lap from a standing start and a flying lap with one
//! set of margins ([`CornerMargins`]); a corner is held when, in its sector, |track_pos| stays
//! within `track_pos_limit`, the car takes no damage and the run does not end there; the run is
//! held when both laps are done and every corner is held. From the config's uniform margins:
//! - after a held run, a corner whose flying-lap sector is more than `sector_tolerance_s` slower
//!   than in the fastest run goes back to that run's margin and is fixed there; every other open
//!   corner is planned with `lateral_step` more of the tire's lateral friction (fixed once at
//!   `max_fraction`);
//! - after a run that was not held, each corner it was not held in goes back to its margin of the
//!   last held run and is fixed there (one already fixed goes a step lower).
//!
//! Once every corner's lateral margin is fixed, practice goes on from the fastest held run's
//! margins with the speed-error preview ([`CornerMargin::preview_s`]) the same way: after a held
//! run each open corner's preview is `preview_step_s` shorter (its braking starts later; fixed at
//! 0), a corner not held goes back to the last held run's preview and is fixed.
//!
//! Practice ends when every corner is fixed or after `max_runs`; it keeps the margins of the
//! fastest held flying lap, timed between samples ([`crate::telemetry::sector_times`]). Runs are
//! deterministic, so the kept margins reproduce their lap. (A car at the limit is chaotic: a change
//! in one corner moves the lap by ±0.1–0.2 s through the trajectory after it, which is why a search
//! corner by corner on the lap time did no better.)

use super::corner_margins::{CornerMargin, CornerMargins, MAX_PREVIEW_S};
use super::drive::{DriveEnd, DriveLimits, drive};
use super::racing::{RacingConfig, RacingDriver};
use crate::sim::{Sample, Sim, SimConfig, StartState};
use crate::telemetry::sector_times;
use crate::track::{Track, TrackPath};
use crate::vehicle::CarSpec;
use std::sync::Arc;

/// How the driver practises (fractions of the tire's peak friction).
#[derive(Debug, Clone, PartialEq)]
pub struct PracticeConfig {
    /// Most practice runs (each a lap from a standing start and a flying lap).
    pub max_runs: usize,
    /// Rise of an open corner's lateral fraction after a held run.
    pub lateral_step: f64,
    /// |track_pos| the car may reach in a corner's sector for the corner to count as held.
    pub track_pos_limit: f64,
    /// A corner whose flying-lap sector time is this much slower than in the fastest run goes
    /// back to that run's margin and stays there, s.
    pub sector_tolerance_s: f64,
    /// Bounds of a corner's fractions.
    pub min_fraction: f64,
    pub max_fraction: f64,
    /// Simulated time after which an unfinished lap ends a run, s.
    pub max_lap_time_s: f64,
    /// Once the lateral margins are fixed, the fall of an open corner's speed-error preview after
    /// a held run (down to 0: braking at the plan's point), s; 0 leaves the preview alone.
    pub preview_step_s: f64,
}

impl Default for PracticeConfig {
    fn default() -> Self {
        Self {
            max_runs: 40,
            lateral_step: 0.02,
            track_pos_limit: 0.9,
            sector_tolerance_s: 0.05,
            min_fraction: 0.5,
            max_fraction: 1.0,
            max_lap_time_s: 300.0,
            preview_step_s: 0.05,
        }
    }
}

/// One practice run.
#[derive(Debug, Clone, PartialEq)]
pub struct PracticeRun {
    /// The margins it was driven with.
    pub margins: CornerMargins,
    pub end: DriveEnd,
    /// The lap from the standing start and the flying lap, s, as far as they were driven.
    pub lap_times_s: Vec<f64>,
    /// The largest |track_pos| of the run.
    pub max_abs_track_pos: f64,
    /// Both laps done and every corner held.
    pub held: bool,
    /// Per corner: |track_pos| within the practice's limit in its sector, no damage taken there,
    /// and the run did not end there (true for corners not reached).
    pub corners_held: Vec<bool>,
    /// The flying lap's time between samples (the sum of its sector times), s, where it was
    /// driven.
    pub flying_lap_s: Option<f64>,
    /// The flying lap's time in each corner's sector, s (empty where it was not driven).
    pub sector_times_s: Vec<f64>,
    /// Whether the search kept these margins (the best so far).
    pub kept: bool,
}

impl PracticeRun {
    /// What the search minimises: the flying lap's time where the run was held, else infinity.
    pub fn objective_s(&self) -> f64 {
        match (self.held, self.flying_lap_s) {
            (true, Some(t)) => t,
            _ => f64::INFINITY,
        }
    }
}

/// The runs of a practice and the one whose margins it keeps.
#[derive(Debug, Clone)]
pub struct Practice {
    pub runs: Vec<PracticeRun>,
    /// The kept run: the fastest held flying lap (the first run when none was held).
    pub best: usize,
    /// The line every run followed ([`RacingDriver::plan_line`]).
    pub line: TrackPath,
}

impl Practice {
    pub fn best_run(&self) -> &PracticeRun {
        &self.runs[self.best]
    }

    /// The racing driver on the practice's line with the kept run's margins (`racing` as
    /// practised with).
    pub fn driver(
        &self,
        track: &Track,
        car: &CarSpec,
        racing: RacingConfig,
        g: f64,
    ) -> RacingDriver {
        RacingDriver::on_line(track, car, racing, g, self.line.clone(), &self.best_run().margins)
    }
}

/// One driven set of margins.
struct Runner<'a> {
    track: &'a Arc<Track>,
    car: &'a CarSpec,
    sim_config: &'a SimConfig,
    racing: &'a RacingConfig,
    practice: &'a PracticeConfig,
    line: TrackPath,
}

impl Runner<'_> {
    fn run(&self, margins: &CornerMargins) -> std::io::Result<PracticeRun> {
        let g = self.sim_config.gravity_mps2;
        let mut driver = RacingDriver::on_line(
            self.track,
            self.car,
            self.racing.clone(),
            g,
            self.line.clone(),
            margins,
        );
        let mut sim =
            Sim::new(self.track.clone(), self.car, self.sim_config.clone(), StartState::at(0.0));
        let limits = DriveLimits { laps: 2, max_lap_time_s: self.practice.max_lap_time_s };
        let mut flying: Vec<Sample> = Vec::new();
        let mut laps_done = 0;
        let mut corners_held = vec![true; margins.corners.len()];
        let mut last_damage = 0.0;
        let summary = drive(&mut sim, &mut driver, &limits, None, |s, lap| {
            let k = margins.corner_at(s.s_m);
            if s.track_pos.abs() > self.practice.track_pos_limit || s.damage > last_damage {
                corners_held[k] = false;
            }
            last_damage = s.damage;
            if laps_done == 1 {
                flying.push(*s);
            }
            if let Some(l) = lap {
                laps_done = l.lap;
                if laps_done == 1 {
                    flying.push(*s);
                }
            }
        })?;
        let done = summary.end == DriveEnd::LapsDone;
        if !done {
            corners_held[margins.corner_at(summary.end_s_m)] = false;
        }
        let sector_times_s: Vec<f64> = if done && flying.len() > 1 {
            sector_times(&flying, self.track.length_m, self.track)
                .into_iter()
                .map(|(_, t)| t)
                .collect()
        } else {
            Vec::new()
        };
        let flying_lap_s = (!sector_times_s.is_empty()).then(|| sector_times_s.iter().sum());
        Ok(PracticeRun {
            margins: margins.clone(),
            end: summary.end,
            lap_times_s: summary.lap_times_s.clone(),
            max_abs_track_pos: summary.max_abs_track_pos,
            held: done && corners_held.iter().all(|&h| h),
            corners_held,
            flying_lap_s,
            sector_times_s,
            kept: false,
        })
    }
}

/// One per-corner setting practice moves: its value in a corner's margins, the step that dares
/// more (signed) and the bounds it stays within, the daring one first.
struct Knob {
    get: fn(&CornerMargin) -> f64,
    set: fn(&mut CornerMargin, f64),
    /// Added to an open corner's value after a held run (negative: daring means less).
    step: f64,
    /// The most daring value, where a corner is fixed.
    daring_limit: f64,
    /// The most cautious value a failed corner steps back to.
    cautious_limit: f64,
}

impl Knob {
    fn clamp(&self, v: f64) -> f64 {
        let (lo, hi) = if self.step > 0.0 {
            (self.cautious_limit, self.daring_limit)
        } else {
            (self.daring_limit, self.cautious_limit)
        };
        tidy(v).clamp(lo, hi)
    }
}

/// Practises the racing driver on `track` with `car` (see the module doc); `on_run` sees each run
/// as it ends, with its number from 0.
pub fn practise(
    track: &Arc<Track>,
    car: &CarSpec,
    sim_config: &SimConfig,
    racing: &RacingConfig,
    practice: &PracticeConfig,
    mut on_run: impl FnMut(usize, &PracticeRun),
) -> std::io::Result<Practice> {
    let line = RacingDriver::plan_line(track, car, racing, sim_config.gravity_mps2);
    let runner = Runner { track, car, sim_config, racing, practice, line };
    let mut knobs = vec![Knob {
        get: |c| c.lateral_fraction,
        set: |c, v| c.lateral_fraction = v,
        step: practice.lateral_step,
        daring_limit: practice.max_fraction,
        cautious_limit: practice.min_fraction,
    }];
    if practice.preview_step_s > 0.0 {
        knobs.push(Knob {
            get: |c| c.preview_s,
            set: |c, v| c.preview_s = v,
            step: -practice.preview_step_s,
            daring_limit: 0.0,
            cautious_limit: MAX_PREVIEW_S,
        });
    }
    let mut runs: Vec<PracticeRun> = Vec::new();
    let mut best = 0;
    let mut margins = racing.uniform_margins(track);
    for knob in &knobs {
        if runs.len() >= practice.max_runs {
            break;
        }
        // each setting starts from the margins of the fastest run so far
        let held = runs.get(best).filter(|b| b.held).map(|b| b.margins.clone());
        if let Some(b) = runs.get(best) {
            margins = b.margins.clone();
        }
        practise_knob(&runner, knob, &mut margins, held, &mut runs, &mut best, &mut on_run)?;
    }
    Ok(Practice { runs, best, line: runner.line })
}

/// Practice on one setting, corner by corner, from `margins` (`last_held`: the margins of the
/// held run the failed corners go back to), until every corner is fixed or the runs run out.
fn practise_knob(
    runner: &Runner,
    knob: &Knob,
    margins: &mut CornerMargins,
    mut last_held: Option<CornerMargins>,
    runs: &mut Vec<PracticeRun>,
    best: &mut usize,
    on_run: &mut impl FnMut(usize, &PracticeRun),
) -> std::io::Result<()> {
    let practice = runner.practice;
    let n = margins.corners.len();
    let mut frozen = vec![false; n];
    // set once every corner is fixed: the run after it times the final margins and ends practice
    let mut last = false;
    while runs.len() < practice.max_runs {
        let mut run = runner.run(margins)?;
        run.kept = runs.get(*best).is_none_or(|b| run.objective_s() < b.objective_s());
        if run.kept {
            *best = runs.len();
        }
        on_run(runs.len(), &run);
        if last {
            runs.push(run);
            break;
        }
        if run.held {
            for k in 0..n {
                if frozen[k] {
                    continue;
                }
                // a corner slower than in the fastest run goes back to that run's value
                let b = if run.kept { None } else { Some(&runs[*best]) };
                if let Some(b) = b
                    && run.sector_times_s[k] > b.sector_times_s[k] + practice.sector_tolerance_s
                {
                    (knob.set)(&mut margins.corners[k], (knob.get)(&b.margins.corners[k]));
                    frozen[k] = true;
                    continue;
                }
                let c = &mut margins.corners[k];
                let v = knob.clamp((knob.get)(c) + knob.step);
                (knob.set)(c, v);
                frozen[k] = v == knob.daring_limit;
            }
            last_held = Some(run.margins.clone());
        } else {
            // the corners it was not held in go back to the last held value and stay there
            // (one already back there, or with no held run yet, goes a step back)
            for k in (0..n).filter(|&k| !run.corners_held[k]) {
                let v = (knob.get)(&margins.corners[k]);
                let back = match &last_held {
                    Some(h) if !frozen[k] => (knob.get)(&h.corners[k]),
                    _ => v - knob.step,
                };
                (knob.set)(&mut margins.corners[k], knob.clamp(back));
                frozen[k] = true;
            }
        }
        let unchanged = run.margins == *margins;
        runs.push(run);
        if frozen.iter().all(|&f| f) {
            // one last run to time the final margins, unless they were just driven
            if unchanged {
                break;
            }
            last = true;
        }
    }
    Ok(())
}

/// A fraction rounded to 1e-9, so that sums of steps read as written (0.98, not 0.9800000000000001).
fn tidy(x: f64) -> f64 {
    (x * 1e9).round() / 1e9
}
