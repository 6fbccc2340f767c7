"""The committed virtual-lab logs can never drift from their generator unnoticed."""
import importlib.util
import json
from pathlib import Path

from coop.identification import logs

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "data" / "ip02"


def test_regenerated_logs_are_identical(tmp_path):
    spec = importlib.util.spec_from_file_location("gen", ROOT / "data" / "generate_ip02_logs.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    written = gen.main(tmp_path)
    committed = sorted(p.name for p in DATA.glob("*.csv"))
    assert sorted(p.name for p in written) == committed
    for path in written:
        side = json.loads(logs.sidecar_path(DATA / path.name).read_text())
        assert side["synthetic"] is True
        assert logs.sha256(path) == side["sha256"] == logs.sha256(DATA / path.name), path.name
