"""Write the regression oracle (oracle_cases.json, oracle_series.npz) from the current models.

Run from the repository root::

    python tests/regression/make_oracle.py

When to run it: only when a change alters the physics or the numerics on purpose (a new force
term, a changed event rule, another integrator default), never to make a failing refactor pass.
A change of structure must leave ``tests/regression/test_oracle.py`` passing against the stored
oracle; a change of physics regenerates it in the same commit and says which numbers moved
and why. ``--check`` runs the cases and compares without writing (what the test does, with a
report of every difference); ``--from-stored`` reruns the stored configurations and writes, so a
physics change regenerates the oracle without the cases moving with the presets; ``--add`` does
the same and resolves the cases new in :data:`regression_oracle.CASES` from their sources;
``--new-keys`` reruns the stored configurations and adds only what the stored oracle lacks (a
new summary key or series, e.g. a new output of a model), after checking every stored value
against the rerun; each stored value is written back as it was.

Each case's configuration is resolved here from its source (a preset or an examples/ file with
overrides, :data:`regression_oracle.CASES`) and stored whole, so the stored oracle does not
depend on the presets. A case must not sit on a threshold: a tape that holds must hold with a
margin (its peak load below 97 % of its strength), or round-off on another CPU could flip it;
the script refuses to write such a case.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

import regression_oracle as O  # noqa: E402

from chuteline import __version__  # noqa: E402
from chuteline.config import config_from_dict, load_config  # noqa: E402
from chuteline.models import simulate  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
#: a held tape's peak load must stay below this fraction of its strength
HOLD_MARGIN = 0.97


def resolve(source: str, overrides: tuple[str, ...]) -> dict:
    """The resolved configuration of a case, as plain data."""
    src = str(ROOT / source) if source.endswith(".yaml") else source
    return load_config(src, list(overrides)).to_dict()


def threshold_problems(result) -> list[str]:
    s = result.summary
    out = []
    for i, e in enumerate(s.tapes):
        if e.t_reach_s is not None and e.t_break_s is None and e.peak_tension_N is not None:
            if e.peak_tension_N > HOLD_MARGIN * e.break_strength_N:
                out.append(f"tape {i} holds at {e.peak_tension_N:.1f} N of {e.break_strength_N:.1f} N")
    if s.outcome == "undecided":
        out.append("the run is undecided")
    return out


def by_id_of(stored) -> dict:
    """The stored cases by id."""
    return {c["id"]: c for c in stored[0]["cases"]}


def stored_series(stored, cid: str) -> dict[str, np.ndarray]:
    """The stored series of one case, by name."""
    return {k.split("/", 1)[1]: v for k, v in stored[1].items() if k.startswith(cid + "/")}


def with_new_keys_only(scalars: dict, ser: dict, want: dict, want_ser: dict) -> tuple[dict, dict, list[str]]:
    """The stored scalars and series with the rerun's new keys added; what disagrees.

    Every stored key must be in the rerun and agree with it (the oracle's rule); only keys the
    stored case lacks are taken from the rerun, so every stored value is kept exactly.
    """
    common = {k: v for k, v in scalars.items() if k in want}
    common_ser = {k: v for k, v in ser.items() if k in want_ser}
    bad = O.compare_scalars(common, want) + O.compare_series(common_ser, want_ser)
    out = {**want, **{k: v for k, v in scalars.items() if k not in want}}
    out_ser = {**want_ser, **{k: v for k, v in ser.items() if k not in want_ser}}
    return out, out_ser, bad


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare with the stored oracle, write nothing")
    ap.add_argument(
        "--from-stored",
        action="store_true",
        help="rerun each case from its stored configuration and write (a physics change; presets not re-read)",
    )
    ap.add_argument(
        "--add",
        action="store_true",
        help="as --from-stored for the stored cases, and resolve the cases new in CASES from their sources",
    )
    ap.add_argument(
        "--new-keys",
        action="store_true",
        help="rerun the stored cases; add the keys the oracle lacks, keep every stored value as it is "
        "(refused where a stored value moved)",
    )
    ap.add_argument("--write-to", type=Path, default=None, help="write the two files into this folder instead")
    args = ap.parse_args()
    stored = O.load() if (args.check or args.from_stored or args.add or args.new_keys) else None
    if args.new_keys and (missing := [c[0] for c in O.CASES if c[0] not in by_id_of(stored)]):
        print("--new-keys adds keys to stored cases only; new cases:", ", ".join(missing), "(use --add)")
        return 1
    by_id = by_id_of(stored) if stored else {}
    cases, series, failed = [], {}, []
    t_all = time.perf_counter()
    for cid, model, source, overrides, record in O.CASES:
        if args.add and cid not in by_id:
            cfg_dict = resolve(source, overrides)
        else:
            cfg_dict = by_id[cid]["config"] if stored else resolve(source, overrides)
        t0 = time.perf_counter()
        result = simulate(config_from_dict(cfg_dict), model, record=record)
        dt = time.perf_counter() - t0
        scalars, ser = O.summary_scalars(result), O.series_of(result)
        problems = threshold_problems(result)
        print(f"{cid:28s} {dt:6.2f} s  {result.summary.headline()}", *(f"  ! {p}" for p in problems), sep="\n")
        if problems:
            failed.append(cid)
        if args.new_keys:
            scalars, ser, bad = with_new_keys_only(scalars, ser, by_id[cid]["summary"], stored_series(stored, cid))
            for b in bad:
                print("   ", b)
            failed += [cid] if bad else []
        if args.check:
            want = by_id[cid]
            want_ser = {k.split("/", 1)[1]: v for k, v in stored[1].items() if k.startswith(cid + "/")}
            bad = O.compare_scalars(scalars, want["summary"]) + O.compare_series(ser, want_ser)
            for b in bad:
                print("   ", b)
            failed += [cid] if bad else []
        cases.append(
            {
                "id": cid,
                "model": model,
                "record": record,
                "source": source,
                "overrides": list(overrides),
                "config": cfg_dict,
                "summary": scalars,
            }
        )
        series.update({f"{cid}/{k}": v for k, v in ser.items()})
    print(f"{len(cases)} cases in {time.perf_counter() - t_all:.1f} s")
    if failed:
        print("failed:", ", ".join(failed))
        return 1
    if not args.check:
        meta = {
            "chuteline_version": __version__,
            "cpu": O.cpu_tag(),
            "ts_step": O.TS_STEP,
            "field_step": [O.FIELD_T_STEP, O.FIELD_S_STEP],
        }
        if args.new_keys:  # the stored cases were made there and then
            meta = stored[0]["meta"]
        folder = args.write_to or O.CASES_JSON.parent
        cases_json, series_npz = folder / O.CASES_JSON.name, folder / O.SERIES_NPZ.name
        cases_json.write_text(json.dumps({"meta": meta, "cases": cases}, indent=1) + "\n")
        np.savez_compressed(series_npz, **series)
        size = cases_json.stat().st_size + series_npz.stat().st_size
        print(f"wrote {cases_json} and {series_npz.name}: {size / 1e6:.2f} MB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
