"""The versions of the libraries that shape a trial or an optimiser's asks.

A trial is a pure function of (parameters, settings, seed) for one MuJoCo release:
another release computes the same trial with other rounding, and in a walk the
difference grows (a fitness 1e-12 to 1e-3 apart). The study found this: its fig3
runs were started on MuJoCo 4.0.1 and finished on 4.1.0 (docs/reproduction.md).
``constraints.txt`` holds the versions the committed runs were made with; ``make``
installs them, and ``gaitopt --version`` says what is installed.
"""

from __future__ import annotations

from importlib import metadata

LIBRARIES = ("mujoco", "numpy", "scipy", "cma", "optuna", "nevergrad")
"""The distributions that change trials (mujoco) or asks (the rest), in that order."""


def library_versions() -> dict[str, str]:
    """The installed version of each of :data:`LIBRARIES` (absent ones left out)."""
    found = {}
    for name in LIBRARIES:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    return found


def version_line() -> str:
    """``gaitopt X (mujoco Y, numpy Z, ...)``: what ``gaitopt --version`` prints."""
    from gaitopt import __version__

    libs = ", ".join(f"{name} {v}" for name, v in library_versions().items())
    return f"gaitopt {__version__} ({libs})"
