"""Scenario *text* and *files*: whatever the bytes, `spacecraft-sim run FILE` ends in one line naming
the problem and exit code 2 -- never a hang, a traceback or a read that does not end.

The cases that hung or read without end before they were fixed run in a child process with a
timeout (and a memory limit), so a regression fails the test instead of stalling the suite."""

from __future__ import annotations

import faulthandler
import os
import re
import resource
import subprocess
import sys
from datetime import timedelta
from pathlib import Path

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from spacecraft_sim import scenario as sc

ROOT = Path(__file__).resolve().parents[2]
ARRS = ROOT / "scenarios" / "arrs.yaml"
ARRS_TEXT = ARRS.read_text()


def with_line(key: str, value: str, text: str = ARRS_TEXT) -> str:
    """arrs.yaml with the first line ``<indent>key: ...`` given ``value`` (comments dropped)."""
    pattern = re.compile(rf"^(\s*){re.escape(key)}:.*$", re.MULTILINE)
    assert pattern.search(text), key
    return pattern.sub(lambda m: f"{m.group(1)}{key}: {value}", text, count=1)


def _limit_memory() -> None:  # a read without end (/dev/zero) must fail, not fill the machine
    resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))


def run_cli(path: Path | str, timeout: float = 30) -> tuple[int, str, str]:
    """``spacecraft-sim run PATH`` in a child process: (exit code, stdout, stderr)."""
    env = dict(os.environ)
    env.pop("ROS_DOMAIN_ID", None)
    try:
        res = subprocess.run(
            [sys.executable, "-m", "spacecraft_sim_nodes.cli", "run", str(path), "--no-bag", "--no-progress"],
            capture_output=True, text=True, timeout=timeout, env=env, preexec_fn=_limit_memory, check=False,
        )
    except subprocess.TimeoutExpired:
        pytest.fail(f"spacecraft-sim run {path} did not end within {timeout} s")
    return res.returncode, res.stdout, res.stderr


def assert_one_line_error(path: Path | str, field: str, phrase: str, timeout: float = 30) -> str:
    code, out, err = run_cli(path, timeout)
    assert "Traceback" not in err, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert code == 2, err
    prefix = f"error: scenario {path}: " + (f"{field}: " if field else "")
    assert lines[0].startswith(prefix), lines[0]
    assert phrase in lines[0], lines[0]
    assert len(lines[0]) < 400, lines[0]
    assert out == ""
    return lines[0]


# --- text that hung, crashed or read without end --------------------------------------------------

