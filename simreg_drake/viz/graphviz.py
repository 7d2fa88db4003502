"""Diagram pictures of ``diagrams/``: Graphviz of each model's Diagram, as DOT and SVG.

Regenerate with ``simreg-drake diagrams`` (needs Graphviz's ``dot``); the
Diagrams come from :func:`simreg_drake.models.registry.picture_diagrams`.  Drake
numbers systems by a process-wide counter, so the DOT text is normalised
(ids renumbered by first appearance) before it is compared or rendered.
"""

import hashlib
import re
import shutil
import subprocess
from pathlib import Path

from ..errors import SimregError

_ID = re.compile(r"\b(digraph _|cluster|s)(\d+)")


def normalized_graphviz(diagram, max_depth: int = 1) -> str:
    """``diagram.GetGraphvizString`` with Drake's system ids renumbered 1, 2, ... by appearance
    and the edges sorted, so the text depends only on the Diagram's structure."""
    text = diagram.GetGraphvizString(max_depth=max_depth)
    ids: dict[str, str] = {}

    def renumber(m):
        ids.setdefault(m.group(2), str(len(ids) + 1))
        return m.group(1) + ids[m.group(2)]
    lines = _ID.sub(renumber, text).splitlines()
    # Drake lists the edges in hash order: sort them where they stand.
    edges = [i for i, line in enumerate(lines) if " -> " in line]
    for i, line in zip(edges, sorted(lines[i] for i in edges)):
        lines[i] = line
    return "\n".join(lines) + "\n"


def dot_digest(dot: str) -> str:
    return hashlib.sha256(dot.encode()).hexdigest()


def render_svg(dot: str) -> str:
    """SVG text of a DOT graph via Graphviz, tagged with the DOT's sha256."""
    exe = shutil.which("dot")
    if exe is None:
        raise SimregError("Graphviz 'dot' not found: install Debian's graphviz (scripts/setup.sh)")
    svg = subprocess.run([exe, "-Tsvg"], input=dot, capture_output=True, text=True, check=True).stdout
    return svg.replace("<svg", f"<!-- dot-sha256: {dot_digest(dot)} -->\n<svg", 1)


def export_diagrams(diagrams: dict, out_dir: Path) -> list[Path]:
    """Writes NAME.dot and NAME.svg for each (name, Diagram) of ``diagrams`` into out_dir; returns the paths."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name, diagram in diagrams.items():
        dot = normalized_graphviz(diagram)
        (out_dir / f"{name}.dot").write_text(dot)
        (out_dir / f"{name}.svg").write_text(render_svg(dot))
        written += [out_dir / f"{name}.dot", out_dir / f"{name}.svg"]
    return written
