"""The committed diagram pictures in diagrams/ match the code that builds the Diagrams."""

import shutil
import subprocess
from pathlib import Path

import pytest

from simreg_drake.diagram_export import dot_digest, model_diagrams, normalized_graphviz

DIAGRAMS = Path(__file__).resolve().parent.parent / "diagrams"
REGENERATE = "regenerate them with `simreg-drake diagrams` and commit diagrams/"


@pytest.fixture(scope="module")
def current():
    return {name: normalized_graphviz(d) for name, d in model_diagrams().items()}


def test_every_model_has_a_picture(current):
    """Each model the command line offers has a committed DOT and SVG."""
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


def test_normalisation_is_stable_across_builds():
    """Building a Diagram twice in one process gives the same normalised DOT (Drake's ids renumbered)."""
    first = {n: normalized_graphviz(d) for n, d in model_diagrams().items()}
    second = {n: normalized_graphviz(d) for n, d in model_diagrams().items()}
    assert first == second


def test_graphviz_renders_the_dot(current, tmp_path):
    """Debian's graphviz turns the pendulum DOT into an SVG (the regeneration command needs it)."""
    exe = shutil.which("dot")
    assert exe is not None, "Graphviz 'dot' not found: run scripts/setup.sh (apt-get install graphviz)"
    out = subprocess.run([exe, "-Tsvg"], input=current["pendulum"], capture_output=True, text=True, check=True)
    assert "simulated_regulator" in out.stdout
