"""gaitopt.space: declared parameters, their maps to [0, 1], and what the simulator walks."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gaitopt import params as gait_params
from gaitopt.space import DeclaredParameter, ParameterSpace, Values, space_from_json

FREQ = DeclaredParameter("freq", "Hz", 1.0, 3.0, 1.6)
GAIN = DeclaredParameter("kp_gain", "1", 0.01, 10.0, 1.0, log=True)
PITCH = DeclaredParameter("torso_pitch", "rad", -0.2, 0.2, 0.0, fixed=0.05)
SPACE = ParameterSpace((FREQ, GAIN, PITCH))


def test_linear_and_log_maps():
    assert FREQ.to_physical(0.3) == pytest.approx(1.6) and FREQ.to_unit(1.6) == pytest.approx(0.3)
    # log: equal steps in u are equal ratios; the middle of [0.01, 10] is sqrt(0.1)
    assert GAIN.to_physical(0.5) == pytest.approx(math.sqrt(0.01 * 10.0))
    assert GAIN.to_physical(1 / 3) == pytest.approx(0.1) and GAIN.to_unit(1.0) == pytest.approx(
        2 / 3
    )
    assert GAIN.to_physical(0.0) == 0.01 and GAIN.to_physical(1.0) == 10.0


def test_values_name_every_parameter_and_keep_fixed_ones():
    assert SPACE.searched == ("freq", "kp_gain") and SPACE.n_dims == 2
    values = SPACE.values([0.3, 1 / 3])
    assert list(values.as_dict()) == ["freq", "kp_gain", "torso_pitch"]
    assert values["torso_pitch"] == 0.05 and values["freq"] == pytest.approx(1.6)
    assert SPACE.start() == pytest.approx([0.3, 2 / 3])
    assert SPACE.units() == {"freq": "Hz", "kp_gain": "1", "torso_pitch": "rad"}
    with pytest.raises(ValueError, match="expected 2 values"):
        SPACE.values([0.5])
    with pytest.raises(ValueError, match="NaN"):
        SPACE.values([0.5, float("nan")])


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-1e3, 1e3, allow_nan=False), min_size=2, max_size=2))
def test_values_sent_never_leave_their_ranges(x):
    values = SPACE.values(np.array(x))
    SPACE.check_values(values.as_dict())  # raises if any is out of range
    for p in SPACE.parameters:
        assert p.low <= values[p.name] <= p.high


def test_check_values_refuses_out_of_range_and_missing_names():
    with pytest.raises(ValueError, match=r"freq = 3.5 is outside its range \[1, 3\] Hz"):
        SPACE.check_values({"freq": 3.5, "kp_gain": 1.0, "torso_pitch": 0.05})
    with pytest.raises(ValueError, match="expected the values of"):
        SPACE.check_values({"freq": 1.5})


def test_the_json_of_a_space_rebuilds_it():
    import dataclasses
    import json

    data = json.loads(json.dumps(dataclasses.asdict(SPACE)))
    assert space_from_json(data) == SPACE
    with pytest.raises(ValueError, match="not a declared parameter space"):
        space_from_json({"parameters": [{"name": "freq"}]})


def test_the_simulator_walks_only_a_space_of_table_one():
    assert "freq, kp_gain, torso_pitch are not parameters" in SPACE.not_walkable()
    subset = ParameterSpace(
        (
            DeclaredParameter("psi", "Hz", 1.4, 2.0, 1.6),
            DeclaredParameter("k_r", "s", 0.02, 0.4, 0.15, log=True),
            DeclaredParameter("t_trans", "s", 0.02, 0.3, 0.1, fixed=0.1),
        )
    )
    assert subset.not_walkable() is None
    gait = subset.gait(subset.values([0.0, 1.0]), gait_params.DEFAULTS)
    assert (gait.psi, gait.k_r, gait.t_trans) == (1.4, 0.4, 0.1)
    assert gait.a_swing == gait_params.DEFAULTS.a_swing
    wide = ParameterSpace((DeclaredParameter("psi", "Hz", 1.0, 2.0, 1.6),))
    assert "leaves the paper's gait range [1.2, 2.4] Hz" in wide.not_walkable()
    with pytest.raises(ValueError, match="cannot walk"):
        wide.gait(Values((("psi", 1.5),)), gait_params.DEFAULTS)
