"""The committed pictures in diagrams/ match the code that builds each model's Diagram."""

import pytest

from simreg_drake.models.registry import MODELS, picture_diagrams
from simreg_drake.viz.graphviz import dot_digest, normalized_graphviz
from tests.helpers.cli import ROOT

DIAGRAMS = ROOT / "diagrams"
REGENERATE = "regenerate them with `simreg-drake diagrams` and commit diagrams/"


@pytest.fixture(scope="module")
def current():
    return {name: normalized_graphviz(d) for name, d in picture_diagrams().items()}


def test_every_model_has_a_picture(current):
    """Each model the command line offers has a committed DOT and SVG."""
    assert set(current) == set(MODELS)
    for name in current:
        assert (DIAGRAMS / f"{name}.dot").is_file(), f"diagrams/{name}.dot missing: {REGENERATE}"
        assert (DIAGRAMS / f"{name}.svg").is_file(), f"diagrams/{name}.svg missing: {REGENERATE}"


def test_committed_dot_matches_code(current):
    """The committed DOT of each model equals the normalised Graphviz of the Diagram built now."""
    for name, dot in current.items():
        assert (DIAGRAMS / f"{name}.dot").read_text() == dot, f"diagrams/{name}.dot is stale: {REGENERATE}"


def test_committed_svg_was_rendered_from_that_dot(current):
    """Each SVG carries the sha256 of the DOT it was rendered from, and it is the current one."""
    for name, dot in current.items():
        svg = (DIAGRAMS / f"{name}.svg").read_text()
        assert f"dot-sha256: {dot_digest(dot)}" in svg, f"diagrams/{name}.svg is stale: {REGENERATE}"
        assert "<svg" in svg


def test_normalisation_is_stable_across_builds(current):
    """Building every model's Diagram again in one process gives the same normalised DOT."""
    assert {n: normalized_graphviz(d) for n, d in picture_diagrams().items()} == current
