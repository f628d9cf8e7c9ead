"""The topic contract in code (``spacecraft_sim/contract.py``) and the one for people (``msgs_doc/``)
name the same topics with the same types, and nothing else names a topic: the two cannot drift.

msgs_doc is read as a person reads it -- the summary table of ``msgs_doc/README.md``, each page's
``# /topic`` heading with its ``**Type**`` line, the sensors' table and the Agena sensors' list -- not
through the code's tables."""

from __future__ import annotations

import ast
import re
from pathlib import Path

from spacecraft_sim import contract

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "msgs_doc"
TOPIC = r"`(/[a-z_/<>]+)`"
TYPE = r"`([a-z_]+/msg/[A-Za-z0-9]+)`"


def _documented() -> dict[str, set[str]]:
    """Topic -> the types msgs_doc gives it (a topic may be documented on several pages)."""
    out: dict[str, set[str]] = {}

    def add(topic: str, ty: str) -> None:
        out.setdefault(topic.replace("&lt;", "<").replace("&gt;", ">"), set()).add(ty)

    # The summary table: | `/a`, `/b` | `type a`, `type b` | ... (one type for all, or one each;
    # "see the page" gives none here).
    for line in (DOCS / "README.md").read_text().splitlines():
        cells = [c.strip() for c in line.split("|")[1:-1]]
        if len(cells) < 2 or not cells[0].startswith("`/"):
            continue
        names, types = re.findall(TOPIC, cells[0]), re.findall(TYPE, cells[1])
        if len(types) == 1:
            types = types * len(names)
        if len(types) == len(names):
            for n, t in zip(names, types, strict=True):
                add(n, t)
        else:
            assert not types, f"msgs_doc/README.md: cannot pair {names} with {types}"
            out.update({n: out.get(n, set()) for n in names})
    for page in sorted((DOCS / "topics").glob("*.md")):
        text = page.read_text()
        # A page per topic: "# /topic" then "- **Type**: `type`".
        for m in re.finditer(r"^# (/\S+)\n(?:.*\n){0,3}?- \*\*Type\*\*: " + TYPE, text, re.M):
            add(m.group(1), m.group(2))
        # Tables whose first two columns are topic and type.
        for m in re.finditer(r"^\| " + TOPIC + r" \| " + TYPE + r" \|", text, re.M):
            add(m.group(1), m.group(2))
        # Lists: "- `/topic`: `type`" or "- `/topic` (optional): `type`".
        for m in re.finditer(r"^- " + TOPIC + r"(?: \([a-z]+\))?: " + TYPE, text, re.M):
            add(m.group(1), m.group(2))
    return out


def test_every_topic_of_the_contract_is_documented_with_its_type():
    docs = _documented()
    for topic, ty in contract.ALL_TOPICS.items():
        assert topic in docs, f"{topic} ({ty}) is in spacecraft_sim/contract.py but not in msgs_doc/"
        assert docs[topic] <= {ty}, f"{topic}: the contract says {ty}, msgs_doc says {sorted(docs[topic])}"
    # the sensors' own page gives every sensor's type (the summary table only says "see the page")
    assert all(docs[contract.sensor(n)] for n in contract.SENSOR_TYPES)


def test_every_documented_topic_is_in_the_contract():
    missing = sorted(set(_documented()) - set(contract.ALL_TOPICS) - {contract.SENSOR_TOPIC})
    assert not missing, f"documented in msgs_doc/ but not in spacecraft_sim/contract.py: {missing}"


def test_the_documentation_reader_reads_what_it_claims():
    """The reader above is not vacuous: it finds the pages' own headings and the sensor tables."""
    docs = _documented()
    assert docs["/recorder/progress"] == {"rosgraph_msgs/msg/Clock"}  # a page's heading + Type line
    assert docs["/sensors/gyro"] == {"sensor_msgs/msg/Imu"}  # the sensors' table
    assert docs["/sensors/sun_yaw"] == {"geometry_msgs/msg/Vector3Stamped"}  # the Agena list
    assert docs["/plant/wall_clock"] == {"sensor_msgs/msg/TimeReference"}  # a paired summary row
    assert len(docs) >= 30


def test_the_environment_field_map_covers_every_environment_topic():
    assert set(contract.FIELD_TOPIC.values()) == set(contract.ENVIRONMENT_TOPICS)


def _imports(path: Path, package: str) -> set[str]:
    """The sibling modules ``path`` imports anywhere in it (function-level imports too)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level == 1:
            out |= {node.module} if node.module else {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith(package + "."):
            out.add(node.module.split(".")[-1])  # type: ignore[union-attr]
    return out


def test_no_import_circle_in_the_control_package():
    folder = ROOT / "spacecraft_sim" / "control"
    graph = {p.stem: _imports(p, "spacecraft_sim.control") for p in folder.glob("*.py")}
    seen: dict[str, int] = {}

    def visit(m: str, trail: tuple[str, ...]) -> None:
        assert m not in trail, "import circle: " + " -> ".join((*trail, m))
        if seen.get(m):
            return
        for n in sorted(graph.get(m, ())):
            if n in graph:
                visit(n, (*trail, m))
        seen[m] = 1

    for m in sorted(graph):
        visit(m, ())
    assert "closed_loop" in graph["from_scenario"]  # the one direction left
