"""landlab_sph: Smoothed Particle Hydrodynamics of water and sediment for Landlab.

The package has two layers:

* ``landlab_sph`` itself is the engine: smoothing kernels, neighbour search,
  particle storage and the physics terms, written as numba-compiled functions on
  arrays. It never imports landlab.
* ``landlab_sph.components`` holds the Landlab ``Component`` wrappers
  (``ShallowWaterSPH``, ``WaterSedimentSPH3D``); it is imported lazily, so
  ``import landlab_sph`` neither imports landlab nor compiles anything.

:class:`landlab_sph.SPHStepError` (from :mod:`landlab_sph.errors`) is the one
exception of a failed step of either component; the state is then restored.

Threads: numba's OpenMP layer (GNU libgomp) spin-waits between parallel
loops by default, and on a machine whose cores are busy (other processes,
other OpenMP code) every step then runs several times slower (README).
``OMP_WAIT_POLICY=PASSIVE`` removes that at no
cost on a quiet machine. It is set here when unset, which takes effect if
``landlab_sph`` is imported before anything that loads libgomp (landlab
does); in scripts, import landlab_sph first or export the variable.
"""

import os

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

from landlab_sph.errors import SPHStepError  # noqa: E402  (imports nothing)

__version__ = "0.1.0"

_COMPONENTS = ("ShallowWaterSPH", "WaterSedimentSPH3D")


def __getattr__(name):
    if name in _COMPONENTS:
        from landlab_sph import components

        return getattr(components, name)
    if name == "rainfall_to_runoff":  # imports landlab: on first use
        from landlab_sph.job.forcing import rainfall_to_runoff

        return rainfall_to_runoff
    raise AttributeError(f"module 'landlab_sph' has no attribute {name!r}")


__all__ = [*_COMPONENTS, "SPHStepError", "rainfall_to_runoff"]
