"""The topic contract in code (``spacecraft_sim/contract.py``) and the one for people (``msgs_doc/``)
name the same topics with the same types, and nothing else names a topic: the two cannot drift.

msgs_doc is read as a person reads it -- the summary table of ``msgs_doc/README.md``, each page's
``# /topic`` heading with its ``**Type**`` line, the sensors' table and the Agena sensors' list -- not
through the code's tables."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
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


PACKAGES = {"spacecraft_sim": ROOT / "spacecraft_sim", "spacecraft_sim_nodes": ROOT / "nodes"}


def _modules() -> dict[str, Path]:
    """Every module of the two packages by its dotted name (a package by its ``__init__.py``)."""
    out = {}
    for package, folder in PACKAGES.items():
        for path in folder.rglob("*.py"):
            parts = [package, *path.relative_to(folder).with_suffix("").parts]
            out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


def _import_graph(modules: dict[str, Path]) -> dict[str, set[str]]:
    """Module -> the modules of the two packages it imports anywhere in it: function-level (lazy)
    imports count too (``ast.walk``), as they run too.  ``from a import b`` imports ``a.b`` if that is a
    module, else (as well) the package ``a``; a module's own parent packages are left out (importing
    ``a.b.c`` runs ``a.b`` first, whatever ``a.b`` imports)."""
    graph = {}
    for name, path in modules.items():
        here = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
        out: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                out |= {a.name for a in node.names}
            elif isinstance(node, ast.ImportFrom):
                base = ".".join([*here[: len(here) - node.level + 1], *([node.module] if node.module else [])]
                                ) if node.level else node.module or ""
                out |= {base, *(f"{base}.{a.name}" for a in node.names)}
        graph[name] = {m for m in out if m in modules and m != name and not name.startswith(m + ".")}
    return graph


def _circle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import circle of ``graph`` (its modules, the first repeated at the end), or None."""
    state: dict[str, str] = {}
    trail: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = "open"
        trail.append(m)
        for n in sorted(graph[m]):
            if state.get(n) == "open":
                return [*trail[trail.index(n):], n]
            if n not in state and (found := visit(n)):
                return found
        trail.pop()
        state[m] = "done"
        return None

    for m in sorted(graph):
        if m not in state and (found := visit(m)):
            return found
    return None


def test_no_import_circle_in_either_package():
    """No circle among every module of ``spacecraft_sim`` and of ``nodes/`` (``spacecraft_sim_nodes``),
    counting function-level imports: each module's job sits on the ones below it."""
    graph = _import_graph(_modules())
    circle = _circle(graph)
    assert circle is None, "import circle (function-level imports count): " + " -> ".join(circle or ())
    # the walker sees what it must: function-level imports, relative and absolute, and both packages
    assert "spacecraft_sim.control.from_scenario" in graph["spacecraft_sim.simulate"]  # lazy, relative
    assert "spacecraft_sim_nodes.graph_tether" in graph["spacecraft_sim_nodes.graph"]  # lazy dispatch
    assert "spacecraft_sim.contract" in graph["spacecraft_sim_nodes.graph"]  # absolute, across packages
    assert _circle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == ["a", "b", "c", "a"]


def test_the_contract_is_light():
    """Importing the contract loads nothing but the standard library (``spacecraft_sim`` itself aside)."""
    code = ("import sys; before = set(sys.modules); import spacecraft_sim.contract; "
            "print(' '.join(sorted(m for m in set(sys.modules) - before)))")
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert "spacecraft_sim.contract" in loaded
    tops = {m.split(".")[0] for m in loaded}
    assert tops - set(sys.stdlib_module_names) == {"spacecraft_sim"}
    assert [m for m in loaded if m.startswith("spacecraft_sim.")] == ["spacecraft_sim.contract"]
