"""Data: configurations in range with spacing, splits by configuration, npz cache without pickles."""

import numpy as np
import pytest
from synthetic_fields import TINY_DATA, synthetic_reduced, synthetic_simulate

from chuteline.surrogate import dataset as ds
from chuteline.surrogate.features import FeatureSpec


def test_configurations_respect_the_design_range():
    spec = ds.DataSpec(base="default", n_configs=30, seed=3)
    configs, split = ds.sample_configs(spec)
    counts = set()
    for c in configs:
        p = np.asarray(c.tapes.positions_m)
        counts.add(len(p))
        if len(p):
            assert p.min() >= 2.0 and p.max() <= 22.0
            assert np.all(np.diff(p) >= 2.0 - 1e-9)
            assert min(c.tapes.break_strength_N) >= 1000 and max(c.tapes.break_strength_N) <= 2000
    assert counts == set(range(7))
    assert configs[0].tapes.count == 0 and 0 in split["train"]
    tr, va, te = (set(split[k]) for k in ("train", "val", "test"))
    assert not (tr & va) and not (tr & te) and not (va & te)
    assert len(tr | va | te) == len(configs)
    assert configs[max(te)].name == "paper-G1"


def test_cache_round_trip_without_pickles(tmp_path):
    spec = ds.DataSpec(**TINY_DATA)
    recs, _ = ds.generate(
        spec,
        tmp_path,
        indices=[1],
        simulate=synthetic_simulate,
        simulate_reduced=synthetic_reduced,
        progress=False,
    )
    f = next(tmp_path.glob("cfg_001_*.npz"))
    back = ds.load_record(f)  # np.load(..., allow_pickle=False) inside
    assert np.array_equal(back.T, recs[0].T)
    assert back.config == recs[0].config
    assert back.events == recs[0].events


def test_single_configuration_splits_points(tmp_path):
    spec = ds.DataSpec(**{**TINY_DATA, "n_configs": 1, "tape_count": (0, 0)})
    recs, split = ds.generate(
        spec, tmp_path, simulate=synthetic_simulate, simulate_reduced=synthetic_reduced, progress=False
    )
    m = ds.grid_split_masks(recs[0], spec.point_split, spec.seed)
    assert not (m["train"] & m["test"]).any() and not (m["val"] & m["test"]).any()
    assert (m["train"] | m["val"] | m["test"]).all()
    fs = FeatureSpec("none", t_max_s=spec.t_max_s)
    tr = ds.build_points(recs, split, "train", spec, fs, 5000.0, 50.0, all_points=True)
    te = ds.build_points(recs, split, "test", spec, fs, 5000.0, 50.0, all_points=True)
    keys_tr = {tuple(x) for x in tr.X.tolist()}
    assert not any(tuple(x) in keys_tr for x in te.X.tolist())


def test_event_sampling_concentrates_points_near_events(tmp_path):
    spec = ds.DataSpec(**TINY_DATA)
    recs, _ = ds.generate(
        spec,
        tmp_path,
        indices=[6],
        simulate=synthetic_simulate,
        simulate_reduced=synthetic_reduced,
        progress=False,
    )
    rec = recs[0]
    times = np.asarray(ds.event_times(rec)[0])

    def near_share(event_fraction):
        sp = ds.DataSpec(**{**TINY_DATA, "event_fraction": event_fraction})
        it, _ = ds.sample_points(rec, 20000, sp, np.random.default_rng(0))
        return (np.min(np.abs(rec.t[it][:, None] - times[None, :]), axis=1) < 0.01).mean()

    assert near_share(0.5) > near_share(0.0) + 0.2


def test_too_many_tapes_for_the_range():
    from chuteline.errors import ChutelineError

    with pytest.raises(ChutelineError, match="do not fit"):
        ds.sample_positions(np.random.default_rng(0), 12, 2.0, 22.0, 2.0)


def test_solver_runs_on_workers_give_the_records_of_one_process(tmp_path):
    """The lumped runs of the data through chuteline.simulate_many on 2 workers are the runs of
    this process, bit for bit (fields, events, summaries)."""
    spec = ds.DataSpec(n_configs=5, n_nodes=21, t_max_s=0.4, seed=1)
    many, _ = ds.generate(spec, tmp_path / "w2", indices=[1, 2, 3, 4], workers=2, progress=False)
    one, _ = ds.generate(spec, tmp_path / "w1", indices=[1, 2, 3, 4], workers=1, progress=False)
    assert [r.index for r in many] == [1, 2, 3, 4]
    for a, b in zip(many, one, strict=True):
        for f in ("T", "alpha", "v_y", "t", "s"):
            assert np.array_equal(getattr(a, f), getattr(b, f)), (a.index, f)
        assert a.events == b.events and a.reduced == b.reduced and a.summary == b.summary
    names = sorted(p.name for p in (tmp_path / "w2").glob("cfg_*.npz"))
    assert names == sorted(p.name for p in (tmp_path / "w1").glob("cfg_*.npz")) and len(names) == 4


def test_progress_lines_on_a_log_file_start_before_the_first_run(tmp_path, capsys):
    """Without a terminal the data's progress is a line at the start (before any solver run)
    and one every 10 % up to the last."""
    seen_before_first_run = []

    def simulate(config):
        if not seen_before_first_run:
            seen_before_first_run.append(capsys.readouterr().err)
        return synthetic_simulate(config)

    spec = ds.DataSpec(**TINY_DATA)
    ds.generate(spec, tmp_path, indices=[1, 2, 3], simulate=simulate, simulate_reduced=synthetic_reduced)
    assert seen_before_first_run[0].strip() == "solver runs (training data): 0/3, 0 s"
    rest = capsys.readouterr().err.strip().splitlines()
    assert [line.split(",")[0] for line in rest] == [f"solver runs (training data): {k}/3" for k in (1, 2, 3)]
