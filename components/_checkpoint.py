"""Checkpoints of both components: one netCDF file format, written and read with xarray.

A checkpoint holds what a component needs to continue a run bitwise as if it
had not stopped:

* attributes ``format_version`` (:data:`FORMAT_VERSION`, read and checked),
  ``component`` (the class name), ``parameters`` (the constructor's keyword
  arguments, JSON), the grid's ``grid_shape``, ``grid_spacing`` [m] and
  ``grid_origin`` [m] (checked against the grid on restore), ``next_id`` (the
  particle ids continue where they stopped), ``scalars`` (the component's
  clocks, counters and budgets, JSON, floats written exactly) and ``runoff``
  (the runoff source's sums, routing mode and random-generator state, JSON);
* variables ``particle__id`` and ``particle__<column>`` for every column of
  the particle store, ``node__status`` (checked), ``node__runoff_store`` [m^3],
  ``node__runoff_target`` and ``node__runoff_bed_routed`` [m], ``field__<name>`` for every output field of the
  component on the grid, and ``array__<name>`` for the component's other
  arrays (its bed as last read, hydrograph, ...).

Both components get ``save_state`` / ``from_state`` from :class:`Checkpointed`,
which call :func:`save` and :func:`load`; what each component writes beyond the
shared part is listed in this module (``_PARTS``).
"""

import json

import numpy as np
import xarray as xr

from landlab_sph.components._checks import check_particles as check_new_particles
from landlab_sph.components._checks import node_values
from landlab_sph.components._fields import grid_kept_on_failure
from landlab_sph.engine.nodes import classify_nodes
from landlab_sph.engine.particles import ParticleStore

__all__ = ["FORMAT_VERSION", "Checkpointed", "save", "load", "check_particles"]

FORMAT_VERSION = 2
"""Version of the checkpoint layout; a file of another version is refused
(2: the shared-depth budget entries, the particles' pair approach, the
morphology's short steps and bed rate)."""

_RUNOFF_NODE_ARRAYS = ("store", "target", "bed_routed")
"""The runoff source's arrays at nodes: water in the stores [m^3], where each
node's runoff is born, the bed the routing was made for [m]."""

_BED_FIELDS = ("topographic__elevation", "soil__depth")
"""Fields of the grid's bed: the grid's own on restore (a checkpoint never overwrites them)."""


def _plain(value):
    if isinstance(value, (np.generic, np.ndarray)):
        return value.tolist()
    raise TypeError(f"save_state: value {value!r} cannot be written")


def _dumps(value):
    return json.dumps(value, default=_plain)


class Checkpointed:
    """``save_state`` / ``from_state`` of a landlab_sph component (both models)."""

    def save_state(self, path):
        """Write the whole state to the netCDF file ``path``, for :meth:`from_state`.

        The file holds the particles with their stable ids, the runoff node
        stores and routing, budgets, counters and clock, the outlet
        hydrograph, the output grid fields, the model's other state (2D: the
        bed as last read, sediment, losses and refinement log; 3D: the sound
        speed, the bed the boundary particles were laid on, the pair tables'
        build positions) and the constructor parameters, with the grid's
        shape, spacing, origin and node status to check the grid on restore
        (layout: :mod:`landlab_sph.components._checkpoint`).
        """
        save(self, path)

    @classmethod
    def from_state(cls, grid, path):
        """A component restored from :meth:`save_state` on ``grid``; continuing
        it gives results bitwise identical to continuing the saved one.

        The grid's own fields (elevation, runoff, soil) are used as they are;
        the component's output fields are restored. A failed restore leaves
        the grid as it was.

        Parameters
        ----------
        grid : RasterModelGrid
            A grid of the saved shape, spacing, origin and node status.
        path : str or path-like
            A file written by :meth:`save_state`.

        Raises
        ------
        ValueError
            If the file is not a saved state of this component or of another
            format version, holds invalid particles, or the grid does not
            match the saved one (the mismatch is named).
        """
        return load(cls, grid, path)


