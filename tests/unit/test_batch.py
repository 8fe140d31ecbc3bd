"""Batched runs: simulate_many against one simulate per configuration."""

from __future__ import annotations

import dataclasses

import pytest

import chuteline
from chuteline.config import load_config
from chuteline.errors import ConfigError
from chuteline.models import simulate
from chuteline.models.batch import BatchError, RunFailure, simulate_many

FRICTIONS_N = [250.0, 320.0, 400.0, 480.0, 560.0, 700.0]


def reduced_cases():
    return [load_config("paper-tapes6", [f"pack.friction_N={f}"]) for f in FRICTIONS_N]


def summaries(results):
    return [dataclasses.asdict(r.summary) for r in results]


def test_public_api_exports_it():
    assert chuteline.simulate_many is simulate_many


@pytest.mark.parametrize("workers", [1, 2])
def test_results_in_input_order_and_equal_to_single_runs(workers):
    cases = reduced_cases()
    got = simulate_many(cases, "reduced", workers=workers, chunksize=2, progress=False)
    want = [simulate(c, "reduced", record=False) for c in cases]
    assert summaries(got) == summaries(want)
    # the friction changes the extraction: the order is visible in the results
    assert len({r.summary.extraction_time_s for r in got}) == len(cases)
    assert [r.config.pack.friction_N for r in got] == FRICTIONS_N
    # a summary-only result carries the caller's configuration and an empty time series
    assert all(r.config == c for r, c in zip(got, cases, strict=True))
    assert all(len(r.timeseries.variables) == 0 and not r.has_fields for r in got)


def test_record_keeps_the_time_series():
    cases = reduced_cases()[:2]
    got = simulate_many(cases, workers=2, record=True, progress=False)
    want = simulate(cases[1], "reduced", record=True)
    assert got[1].timeseries.equals(want.timeseries)
    assert len(got[1].timeseries["time"]) > 100


def test_lumped_summary_only_leaves_the_field_in_the_worker():
    ov = ["lumped.n_nodes=30", "solver.t_end_s=0.4"]
    cases = [load_config("paper-notape", [*ov, f"pack.friction_N={f}"]) for f in (400.0, 500.0)]
    got = simulate_many(cases, "lumped", workers=2, progress=False)
    assert not got[0].has_fields and len(got[0].timeseries.data_vars) == 0
    assert summaries(got) == summaries([simulate(c, "lumped") for c in cases])


def bad_case():
    # a step above the lumped model's stability limit: refused for this configuration only
    return load_config(
        "paper-notape", ["lumped.n_nodes=30", "solver.t_end_s=0.2", "lumped.dt_s=0.01", "name=too-coarse"]
    )


def good_case():
    return load_config("paper-notape", ["lumped.n_nodes=30", "solver.t_end_s=0.2"])


def test_a_failing_configuration_is_named_after_all_others_ran():
    with pytest.raises(BatchError) as info:
        simulate_many([good_case(), bad_case(), good_case()], "lumped", workers=2, progress=False)
    err = info.value
    assert [f.index for f in err.failures] == [1]
    assert err.failures[0].error == "ConfigError" and "lumped.dt_s" in err.failures[0].message
    assert "1 of 3 configurations failed" in str(err) and "configuration 1 ('too-coarse')" in str(err)


def test_keep_returns_the_failure_in_its_place():
    got = simulate_many([bad_case(), good_case()], "lumped", workers=1, on_error="keep", progress=False)
    assert isinstance(got[0], RunFailure) and got[0].index == 0 and got[0].name == "too-coarse"
    assert not isinstance(got[1], RunFailure) and got[1].summary.model == "lumped"


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"workers": 0}, "workers"),
        ({"chunksize": 0}, "chunksize"),
        ({"model": "nope"}, "model"),
        ({"on_error": "x"}, "on_error"),
    ],
)
def test_bad_arguments_name_the_argument(kwargs, field):
    with pytest.raises(ConfigError, match=field):
        simulate_many(reduced_cases()[:1], progress=False, **kwargs)


def test_progress_bar_and_empty_input(capsys):
    assert simulate_many([], workers=2) == []
    got = simulate_many(reduced_cases()[:2], workers=1, progress=True)
    assert len(got) == 2
