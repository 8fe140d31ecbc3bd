"""The regression oracle: every stored case, rerun, agrees with its stored numbers to 1e-9.

See ``regression_oracle.py`` (what is stored, the tolerance) and ``make_oracle.py`` (when and
how the oracle is regenerated). The lumped kernel is compiled with fast-math flags for the host
CPU, so its round-off, amplified by the snatch dynamics, depends on the CPU: its cases are
compared where the oracle's CPU is the host's and skipped, with that reason, elsewhere. The
reduced model's cases are compared on every CPU.
"""

from __future__ import annotations

import pytest
import regression_oracle as O

from chuteline.config import config_from_dict
from chuteline.models import simulate

CASES, SERIES = O.load()


def test_oracle_covers_the_case_list():
    stored = [c["id"] for c in CASES["cases"]]
    assert stored == [c[0] for c in O.CASES]
    assert len(stored) >= 30
    assert {c["model"] for c in CASES["cases"]} == {"reduced", "lumped"}


@pytest.mark.parametrize("case", CASES["cases"], ids=[c["id"] for c in CASES["cases"]])
def test_case_agrees_with_oracle(case):
    if case["model"] == "lumped" and CASES["meta"]["cpu"] != O.cpu_tag():
        pytest.skip(f"lumped oracle made on {CASES['meta']['cpu']}, this CPU is {O.cpu_tag()} (fast-math kernel)")
    result = simulate(config_from_dict(case["config"]), case["model"], record=case["record"])
    want_series = {k.split("/", 1)[1]: v for k, v in SERIES.items() if k.startswith(case["id"] + "/")}
    bad = O.compare_scalars(O.summary_scalars(result), case["summary"])
    bad += O.compare_series(O.series_of(result), want_series)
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
