"""clamp and at_least give the builtins' results bit for bit (the trial depends on it)."""

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from gaitopt.gait.scalar import at_least, clamp

SPECIAL = [0.0, -0.0, 1.0, -1.0, 0.95, math.inf, -math.inf, math.nan, 1e-300, -1e-300]
anything = st.floats(allow_nan=True, allow_infinity=True) | st.sampled_from(SPECIAL)


def same(a, b):
    """The same object, or floats of the same type with the same bits (NaN, -0.0)."""
    return a is b or (type(a) is type(b) and repr(a) == repr(b))


@given(x=anything, low=anything, high=anything)
def test_clamp_is_min_of_max(x, low, high):
    assert same(clamp(x, low, high), min(max(x, low), high))


@given(x=anything, low=anything)
def test_at_least_is_max(x, low):
    assert same(at_least(x, low), max(x, low))


def test_signed_zeros_and_nan_as_the_builtins():
    assert repr(clamp(-0.0, 0.0, 1.0)) == repr(min(max(-0.0, 0.0), 1.0)) == "-0.0"
    assert repr(at_least(0.0, -0.0)) == repr(max(0.0, -0.0)) == "0.0"
    assert math.isnan(clamp(math.nan, 0.0, 1.0))  # NaN passes through, as in min(max())
    assert clamp(2.0, 0.0, 1.0) == 1.0 and clamp(-2.0, 0.0, 1.0) == 0.0


def test_numpy_scalars_pass_through_unchanged():
    x = np.float64(0.5)
    assert clamp(x, 0.0, 1.0) is x is min(max(x, 0.0), 1.0)
    assert clamp(np.float64(1.5), -1.0, 1.0) == 1.0
