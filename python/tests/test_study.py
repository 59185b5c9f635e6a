"""The lap study from Python."""

import pytest

from griplimit import study


def test_lap_study_on_the_oval_and_a_car_parameter_moves_it():
    base = study.lap("oval", drivers=["baseline"])
    assert base["track"] == "Oval" and 600 < base["track_length_m"] < 700
    assert base["qss_line_s"] < base["qss_centreline_s"]
    lap = base["drivers"]["baseline"]
    assert lap["clean"] and lap["lap_time_s"] > base["qss_line_s"]
    assert 0 < lap["metrics"]["full_throttle_share"] <= 1
    grippy = study.lap("oval", drivers=["baseline"], overrides={"tire.pacejka.pdy1": 1.9})
    assert grippy["qss_centreline_s"] < base["qss_centreline_s"], "more lateral grip, faster QSS lap"


def test_lap_study_bad_arguments():
    with pytest.raises(ValueError, match="unknown driver `robot`"):
        study.lap("oval", drivers=["robot"])
    with pytest.raises(ValueError, match="tire.pacejka.nope"):
        study.lap("oval", overrides={"tire.pacejka.nope": 1.0})
    with pytest.raises(ValueError, match="expected a float"):
        study.lap("oval", overrides={"tire.pacejka.pdy1": "high"})
