//! The physics-fidelity studies callable from Python: results as dicts, the GIL released while
//! they run (so threads and Ray workers run them side by side).

use crate::convert::{self, value_error};
use crate::envs::overrides;
use crate::spec::{load_car, load_sim, load_track};
use clap::ValueEnum;
use griplimit::driver::DriverKind;
use griplimit::study::manoeuvres::{flying_lap, qss_laps};
use griplimit::telemetry::driving_metrics;
use pyo3::prelude::*;
use serde_json::json;
use std::sync::Arc;

/// The lap study: the QSS lap times on the centreline and the minimum-curvature line, and each
/// driver's flying lap (time, clean, ratios to both QSS laps, driving measures) as a dict.
#[pyfunction]
#[pyo3(signature = (track, car, sim, car_overrides, drivers))]
pub fn study_lap<'py>(
    py: Python<'py>,
    track: &str,
    car: &str,
    sim: &str,
    car_overrides: &str,
    drivers: Vec<String>,
) -> PyResult<Bound<'py, PyAny>> {
    let kinds: Vec<DriverKind> = drivers
        .iter()
        .map(|d| {
            DriverKind::from_str(d, true).map_err(|_| {
                value_error(format!("drivers: unknown driver `{d}`; expected baseline or racing"))
            })
        })
        .collect::<PyResult<_>>()?;
    let track = Arc::new(load_track(track).map_err(value_error)?);
    let car = load_car(car, &overrides(car_overrides, "overrides")?).map_err(value_error)?;
    let sim = load_sim(sim).map_err(value_error)?;
    let summary = py
        .detach(|| -> anyhow::Result<serde_json::Value> {
            let road = track.spec.surfaces.road.friction;
            let qss = qss_laps(&track, &car, sim.gravity_mps2);
            let (qss_cl, qss_rl) = (qss.centreline_lap.lap_time_s, qss.line_lap.lap_time_s);
            let mut laps = serde_json::Map::new();
            for kind in kinds {
                let lap = flying_lap(track.clone(), &car, &sim, kind)?;
                let m = driving_metrics(&lap.trace, &car, road, sim.gravity_mps2);
                laps.insert(
                    kind.name().to_string(),
                    json!({
                        "lap_time_s": lap.lap_time_s,
                        "clean": lap.clean,
                        "of_qss_line": lap.lap_time_s / qss_rl,
                        "of_qss_centreline": lap.lap_time_s / qss_cl,
                        "metrics": m,
                    }),
                );
            }
            Ok(json!({
                "track": track.name,
                "car": car.name,
                "track_length_m": track.length_m,
                "qss_centreline_s": qss_cl,
                "qss_line_s": qss_rl,
                "drivers": laps,
            }))
        })
        .map_err(|e| value_error(format!("{e:#}")))?;
    convert::json(py, &summary)
}