DEEP = 10_000
ALIAS_BOMB = "\n".join(
    ["x0: &x0 [1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    + [f"x{i}: &x{i} [{', '.join([f'*x{i - 1}'] * 9)}]" for i in range(1, 10)]
)

# (name, scenario text, the field the error names, a phrase it must contain)
BAD_TEXT = [
    ("tower", with_line("altitude", "'2**2**2**2**2**2 m'"), "orbit.altitude", "exponent"),
    ("caret tower", with_line("altitude", "'2^2^2^2^2^2 m'"), "orbit.altitude", "exponent"),
    ("nested powers", with_line("altitude", "'((((((2**9)**9)**9)**9)**9)**9) m'"), "orbit.altitude", "exponent"),
    ("huge exponent", with_line("altitude", "'10**400000000 m'"), "orbit.altitude", "exponent"),
    ("unit exponent", with_line("inclination", "'2**deg'"), "orbit.inclination", "exponent"),
    ("tower in an array unit",
     with_line("inertia", "{value: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], unit: 'kg*m**2**2**2**2**2**2'}"),
     "spacecraft.inertia", "exponent"),
    ("tower in a surface model", with_line("surfaces", "{parts: [{type: disk, radius: '9**9**9**9 m'}]}"),
     "spacecraft.surfaces.parts[0].radius", "exponent"),
    ("deep list", with_line("description", "[" * DEEP + "]" * DEEP), "description", "nested more than"),
    ("deep mapping", with_line("description", "{a: " * DEEP + "1" + "}" * DEEP), "description", "nested more than"),
    ("deep document", "[" * DEEP + "]" * DEEP, "", "nested more than"),
    ("alias bomb", ALIAS_BOMB + "\n" + with_line("surfaces", "{parts: *x9}"), "", "aliases"),
    ("400-digit integer", with_line("eccentricity", "1" + "0" * 400), "orbit.eccentricity", "too large"),
    ("400-digit integer with a unit", with_line("altitude", "'1" + "0" * 400 + " km'"), "orbit.altitude", "too large"),
    ("400-digit integer in an array",
     with_line("inertia", "{value: [[1" + "0" * 400 + ", 0, 0], [0, 1, 0], [0, 0, 1]], unit: kg*m^2}"),
     "spacecraft.inertia", "too large"),
    ("5000-digit integer", with_line("seed", "9" * 5000), "seed", "digits"),
    ("1e400", with_line("duration", "1.0e+400 s"), "duration", "finite"),
    ("1e400 as a float", with_line("eccentricity", "1.0e+400"), "orbit.eccentricity", "finite"),
    ("year 0 timestamp", with_line("description", "0000-01-01"), "description", "year 0 is out of range"),
    ("first day of the calendar", with_line("epoch", "'0001-01-01T00:00:00Z'"), "epoch", "1900-2100"),
    ("last second of the calendar", with_line("epoch", "'9999-12-31T23:59:59Z'"), "epoch", "1900-2100"),
    ("first day, east of Greenwich", with_line("epoch", "'0001-01-01T00:00:00+01:00'"), "epoch", "1900-2100"),
    ("last day, no field", with_line("magnetic_field", "none", with_line("epoch", "'9999-12-31T23:59:59Z'")),
     "epoch", "1900-2100"),
    ("duplicate top-level key", ARRS_TEXT + "\nname: again\n", "name", "duplicate key"),
    ("duplicate nested key", with_line("raan", "45 deg\n  inclination: 98 deg"), "orbit.inclination", "duplicate key"),
    ("5e-6 in an array", with_line("moment", "{value: [5e-6, 5e-6, 5e-6], unit: ft-lb/gauss}"),
     "torques.residual_magnetic.moment", "write it as 5.0e-6"),
    ("1e6 as a whole number", ARRS_TEXT + "\nrecorder: {chunk_size: 1e6}\n", "recorder.chunk_size",
     "write it as 1000000"),
    ("tiny integration step", with_line("integration_step", "5e-324 s"), "integration_step", "at least 1 ns"),
    ("tiny sensor rate", ARRS_TEXT + "\nsensors: {gyro: {rate: 5e-324 Hz}}\n", "sensors.gyro.rate", "whole number"),
]


@pytest.mark.parametrize("name,text,field,phrase", BAD_TEXT, ids=[c[0] for c in BAD_TEXT])
def test_bad_text_is_one_line_and_exit_2(tmp_path, name, text, field, phrase):
    path = tmp_path / "scenario.yaml"
    path.write_text(text)
    assert_one_line_error(path, field, phrase)


def test_not_utf8_names_the_line(tmp_path):
    path = tmp_path / "latin1.yaml"
    path.write_bytes(ARRS_TEXT.replace("ARRS spinner", "ARRS Kreisel \xfcber").encode("latin-1"))
    line = 1 + ARRS_TEXT[: ARRS_TEXT.index("ARRS spinner")].count("\n")
    assert_one_line_error(path, "", f"not UTF-8 text (byte 0xfc at line {line})")


def test_fifo_is_refused_without_waiting_for_a_writer(tmp_path):
    fifo = tmp_path / "scenario.fifo"
    os.mkfifo(fifo)
    assert_one_line_error(fifo, "", "not a regular file", timeout=20)


def test_dev_zero_is_refused_without_reading_it():
    assert_one_line_error("/dev/zero", "", "not a regular file", timeout=20)


def test_a_huge_file_is_refused_before_it_is_parsed(tmp_path):
    path = tmp_path / "huge.yaml"
    with open(path, "w") as f:
        f.write(ARRS_TEXT)
        f.writelines("# " + "x" * 100 + "\n" for _ in range(40_000))
    assert_one_line_error(path, "", "larger than 1 MiB")


def test_a_directory_is_refused(tmp_path):
    assert_one_line_error(tmp_path, "", "not a regular file")


def test_duplicate_key_error_gives_both_lines():
    with pytest.raises(sc.ScenarioError) as info:
        sc.loads(ARRS_TEXT + "\nname: again\n")
    assert info.value.path == "name"
    first = 1 + ARRS_TEXT[: ARRS_TEXT.index("name: arrs")].count("\n")
    last = ARRS_TEXT.count("\n") + 2
    assert str(info.value) == f"name: duplicate key (at lines {first} and {last})"


def test_yaml_merge_keys_are_not_duplicates():
    """``<<: *anchor`` and then a key of its own is YAML's way of writing a variant, not a duplicate."""
    text = "x-defaults: &p {torque_hold: zoh}\n" + ARRS_TEXT.replace("\nplant:\n", "\nplant:\n  <<: *p\n", 1)
    assert "<<: *p" in text
    with pytest.raises(sc.ScenarioError) as info:  # the anchor's holder is unknown; the merge is fine
        sc.loads(text)
    assert info.value.path == "x-defaults" and "unknown key" in str(info.value)


def test_number_hint_only_for_numbers_yaml_reads_as_text():
    s = sc.loads(with_line("eccentricity", "5e-6",
                           ARRS_TEXT.replace("  altitude: 500 km", "  semi_major_axis: 6878 km")))
    assert s.orbit.eccentricity == 5e-6  # a dimensionless quantity may be written so (pint reads it)
    with pytest.raises(sc.ScenarioError) as info:
        sc.loads(with_line("moment", "{value: [5e-6, 1.0e+400, 0], unit: ft-lb/gauss}"))
    assert str(info.value) == (
        "torques.residual_magnetic.moment: array entries must be numbers, got '5e-6' (YAML 1.1 reads a number "
        "with an exponent but no dot as text: write it as 5.0e-6) (allowed: shape (3,), unit of A*m**2)"
    )


@pytest.mark.parametrize("text", ["1.4082*10**16 ft^3/s^2", "1.4082e16 ft**3 * s**-2", "1.4082e16 ft³/s²",
                                  "(1.4082e16) ft**(3) / s**(4/2)"])
def test_ordinary_powers_are_read(text):
    s = sc.loads(with_line("gravitational_parameter", f"'{text}'"))
    assert s.orbit.gravitational_parameter == pytest.approx(sc.load(ARRS).orbit.gravitational_parameter,
                                                               rel=1e-12)


def test_the_readme_rows_are_unchanged():
    """The shortened values keep the README's exact wording for ordinary input."""
    with pytest.raises(sc.ScenarioError) as info:
        sc.loads(with_line("inclination", "97.38"))
    assert str(info.value) == (
        "orbit.inclination: 97.38 has no unit; write it with one, e.g. '97.38 deg' "
        "(allowed: 0 deg <= value <= 180 deg, in any unit convertible to rad)"
    )


# --- fuzzing the text --------------------------------------------------------------------------------

ARRS_LINES = ARRS_TEXT.splitlines()
VALUE_LINES = [i for i, line in enumerate(ARRS_LINES) if re.match(r"^\s*[a-z_]+: \S", line)]

numbers = st.one_of(
    st.sampled_from(["1e400", "1.0e+400", "-1.0e+400", "1e-400", "1.0e-400", "5e-6", "5E+6", ".inf", "-.inf", ".nan",
                     "0x7fffffffffffffffffff", "0o777", "1_000", "-0", "4.9e-324", "1.7976931348623157e+308"]),
    st.integers(1, 5000).map(lambda n: "9" * n),
    st.integers(-(10**400), 10**400).map(str),
    st.floats().map(repr),
)
unit_words = st.sampled_from(["m", "km", "deg", "rad", "s", "rpm", "ft", "lb", "gauss", "G", "slug", "kg", "T", "Hz",
                              "N", "A", "W", "Pa", "ft-lb", "inf", "nan", "dimensionless", "bogus", "π", "e"])
operators = st.sampled_from(["**", "^", "*", "/", " ", "-", "+", "%", "//", "²", "³", "(", ")", "+/-", "e"])
unit_exprs = st.lists(st.one_of(numbers, unit_words, operators), min_size=1, max_size=14).map("".join)
nests = st.tuples(st.integers(1, 3000), st.sampled_from(["[", "{a: ", "- ", "[{b: "])).map(
    lambda t: t[1] * t[0] + "1" + {"[": "]", "{a: ": "}", "- ": "", "[{b: ": "}]"}[t[1]] * t[0]
)
scalars = st.one_of(numbers, unit_exprs, unit_exprs.map(repr), nests, st.text(max_size=30),
                    st.sampled_from(["'0001-01-01T00:00:00Z'", "'9999-12-31T23:59:59Z'", "0000-01-01", "2026-02-30",
                                     "'2026-03-21T03:00:00+23:59'", "*undefined", "&a", "!!python/object:os.system",
                                     "!!binary AAAA", "? [1, 2]", "<<: 1", "|", "\t", "\x00", "\ufeff", "%YAML 1.2"]))


@st.composite
def scenario_texts(draw):
    """arrs.yaml with a few of its values replaced, lines duplicated, or bytes inserted."""
    lines = list(ARRS_LINES)
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["value", "value", "value", "duplicate", "insert"]))
        i = draw(st.sampled_from(VALUE_LINES))
        if kind == "value":
            key = lines[i].split(":", 1)[0]
            lines[i] = f"{key}: {draw(scalars)}"
        elif kind == "duplicate":
            lines.insert(i, lines[i])
        else:
            lines.insert(i, draw(st.text(max_size=40)))
    return "\n".join(lines) + "\n"


