"""A wheel of the repository ships everything: every module, every preset, and it renders.

The wheel is built from a copy of the source tree (so ``build/`` and the egg-info of
the checkout stay untouched), installed with ``pip --target`` into ``tmp_path`` and
run in subprocesses that cannot see the checkout: ``-S`` keeps the editable finder
of this environment's site-packages out (it would serve any module the wheel lacks
from the repository), ``-P`` keeps the working directory out, and ``PYTHONPATH`` lists
the wheel's target first, then this environment's site-packages for numpy, bpy, etc.
No network: ``--no-build-isolation --no-index`` builds with the installed setuptools.
"""

from __future__ import annotations

import json
import os
import shutil
import site
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from synthgen.testing import gl_unavailable

REPO = Path(__file__).resolve().parents[2]
PRESETS = sorted(p.stem for p in (REPO / "scenes").glob("*.toml"))
#: Folders of the source tree that the wheel does not need.
SKIP = shutil.ignore_patterns(".git", ".venv", "build", "dist", "*.egg-info", "__pycache__",
                              ".pytest_cache", "out", "runs", "docs", "benchmarks", "tests")




def _pip(*args: str, cwd: Path) -> None:
    cmd = [sys.executable, "-m", "pip", "--disable-pip-version-check", "--no-input", *args]
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=180)
    assert proc.returncode == 0, f"{' '.join(cmd)} failed:\n{proc.stdout}\n{proc.stderr}"


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """The wheel built from a copy of the repository."""
    pytest.importorskip("setuptools", reason="building the wheel offline needs setuptools in this environment")
    tmp = tmp_path_factory.mktemp("wheel")
    src = tmp / "src"
    shutil.copytree(REPO, src, ignore=SKIP)
    _pip("wheel", str(src), "--no-deps", "--no-build-isolation", "--no-index", "-q", "-w", str(tmp / "dist"), cwd=tmp)
    (built,) = (tmp / "dist").glob("synthgen-*.whl")
    return built


@pytest.fixture(scope="module")
def target(wheel, tmp_path_factory) -> Path:
    """The wheel installed with ``pip install --no-deps --target``."""
    tmp = tmp_path_factory.mktemp("installed")
    _pip("install", "--no-deps", "--no-index", "-q", "--target", str(tmp / "site"), str(wheel), cwd=tmp)
    return tmp / "site"


def _run(target: Path, cwd: Path, *args: str) -> subprocess.CompletedProcess:
    """``python -S -P ARGS`` seeing the installed wheel and this environment's third-party packages."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(target), *site.getsitepackages()])
    env.pop("PYTHONHOME", None)
    return subprocess.run([sys.executable, "-S", "-P", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=120)


def test_the_editable_install_finds_the_presets_of_scenes():
    from synthgen.errors import UsageError
    from synthgen.scene.catalog import available_presets, preset_path

    assert PRESETS and available_presets() == PRESETS
    assert preset_path(PRESETS[0]).resolve() == (REPO / "scenes" / f"{PRESETS[0]}.toml").resolve()
    assert preset_path(str(REPO / "scenes" / f"{PRESETS[0]}.toml")) == REPO / "scenes" / f"{PRESETS[0]}.toml"
    with pytest.raises(UsageError, match=r"^--scene 'nope': unknown preset \(known: " + ", ".join(PRESETS) + r"\)$"):
        preset_path("nope")


def test_the_wheel_holds_every_module_and_preset(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    for name in PRESETS:
        assert f"synthgen/scenes/{name}.toml" in names, f"preset {name} is not in {wheel.name}"
    for config in (REPO / "training" / "configs").glob("*.toml"):
        assert f"training/configs/{config.name}" in names, f"training config {config.name} is not in {wheel.name}"
    missing = sorted(str(p.relative_to(REPO)) for top in ("synthgen", "training") for p in (REPO / top).rglob("*.py")
                     if "__pycache__" not in p.parts and str(p.relative_to(REPO)) not in names)
    assert not missing, (f"{wheel.name} lacks {missing}: add the new subpackage to "
                         f"[tool.setuptools] packages in pyproject.toml")


def test_the_installed_wheel_finds_its_presets_without_the_repository(target, tmp_path):
    probe = (
        "import json, sys, synthgen, synthgen.scene.catalog as c, synthgen.scene.presets as p\n"
        "print(json.dumps({'path': sys.path, 'modules': [m.__file__ for n, m in list(sys.modules.items())\n"
        "    if n.split('.')[0] in ('synthgen', 'training') and getattr(m, '__file__', None)],\n"
        "    'catalog': c.available_presets(), 'presets': p.available_presets(),\n"
        "    'files': [str(c.preset_path(n)) for n in c.available_presets()]}))\n"
    )
    proc = _run(target, tmp_path, "-c", probe)
    assert proc.returncode == 0, proc.stderr
    seen = json.loads(proc.stdout)
    assert not [p for p in seen["path"] if p and Path(p).resolve().is_relative_to(REPO.resolve())
                and not Path(p).resolve().is_relative_to(REPO.resolve() / ".venv")], seen["path"]
    assert all(Path(f).resolve().is_relative_to(target.resolve()) for f in seen["modules"]), seen["modules"]
    assert seen["catalog"] == PRESETS
    assert all(Path(f).resolve().is_relative_to(target.resolve()) for f in seen["files"]), seen["files"]
    assert seen["presets"] == PRESETS, ("synthgen.scene.presets does not find the presets shipped in the wheel "
                                        "(it should use synthgen.scene.catalog)")


@pytest.mark.parametrize("scene", PRESETS)
def test_every_preset_renders_from_the_installed_wheel(target, tmp_path, scene):
    reason = gl_unavailable()
    if reason:
        pytest.skip(reason)
    out = tmp_path / scene
    render = _run(target, tmp_path, "-m", "synthgen", "render", "--scene", scene, "--crowd", "3",
                  "--resolution", "48x36", "--samples", "1", "--sequences", "1", "--out", str(out),
                  "--quiet", "--backend", "raster")
    assert render.returncode == 0, f"render --scene {scene} from the wheel failed:\n{render.stdout}\n{render.stderr}"
    verify = _run(target, tmp_path, "-m", "synthgen", "verify", str(out))
    assert verify.returncode == 0, f"verify failed:\n{verify.stdout}\n{verify.stderr}"
    assert "0 problems" in verify.stdout, verify.stdout
