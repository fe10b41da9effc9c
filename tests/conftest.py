"""Hypothesis profiles: a fast ``dev`` one and a derandomised ``ci`` one (selected by $CI)."""

import os

from hypothesis import HealthCheck, settings

settings.register_profile("dev", max_examples=40, deadline=None)
settings.register_profile(
    "ci",
    max_examples=150,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile("ci" if os.environ.get("CI") else "dev")

import pytest  # noqa: E402

import arnold_ccpp as ac  # noqa: E402


@pytest.fixture(scope="session")
def paper_candidates():
    """The paper's candidate set: 101 x 101 starts on [0, 10]^2, horizons 800..1900, 40 %."""
    return ac.build_candidates(ac.Workplace(), ac.ChaoticRobot())


@pytest.fixture(scope="session")
def paper_plan(paper_candidates):
    """The paper's mission: 20 x 20, start (10, 10), target 90 %."""
    return ac.plan_coverage(
        ac.Workplace(), ac.ChaoticRobot(), (10.0, 10.0), 0.90, paper_candidates, selection="nearest"
    )
