"""Stowed geometry of the line in the pack: where each node sits before it is released.

Pack frame (metres): ``a`` along the pack axis, positive out of the mouth (backwards, toward
the pilot chute; ``a = 0`` is the mouth plane, the pack fills ``-H <= a <= 0``), ``b`` across
it. The line, from the payload end (s = 0) to the pilot-chute end (s = 1), is laid as
(MODEL.md section 5; paper Sect. 2.1 and Fig. 1b)::

    s in [0, s_f0]     lower straight run: a column at b = 0 from the mouth plane (node 0,
                       the payload attachment, a = 0) down to the pack bottom (a = -H)
    s in [s_f0, s_f1]  the Z-fold, its arc length true: n_b bights side by side, each a
                       sideways step w then a run of height H, up and down alternately
                       (bight k at b = (k + 1) w), and a last step w
    s in [s_f1, 1]     upper straight run: back along the pack bottom from b = (n_b + 1) w
                       to b = -w, then a column up to the mouth plane (the pilot-chute end
                       at a = 0, b = -w, beside node 0)

with H the bight height and w = ``fold_spacing_m``. Two choices the paper leaves open:

- The straight runs (4.8 m and 4.56 m of the 24 m line) are stowed as *flaked straight
  columns* one pack height tall: their nodes are collinear but closer than their rest length
  (the line is bunched). A pack cannot hold 4.6 m of straight, taut line, and a taut stowed
  run would be released in a single wave transit (~3 ms) and reach its tapes at t = 0,
  which no pack does. Bunched, each node leaves after about one rest length has paid out,
  as in the reduced model (MODEL.md section 4).
- The bight height is set to the value nearest ``fold_height_m`` that makes the fold an
  even number of whole bights, so the fold ends at the pack bottom where the upper column
  starts: 0.1991 m instead of 0.2 m for the paper's 14.64 m fold and 0.01 m spacing.

Both ends of the line (node 0 and the pilot chute) sit on the mouth plane: at t = 0 the
separation of payload and pilot chute along the flight path is zero, as in the reduced model.
The chord between any two consecutive nodes is at most their rest length, so no segment
starts in tension.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FoldLayout:
    """The Z-fold's layout: number of bights, the bight height used, the pack's extent (m)."""

    n_bights: int
    bight_height_m: float
    spacing_m: float
    width_m: float
    fold_length_m: float


def fold_layout(
    length_m: float, folded_s_start: float, folded_s_end: float, fold_height_m: float, fold_spacing_m: float
) -> FoldLayout:
    """Number of bights and the bight height of the Z-fold.

    The fold has arc length L_f = (s_f1 - s_f0) L; a bight is a sideways step w and a run
    of height H, and a last step w closes the fold, so n_b (H + w) + w = L_f. n_b is the even
    integer nearest (L_f - w) / (fold_height + w) (at least 2), and H = (L_f - w) / n_b - w.
    """
    lf = (folded_s_end - folded_s_start) * length_m
    nb = max(2, 2 * round((lf - fold_spacing_m) / (fold_height_m + fold_spacing_m) / 2.0))
    h = (lf - fold_spacing_m) / nb - fold_spacing_m
    if h <= 0:
        nb = 2
        h = (lf - fold_spacing_m) / nb - fold_spacing_m
    if h <= 0:
        raise ValueError(f"pack.stowage.fold_spacing_m = {fold_spacing_m} m is too large for a fold of {lf:.3g} m")
    return FoldLayout(
        n_bights=int(nb),
        bight_height_m=float(h),
        spacing_m=float(fold_spacing_m),
        width_m=float((nb + 1) * fold_spacing_m),
        fold_length_m=float(lf),
    )


def _fold_point(sigma: np.ndarray, lay: FoldLayout) -> tuple[np.ndarray, np.ndarray]:
    """Point at arc length sigma (0..L_f) along the Z-fold path, pack frame (a, b), m.

    The path starts at the pack bottom (a = -H, b = 0), where the lower column ends. Bight k
    (0-based) steps sideways by w, then runs up (k even) or down (k odd) over H; after the
    n_b-th bight (n_b even, so at the bottom) a last step w leads to the upper column.
    The path is continuous, so no chord exceeds the arc it spans.
    """
    h, w, nb = lay.bight_height_m, lay.spacing_m, lay.n_bights
    period = h + w
    k = np.minimum(np.floor(sigma / period), nb)
    r = sigma - k * period  # arc within bight k
    side = np.minimum(r, w)  # the sideways step done
    along = np.clip(r - w, 0.0, h)  # distance travelled along the bight's run
    up = (k % 2) == 0
    a = np.where(k >= nb, -h, np.where(up, -h + along, -along))
    b = k * w + side
    return a, b


def stowed_positions(
    s: np.ndarray,
    length_m: float,
    folded_s_start: float,
    folded_s_end: float,
    fold_height_m: float,
    fold_spacing_m: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Stowed positions (a, b) in the pack frame of the line points at normalised arc lengths s.

    Parameters
    ----------
    s
        Normalised arc lengths in [0, 1] (0 at the payload, 1 at the pilot chute).
    length_m
        Line length L, m.
    folded_s_start, folded_s_end
        Ends of the Z-folded part, normalised (paper Table 2: 0.20 and 0.81).
    fold_height_m, fold_spacing_m
        Bight height (adjusted, see :func:`fold_layout`) and the spacing of bights, m.

    Returns
    -------
    a, b
        Along-axis (positive out of the mouth, 0 at the mouth plane) and lateral coordinates, m.
        The layout is described in the module docstring.
    """
    s = np.asarray(s, dtype=float)
    lay = fold_layout(length_m, folded_s_start, folded_s_end, fold_height_m, fold_spacing_m)
    h = lay.bight_height_m
    a = np.empty_like(s)
    b = np.empty_like(s)
    low = s < folded_s_start
    high = s > folded_s_end
    mid = ~(low | high)
    # lower column: s = 0 at the mouth plane, s = s_f0 at the pack bottom
    if folded_s_start > 0:
        a[low] = -h * s[low] / folded_s_start
    b[low] = 0.0
    # the fold, arc length true
    sigma = (s[mid] - folded_s_start) * length_m
    a[mid], b[mid] = _fold_point(np.clip(sigma, 0.0, lay.fold_length_m), lay)
    # upper run: along the bottom from b = W to b = -w, then up to the mouth plane at b = -w;
    # its path (W + w + H) is shorter than its line, so it is bunched too
    if folded_s_end < 1:
        w = lay.spacing_m
        bottom = lay.width_m + w
        path = bottom + h
        q = (s[high] - folded_s_end) / (1.0 - folded_s_end) * path
        a[high] = np.where(q < bottom, -h, -h + (q - bottom))
        b[high] = np.where(q < bottom, lay.width_m - q, -w)
    return a, b


def max_chord_ratio(a: np.ndarray, b: np.ndarray, rest_m: np.ndarray) -> float:
    """Largest chord between consecutive points over its rest length (must be <= 1)."""
    chord = np.hypot(np.diff(a), np.diff(b))
    return float(np.max(chord / rest_m)) if len(chord) else 0.0


def pack_extent_m(lay: FoldLayout) -> tuple[float, float]:
    """Depth and width of the stowed line, m."""
    return lay.bight_height_m, lay.width_m


__all__ = ["FoldLayout", "fold_layout", "max_chord_ratio", "pack_extent_m", "stowed_positions"]
