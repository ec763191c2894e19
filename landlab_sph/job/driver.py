"""The flood run: a scene assembled from Landlab components and stepped in time.

User layer. :class:`FloodRun` builds, from a checked :class:`~landlab_sph.job.scene.Scene`,
the grid (DEM, walls, outlets), the storms, optional infiltration and hillslope
creep, the initial water (``initial_water`` -> ``surface_water__depth``), and the
scene's model: :class:`~landlab_sph.components.ShallowWaterSPH` (``model:
shallow_water``) or :class:`~landlab_sph.components.WaterSedimentSPH3D` (``model:
water_sediment_3d``), which makes the runoff births itself from its node stores
(in channel mode when the scene gives ``runoff.channel_area_threshold_m2``).
Everything is checked while building: a bad DEM, outlet or component keyword is
a :class:`~landlab_sph.job.scene.SceneError` naming the key or path, raised
before any file is written. Then it steps them:

for each storm: every coupling step ``dt`` (``run.coupling_step_s``)

1. rain -> (Green-Ampt) -> runoff rate, written to ``water__unit_flux_in``;
2. the model's ``run_one_step(dt)`` (runoff into the node stores, births, flow);
3. the hydrograph takes the step's mean outlet discharge (the model's
   ``outlet_hydrograph``); the callbacks run;

then, in a Poisson storm sequence, the flow runs on for at most
``run.flow_after_storm_s`` and the hillslopes creep for the whole interstorm
(the clock jumps over it; any water left stays where it is). The component
notices the changed bed at its next step and re-routes the stored runoff.

A run that stops early (a failed step, Ctrl-C, or :attr:`FloodRun.stop_requested`
set, which stops it after the current coupling step) still calls every
callback's ``finish``, so what was recorded so far is written.
"""

import time as _time

import numpy as np
from landlab import NodeStatus

from landlab_sph.job.dem import read_dem, read_node_raster, set_outlets
from landlab_sph.job.forcing import GreenAmptRunoff, Hillslope, storm_sequence
from landlab_sph.job.scene import MODELS, SceneError, component_class, component_keywords, one_line

__all__ = ["FloodRun", "flood_budget", "initial_depth"]

# the component keyword each runoff-section key sets, and the key a component error names
_RUNOFF_KEYS = {
    "channel_area_threshold": "runoff.channel_area_threshold_m2",
    "runoff_particle_volume": "runoff.particle_depth_m",
    "seed": "runoff.seed",
}


def _water_budget(sph):
    """The model's ``water_budget`` (both components: ``added``, ``removed``,
    ``stored``, ``runoff`` and ``given_by_grid`` inside ``added``, ``in_particles``, ``in_node_stores``)."""
    return dict(sph.water_budget)


def flood_budget(sph):
    """The whole water budget of a flood run [m^3].

    Parameters
    ----------
    sph : ShallowWaterSPH or WaterSedimentSPH3D
        The flow, with its runoff node stores.

    Returns
    -------
    dict
        ``initial`` (water seeded or added as particles), ``runoff`` (added to
        the node stores), ``in_node_stores``, ``in_particles``,
        ``left_at_outlets`` (particles removed at outlets plus raster runoff that
        reached an outlet), ``residual`` = initial + runoff - stores - particles
        - outlets (the model's added - removed - stored), and
        ``relative_residual`` (residual / (initial + runoff)).
    """
    w = _water_budget(sph)
    residual = w["added"] - w["removed"] - w["stored"]
    return {
        "initial": w["added"] - w["runoff"] - w["given_by_grid"],
        "runoff": w["runoff"],
        "in_node_stores": w["in_node_stores"],
        "in_particles": w["in_particles"],
        "left_at_outlets": w["removed"],
        "residual": residual,
        "relative_residual": residual / max(w["added"], np.finfo(float).tiny),
    }


def initial_depth(grid, initial_water):
    """The initial ``surface_water__depth`` [m] of a scene's ``initial_water`` section.

    ``depth_m`` gives that depth, ``level_m`` the depth ``max(level - z, 0)``
    under a flat water surface, at the open nodes whose offsets from the grid's
    lower-left node lie in ``x_offset_m`` and ``y_offset_m`` (closed interval;
    default: everywhere); 0 elsewhere.
    """
    x = grid.x_of_node - grid.x_of_node[0]
    y = grid.y_of_node - grid.y_of_node[0]
    inside = grid.status_at_node != NodeStatus.CLOSED
    for offsets, coord in ((initial_water["x_offset_m"], x), (initial_water["y_offset_m"], y)):
        if offsets is not None:
            inside &= (coord >= offsets[0]) & (coord <= offsets[1])
    if initial_water["depth_m"] is not None:
        depth = np.full(grid.number_of_nodes, initial_water["depth_m"])
    else:
        depth = np.maximum(initial_water["level_m"] - grid.at_node["topographic__elevation"], 0.0)
    depth = np.where(inside, depth, 0.0)
    if not np.any(depth > 0.0):
        raise SceneError("initial_water: no open node of the region is under water (check level_m and the offsets)")
    return depth


