"""`python -m derive` runs end to end and writes the same bytes under any hash seed."""
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _derive(out: Path, seed: str) -> bytes:
    env = {**os.environ, "PYTHONHASHSEED": seed}
    subprocess.run([sys.executable, "-m", "derive", "--out", str(out)], cwd=ROOT, env=env, check=True,
                   capture_output=True)
    return (out / "errata" / "scara.json").read_bytes()


def test_errata_file_is_deterministic_and_checked_in(tmp_path):
    first = _derive(tmp_path / "a", "1")
    second = _derive(tmp_path / "b", "4242")
    assert first == second
    checked_in = ROOT / "generated" / "errata" / "scara.json"
    assert checked_in.read_bytes() == first, "generated/ is stale: run `make derive`"
    document = json.loads(first)
    statuses = {e["label"]: e["status"] for e in document["entries"]}
    assert statuses["Gamma_1"] == "misprint" and statuses["Gamma_2"] == "matches"
    assert {c["claim"] for c in document["claims"]}
