"""The documentation holds: README is a front door (at most 300 lines), every relative
link of README and doc/ resolves (file and heading), and the code map names every module
of the tree and nothing that is not there."""

from __future__ import annotations

import re
from pathlib import Path

from conftest import REPO

DOCS = [REPO / "README.md", *sorted((REPO / "doc").glob("*.md"))]
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")


def _slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to '-'."""
    text = heading.strip().lower()
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def _anchors(path: Path) -> set[str]:
    return {_slug(line.lstrip("#")) for line in path.read_text().splitlines()
            if line.startswith("#")}


def test_readme_is_a_front_door():
    assert len((REPO / "README.md").read_text().splitlines()) <= 300


def test_every_relative_link_resolves():
    bad = []
    for doc in DOCS:
        for target in LINK.findall(doc.read_text()):
            if re.match(r"[a-z]+://", target) or target.startswith("mailto:"):
                continue
            file, _, anchor = target.partition("#")
            path = (doc.parent / file).resolve() if file else doc
            if not path.exists():
                bad.append(f"{doc.name}: {target} (no such file)")
            elif anchor and path.suffix == ".md" and anchor not in _anchors(path):
                bad.append(f"{doc.name}: {target} (no such heading)")
    assert bad == []


def _modules() -> set[str]:
    out = set()
    for root in ("heol_usv_ros", "sim_node"):
        for p in (REPO / root).rglob("*.py"):
            if p.name != "__init__.py":
                out.add(p.relative_to(REPO).as_posix())
    return out


def test_the_code_map_names_every_module_and_only_those():
    text = (REPO / "doc" / "code-map.md").read_text()
    named = set()
    for line in text.splitlines():
        if not line.startswith("| `"):
            continue
        cell = line.split("|")[1]
        tokens = re.findall(r"`([^`]+)`", cell)
        folder = tokens[0].rsplit("/", 1)[0] if "/" in tokens[0] else ""
        for t in tokens:
            named.add(t if "/" in t else f"{folder}/{t}")
    assert named - _modules() == set(), "named in the code map, not in the tree"
    assert _modules() - named == set(), "in the tree, missing from doc/code-map.md"
