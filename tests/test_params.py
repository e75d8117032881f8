import math
import re

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from gaitopt.params import (
    ALL,
    DEFAULTS,
    P1,
    PARAMETERS,
    REAL,
    lookup,
    parameter_set,
    with_overrides,
)


def test_thirteen_parameters_with_sane_ranges():
    from gaitopt.params import TABLE_I

    assert len(TABLE_I) == 13  # Table I's; the others are gaitopt's own, off by default
    assert all(p.extension and p.default == 0.0 for p in PARAMETERS if p not in TABLE_I)
    for p in PARAMETERS:
        assert p.low < p.high
        assert p.low <= p.default <= p.high, p.name


def test_named_sets():
    assert P1.names == (
        "psi",
        "a_swing",
        "a_shift",
        "lambda_footpitch",
        "k_r",
        "k_p",
        "phi_reset",
        "t_trans",
    )
    assert set(REAL.names) == {
        "psi",
        "a_swing",
        "a_shift",
        "lambda_footswing",
        "lambda_footpitch",
        "a_footpitch",
        "k_r",
        "k_p",
        "phi_reset",
    }
    assert ALL.n_dims == 13
    assert parameter_set("p1") is P1
    with pytest.raises(KeyError):
        parameter_set("P7")


@given(st.lists(st.floats(0.0, 1.0), min_size=8, max_size=8))
def test_unit_round_trip(x):
    params = P1.to_physical(x)
    assert np.allclose(P1.to_unit(params), x, atol=1e-12)
    # parameters outside the set keep their base values
    assert params.a_arms == DEFAULTS.a_arms


def test_to_physical_rejects_bad_vectors():
    with pytest.raises(ValueError, match="NaN"):
        P1.to_physical([math.nan] * 8)
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        P1.to_physical([1.2] + [0.5] * 7)
    with pytest.raises(ValueError, match="expected 8"):
        P1.to_physical([0.5] * 3)


def test_lookup_accepts_paper_spellings():
    assert lookup("K^r").name == "k_r"
    assert lookup("a_Swing").name == "a_swing"
    with pytest.raises(KeyError, match="known"):
        lookup("speed")


def test_overrides_are_range_checked():
    assert with_overrides(DEFAULTS, {"psi": lookup("psi").high}).psi == lookup("psi").high
    with pytest.raises(ValueError, match="outside"):
        with_overrides(DEFAULTS, {"psi": 100.0})


def test_set_edits_for_parameter_selection():
    assert P1.with_added("a_arms").names[-1] == "a_arms"
    assert "t_trans" not in P1.without("t_trans").names
    with pytest.raises(KeyError):
        P1.without("a_arms")


def test_set_values_are_read_by_name_and_each_mistake_is_named():
    from gaitopt.params import parse_assignments

    assert parse_assignments(["psi=1.8", "K^r=0.1"]) == {"psi": 1.8, "k_r": 0.1}
    assert parse_assignments([]) == {}
    for items, message in [
        (["psi"], "expects NAME=VALUE"),
        (["=1"], "expects NAME=VALUE"),
        (["nope=1"], "unknown parameter 'nope'"),
        (["psi=fast"], "'fast' is not a number"),
        (["psi=nan"], "finite"),
        (["psi=9"], "outside its range"),
        (["psi=1.8", "PSI=2.0"], "psi given twice (1.8 and 2)"),
    ]:
        with pytest.raises(ValueError, match=re.escape(message)):
            parse_assignments(items)
