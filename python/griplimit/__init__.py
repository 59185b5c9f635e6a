"""griplimit for Python: a Rapier multibody race car with a Pacejka tire layer on TORCS-style
tracks, rendered by wgpu, as Gymnasium environments (pixels or state), a native vector environment,
a Stable-Baselines3 adapter (`griplimit.sb3`) and the physics studies (`griplimit.study`).

    import gymnasium, griplimit
    env = gymnasium.make("griplimit/Brondehach-v0")               # 4x84x84 uint8 frames
    env = gymnasium.make("griplimit/Track-v0", track="tracks/x.toml", observation="state")
    envs = gymnasium.make_vec("griplimit/Brondehach-v0", num_envs=24,
                              vectorization_mode="vector_entry_point")
"""

import os as _os
import tempfile as _tempfile

# as the griplimit command sets them (docs/camera.md): lavapipe rasterises in the thread that
# submits (fastest with one renderer per worker thread), and Mesa's warning about a missing
# XDG_RUNTIME_DIR on headless machines stays silent; read when the first renderer is made
_os.environ.setdefault("LP_NUM_THREADS", "0")
_os.environ.setdefault("XDG_RUNTIME_DIR", _tempfile.gettempdir())

from gymnasium.envs.registration import register, registry  # noqa: E402

from . import _griplimit  # noqa: E402
from .envs import GriplimitEnv, GriplimitVectorEnv, build_shared  # noqa: E402

__all__ = ["GriplimitEnv", "GriplimitVectorEnv", "build_shared", "ENV_IDS", "bundled_files"]

#: The registered ids and the keyword arguments each one fixes.
ENV_IDS = {
    "griplimit/Brondehach-v0": {"track": "brondehach"},
    "griplimit/Oval-v0": {"track": "oval"},
    "griplimit/Track-v0": {"require_track": True},
}

for _id, _kwargs in ENV_IDS.items():
    if _id not in registry:
        register(
            id=_id,
            entry_point="griplimit.envs:GriplimitEnv",
            vector_entry_point="griplimit.envs:GriplimitVectorEnv",
            kwargs=dict(_kwargs),
        )


def bundled_files() -> list[str]:
    """The tracks, car, stepping and run files compiled into the package."""
    return list(_griplimit.bundled())
