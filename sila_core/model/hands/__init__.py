"""The hand models SiLa simulates, one folder each with its URDF and README.

`hand_model(name)` gives a model's `HandSpec`; `urdf_path(name)` its committed URDF, which a test
checks equals `hand_model(name).urdf()`. `paper15` is the default wherever the paper's
formulation or its Table II is run.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

from sila_core.errors import ConfigError
from sila_core.model.spec import HandSpec

HANDS_DIR = Path(__file__).resolve().parent
HAND_MODELS: tuple[str, ...] = ("paper15", "human23", "shadow", "leap")
DEFAULT_HAND_MODEL = "paper15"


def check_hand_model(name: object) -> str:
    if not isinstance(name, str) or name not in HAND_MODELS:
        raise ConfigError(f"hand_model: {name!r}, expected one of {', '.join(HAND_MODELS)}")
    return name


@cache
def hand_model(name: str = DEFAULT_HAND_MODEL) -> HandSpec:
    check_hand_model(name)
    if name == "paper15":
        from sila_core.model.hand import paper15_spec

        return paper15_spec()
    if name == "shadow":
        from sila_core.model.hands.shadow.spec import shadow_spec

        return shadow_spec()
    if name == "leap":
        from sila_core.model.hands.leap.spec import leap_spec

        return leap_spec()
    from sila_core.model.hands.human23.spec import human23_spec

    return human23_spec()


def urdf_path(name: str = DEFAULT_HAND_MODEL) -> Path:
    return HANDS_DIR / check_hand_model(name) / f"{name}.urdf"


def write_urdfs() -> list[Path]:
    out = []
    for name in HAND_MODELS:
        path = urdf_path(name)
        path.write_text(hand_model(name).urdf())
        out.append(path)
    return out