# ----------------------------------------------------------------- writing
def save(component, path):
    """Write ``component``'s state to the netCDF file ``path``.

    Parameters
    ----------
    component : ShallowWaterSPH or WaterSedimentSPH3D
        The component to save.
    path : str or path-like
        The netCDF file to write.
    """
    name = type(component).__name__
    grid = component.grid
    st = component._store
    data = {"particle__id": ("particle", st.ids.copy())}
    for column in st.fields:
        a = np.array(st[column])
        data[f"particle__{column}"] = (("particle",) + tuple(f"{column}__axis{k}" for k in range(1, a.ndim)), a)
    runoff = component._runoff.get_state()
    data["node__status"] = ("node", np.asarray(grid.status_at_node).copy())
    for key in _RUNOFF_NODE_ARRAYS:
        data[f"node__runoff_{key}"] = ("node", runoff.pop(key))
    for field in _output_fields(component):
        if field in grid.at_node:
            data[f"field__{field}"] = ("node", np.array(grid.at_node[field]))
    scalars, arrays = _PARTS[name][0](component)
    for key, value in arrays.items():
        a = np.asarray(value)
        data[f"array__{key}"] = (tuple(f"{key}__axis{k}" for k in range(a.ndim)), a)
    attrs = {
        "format_version": FORMAT_VERSION,
        "component": name,
        "parameters": _dumps(component._parameters),
        "grid_shape": np.array(grid.shape, dtype=np.int64),
        "grid_spacing": np.array([float(grid.dx), float(grid.dy)]),
        "grid_origin": np.array([float(grid.x_of_node[0]), float(grid.y_of_node[0])]),
        "next_id": st.next_id,
        "scalars": _dumps(scalars),
        "runoff": _dumps(runoff),
        "array_keys": _dumps(sorted(arrays)),
    }
    xr.Dataset(data, attrs=attrs).to_netcdf(path)


# ----------------------------------------------------------------- reading
def load(cls, grid, path):
    """A ``cls`` component on ``grid`` restored from the checkpoint ``path``.

    The grid's own fields (elevation, runoff rate, soil) are used as they are;
    the component's output fields are restored. If the restore fails, the
    grid is left as it was: no new fields, old fields unchanged.

    Raises
    ------
    ValueError
        If the file is not a checkpoint of ``cls``, is of another
        ``format_version``, does not match the grid (shape, spacing, origin,
        node status), or holds invalid data (see :func:`check_particles`).
    """
    with xr.open_dataset(path) as ds:
        ds = ds.load()
    attrs = ds.attrs
    if attrs.get("component") != cls.__name__:
        raise ValueError(f"path: {path} is not a saved {cls.__name__} state")
    version = attrs.get("format_version")
    if version is None or int(version) != FORMAT_VERSION:
        found = "none" if version is None else int(version)
        raise ValueError(f"path: {path} has format_version {found}, expected {FORMAT_VERSION}")
    _check_grid(grid, ds)
    component = cls.__new__(cls)
    component._restoring = True  # the constructor seeds no water: the state brings its own
    with grid_kept_on_failure(grid):
        component.__init__(grid, **json.loads(attrs["parameters"]))
        del component._restoring
        store = _read_store(ds)
        node_values(f"path: {path}: node runoff stores", ds["node__runoff_store"].values, grid.number_of_nodes,
                    lo=component._runoff.source.least_store, units="m**3")
        scalars = json.loads(attrs["scalars"])
        arrays = {key: ds[f"array__{key}"].values for key in json.loads(attrs["array_keys"])}
        _PARTS[cls.__name__][1](component, store, scalars, arrays, path)
        runoff = json.loads(attrs["runoff"])
        runoff.update({key: ds[f"node__runoff_{key}"].values for key in _RUNOFF_NODE_ARRAYS})
        component._runoff.set_state(runoff)
        for field in _output_fields(component):
            key = f"field__{field}"
            if key in ds:
                if field in grid.at_node:
                    grid.at_node[field][:] = ds[key].values
                else:
                    grid.add_field(field, ds[key].values.copy(), at="node")
    return component


