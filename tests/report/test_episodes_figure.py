"""The figure of the tested statistic at 200 trials from the hand-tuned gait."""

from __future__ import annotations

import dataclasses

import pytest

from gaitopt.report import episodes_figure as fig
from gaitopt.report import team
from tests.report.helpers import HIGH, LOW, MIXED
from tests.report.helpers import episode_entry as entry


def own(run, values, group):
    return dataclasses.replace(entry(run, values, group), method="race-cma")


def test_the_layout_keeps_the_recommendations_at_200_in_the_figures_order():
    entries = [
        own("successor-race-cma3", HIGH, "successor-mirrored"),
        entry("fair-pgrl", LOW, "fair"),
        own("fair-race-cma", MIXED, "fair"),
        # not drawn: the K best, another budget, a run the figure does not name
        dataclasses.replace(entry("fair-pso1", LOW, "fair"), kind=team.TOP_K),
        dataclasses.replace(own("successor-race-cma2", HIGH, "successor"), at_trials=1000),
        entry("pgrl", LOW, "fig2"),
    ]
    columns = fig.layout(entries)
    assert [c.run for c in columns] == ["fair-pgrl", "fair-race-cma", "successor-race-cma3"]
    assert [c.colour for c in columns] == [fig.PAPER_COLOUR, fig.OWN_COLOUR, fig.OWN_COLOUR]
    assert columns[0].label == "PGRL" and columns[2].label == "race-cma3"
    assert columns[1].values.tolist() == list(MIXED)
    assert (columns[1].falls, columns[1].reevals) == (1, 100)
    assert all(c.notched for c in columns)  # ten evenly spread values: the notch fits
    few = fig.layout([own("fair-race-cma", (1.2, 1.3, 1.4), "fair")])
    assert not few[0].notched


def test_every_run_it_names_is_a_run_of_a_shipped_group_at_200_trials():
    from gaitopt.experiments import config as cfg

    runs = {c.name: c for group in cfg.builtin_groups().values() for c in group.configurations}
    for name in fig.RUNS:
        assert runs[name].budget_trials == fig.AT_TRIALS, name
        assert runs[name].start == runs["fair-race-cma"].start, name


def test_draw_writes_the_figure_and_refuses_an_empty_one(tmp_path):
    path = fig.draw([entry("fair-pgrl", LOW, "fair")], tmp_path / "f.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(ValueError, match="no run of the figure"):
        fig.draw([entry("pgrl", LOW, "fig2")], tmp_path / "g.png")
    assert not (tmp_path / "g.png").exists()
