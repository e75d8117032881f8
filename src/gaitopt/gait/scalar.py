"""Clamping of plain floats, for the maths that runs every control tick.

``min(max(x, low), high)`` reads well but costs two generic builtin calls (about
0.2 us on the development machine, several times more in the trial loop, where
MuJoCo's step has just evicted the caches); these comparisons cost a tenth of that.
They give the builtins' results bit for bit, NaN and signed zeros included
(``tests/gait/test_scalar.py``): ``max(x, low)`` keeps ``x`` unless ``low > x``, and
``min(m, high)`` keeps ``m`` unless ``high < m``.
"""

from __future__ import annotations


def clamp(x: float, low: float, high: float) -> float:
    """``x`` limited to ``[low, high]``: exactly ``min(max(x, low), high)``."""
    m = low if low > x else x
    return high if high < m else m


def at_least(x: float, low: float) -> float:
    """``x`` or ``low`` if that is larger: exactly ``max(x, low)``."""
    return low if low > x else x
