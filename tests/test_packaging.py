"""pyproject.toml: the licence as an SPDX string, with the setuptools that reads it.

A ``license = {text = ...}`` table makes setuptools >= 77 print a deprecation warning
on every install; the string form needs setuptools >= 77 in the build requirements.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

PYPROJECT = Path(__file__).resolve().parents[1] / "pyproject.toml"


def test_license_is_an_spdx_string_and_the_build_requires_setuptools_77():
    data = tomllib.loads(PYPROJECT.read_text())
    assert data["project"]["license"] == "MIT"
    [setuptools] = [r for r in data["build-system"]["requires"] if r.startswith("setuptools")]
    version = re.fullmatch(r"setuptools>=(\d+)(?:\.\d+)*", setuptools.replace(" ", ""))
    assert version and int(version.group(1)) >= 77
