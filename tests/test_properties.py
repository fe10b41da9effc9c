"""Hypothesis properties of coverage, the Map and the contraction."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import arnold_ccpp as ac

# The ranges of the Rust proptests (crates/arnold-core/tests/proptest_geometry.rs): sides 0.1-100,
# coordinates weighted towards moderate values but reaching huge (overflowing differences),
# subnormal and signed-zero ones.
sizes = st.floats(0.1, 100.0)
cells = st.floats(0.05, 5.0)
coords = st.one_of(
    st.floats(-30.0, 30.0),
    st.floats(-1e6, 1e6),
    st.floats(allow_nan=False, allow_infinity=False),
    st.sampled_from([0.0, -0.0, 5e-324, -5e-324, 1.7976931348623157e308, -1.7976931348623157e308]),
    st.floats(1e307, 1.7976931348623157e308),
    st.floats(-1.7976931348623157e308, -1e307),
)
# Fractions of a side: anywhere in [0, 1], subnormal ones included, and often exactly on a wall.
fractions = st.one_of(st.floats(0.0, 1.0), st.sampled_from([0.0, -0.0, 5e-324, 1.0]))


@st.composite
def workplace_and_path(draw, inside=False):
    w, h, c = draw(sizes), draw(sizes), draw(cells)
    if w * h / (c * c) > 1e5:
        c = float(np.sqrt(w * h / 1e5))
    n = draw(st.integers(1, 60))
    if inside:
        fx = draw(arrays(np.float64, n, elements=fractions))
        fy = draw(arrays(np.float64, n, elements=fractions))
        path = np.column_stack([fx * w, fy * h])
        path = np.minimum(path, [w, h])
    else:
        path = draw(arrays(np.float64, (n, 2), elements=coords))
    return ac.Workplace(w, h, c), path


@given(workplace_and_path())
def test_coverage_in_unit_interval_and_monotone_in_prefixes(wp):
    ws, path = wp
    curve = ws.coverage_curve(path)
    assert ((0.0 <= curve) & (curve <= 1.0)).all()
    assert (np.diff(curve) >= 0).all()
    assert curve[-1] == ws.coverage(path)
    k = len(path) // 2 + 1
    assert ws.coverage(path[:k]) == curve[k - 1]


@given(workplace_and_path())
def test_map_spans_the_workplace(wp):
    ws, path = wp
    m = ws.compress(path)
    assert ((m >= 0) & (m <= [ws.width, ws.height])).all()
    for k, length in enumerate((ws.width, ws.height)):
        if path[:, k].max() > path[:, k].min():
            assert m[:, k].min() == 0.0 and m[:, k].max() == length
        else:
            assert (m[:, k] == length / 2).all()


@given(workplace_and_path(inside=True), fractions, fractions)
def test_contraction_lands_on_target_and_stays_inside(wp, tx, ty):
    ws, path = wp
    target = (min(tx * ws.width, ws.width), min(ty * ws.height, ws.height))
    c = ws.contraction(path, target)
    assert tuple(c.path[0]) == target
    assert ((c.path >= 0) & (c.path <= [ws.width, ws.height])).all()
    assert all(0.0 <= f <= 1.0 for f in c.factors)
    assert np.isfinite(c.path).all()


@given(
    st.one_of(
        st.floats(allow_nan=True, allow_infinity=True).filter(
            lambda x: not (np.isfinite(x) and x > 0)
        ),
        st.just(0.0),
    )
)
def test_bad_sizes_always_raise_value_error(x):
    for kwargs in ({"width": x}, {"height": x}, {"cell": x}):
        try:
            ac.Workplace(**kwargs)
        except ValueError as exc:
            assert next(iter(kwargs)) in str(exc)
        else:
            raise AssertionError(f"accepted {kwargs}")
    for kwargs in ({"speed": x}, {"step": x}):
        try:
            ac.ChaoticRobot(**kwargs)
        except ValueError:
            pass
        else:
            raise AssertionError(f"accepted {kwargs}")


@given(workplace_and_path(inside=True), st.floats(0.01, 3.0), st.floats(0.01, 3.0))
def test_coverage_methods_are_nested(wp, r1, r2):
    ws, path = wp
    lo, hi = sorted((r1, r2))
    points = ws.coverage(path)
    segments = ws.coverage(path, method="segments")
    small = ws.coverage(path, method="footprint", radius=lo)
    large = ws.coverage(path, method="footprint", radius=hi)
    assert 0.0 <= points <= segments <= small <= large <= 1.0
    curve = ws.coverage_curve(path, method="footprint", radius=lo)
    assert (np.diff(curve) >= 0).all() and curve[-1] == small
