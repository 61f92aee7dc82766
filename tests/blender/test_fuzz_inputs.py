"""Property-based fuzzing of ``synthgen render``'s flags and of every shipped preset (hypothesis).

Every example goes through the CLI's own parser and :func:`synthgen.render.pipeline.plan_render`,
which checks everything a render checks before it writes (no rendering): it is refused with exit
2, one line and nothing written, or it is a valid render plan.  A few valid plans that are cheap
are rendered for real (Cycles, 32x24, 1 sample) and verified.  The example budgets are fixed
and derandomized, so CI time is bounded and a failure reproduces.
"""

from __future__ import annotations

import io
import json
import math
import re
import tempfile
import tomllib
from contextlib import redirect_stderr
from pathlib import Path

import pytest

hypothesis = pytest.importorskip("hypothesis", reason="the fuzz tests need hypothesis (pip install -e .[test])")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from synthgen.cli import build_parser, main, render_config  # noqa: E402
from synthgen.dataset.verify import verify_dataset  # noqa: E402
from synthgen.errors import UsageError  # noqa: E402
from synthgen.render.pipeline import plan_render  # noqa: E402

#: Examples per test: fixed, so the fuzzing costs the same in every CI run (about a minute in all).
FLAG_EXAMPLES = 100
PRESET_EXAMPLES = 80
#: Valid plans rendered for real: flag changes, and preset mutations (which may break a build).
FLAG_RENDERS, PRESET_RENDERS = 1, 2

SCENES = sorted((Path(__file__).resolve().parents[2] / "scenes").glob("*.toml"))
TINY = ["--people", "primitive", "--crowd", "3", "--resolution", "32x24", "--samples", "1", "--sequences", "1",
        "--frames", "1", "--quiet"]
FUZZ = settings(max_examples=FLAG_EXAMPLES, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])

NUMERIC_FLAGS = ["--crowd", "--sequences", "--frames", "--fps", "--samples", "--seed", "--roi-max-depth",
                 "--latitude", "--longitude", "--workers"]
TEXT_FLAGS = ["--hours", "--resolution", "--scene", "--weather", "--quality", "--device", "--camera", "--people",
              "--date", "--timezone", "--backend"]

numbers = st.one_of(st.integers(-10**20, 10**20), st.floats(allow_nan=True, allow_infinity=True),
                    st.sampled_from([0, 1, -1, 2**63, 2**64, 10**400, 5000, 5001, 100000, 100001, 1e-9, 1e308]))
words = st.one_of(st.text(max_size=12), st.sampled_from(
    ["day", "night", "6-9", "22-2", "25", "-1", "320x240", "0x0", "99999x2", "1x1", "mix", "plaza:2,street:-1",
     "plaza:nan", "fog", "draft", "final", "cpu", "cuda", "cctv", "2026-02-30", "UTC", "Mars/Olympus",
     "raster", "", " ", "nan", "inf"]))


def _value_text(value) -> str:
    return repr(value) if isinstance(value, float) else str(value)


@st.composite
def flag_changes(draw) -> list[str]:
    """One to three render flags with random values, on top of :data:`TINY`."""
    argv: list[str] = []
    for _ in range(draw(st.integers(1, 3))):
        if draw(st.booleans()):
            argv += [draw(st.sampled_from(NUMERIC_FLAGS)), _value_text(draw(numbers))]
        else:
            argv += [draw(st.sampled_from(TEXT_FLAGS)), draw(words)]
    return argv


def _plan(argv: list[str]) -> tuple[int, list[str]]:
    """(0, []) for a valid plan, else (exit code, the stderr lines) as the CLI would print them."""
    stderr = io.StringIO()
    try:
        with redirect_stderr(stderr):
            args = build_parser().parse_args(argv)
    except SystemExit as exc:   # argparse: a value of the wrong type
        return int(exc.code), stderr.getvalue().strip().splitlines()
    try:
        plan_render(render_config(args))
    except UsageError as exc:
        return exc.exit_code, [f"synthgen render: error: {exc}"]
    return 0, []


