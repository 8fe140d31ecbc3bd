r"""Seeded, resumable training of a surrogate on solver fields.

Optimiser AdamW (decoupled weight decay) with a linear warm-up and a cosine decay of the
learning rate, :math:`\eta(k) = \eta_{min} + \tfrac12(\eta_0 - \eta_{min})(1 + \cos(\pi
(k - k_w) / (K - k_w)))` after ``warmup_steps`` k_w, gradient-norm clipping, mini-batches drawn
with replacement from the training points by a seeded ``torch.Generator``.

Reproducibility: the data (configurations, points), the initial weights and the batch order all
derive from the seeds; with the same thread count two runs give the same weights. Every
``checkpoint_every`` steps the weights, the AdamW moments and the batch generator's state are
written to ``checkpoint/ckpt.safetensors`` (+ ``ckpt.json``: step, history, settings); a run
started again on the same directory resumes from there and ends with the same weights as an
uninterrupted run (tested).

Outputs in ``out_dir``: ``model.safetensors`` + ``model.json`` (:mod:`chuteline.surrogate.
model_io`), ``train_log.json`` (loss and validation history), ``data/`` (the cached solver
fields, .npz).
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import torch

from chuteline.errors import ChutelineError
from chuteline.surrogate import dataset as ds
from chuteline.surrogate.features import FeatureSpec
from chuteline.surrogate.loss import LossSpec, PhysicsConstants, data_loss, physics_residual
from chuteline.surrogate.network import ArchSpec, arch_preset, build, count_parameters
from chuteline.surrogate.results import LogEntry, TrainResult, ValidationMetrics


@dataclass(frozen=True)
class TrainSpec:
    """Optimisation settings (stored in model.json)."""

    steps: int = 4000
    batch_size: int = 4096
    lr: float = 2e-3
    min_lr_fraction: float = 0.01
    weight_decay: float = 1e-5
    warmup_steps: int = 100
    grad_clip: float = 1.0
    seed: int = 0
    checkpoint_every: int = 500
    eval_every: int = 500
    threads: int = 1
    val_points_per_config: int = 10000

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def lr_at(step: int, spec: TrainSpec) -> float:
    """Learning rate at step ``step`` (0-based): linear warm-up then cosine decay."""
    if step < spec.warmup_steps:
        return spec.lr * (step + 1) / spec.warmup_steps
    span = max(spec.steps - spec.warmup_steps, 1)
    x = min((step - spec.warmup_steps) / span, 1.0)
    lo = spec.lr * spec.min_lr_fraction
    return lo + 0.5 * (spec.lr - lo) * (1.0 + math.cos(math.pi * x))


#: Optimisation settings of each preset (``chuteline train --arch NAME``).
PRESET_TRAINING: dict[str, TrainSpec] = {
    "cpu": TrainSpec(steps=6000, batch_size=4096, lr=2e-3),
    "cpu-fast": TrainSpec(steps=6000, batch_size=4096, lr=2e-3),
    "paper-a": TrainSpec(steps=12000, batch_size=4096, lr=1e-3),
    "paper-b": TrainSpec(steps=5000, batch_size=4096, lr=5e-4),
}


def default_data(arch: str) -> ds.DataSpec:
    """The data set a preset trains on: paper-a one no-tape configuration, else tape layouts."""
    if arch == "paper-a":
        return ds.DataSpec(base="paper-notape", n_configs=1, tape_count=(0, 0), n_nodes=None, paper_g1_test=False)
    return ds.DataSpec()


def design_data(data: ds.DataSpec, base: str | None, vary: list[str], arch: str) -> ds.DataSpec:
    """``data`` over the design space ``vary`` (``KEY=LO:HI`` items) of the system ``base``.

    ``base`` is a preset name or YAML file (None: ``data.base``). Tape ranges replace the
    drawn tapes' ranges (the tape count defaults to as many as fit at ``data.min_spacing_m``,
    at most 6); without them every configuration keeps the base's tapes. The varied scalars
    are stored in ``data.scalars``. One-line :class:`~chuteline.errors.ChutelineError` on a bad item.
    """
    from chuteline.surrogate.design_space import parse_design_space
    from chuteline.surrogate.features import MAX_TAPES

    if arch == "paper-a":
        raise ChutelineError("--vary/--base: paper-a trains on one configuration; choose cpu, cpu-fast or paper-b")
    if base is not None and Path(base).is_file():
        base = str(Path(base).resolve())  # the data can be remade from elsewhere (evaluate)
    data = dataclasses.replace(data, base=base or data.base, paper_g1_test=False)
    space = parse_design_space(ds.base_config(dataclasses.replace(data, fixed_tapes=True)), vary)
    scalars = tuple((v.key, v.lo, v.hi) for v in space.scalars)
    if not space.varies_tapes:
        return dataclasses.replace(data, scalars=scalars, fixed_tapes=True)
    assert space.positions_m is not None and space.strengths_N is not None
    lo, hi = space.positions_m
    fit = min(MAX_TAPES, int((hi - lo) // data.min_spacing_m) + 1)
    count = space.tape_count or (0, fit)
    if count[1] > fit:
        raise ChutelineError(
            f"--vary tapes.count: {count[1]} tapes at {data.min_spacing_m:g} m spacing do not fit in "
            f"positions [{lo:g}, {hi:g}] m (at most {fit})"
        )
    return dataclasses.replace(
        data, scalars=scalars, positions_m=(lo, hi), strengths_N=space.strengths_N, tape_count=count
    )


def default_events_from(kind: str) -> str:  # noqa: ARG001 - one default for every kind so far
    """Event source of a feature kind: the reduced model's own events. ``event-model`` (the
    lumped model's, predicted, with the reduced state aligned to them) is chosen explicitly
    (``--events-from event-model``); docs/SURROGATE.md section 2 has its measured errors."""
    return "reduced"


def default_features(arch: str) -> str:
    """Feature kind of a preset: none (paper-a), events (paper-b: 18), events+state (cpu: 19 + 6 per point)."""
    return {"paper-a": "none", "paper-b": "events"}.get(arch, "events+state")


# ---------------------------------------------------------------- checkpoints


def _save_checkpoint(path: Path, net, opt, gen: torch.Generator, state: dict[str, Any]) -> None:
    from safetensors.torch import save_file

    path.mkdir(parents=True, exist_ok=True)
    tensors = {f"model.{k}": v.detach().contiguous() for k, v in net.state_dict().items()}
    osd = opt.state_dict()
    for i, st in osd["state"].items():
        for k, v in st.items():
            tensors[f"opt.{i}.{k}"] = torch.as_tensor(v).detach().contiguous().clone()
    tensors["rng.batch"] = gen.get_state()
    tmp = path / "ckpt.tmp.safetensors"
    save_file(tensors, str(tmp))
    tmp.replace(path / "ckpt.safetensors")
    meta = {**state, "param_groups": osd["param_groups"]}
    (path / "ckpt.tmp.json").write_text(json.dumps(meta, indent=1))
    (path / "ckpt.tmp.json").replace(path / "ckpt.json")


def _load_checkpoint(path: Path, net, opt, gen: torch.Generator) -> dict[str, Any]:
    from safetensors.torch import load_file

    from chuteline.surrogate.model_io import _check_safetensors

    f = path / "ckpt.safetensors"
    _check_safetensors(f)
    tensors = load_file(str(f))
    meta = json.loads((path / "ckpt.json").read_text())
    net.load_state_dict({k[6:]: v for k, v in tensors.items() if k.startswith("model.")})
    opt_state: dict[int, dict[str, torch.Tensor]] = {}
    for k, v in tensors.items():
        if k.startswith("opt."):
            _, i, name = k.split(".", 2)
            opt_state.setdefault(int(i), {})[name] = v
    opt.load_state_dict({"state": opt_state, "param_groups": meta["param_groups"]})
    gen.set_state(tensors["rng.batch"])
    return meta


# ---------------------------------------------------------------- training


@torch.no_grad()
def _val_metrics(net, pts: ds.PointSet, spec: ArchSpec, loss: LossSpec) -> dict[str, float]:
    X = torch.from_numpy(pts.X)
    C = torch.from_numpy(pts.context)
    cfg = torch.from_numpy(pts.cfg)
    Y = torch.from_numpy(pts.Y)
    preds = []
    for a in range(0, len(X), 65536):
        ctx = C[cfg[a : a + 65536]] if C.shape[1] else None
        preds.append(net(X[a : a + 65536], ctx))
    P = torch.cat(preds)
    total, parts = data_loss(P, Y, loss)
    err = P - Y
    return {
        "val_loss": float(total),
        "val_rms_alpha": float(err[:, 0].pow(2).mean().sqrt()),
        "val_rms_T_N": float(err[:, 1].pow(2).mean().sqrt()) * spec.T_scale_N,
        "val_rms_v_m_s": float(err[:, 2].pow(2).mean().sqrt()) * spec.v_scale_m_s,
    }


def _train_result(
    model_dir: Path | None,
    net,
    step: int,
    running: float,
    seconds: float,
    history: list[dict[str, float]],
    val: dict[str, float] | None,
) -> TrainResult:
    """What :func:`train` returns: ``model_dir`` None (and ``val`` None) for a run stopped at
    ``stop_after``; ``running`` is the smoothed loss, ``seconds`` the optimisation's time."""
    return TrainResult(
        model_dir=model_dir,
        steps=step,
        stopped=model_dir is None,
        n_parameters=count_parameters(net),
        final_loss=running,
        seconds=seconds,
        history=tuple(LogEntry.from_dict(h) for h in history),
        val=None if val is None else ValidationMetrics.from_dict(val),
    )


