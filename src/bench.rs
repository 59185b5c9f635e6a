//! `griplimit bench physics`: control steps per second (25 substeps each) for one car and for many
//! cars across the cores, each car in its own Rapier world driven by the baseline driver.

use crate::driver::{BaselineConfig, BaselineDriver, Driver};
use crate::sim::{Sim, SimConfig, StartState};
use crate::track::Track;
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
pub fn physics(track: Arc<Track>, car: &CarSpec, sim: &SimConfig, cars: usize, threads: usize, steps: u64) -> PhysicsBenchRow {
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
                            let start = StartState::at(s.s_m);
                            s.reset(start);
                        }
                    }
                }
            });
        }
    });
    PhysicsBenchRow { cars, threads, control_steps: steps * cars as u64, wall_s: t0.elapsed().as_secs_f64() }
}
