"""The regression oracle: every stored case, rerun, agrees with its stored numbers to 1e-9.

See ``regression_oracle.py`` (what is stored, the tolerance) and ``make_oracle.py`` (when and
how the oracle is regenerated). The lumped kernel is compiled with fast-math flags for the host
CPU, so its round-off, amplified by the snatch dynamics, depends on the CPU: its cases are
compared where the oracle's CPU is the host's and skipped, with that reason, elsewhere. The
reduced model's cases are compared on every CPU.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import regression_oracle as O

CASES, SERIES = O.load()


@pytest.fixture(scope="module")
def rerun(tmp_path_factory) -> tuple[dict, dict]:
    """Every stored case rerun in a fresh process with an empty numba cache.

    A compiled kernel's round-off can depend on which of its functions were compiled in the same
    process and which were loaded from numba's disk cache (inlining), and the tape cases amplify
    that to ~1e-7. Rerunning in one process from an empty cache, in the oracle's own order, is the
    condition the oracle was written under, whatever other tests compiled before.
    """
    out = tmp_path_factory.mktemp("oracle-rerun")
    env = {**os.environ, "NUMBA_CACHE_DIR": str(out / "numba")}
    script = Path(__file__).with_name("make_oracle.py")
    proc = subprocess.run(
        [sys.executable, str(script), "--from-stored", "--write-to", str(out)],
        env=env,
        capture_output=True,
        text=True,
        timeout=1800,
    )
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    return O.load(out)


def test_oracle_covers_the_case_list():
    stored = [c["id"] for c in CASES["cases"]]
    assert stored == [c[0] for c in O.CASES]
    assert len(stored) >= 30
    assert {c["model"] for c in CASES["cases"]} == {"reduced", "lumped"}


@pytest.mark.parametrize("case", CASES["cases"], ids=[c["id"] for c in CASES["cases"]])
def test_case_agrees_with_oracle(case, rerun):
    if case["model"] == "lumped" and CASES["meta"]["cpu"] != O.cpu_tag():
        pytest.skip(f"lumped oracle made on {CASES['meta']['cpu']}, this CPU is {O.cpu_tag()} (fast-math kernel)")
    got_cases, got_series = rerun
    got = next(c for c in got_cases["cases"] if c["id"] == case["id"])
    assert got["config"] == case["config"]
    want_series = {k.split("/", 1)[1]: v for k, v in SERIES.items() if k.startswith(case["id"] + "/")}
    have_series = {k.split("/", 1)[1]: v for k, v in got_series.items() if k.startswith(case["id"] + "/")}
    bad = O.compare_scalars(got["summary"], case["summary"])
    bad += O.compare_series(have_series, want_series)
    assert not bad, "\n".join(bad[:20])


def test_comparison_detects_a_change():
    """The rule flags a relative change of 1e-8 in a scalar and in one sample of a series."""
    case = CASES["cases"][0]
    key = "snatch_load_N"
    moved = {**case["summary"], key: case["summary"][key] * (1 + 1e-8)}
    diff = O.compare_scalars(moved, case["summary"])
    assert len(diff) == 1 and diff[0].startswith(key)
    assert O.compare_scalars(case["summary"], case["summary"]) == []
    ser = {k.split("/", 1)[1]: v for k, v in SERIES.items() if k.startswith(case["id"] + "/")}
    bumped = {k: v.copy() for k, v in ser.items()}
    i = int(abs(bumped["tension_pilot_end_N"]).argmax())
    bumped["tension_pilot_end_N"][i] *= 1 + 1e-8
    assert len(O.compare_series(bumped, ser)) == 1
    assert O.compare_series(ser, ser) == []
