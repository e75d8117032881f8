from __future__ import annotations

import subprocess
import sys

from gaitopt.experiments import seeds


def test_seeds_are_stable_across_processes():
    here = seeds.trial_seed(0, "pgrl2", 3, 17)
    code = "from gaitopt.experiments import seeds; print(seeds.trial_seed(0, 'pgrl2', 3, 17))"
    there = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert int(there.stdout) == here


def test_seeds_differ_by_every_coordinate():
    base = seeds.trial_seed(0, "a", 1, 2)
    others = {
        seeds.trial_seed(1, "a", 1, 2),
        seeds.trial_seed(0, "b", 1, 2),
        seeds.trial_seed(0, "a", 2, 1),
        seeds.trial_seed(0, "a", 1, 3),
        seeds.reeval_seed(0, "a", 1, 2),
        seeds.optimizer_seed(0, "a", 1),
    }
    assert base not in others and len(others) == 6
    assert 0 <= base < 2**63
