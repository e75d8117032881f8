"""The message for a name a user typed that gaitopt does not know."""

import pytest

from gaitopt.names import closest, unknown

PROBLEMS = ["cliff", "cliff-far", "cliff-far-ellipse", "sphere-noisy"]


def test_a_misspelt_name_gets_the_nearest_known_one():
    assert closest("cliff-far-elipse", PROBLEMS) == "cliff-far-ellipse"
    assert closest("sphere-noisey", PROBLEMS) == "sphere-noisy"
    assert closest("CLIFF-FAR", PROBLEMS) == "cliff-far"  # case is ignored


def test_a_name_without_its_unit_gets_the_one_with_it():
    fields = ["budget_trials", "duration_s", "seed"]
    assert closest("budget", fields) == "budget_trials"
    assert closest("duration", fields) == "duration_s"
    # two fields with the same stem: no guess between them
    assert closest("speed", ["speed_mps", "speed_max_mps"]) is None


@pytest.mark.parametrize("name", ["nope", "rosenbrock", "", 3, None])
def test_nothing_is_offered_where_nothing_is_close(name):
    assert closest(name, PROBLEMS) is None


def test_the_message_names_the_kind_the_hint_and_every_known_name():
    msg = unknown("problem", "cliff-far-elipse", PROBLEMS)
    assert msg == (
        "unknown problem 'cliff-far-elipse' (did you mean 'cliff-far-ellipse'?); "
        "known: cliff, cliff-far, cliff-far-ellipse, sphere-noisy"
    )
    assert unknown("problem", "nope", PROBLEMS).startswith("unknown problem 'nope'; known: cliff,")
    assert unknown("preset", "x", [], suffix=" for method 'pso'") == (
        "unknown preset 'x' for method 'pso'; known: none"
    )


def test_a_typo_in_a_configuration_file_is_answered_with_the_field_meant(tmp_path):
    from gaitopt.experiments import config as cfg

    path = tmp_path / "typo.toml"
    path.write_text("[[configuration]]\nname = 'a'\noptimizer = { method = 'pgrl' }\nbudget = 3\n")
    with pytest.raises(
        cfg.ConfigError, match=r"unknown field 'budget' \(did you mean 'budget_trials'\?\)"
    ):
        cfg.load_file(path)


def test_a_misspelt_preset_names_the_one_meant():
    from gaitopt.optim import registry

    with pytest.raises(
        ValueError,
        match=r"unknown preset 'race-cma55' for method 'race-cma' \(did you mean 'race-cma5'\?\)",
    ):
        registry.make_settings("race-cma", "race-cma55")


def test_a_misspelt_setting_names_the_one_meant_and_two_unknown_are_both_named():
    from gaitopt.optim import registry

    with pytest.raises(ValueError, match=r"unknown setting 'sigam0' .*did you mean 'sigma0'"):
        registry.make_settings("race-cma", None, sigam0=0.1)
    with pytest.raises(ValueError, match=r"unknown settings a, b for method 'race-cma'; known: "):
        registry.make_settings("race-cma", None, a=1, b=2)
