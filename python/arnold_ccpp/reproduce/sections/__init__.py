"""One module per item of the paper, in the order of the report. Each has ``KEY`` (its entry in
the JSON), ``LABEL`` (its progress line), ``compute(study) -> (numbers, arrays)`` (the numbers go
to the JSON, the arrays only to the figures) and ``write(report, study, arrays)`` (Markdown and
figures from the numbers). A section may read the numbers of the sections before it."""

from . import (
    closing,
    fig01_phase_portrait,
    fig02_trajectories,
    fig03_sensitivity,
    fig13_contraction,
    fig14_planner,
    figs_04_05_bounded,
    figs_08_11_candidates,
    figs_15_16_mirror,
    lyapunov,
    table_3,
    tables_1_2,
)

#: The report's order.
SECTIONS = (
    fig01_phase_portrait,
    lyapunov,
    fig02_trajectories,
    fig03_sensitivity,
    tables_1_2,
    figs_04_05_bounded,
    table_3,
    figs_08_11_candidates,
    fig13_contraction,
    fig14_planner,
    figs_15_16_mirror,
    closing,
)

__all__ = ["SECTIONS"]
