"""gaitopt: stochastic optimisation of bipedal walking (Faber and Behnke).

The package is layered; data flows one way:

- :mod:`gaitopt.params`: Table I, named and bounded gait parameters, [0, 1] maps.
- :mod:`gaitopt.fitness`: the trial fitness of Sec. VI.
- :mod:`gaitopt.gait`: the open-loop gait engine and its feedback, pure maths.
- :mod:`gaitopt.sim`: the simulated Jupp-like robot in MuJoCo and one trial.
- :mod:`gaitopt.optim`: ask/tell optimisers, independent of the robot.
- :mod:`gaitopt.cli`: the ``gaitopt`` command.
"""

__version__ = "0.1.0"