def _scene_error(err, sph_keys):
    """A component's error in a scene's words: ``cfl: ...`` -> ``sph.cfl: ...``."""
    text = one_line(err)
    name = text.split(":", 1)[0].strip()
    if name in _RUNOFF_KEYS:
        return SceneError(f"{_RUNOFF_KEYS[name]} ({name}){text[len(name):]}")
    if name in sph_keys:
        return SceneError(f"sph.{text}")
    if name == "surface_water__depth":  # the field the scene's initial_water filled
        return SceneError(f"initial_water: {text}")
    return SceneError(f"sph: {text}")


class FloodRun:
    """A scene's flood, ready to run.

    Parameters
    ----------
    scene : Scene
        From :func:`landlab_sph.job.scene.load_scene`.
    callbacks : sequence, optional
        Objects with ``on_step(run)`` (called at the start and after every
        coupling step) and ``finish(run)`` (called once at the end, also when
        the run stops early); see :mod:`landlab_sph.job.output`.

    Raises
    ------
    SceneError
        A DEM that cannot be read or is all NODATA, outlets off the grid, a
        component keyword out of its range, ... (naming the key or the path).

    Attributes
    ----------
    grid : RasterModelGrid
    sph : ShallowWaterSPH or WaterSedimentSPH3D
        The scene's model.
    model : str
        The scene's ``model`` (``shallow_water`` or ``water_sediment_3d``).
    source : RunoffSource or None
        ``sph.runoff``, the node stores of the births (None for a model without one).
    time : float
        Simulated time [s] (storm clock; interstorms are jumped over).
    hydrograph : dict of lists
        ``time`` [s] (end of each coupling step), ``discharge`` [m^3/s]
        (mean outlet discharge over the step), ``runoff`` [m^3/s] (runoff
        entering), ``particles`` (count).
    completed : bool
        True once :meth:`run` has stepped every storm.
    stop_requested : bool
        Set it (e.g. from a signal handler) to stop :meth:`run` after the
        current coupling step, with a ``KeyboardInterrupt``.
    """

    def __init__(self, scene, *, callbacks=()):
        self.scene = scene
        self.model = scene["model"]
        dem = scene["dem"]
        path = scene.resolve(dem["path"])
        try:
            self.grid, missing = read_dem(path, format=dem["format"], variable=dem["variable"], nodata=dem["nodata"])
        except Exception as err:  # any reader's failure: a file that is not such a DEM
            text = one_line(err)
            if isinstance(err, ValueError) and text.startswith("dem."):  # read_dem's own checks name their key
                raise SceneError(text) from None
            raise SceneError(f"dem.path: cannot read {str(path)!r} as a DEM (format {dem['format']}): {text}") from None
        try:
            self.outlets = set_outlets(self.grid, scene["outlet"], missing)
        except ValueError as err:
            raise SceneError(one_line(err)) from None
        grid = self.grid
        self.storms = storm_sequence(scene["storm"], scene["run"]["duration_s"])
        inf = scene["infiltration"]
        try:
            self.infiltration = None if inf is None else GreenAmptRunoff(grid, **inf)
        except (ValueError, KeyError, TypeError) as err:
            raise SceneError(f"infiltration: {one_line(err)}") from None
        hs = scene["hillslope"]
        self.hillslope = None if hs is None else Hillslope(grid, **hs)
        if scene["initial_water"] is not None:
            grid.add_field("surface_water__depth", initial_depth(grid, scene["initial_water"]), at="node",
                           units="m", clobber=True)
        self._rate = grid.add_zeros("water__unit_flux_in", at="node", clobber=True)
        self.sph = self._build_model()
        from landlab_sph.job.output import DERIVED_FIELDS

        missing = [n for n in scene["output"]["fields"] if n not in grid.at_node and n not in DERIVED_FIELDS]
        if missing:
            hint = " (made only when sediment is on: give sph.erosion_coefficient > 0)" if missing[0].startswith(
                "sediment__") else " (an optional field)"
            raise SceneError(f"output.fields: {self.model} did not create {missing[0]}{hint}")
        self.source = getattr(self.sph, "runoff", None)
        self.callbacks = list(callbacks)
        self.time = 0.0
        self.rain = 0.0
        self.births = 0 if self.source is not None else None
        self.max_particles = self.sph.number_of_particles
        self._rows = [(0.0, 0.0, 0.0, self.max_particles)]
        self.wall_time = 0.0
        self.completed = False
        self.stop_requested = False
        self._open_area = float(np.count_nonzero(grid.status_at_node != NodeStatus.CLOSED)) * grid.dx * grid.dy

    def _build_model(self):
        """The scene's component on the grid, with the runoff section's keywords."""
        keywords = component_keywords(self.model)
        runoff = self.scene["runoff"]
        sph = dict(self.scene["sph"])
        kwargs = {}
        if "channel_area_threshold" in keywords:
            kwargs["channel_area_threshold"] = runoff["channel_area_threshold_m2"]
        if runoff["particle_depth_m"] is not None:  # the scene checked that the model has runoff_particle_volume
            grid = self.grid
            spacing = sph.get("particle_spacing") or (0.5 if self.model == "shallow_water" else 0.25) * grid.dx
            kwargs["runoff_particle_volume"] = runoff["particle_depth_m"] * spacing**2
        kwargs["seed"] = runoff["seed"]
        for name, value in sph.items():  # rasters of values at nodes (scene.NODE_KEYWORDS)
            if isinstance(value, dict):
                key = f"sph.{name}"
                try:
                    sph[name] = read_node_raster(self.scene.resolve(value["path"], f"{key}.path"), self.grid, key,
                                                 format=value["format"], variable=value["variable"])
                except ValueError as err:
                    raise SceneError(one_line(err)) from None
        try:
            return component_class(self.model)(self.grid, **kwargs, **sph)
        except (ValueError, TypeError) as err:
            raise _scene_error(err, sph) from None

    # ----------------------------------------------------------- schedule
    @property
    def component_name(self):
        """Class name of the scene's model (e.g. ``ShallowWaterSPH``)."""
        return MODELS[self.model]

    @property
    def sediment_on(self):
        """True when the scene's model erodes: ``sph.erosion_coefficient`` > 0."""
        return float(self.scene["sph"].get("erosion_coefficient") or 0.0) > 0.0

    @property
    def hydrograph(self):
        """The hydrograph so far, as lists (see the class docstring)."""
        columns = list(zip(*self._rows))
        return dict(zip(("time", "discharge", "runoff", "particles"), (list(c) for c in columns)))

    @property
    def flow_time(self):
        """Simulated seconds of flow that :meth:`run` will step (for progress bars)."""
        after = self.scene["run"]["flow_after_storm_s"]
        poisson = self.scene["storm"]["kind"] == "poisson"
        return sum(s.duration + (min(after, s.interstorm) if poisson else s.interstorm) for s in self.storms)

    @property
    def budget(self):
        """:func:`flood_budget` of this run, plus ``rain`` and ``infiltrated`` [m^3]."""
        b = flood_budget(self.sph)
        b["rain"] = self.rain
        b["infiltrated"] = 0.0 if self.infiltration is None else self.infiltration.infiltrated
        return b

    def run(self, progress=None):
        """Run every storm; ``progress(seconds)`` is told each step's length.

        Whatever stops it (a failed step, ``KeyboardInterrupt``, or
        :attr:`stop_requested`, which raises ``KeyboardInterrupt`` after the
        current coupling step), the callbacks' ``finish`` runs first, then the
        exception goes on.
        """
        start = _time.perf_counter()
        poisson = self.scene["storm"]["kind"] == "poisson"
        after = self.scene["run"]["flow_after_storm_s"]
        try:
            for cb in self.callbacks:
                cb.on_step(self)
            for storm in self.storms:
                self.flow(storm.duration, storm.rate, progress)
                flow_on = min(after, storm.interstorm) if poisson else storm.interstorm
                self.flow(flow_on, 0.0, progress)
                if poisson:
                    self.between_storms(storm.interstorm - flow_on)
            self.completed = True
        finally:
            self.wall_time += _time.perf_counter() - start
            for cb in self.callbacks:
                cb.finish(self)
        return self.budget

    def flow(self, duration, rain_rate, progress=None):
        """Step the flow for ``duration`` [s] under rain of ``rain_rate`` [m/s]."""
        dt_max = self.scene["run"]["coupling_step_s"]
        n = int(np.ceil(duration / dt_max - 1e-9)) if duration > 0.0 else 0
        for k in range(n):
            dt = min(dt_max, duration - k * dt_max)
            self.step(dt, rain_rate)
            if progress is not None:
                progress(dt)
            if self.stop_requested:
                raise KeyboardInterrupt

    def step(self, dt, rain_rate):
        """One coupling step of ``dt`` [s] under rain of ``rain_rate`` [m/s]."""
        if self.infiltration is not None:
            runoff = self.infiltration.runoff_rate(rain_rate, dt)
        else:
            runoff = np.where(self.grid.status_at_node == NodeStatus.CLOSED, 0.0, rain_rate)
        self._rate[:] = runoff
        before = _water_budget(self.sph)["runoff"]
        born_before = None if self.source is None else self.source.born
        self.sph.run_one_step(dt)
        # the step is done: record it (one append, so an interrupt leaves the rows whole)
        self.rain += rain_rate * dt * self._open_area
        if self.source is not None:
            self.births += round((self.source.born - born_before) / self.source.particle_volume)
        self.time += dt
        n = self.sph.number_of_particles
        discharge = float(self.sph.outlet_hydrograph["discharge"][-1])
        self._rows.append((self.time, discharge, (_water_budget(self.sph)["runoff"] - before) / dt, n))
        self.max_particles = max(self.max_particles, n)
        for cb in self.callbacks:
            cb.on_step(self)

    def between_storms(self, duration):
        """Hillslope creep over ``duration`` [s] (the component re-reads the bed,
        and re-routes its stored runoff, at its next step)."""
        self.time += duration
        if self.hillslope is None or duration <= 0.0:
            return
        self.hillslope.run(duration)
