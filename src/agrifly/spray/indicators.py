"""What a grid of spray counts or deposits says: the paper's indicators CR, OR and U (Eq. 7-9) and the
deposit's CV, Christiansen's CU and under-dosed share (:mod:`.deposit` computes the grids; its
docstring defines the indicators)."""

from __future__ import annotations

import numpy as np

from ..errors import AgriflyInputError


def indicators(counts, target=None, c_ideal: float = 1.0, unsprayed_cells: int = 0) -> dict:
    """CR, OR and U (Eq. 7-9) of one count grid over the target cells.

    Parameters
    ----------
    counts : ndarray, shape (ny, nx)
    target : ndarray of bool, shape (ny, nx), optional
        Cells that count (default: all).
    c_ideal : float
        The ideal count of Eq. 8 (default 1: any repeat is overlap).
    unsprayed_cells : int
        Target cells beyond the grid, which no pass reaches (count 0): a sparse grid over the
        swath corridor of a path keeps the denominators of CR and OR the whole target area's.
    """
    counts = np.asarray(counts)
    mask = np.ones(counts.shape, dtype=bool) if target is None else np.asarray(target, dtype=bool)
    n = int(mask.sum()) + int(unsprayed_cells)
    if n == 0:
        raise AgriflyInputError("the target area holds no grid cell")
    c = counts[mask]
    covered = c[c >= 1]
    if covered.size:
        mu = float(covered.mean())
        uniformity = 1.0 - float(covered.std()) / mu
    else:
        uniformity = 0.0
    return {
        "coverage_rate": covered.size / n,
        "overlap_ratio": int(np.count_nonzero(c > c_ideal)) / n,
        "uniformity": uniformity,
        "target_cells": n,
        "covered_cells": int(covered.size),
    }


def deposition_stats(dose, target=None, nominal_lpha: float | None = None, underdose_fraction: float = 0.5) -> dict:
    """CV, Christiansen CU and under-dosed share of a deposit grid over the target cells.

    With no deposit at all, ``cv = 0``, ``cu = 0`` and ``underdosed_share = 1``.
    """
    dose = np.asarray(dose, dtype=float)
    mask = np.ones(dose.shape, dtype=bool) if target is None else np.asarray(target, dtype=bool)
    d = dose[mask]
    if d.size == 0:
        raise AgriflyInputError("the target area holds no grid cell")
    mean = float(d.mean())
    threshold = underdose_fraction * (nominal_lpha if nominal_lpha is not None else mean)
    if mean <= 0:
        return {"mean_lpha": 0.0, "cv": 0.0, "cu": 0.0, "underdosed_share": 1.0, "underdose_threshold_lpha": threshold}
    return {
        "mean_lpha": mean,
        "cv": float(d.std()) / mean,
        "cu": 1.0 - float(np.abs(d - mean).sum()) / (d.size * mean),
        "underdosed_share": float(np.count_nonzero(d < threshold)) / d.size,
        "underdose_threshold_lpha": threshold,
    }
