"""Clamping of plain floats, for the maths that runs every control tick.

``min(max(x, low), high)`` reads well but costs two calls of the generic builtins,
which parse their arguments as any iterable's; two comparisons cost a fraction of
that, and the trial loop clamps several times a tick (``bench/tick_costs.py``).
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