def _output_fields(component):
    return [name for name, meta in component._info.items() if "out" in meta["intent"] and name not in _BED_FIELDS]


def _check_grid(grid, ds):
    attrs = ds.attrs
    checks = (
        ("shape", tuple(grid.shape), tuple(int(v) for v in np.atleast_1d(attrs["grid_shape"]))),
        ("spacing", (float(grid.dx), float(grid.dy)), tuple(float(v) for v in attrs["grid_spacing"])),
        ("origin", (float(grid.x_of_node[0]), float(grid.y_of_node[0])),
         tuple(float(v) for v in attrs["grid_origin"])),
    )
    for what, have, saved in checks:
        if have != saved:
            raise ValueError(f"grid: {what} {have} does not match the saved state's {saved}")
    if not np.array_equal(grid.status_at_node, ds["node__status"].values):
        raise ValueError("grid: status_at_node does not match the saved state's")


def _read_store(ds):
    columns = {name[len("particle__"):]: ds[name].values for name in ds.data_vars if name.startswith("particle__")}
    ids = columns.pop("id")
    store = ParticleStore({name: (a.dtype, a.shape[1:]) for name, a in columns.items()})
    if ids.size:
        store.add(**columns)
        store.ids[:] = ids
    store._next_id = int(ds.attrs["next_id"])
    return store


def check_particles(path, grid, store, x, y, volume):
    """Refuse restored particles that the model could not have produced.

    Every float column of the store must be finite and ids must be unique and
    below ``next_id``; positions and volumes are checked as ``add_particles``
    checks new particles (:func:`landlab_sph.components._checks.check_particles`):
    every particle over an open cell (not a wall or an outlet) of ``grid``,
    with a water volume [m^3] that is finite and > 0.

    Raises
    ------
    ValueError
        Naming the file, the column and the first bad particle.
    """
    for name in store.fields:
        a = store[name]
        if np.issubdtype(a.dtype, np.floating) and not np.all(np.isfinite(a)):
            k = int(np.flatnonzero(~np.all(np.isfinite(a.reshape(len(store), -1)), axis=1))[0])
            raise ValueError(f"path: {path}: particle column {name!r} is not finite (particle {k})")
    ids = store.ids
    if ids.size and (np.unique(ids).size != ids.size or ids.min() < 0 or ids.max() >= store.next_id):
        raise ValueError(f"path: {path}: particle ids are not unique and in [0, next_id)")
    kind = classify_nodes(grid.status_at_node, grid.shape)
    geometry = (float(grid.x_of_node[0]), float(grid.y_of_node[0]), float(grid.dx), float(grid.dy))
    try:
        check_new_particles(kind, geometry, x=x, y=y, volume=volume)
    except ValueError as err:
        raise ValueError(f"path: {path}: {err}") from None


# ----------------------------------------------------------- ShallowWaterSPH
def _shallow_water_parts(sph):
    scalars = {"time": sph._time, "added": sph._added, "removed": sph._removed,
               "forces_valid": sph._forces.valid, "losses": sph._losses.get_state(),
               "shared_depth": {k: v for k, v in sph._shared.get_state().items() if k != "written"},
               "refinement_log": sph._refinement_log}
    series = sph._record.series
    arrays = {"bed_read": sph._z_read.copy(), "hydrograph_time": np.array(series[0], dtype=float),
              "hydrograph_discharge": np.array(series[1], dtype=float),
              "hydrograph_removal": np.array(series[2], dtype=float),
              "gauge_discharge": np.array(series[3], dtype=float),
              "depth_written": sph._shared.written}
    arrays.update({f"sediment__{key}": np.asarray(value) for key, value in sph._sediment.get_state().items()})
    return scalars, arrays


