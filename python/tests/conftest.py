import pathlib

import pytest


@pytest.fixture
def repo_root() -> pathlib.Path:
    """The repository (for the track files given by path)."""
    return pathlib.Path(__file__).resolve().parents[2]
