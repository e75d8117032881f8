"""gaitopt: stochastic optimisation of bipedal walking (Faber and Behnke).

The package is layered; data flows one way, from the command line
(:mod:`gaitopt.cli`, the only package that parses arguments) down: the store and
the protocol (:mod:`gaitopt.experiments`, with :mod:`gaitopt.lab`,
:mod:`gaitopt.bench` and :mod:`gaitopt.report` on top of it) drive the optimisers
(:mod:`gaitopt.optim`, independent of the robot) on trials of the simulated robot
(:mod:`gaitopt.sim`), which walks with the gait engine (:mod:`gaitopt.gait`, pure
maths); below them all the shared vocabulary (:mod:`gaitopt.params`, the fitness,
the limits of user input). ``tests/test_architecture.py`` holds the layers and
what each may import, and checks every import against them.
"""

__version__ = "0.1.0"