def train(
    arch: str | ArchSpec,
    out_dir: Path | str,
    *,
    data: ds.DataSpec | None = None,
    features: str | None = None,
    events_from: str | None = None,
    loss: LossSpec | None = None,
    train_spec: TrainSpec | None = None,
    arch_overrides: dict[str, Any] | None = None,
    records: list[ds.ConfigRecord] | None = None,
    split: dict[str, list[int]] | None = None,
    simulate=None,
    simulate_reduced=None,
    resume: bool = True,
    stop_after: int | None = None,
    progress: bool = True,
    init_seed: int | None = None,
    workers: int | None = None,
) -> TrainResult:
    """Train a surrogate and save it in ``out_dir``.

    Parameters
    ----------
    arch : preset name (``paper-a``, ``paper-b``, ``cpu``) or an :class:`ArchSpec`.
    out_dir : model directory (weights, model.json, checkpoints, data cache).
    data : how to make the data (default per preset, :func:`default_data`).
    features : tape feature kind (default per preset, :func:`default_features`).
    events_from : where the event times of the features come from (``reduced``,
        ``event-model`` or ``lumped``; default :func:`default_events_from`). With
        ``event-model`` an :class:`~chuteline.surrogate.events.EventModel` is fitted to the
        training configurations' lumped events first and stored in model.json.
    loss : loss weights and physics term (default: the paper's eq. 11, no physics).
    train_spec : optimisation settings.
    arch_overrides : fields of the preset to change (e.g. ``{"width": 64}``).
    records, split : pre-built data (tests); otherwise :func:`dataset.generate`.
    simulate, simulate_reduced : solver callables (default: the lumped and reduced models).
    resume : continue from ``out_dir/checkpoint`` when present.
    stop_after : stop (after checkpointing) at this step, without writing the final model.
    progress : show a rich progress bar.
    init_seed : seed of the initial weights (default ``train_spec.seed``).
    workers : solver processes for the data (:func:`chuteline.simulate_many`; default every core).

    Returns
    -------
    TrainResult
        The model directory, steps, parameter count, smoothed final loss, optimisation time,
        the learning curve and the validation errors (:class:`~chuteline.surrogate.results.TrainResult`).
    """
    out = Path(out_dir)
    name = arch if isinstance(arch, str) else arch.name
    data = data or default_data(name)
    kind = features or default_features(name)
    fspec = FeatureSpec(
        kind=kind,
        t_max_s=data.t_max_s,
        F_ref_N=data.strengths_N[1],
        scalars=data.varied,  # the design space's varied scalars join the context
        events_from=events_from or default_events_from(kind),
    )
    loss = loss or LossSpec()
    tspec = train_spec or TrainSpec()
    if records is None:
        records, split = ds.generate(
            data,
            out / "data",
            simulate=simulate,
            simulate_reduced=simulate_reduced,
            progress=progress,
            workers=workers,
        )
    assert split is not None
    from chuteline.prints.console import progress_bar

    prep = progress_bar(enabled=progress)  # the steps before the first optimiser step
    prep.start()
    try:
        event_model = None
        if fspec.events_from == "event-model":
            from chuteline.surrogate.events import fit_from_records

            n_ev = sum(len(split[k]) for k in ("train", "val", "test"))
            t_ev = prep.add_task("event model: reduced runs", total=n_ev)
            event_model = fit_from_records(records, split, data.t_max_s, tick=lambda: prep.advance(t_ev))
        n_lines = records[0].config.lines.n_lines
        if isinstance(arch, str):
            spec = arch_preset(arch, n_lines, **(arch_overrides or {}))
        else:
            spec = dataclasses.replace(arch, **(arch_overrides or {}))
        if spec.n_context != fspec.n_context:
            if spec.n_context == 0 or fspec.n_context == 0:
                raise ChutelineError(
                    f"architecture {spec.name} takes {spec.n_context} context values but features "
                    f"{fspec.kind!r} give {fspec.n_context}"
                )
            spec = dataclasses.replace(spec, n_context=fspec.n_context)
        if spec.n_state != fspec.n_state:  # the state inputs (and the velocity prior) follow the features
            on = fspec.n_state > 0
            spec = dataclasses.replace(
                spec,
                n_state=fspec.n_state,
                v_prior=spec.v_prior and on,
                T_prior=spec.T_prior and on,
                T_pilot_bc_width=spec.T_pilot_bc_width if on else 0.0,
            )
        if spec.n_state and loss.physics != "none":
            raise ChutelineError(
                f"--physics {loss.physics}: the residual differentiates the network in (t, s), and the "
                f"{fspec.kind!r} state inputs are computed outside it; choose --features events+stretch"
            )
        if spec.event_basis and not fspec.needs_events:
            raise ChutelineError(f"architecture {spec.name} uses event features: choose --features events")
        spec = dataclasses.replace(spec, t_max_s=data.t_max_s)
        torch.set_num_threads(tspec.threads)

        t_pts = prep.add_task("training points", total=len(split["train"]) + len(split["val"]))
        train_pts = ds.build_points(
            records,
            split,
            "train",
            data,
            fspec,
            spec.T_scale_N,
            spec.v_scale_m_s,
            all_points=data.single_config,
            event_model=event_model,
            tick=lambda: prep.advance(t_pts),
        )
        val_pts = ds.build_points(
            records,
            split,
            "val",
            data,
            fspec,
            spec.T_scale_N,
            spec.v_scale_m_s,
            n_per_config=tspec.val_points_per_config,
            all_points=data.single_config,
            event_model=event_model,
            tick=lambda: prep.advance(t_pts),
        )
        X = torch.from_numpy(train_pts.X)
        Y = torch.from_numpy(train_pts.Y)
        cfg = torch.from_numpy(train_pts.cfg)
        C = torch.from_numpy(train_pts.context)
        phys = PhysicsConstants.from_config(records[0].config, data.t_max_s) if loss.physics == "momentum" else None

        net = build(spec, seed=tspec.seed if init_seed is None else init_seed)
        decay = [p for n, p in net.named_parameters() if p.ndim >= 2]
        no_decay = [p for n, p in net.named_parameters() if p.ndim < 2]
        opt = torch.optim.AdamW(
            [{"params": decay, "weight_decay": tspec.weight_decay}, {"params": no_decay, "weight_decay": 0.0}],
            lr=tspec.lr,
        )
        gen = torch.Generator().manual_seed(tspec.seed + 1)
        ckdir = out / "checkpoint"
        step = 0
        history: list[dict[str, float]] = []
        if resume and (ckdir / "ckpt.json").is_file():
            meta = _load_checkpoint(ckdir, net, opt, gen)
            if meta.get("arch") != spec.to_dict() or meta.get("train") != tspec.to_dict():
                raise ChutelineError(
                    f"{ckdir}: the checkpoint was made with other settings; remove it or use a new --out"
                )
            step = int(meta["step"])
            history = meta["history"]

        def ckpt_state() -> dict[str, Any]:
            return {
                "step": step,
                "history": history,
                "arch": spec.to_dict(),
                "train": tspec.to_dict(),
                "loss": loss.to_dict(),
                "features": fspec.to_dict(),
                "data": data.to_dict(),
            }

        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

        from chuteline.prints.console import progress_console

        t_net = prep.add_task("network: first validation", total=1)
        if step == 0 and not history:  # the untrained network: the start of the learning curve
            net.eval()
            history.append({"step": 0, **_val_metrics(net, val_pts, spec, loss)})
        prep.advance(t_net)
    finally:
        prep.stop()
    t0 = time.perf_counter()
    n_phys = int(round(tspec.batch_size * loss.physics_fraction)) if loss.physics != "none" else 0
    running = float("nan")
    net.train()
    with Progress(
        TextColumn("[bold]train {task.fields[arch]}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("loss {task.fields[loss]:.3e}"),
        TimeRemainingColumn(),
        console=progress_console,
        disable=not progress or not progress_console.is_terminal,
        transient=False,
    ) as bar:
        task = bar.add_task("train", total=tspec.steps, completed=step, arch=spec.name, loss=running)
        # on a log file (no terminal) a line every 10 % of the steps instead
        lines = ds.LineProgress(f"train {spec.name}", tspec.steps, progress and not progress_console.is_terminal, step)
        while step < tspec.steps:
            for g in opt.param_groups:
                g["lr"] = lr_at(step, tspec)
            idx = torch.randint(0, len(X), (tspec.batch_size,), generator=gen)
            xb, yb = X[idx], Y[idx]
            cb = C[cfg[idx]] if C.shape[1] else None
            pred = net(xb, cb)
            total, parts = data_loss(pred, yb, loss)
            if n_phys:
                r = physics_residual(
                    net, xb[:n_phys], None if cb is None else cb[:n_phys], yb[:n_phys, 0], loss.physics, phys
                )
                total = total + loss.w_physics * r
                parts["physics"] = r.detach()
            opt.zero_grad(set_to_none=True)
            total.backward()
            if tspec.grad_clip:
                torch.nn.utils.clip_grad_norm_(net.parameters(), tspec.grad_clip)
            opt.step()
            step += 1
            lv = float(total.detach())
            running = lv if math.isnan(running) else 0.98 * running + 0.02 * lv
            if not math.isfinite(lv):
                raise ChutelineError(f"training diverged at step {step} (loss {lv}); lower --lr")
            if step % tspec.eval_every == 0 or step == tspec.steps:
                net.eval()
                rec = {
                    "step": step,
                    "loss": lv,
                    "loss_smooth": running,
                    "lr": lr_at(step - 1, tspec),
                    **{k: float(v) for k, v in parts.items()},
                    **_val_metrics(net, val_pts, spec, loss),
                }
                net.train()
                history.append(rec)
            bar.update(task, completed=step, loss=running)
            lines.advance()
            if step % tspec.checkpoint_every == 0 or step == tspec.steps or step == stop_after:
                _save_checkpoint(ckdir, net, opt, gen, ckpt_state())
            if stop_after is not None and step >= stop_after:
                return _train_result(None, net, step, running, time.perf_counter() - t0, history, None)
    net.eval()
    seconds = time.perf_counter() - t0
    val = _val_metrics(net, val_pts, spec, loss)
    from chuteline.surrogate.model_io import save

    meta = {
        "features": fspec.to_dict(),
        "normalisation": {
            "t_max_s": data.t_max_s,
            "T_scale_N": spec.T_scale_N,
            "v_scale_m_s": spec.v_scale_m_s,
        },
        "training_range": ds.describe_range(data, records, split),
        "base_config": {k: v for k, v in records[0].config.to_dict().items() if k != "name"},
        "data": data.to_dict(),
        "split": split,
        "loss": loss.to_dict(),
        "training": {**tspec.to_dict(), "seconds_last_run": seconds, "torch": torch.__version__},
        "n_parameters": count_parameters(net),
        "val": val,
    }
    if event_model is not None:
        meta["event_model"] = event_model.to_dict()
    save(out, net, meta)
    (out / "train_log.json").write_text(json.dumps({"history": history, "val": val}, indent=1))
    return _train_result(out, net, step, running, seconds, history, val)
