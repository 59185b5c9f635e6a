"""The physics-fidelity studies from Python; each returns its summary as a dict and releases the
GIL while it runs (threads, processes and Ray workers run them side by side)."""

from __future__ import annotations

import json
import os
from typing import Any, Sequence

from . import _griplimit
from .envs import CARS, TRACKS, _source


def lap(
    track: str | os.PathLike = "brondehach",
    car: str | os.PathLike = "155-dtm",
    *,
    sim: str | os.PathLike | None = None,
    overrides: dict[str, Any] | None = None,
    drivers: Sequence[str] = ("baseline", "racing"),
) -> dict[str, Any]:
    """The lap study (`griplimit study lap`): the QSS lap times on the centreline and on the
    minimum-curvature line, and each classical driver's flying lap with its time, whether it was
    clean, its ratios to both QSS laps and its driving measures.

    `overrides`: dotted keys of the car file set to new values, e.g.
    `{"tire.pacejka.pdy1": 1.5}`; each key must exist in the file.
    """
    track_src = _source(track, {t: f"tracks/{t}.toml" for t in TRACKS}, "track")
    car_src = _source(car, CARS, "car")
    sim_src = "bundled:configs/sim.toml" if sim is None else _source(sim, {}, "sim")
    if isinstance(drivers, str):
        drivers = [drivers]
    return _griplimit.study_lap(
        track_src, car_src, sim_src, json.dumps(dict(overrides or {})), list(drivers)
    )