def _only_scenario_errors(load, arg):
    """The validator either accepts or raises one ScenarioError of one short line; nothing else,
    and nothing stuck (a stuck example kills the run with its traceback rather than hang it)."""
    faulthandler.dump_traceback_later(60, exit=True)
    try:
        load(arg)
    except sc.ScenarioError as exc:
        text = str(exc)
        assert "\n" not in text and len(text) < 1000, text
    finally:
        faulthandler.cancel_dump_traceback_later()


FUZZ = settings(max_examples=250, deadline=timedelta(seconds=3), suppress_health_check=[HealthCheck.too_slow])


@FUZZ
@given(scenario_texts())
@example(with_line("altitude", "'2**2**2**2**2**2 m'"))
@example(with_line("description", "[" * DEEP + "]" * DEEP))
@example(ARRS_TEXT + "\nname: again\n")
@example(ALIAS_BOMB + "\n" + with_line("surfaces", "{parts: *x9}"))
def test_validator_never_hangs_or_crashes_on_generated_text(text):
    _only_scenario_errors(sc.loads, text)


@FUZZ
@given(st.one_of(st.binary(max_size=400), scenario_texts().map(str.encode).flatmap(
    lambda b: st.tuples(st.integers(0, len(b)), st.binary(min_size=1, max_size=8)).map(
        lambda t: b[: t[0]] + t[1] + b[t[0]:]))))
def test_validator_never_hangs_or_crashes_on_generated_bytes(tmp_path_factory, data):
    path = tmp_path_factory.getbasetemp() / "fuzzed.yaml"
    path.write_bytes(data)
    _only_scenario_errors(sc.load, path)
