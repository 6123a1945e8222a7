"""The DSR paper's published numbers, for reports to show beside ours.

Table 1 (section 4.2): QMIX without DSR (the fixed range d) and with DSR (SW-UCB over the paper's set
ending at d), the final test return (LBF, RWARE) or win rate (SMAC), mean ± std over 5 seeds, keyed
by (scenario, d) as this package names them (the paper's row 10x10-4p-4f-coop-10s is
lbf-10x10-4p-4f-coop at d = 10).
"""
from __future__ import annotations

TABLE1_TRAINER = "qmix"
TABLE1: dict[tuple[str, float], tuple[tuple[float, float], tuple[float, float]]] = {
    ("lbf-10x10-4p-2f-coop", 10): ((0.769, 0.384), (0.925, 0.064)),
    ("lbf-10x10-4p-2f-coop", 6): ((0.972, 0.037), (0.957, 0.040)),
    ("lbf-10x10-4p-2f", 10): ((0.988, 0.005), (0.993, 0.004)),
    ("lbf-10x10-4p-2f", 6): ((0.998, 0.004), (0.987, 0.010)),
    ("lbf-10x10-4p-4f-coop", 10): ((0.338, 0.339), (0.798, 0.050)),
    ("lbf-10x10-4p-4f-coop", 6): ((0.277, 0.194), (0.772, 0.068)),
    ("rware-tiny-2ag", 5): ((1.486, 1.361), (4.762, 4.702)),
    ("rware-tiny-2ag", 3): ((5.846, 1.426), (11.900, 6.474)),
    ("rware-small-2ag", 5): ((0.074, 0.148), (0.050, 0.100)),
    ("rware-small-2ag", 3): ((0.182, 0.359), (0.036, 0.072)),
    ("5m_vs_6m", 9): ((0.102, 0.028), (0.128, 0.066)),
    ("5m_vs_6m", 15): ((0.080, 0.100), (0.140, 0.055)),
    ("5m_vs_6m", 21): ((0.054, 0.079), (0.112, 0.053)),
    ("8m_vs_9m", 9): ((0.452, 0.114), (0.508, 0.077)),
    ("8m_vs_9m", 15): ((0.234, 0.287), (0.504, 0.087)),
    ("8m_vs_9m", 21): ((0.120, 0.190), (0.472, 0.078)),
    ("10m_vs_11m", 9): ((0.402, 0.220), (0.540, 0.061)),
    ("10m_vs_11m", 15): ((0.122, 0.202), (0.546, 0.127)),
    ("10m_vs_11m", 21): ((0.186, 0.262), (0.680, 0.066)),
    ("3s_vs_5z", 9): ((0.716, 0.143), (0.676, 0.065)),
    ("3s_vs_5z", 15): ((0.498, 0.409), (0.660, 0.081)),
    ("3s_vs_5z", 21): ((0.292, 0.260), (0.712, 0.110)),
    ("3s5z", 9): ((0.854, 0.086), (0.854, 0.051)),
    ("3s5z", 15): ((0.808, 0.094), (0.770, 0.075)),
    ("3s5z", 21): ((0.784, 0.156), (0.736, 0.069)),
    ("MMM2", 9): ((0.690, 0.122), (0.736, 0.076)),
    ("MMM2", 15): ((0.572, 0.113), (0.648, 0.094)),
    ("MMM2", 21): ((0.190, 0.266), (0.714, 0.101)),
}


TABLE1_METRICS = {"lbf": "test/return_mean", "rware": "test/return_mean", "combat": "test/win_rate"}
"""What Table 1 reports for each kind of scenario (its SMAC rows are test win rates)."""
TABLE1_SWITCHES = ("timeout_terminal", "bf16")
"""Trainer switches under which a run is still the paper's QMIX: EPyMARL stores a timeout as a terminal
(gymma and SMAC report no truncation), so `qmix+timeout_terminal` is the paper's rule, not a variant;
`+bf16` changes the products' arithmetic, not the algorithm."""


def table1_means(scenario: str, trainer: str, d: float | None) -> tuple[float, float] | None:
    """The paper's (w/o DSR, w/ DSR) means for a Table-1 setting, or None where it has no such row."""
    base, *switches = trainer.split("+")
    if base != TABLE1_TRAINER or d is None or any(x not in TABLE1_SWITCHES for x in switches):
        return None
    cells = TABLE1.get((scenario, float(d)))
    return None if cells is None else (cells[0][0], cells[1][0])


def table1_cells(scenario: str, trainer: str, d: float | None) -> tuple[str, str] | None:
    """The paper's (w/o DSR, w/ DSR) cells as 'mean ± std' for a Table-1 setting, or None where the
    paper has no such row (another trainer, scenario or d)."""
    if table1_means(scenario, trainer, d) is None:
        return None
    cells = TABLE1[(scenario, float(d))]
    return tuple(f"{m:.3f} ± {s:.3f}" for m, s in cells)  # type: ignore[return-value]
