"""simreg_drake.viz.graphviz: normalised Graphviz of a Diagram, its SVG, and the export of diagrams/."""

import hashlib
import re
import shutil

import pytest

from simreg_drake.models.pendulum import build_walking_diagram
from simreg_drake.viz.graphviz import dot_digest, export_diagrams, normalized_graphviz, render_svg


@pytest.fixture(scope="module")
def pendulum_dot(default_config):
    return normalized_graphviz(build_walking_diagram(default_config, with_loggers=False).diagram)


def test_normalisation_is_stable_across_builds(default_config, pendulum_dot):
    """Building a Diagram again in one process gives the same normalised DOT (Drake's ids renumbered)."""
    again = normalized_graphviz(build_walking_diagram(default_config, with_loggers=False).diagram)
    assert again == pendulum_dot
    ids = {int(i) for i in re.findall(r"\b(?:digraph _|cluster|s)(\d+)", pendulum_dot)}
    assert ids == set(range(1, len(ids) + 1))  # renumbered 1, 2, ... by appearance
    edges = [line for line in pendulum_dot.splitlines() if " -> " in line]
    assert edges == sorted(edges)


def test_dot_names_the_controllers_blocks(pendulum_dot):
    """The pendulum's DOT shows the controller blocks and not the loggers (built without them)."""
    for name in ("simulated_regulator", "zmp_saturator", "gait_transition", "foot_planner", "swing_foot",
                 "ip_observer", "plant", "push_force"):
        assert name in pendulum_dot
    assert "log_" not in pendulum_dot


def test_dot_digest_is_the_sha256():
    """dot_digest is the hex sha256 of the DOT text."""
    assert dot_digest("digraph {}") == hashlib.sha256(b"digraph {}").hexdigest()


def test_render_svg_is_tagged_with_the_dots_digest(pendulum_dot):
    """render_svg (Graphviz's dot) gives an SVG carrying the sha256 of its DOT."""
    assert shutil.which("dot"), "Graphviz 'dot' not found: run scripts/setup.sh (apt-get install graphviz)"
    svg = render_svg(pendulum_dot)
    assert f"dot-sha256: {dot_digest(pendulum_dot)}" in svg and "<svg" in svg
    assert "simulated_regulator" in svg


def test_export_diagrams_writes_dot_and_svg(default_config, tmp_path):
    """export_diagrams writes NAME.dot and NAME.svg for each diagram and returns their paths."""
    diagram = build_walking_diagram(default_config, with_loggers=False).diagram
    paths = export_diagrams({"pendulum": diagram}, tmp_path / "out")
    assert [p.name for p in paths] == ["pendulum.dot", "pendulum.svg"]
    dot = (tmp_path / "out" / "pendulum.dot").read_text()
    assert dot == normalized_graphviz(diagram)
    assert f"dot-sha256: {dot_digest(dot)}" in (tmp_path / "out" / "pendulum.svg").read_text()
