"""The package's layers: the engine and the physics never import landlab, and
``import landlab_sph`` is cheap (it compiles nothing)."""

import pkgutil
import subprocess
import sys

import pytest

import landlab_sph

LANDLAB_FREE = ("engine", "surface", "wcsph")


def _modules(subpackage):
    pkg = __import__(f"landlab_sph.{subpackage}", fromlist=["_"])
    return [f"landlab_sph.{subpackage}.{m.name}" for m in pkgutil.iter_modules(pkg.__path__)]


def _fresh(code):
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return out.stdout.split()


@pytest.mark.parametrize("subpackage", LANDLAB_FREE)
def test_physics_layers_never_import_landlab(subpackage):
    modules = _modules(subpackage)
    assert len(modules) >= 2
    code = "import sys\n" + "".join(f"import {m}\n" for m in modules) + "print('landlab' in sys.modules)"
    assert _fresh(code) == ["False"], f"{subpackage} imports landlab"


def test_import_compiles_nothing_and_skips_landlab():
    code = r"""
import sys
import landlab_sph
from landlab_sph.engine import kernels, neighbours, sums
from numba.core.registry import CPUDispatcher
from landlab_sph.engine._numba import SizeDispatch
builds = [(name, b) for mod in (kernels, neighbours, sums) for name, obj in vars(mod).items()
          for b in ((obj.serial, obj.parallel) if isinstance(obj, SizeDispatch) else (obj,))]
assert any(isinstance(b, CPUDispatcher) for _, b in builds)
compiled = [name for name, b in builds if isinstance(b, CPUDispatcher) and b.signatures]
print(len(compiled), "landlab" in sys.modules)
"""
    assert _fresh(code) == ["0", "False"]


def test_every_subpackage_is_installed():
    """Each subpackage on disk is listed in pyproject's packages (else a wheel lacks it)."""
    import pathlib
    import tomllib

    root = pathlib.Path(landlab_sph.__file__).parent
    listed = set(tomllib.loads((root.parent / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    on_disk = {"landlab_sph." + p.parent.name for p in root.glob("*/__init__.py")} | {"landlab_sph"}
    assert on_disk <= listed


def test_step_error_is_exported_without_importing_landlab():
    code = r"""
import sys
import landlab_sph
from landlab_sph.errors import SPHStepError
print(landlab_sph.SPHStepError is SPHStepError, issubclass(SPHStepError, RuntimeError), "landlab" in sys.modules)
"""
    assert _fresh(code) == ["True", "True", "False"]
