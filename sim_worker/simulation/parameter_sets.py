"""Named gait parameter sets: 0X (hand-tuned, the examples' start), the search reference, and two
bad starts for the paper's section 6.1.2 (``stridelab reproduce``).

The reference is the best set that ``bench/tune_gait.py`` found by searching the fitness itself from
0X (docs/gait.md gives the run); it shows how far the fitness can be raised on this robot, and is
never the start of an example campaign. The bad starts are 0X with one idea spoilt, as the paper's
initial sets 3 and 4 (F_0 1.107 and 0.698): short, low steps (F about 1.7 on the 1 m circle), and
almost no lateral sway or trunk roll (F about 1.0 to 1.5, and it falls now and then).
"""

from __future__ import annotations

from sim_worker.simulation.gait import DEFAULT_PARAMETERS

# Two runs of bench/tune_gait.py (seed 1, 2026-12-15, docs/gait.md): 30 iterations x 14 from 0X
# (about 3,300 walks), then, its best touching its soles in turns, 12 x 12 from that best with the
# self-contact penalty (`--start search-reference --iterations 12 --population 12 --spread 0.02`).
# Found on model 2's servo in the old box; X_tot (0.0802) clipped to the sourced box's 0.08 m.
SEARCH_REFERENCE: dict[str, float] = {
    "ss_ratio": 0.5925, "X_tot": 0.0800, "X_sw0": -0.0569, "X_ds": 0.0015, "Z_st": 0.1862,
    "Z_sw": 0.0213, "Y_ft": 0.1090, "Y_ss": 0.0300, "Y_ds": 0.0208, "K_R": 0.0496, "K_S": 0.1689,
}  # fmt: skip

PARAMETER_SETS: dict[str, dict[str, float]] = {
    "0X": dict(DEFAULT_PARAMETERS),
    "search-reference": SEARCH_REFERENCE,
    "bad-short-steps": {**DEFAULT_PARAMETERS, "X_tot": 0.020, "Z_sw": 0.012, "X_sw0": -0.018},
    "bad-no-sway": {**DEFAULT_PARAMETERS, "Y_ss": 0.012, "Y_ds": 0.008, "K_R": 0.010},
}
