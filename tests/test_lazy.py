"""mis_theory._lazy: the lazy scipy wrappers and the numpy-only row log-sum-exp."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.special import logsumexp

from mis_theory._lazy import logsumexp_rows

_VALUES = st.one_of(
    st.floats(-1e300, 1e300, allow_nan=False, allow_infinity=False),
    st.just(-np.inf),
    st.floats(-800.0, 800.0),
)


@settings(max_examples=200, deadline=None)
@given(arrays(np.float64, st.tuples(st.integers(1, 5), st.integers(1, 7)), elements=_VALUES))
def test_logsumexp_rows_matches_scipy(a):
    want = logsumexp(a, axis=1)
    got = logsumexp_rows(a)
    assert got.shape == want.shape
    same_inf = np.isinf(want) & (got == want)
    close = np.isclose(got, want, rtol=1e-13, atol=1e-13)
    assert np.all(same_inf | close), (a, got, want)


def test_logsumexp_rows_infinities_without_warnings():
    import warnings

    a = np.array([[-np.inf, -np.inf], [np.inf, 0.0], [np.inf, -np.inf], [709.0, 709.0]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        out = logsumexp_rows(a)
    assert out[0] == -np.inf and out[1] == np.inf and out[2] == np.inf
    assert abs(out[3] - (709.0 + np.log(2.0))) < 1e-12
