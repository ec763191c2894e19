"""Grid fields the landlab_sph components read and write, described once.

This is the catalogue of field names, units and doc strings of the package:
each component's ``_info`` is built by :func:`info` from it and the
component's own intent/optional flags, and the job layer's writers and scene
checks read units and the recordable fields from here (:func:`units`,
:data:`WATER_OUTPUTS`), so that units and docs (Landlab's own, for the fields
Landlab defines) are the same everywhere. It imports neither landlab nor the
components.
"""

import contextlib

import numpy as np
import xarray as xr

from landlab_sph.errors import SPHStepError

__all__ = ["FIELDS", "WATER_OUTPUTS", "info", "units", "doc", "write_water", "grid_kept_on_failure",
           "step_kept_on_failure", "particle_dataset"]

FIELDS = {
    "topographic__elevation": ("m", "Land surface topographic elevation"),
    "soil__depth": ("m", "Depth of soil or weathered bedrock"),
    "water__unit_flux_in": ("m/s", "External volume water per area per time input to each node (e.g., rainfall rate)"),
    "surface_water__depth": ("m", "Depth of water on the surface"),
    "surface_water__velocity": ("m/s", "Speed of water flow above the surface"),
    "surface_water__discharge": ("m**3/s", "Volumetric discharge of surface water"),
    "sediment__erosion_flux": ("m/s", "Sediment erosion flux from bed to water column (depth eroded per unit time)"),
    "sediment__deposition_flux": (
        "m/s",
        "Sediment deposition flux from water column to bed (depth deposited per unit time)",
    ),
    "sediment__outflux": ("m**3/s", "Sediment flux (volume per unit time of sediment leaving each node)"),
}
"""Field name -> (units, doc) of every node field the components use."""

WATER_OUTPUTS = ("surface_water__depth", "surface_water__velocity", "surface_water__discharge")
"""The node fields of the water that both components write after every step."""


def write_water(grid, depth, speed, width):
    """Write the :data:`WATER_OUTPUTS` at the nodes of ``grid``: ``depth`` [m], ``speed`` [m/s] and the
    discharge depth x speed x ``width`` [m^3/s] (``width`` [m], the cell width across the flow)."""
    at = grid.at_node
    at["surface_water__depth"][:] = depth
    at["surface_water__velocity"][:] = speed
    at["surface_water__discharge"][:] = depth * speed * width


def units(name):
    """Units of the catalogued field ``name`` ("" for a field not catalogued).

    >>> units("surface_water__discharge")
    'm**3/s'
    """
    return FIELDS[name][0] if name in FIELDS else ""


def doc(name):
    """Doc string of the catalogued field ``name``."""
    return FIELDS[name][1]


def info(**fields):
    """A Landlab ``_info`` dict: ``name=(intent, optional)`` for each field used.

    >>> info(topographic__elevation=("in", False))["topographic__elevation"]["units"]
    'm'
    """
    out = {}
    for name, (intent, optional) in fields.items():
        unit, text = FIELDS[name]
        out[name] = {"dtype": float, "intent": intent, "optional": optional, "units": unit, "mapping": "node",
                     "doc": text}
    return out


@contextlib.contextmanager
def grid_kept_on_failure(grid):
    """Within the block, if it raises, the grid's fields are put back as they
    were: a field added is removed, a field that existed gets its values back.
    A failed constructor or checkpoint restore leaves the grid untouched."""
    before = {(at, name): np.array(grid[at][name]) for at in grid.groups for name in grid[at].keys()}
    try:
        yield
    except BaseException:
        for at in grid.groups:
            for name in list(grid[at].keys()):
                if (at, name) in before:
                    grid[at][name][...] = before[at, name]
                else:
                    grid.delete_field(at, name)
        raise


@contextlib.contextmanager
def step_kept_on_failure(component, restore):
    """Within the block (one ``run_one_step`` of ``component``), if it raises:
    ``restore()`` puts the component's own state back and the grid's fields of
    its ``_info`` get their values of the block's start back; then an error
    becomes a :class:`landlab_sph.SPHStepError` naming the component, with the
    error as its ``__cause__`` (an ``SPHStepError`` passes as it is, and so do
    ``KeyboardInterrupt`` and ``SystemExit``)."""
    grid = component.grid
    fields = {name: grid.at_node[name].copy() for name in component._info if name in grid.at_node}
    try:
        yield
    except BaseException as err:
        restore()
        for name, values in fields.items():
            grid.at_node[name][:] = values
        if isinstance(err, SPHStepError) or not isinstance(err, Exception):
            raise
        raise SPHStepError(f"{component._name}: step failed ({type(err).__name__}: {err}); state restored") from err


def particle_dataset(variables, ids, attrs=None):
    """The particles as an :class:`xarray.Dataset` over dimension ``particle``, as both
    components' ``particles`` show them.

    Parameters
    ----------
    variables : dict
        Name -> ``(values, units)`` or ``(values, units, long_name)`` of each variable (copied).
    ids : array of int
        The stable particle ids, the coordinate ``id`` (copied).
    attrs : dict, optional
        The Dataset's attributes.
    """

    def var(values, units, long_name=None):
        meta = {"units": units} if long_name is None else {"units": units, "long_name": long_name}
        return ("particle", np.array(values), meta)

    return xr.Dataset({name: var(*v) for name, v in variables.items()},
                      coords={"id": ("particle", np.array(ids), {"long_name": "stable particle id"})}, attrs=attrs)