def _restore_shallow_water(sph, store, scalars, arrays, path):
    missing = sorted(set(sph._store.fields) - set(store.fields))
    if missing:
        raise ValueError(f"path: the saved state has no particle column(s) {missing}")
    check_particles(path, sph.grid, store, store["x"], store["y"], store["volume"])
    sph._store = store
    sph._time, sph._added, sph._removed = (float(scalars[k]) for k in ("time", "added", "removed"))
    sph._losses.set_state(scalars["losses"])
    sph._shared.set_state({**scalars["shared_depth"], "written": arrays["depth_written"]})
    sph._refinement_log = {k: int(v) for k, v in scalars["refinement_log"].items()}
    sph._z_read = np.array(arrays["bed_read"], dtype=float)  # a changed bed is re-read at the next step
    sph._record.series = tuple(arrays[key].tolist() for key in ("hydrograph_time", "hydrograph_discharge",
                                                                 "hydrograph_removal", "gauge_discharge"))
    # the store holds the forces of its positions; the next sub-step recomputes the rest
    sph._forces.valid = bool(scalars["forces_valid"])
    sph._forces.sorted = None
    sph._forces.lists = None
    sph._sediment.set_state({key[len("sediment__"):]: value for key, value in arrays.items()
                             if key.startswith("sediment__")})


# --------------------------------------------------------- WaterSedimentSPH3D
def _water_sediment_3d_parts(sph):
    scalars = {"time": sph._time, "sound_speed": sph._c0, "water": sph._water, "sediment": sph._bed_exchange.budget,
               "guard_count": sph.guard_count, "escaped_count": sph.escaped_count,
               "table_builds": sph.table_builds, "rates_valid": sph._rates_valid, "z_top": sph._bed.top,
               "tables": sph._pairs.tables is not None}
    arrays = {"bed_layout": sph._bed.z.copy(), "hydrograph_time": np.array(sph._hydrograph[0], dtype=float),
              "hydrograph_discharge": np.array(sph._hydrograph[1], dtype=float)}
    if sph._pairs.tables is not None:
        arrays["table_positions"] = sph._pairs.positions.copy()
    return scalars, arrays


def _restore_water_sediment_3d(sph, store, scalars, arrays, path):
    if set(store.fields) != set(sph._store.fields):
        raise ValueError(f"path: the saved particle columns {sorted(store.fields)} are not "
                         f"{sorted(sph._store.fields)}")
    pos = store["pos"]
    check_particles(path, sph.grid, store, pos[:, 0], pos[:, 1], sph._mass / store["rho"])
    sph._store = store
    sph._time = float(scalars["time"])
    sph._hydrograph = (arrays["hydrograph_time"].tolist(), arrays["hydrograph_discharge"].tolist())
    sph._set_sound_speed(scalars["sound_speed"])
    sph._water = {key: float(v) for key, v in scalars["water"].items()}
    sph._bed_exchange.budget = {key: float(v) for key, v in scalars["sediment"].items()}
    # the boundary particles of the bed and the height they were laid to
    sph._lay_bed(np.array(arrays["bed_layout"], dtype=float), float(scalars["z_top"]))
    if scalars["tables"]:
        sph._pairs.restore(np.array(arrays["table_positions"], dtype=float), sph._store["pos"],
                           sph._bed.positions, sph._bed.cells)
    sph.guard_count, sph.escaped_count = int(scalars["guard_count"]), int(scalars["escaped_count"])
    sph._pairs.builds = int(scalars["table_builds"])
    sph._rates_valid = bool(scalars["rates_valid"])


_PARTS = {
    "ShallowWaterSPH": (_shallow_water_parts, _restore_shallow_water),
    "WaterSedimentSPH3D": (_water_sediment_3d_parts, _restore_water_sediment_3d),
}