class _Renders:
    def __init__(self, left: int) -> None:
        self.left = left

    def render_if_cheap(self, argv: list[str], out: Path) -> None:
        """Render a valid plan for real when it is tiny (and renders are left): it must verify."""
        args = build_parser().parse_args(argv)
        tiny = (args.sequences * args.frames <= 2 and (args.crowd or 0) <= 10 and (args.samples or 1) <= 4
                and args.workers == 1 and args.backend == "cycles" and args.people == "primitive"
                and re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", args.resolution)
                and math.prod(int(v) for v in re.findall(r"\d+", args.resolution)) <= 64 * 48)
        if not tiny or self.left <= 0:
            return
        self.left -= 1
        assert main(argv) == 0
        assert verify_dataset(out, workers=1).ok


def _check(argv: list[str], out: Path, renders: _Renders) -> None:
    code, err = _plan(argv)
    if code:
        assert code == 2, (argv, err)
        assert len(err) == 1 and "error" in err[0], (argv, err)
        assert not out.exists(), argv   # nothing written
    else:
        renders.render_if_cheap(argv, out)


def test_fuzz_render_flags():
    renders = _Renders(FLAG_RENDERS)

    @FUZZ
    @given(flag_changes())
    def check(changes):
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / "out"
            _check(["render", "--out", str(out), *TINY, *changes], out, renders)

    check()


# --------------------------------------------------------------------------- presets

def _toml_key(key: str) -> str:
    return key if re.fullmatch(r"[A-Za-z0-9_-]+", key) else json.dumps(key)


def _toml_value(value) -> str:
    """A value as TOML (inline tables and arrays, so one line per top-level key)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf") if math.isinf(value) else repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {_toml_value(v)}" for k, v in value.items()) + "}"
    raise TypeError(type(value))


def to_toml(table: dict) -> str:
    return "".join(f"{_toml_key(k)} = {_toml_value(v)}\n" for k, v in table.items())


def _paths(node, prefix=()) -> list[tuple]:
    """Every key path in a TOML tree (dict keys and list indices)."""
    found = []
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for key, child in items:
        found.append(prefix + (key,))
        found += _paths(child, prefix + (key,))
    return found


def _at(node, path):
    for key in path:
        node = node[key]
    return node


preset_values = st.one_of(
    numbers.filter(lambda v: not isinstance(v, int) or abs(v) < 2**63), st.text(max_size=6), st.booleans(),
    st.lists(st.floats(-1e5, 1e5), max_size=4), st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=3),
    st.just([]), st.just({}), st.dictionaries(st.sampled_from(["x", "size", "kind", "weight"]), st.integers(-5, 5),
                                              max_size=2))


@st.composite
def preset_mutations(draw) -> tuple[Path, dict]:
    """A shipped preset with one to three random mutations: a value replaced or scaled, a key
    or item removed, an unknown key added."""
    source = draw(st.sampled_from(SCENES))
    table = tomllib.loads(source.read_text())
    for _ in range(draw(st.integers(1, 3))):
        paths = _paths(table)
        path = draw(st.sampled_from(paths))
        parent, key = _at(table, path[:-1]), path[-1]
        action = draw(st.sampled_from(["replace", "scale", "remove", "add"]))
        if action == "replace":
            parent[key] = draw(preset_values)
        elif action == "scale" and isinstance(parent[key], (int, float)) and not isinstance(parent[key], bool):
            factor = draw(st.sampled_from([-1.0, 0.0, 1e-9, 1e3, 1e30, float("inf"), float("nan")]))
            scaled = parent[key] * factor
            parent[key] = int(scaled) if isinstance(parent[key], int) and math.isfinite(scaled) \
                and abs(scaled) < 2**63 else scaled
        elif action == "remove":
            del parent[key]
        elif isinstance(parent, dict):
            parent[draw(st.sampled_from(["colour", "extra", "sizes"]))] = draw(preset_values)
    return source, table


def test_fuzz_presets():
    renders = _Renders(PRESET_RENDERS)

    @settings(FUZZ, max_examples=PRESET_EXAMPLES)
    @given(preset_mutations())
    def check(mutation):
        source, table = mutation
        with tempfile.TemporaryDirectory() as tmp:
            preset = Path(tmp) / source.name
            preset.write_text(to_toml(table))
            out = Path(tmp) / "out"
            _check(["render", "--out", str(out), "--scene", str(preset), *TINY], out, renders)

    check()


def test_every_shipped_preset_round_trips_through_the_fuzzers_toml():
    for source in SCENES:
        table = tomllib.loads(source.read_text())
        assert tomllib.loads(to_toml(table)) == table, source.name
