"""The thesis's published numbers, as transcribed in ``data/thesis-values.json``.

The file lives in the repository's ``data/`` folder (set ``COOP_DATA`` to use
another folder). Indices in it are 1-based, as in the thesis.
"""
from __future__ import annotations

import json
import os
from functools import lru_cache
from pathlib import Path

from ..errors import InputError


def data_dir() -> Path:
    """The repository's ``data/`` folder (or ``$COOP_DATA``)."""
    env = os.environ.get("COOP_DATA")
    path = Path(env) if env else Path(__file__).resolve().parents[2] / "data"
    if not path.is_dir():
        raise InputError("COOP_DATA", "the coop repository's data/ folder (run from a clone, "
                         "or set COOP_DATA)", str(path))
    return path


@lru_cache(maxsize=None)
def values() -> dict:
    """All published values (the parsed ``thesis-values.json``)."""
    path = data_dir() / "thesis-values.json"
    if not path.is_file():
        raise InputError("data/thesis-values.json", "the transcribed thesis values", "missing file")
    return json.loads(path.read_text())
