r"""ShallowWaterSPH: depth-averaged SPH of water on the terrain surface.

The physics terms live in :mod:`landlab_sph.surface.swe`, the force pass and its
pair lists in :mod:`landlab_sph.surface.forces`, the bed interpolant in
:mod:`landlab_sph.surface.terrain`, walls and outlets in :mod:`landlab_sph.surface.walls`; this
module holds the state and lists the passes of one step.
"""


import copy

import numpy as np
from landlab import Component

from landlab_sph.components._budgets import sediment_budget, water_budget
from landlab_sph.components._checkpoint import Checkpointed
from landlab_sph.components import _checks as checks
from landlab_sph.components._docs import ADD_PARTICLES, SEDIMENT_BUDGET, WATER_BUDGET, documented
from landlab_sph.components._fields import (grid_kept_on_failure, info, particle_dataset, step_kept_on_failure,
                                            write_water)
from landlab_sph.components._losses import SharedDepth, StandingWaterLosses
from landlab_sph.components._runoff import GridRunoff
from landlab_sph.components._settings import shallow_water_settings
from landlab_sph.components._surface_sediment import SurfaceSedimentExchange
from landlab_sph.engine.particles import ParticleStore
from landlab_sph.surface.swe import accelerations, energy, stable_time_step
from landlab_sph.surface.forces import SurfaceForces
from landlab_sph.surface.gauge import outlet_fence, outlet_gauge_cells
from landlab_sph.surface.hydrograph import GaugeRecord
from landlab_sph.surface.refine import Refinement, refine_store
from landlab_sph.surface.motion import ENERGY_GUARD, EnergyGuard, drift_within_walls, half_kick
from landlab_sph.surface.terrain import (
    bicubic_coefficients, curvature_at, curvature_bound, fill_solid, seeding_lattice,
)
from landlab_sph.engine.nodes import OPEN, WALL, classify_nodes, nearest_nodes
from landlab_sph.surface.walls import node_kinds_at, wall_clearance

# the particle columns; fx, fy: pair force (covector) at the current position; approach: fastest pair approach
# max_j |mu_ij| of the last force pass [m/s]; b..byy: the bed and its derivatives under the particle; sediment:
# grain volume [m^3] (C = sediment / volume); h_growth: dh / h of the last force pass; from_split: 1 for a
# daughter of a split (landlab_sph.surface.refine)
_PARTICLE_FIELDS = {name: np.float64 for name in ("x", "y", "vx", "vy", "volume", "h", "depth", "omega", "fx", "fy",
                                                  "approach", "b", "bx", "by", "bxx", "bxy", "byy", "sediment",
                                                  "h_growth")} | {"from_split": np.int8}


class ShallowWaterSPH(Checkpointed, Component):
    r"""Depth-averaged SPH of surface water moving on the terrain surface.

    Water is a set of particles, each a column of volume :math:`V_i` [m^3],
    that slide on the surface z = b(x, y), a C1 bicubic interpolant of the
    grid's ``topographic__elevation``. The depth at a particle is the SPH sum
    :math:`d_i = \sum_j V_j W(|x_i - x_j|, h_i)` with
    :math:`h_i = \eta \sqrt{V_i / d_i}` solved to consistency; the motion
    follows the Lagrangian of columns on a curved surface (right on slopes of
    any steepness), with Manning friction (implicit) and artificial viscosity
    for bores (:mod:`landlab_sph.surface.swe`). The output fields at open nodes
    are means over each node's cell: depth [m], volume-weighted mean speed
    [m/s] and discharge depth x speed x dx [m^3/s]
    (:func:`landlab_sph.surface.swe.cell_means_at_nodes`); closed and outlet
    nodes read 0.

    Boundaries come from ``status_at_node`` as it is at construction (a later
    change is an error at the next ``run_one_step``; the bed may change
    between calls): CLOSED nodes are walls (:mod:`landlab_sph.surface.walls`),
    FIXED_VALUE and FIXED_GRADIENT nodes outlets, where particles leave and are
    counted in ``water_budget["removed"]``.

    Sediment (on when ``erosion_coefficient`` > 0 or particles are added with
    a ``concentration``): each particle carries a grain volume (C = grains /
    water volume), eroded from the bed at :math:`J_e = K_e (\tau - \tau_c)^a`
    with :math:`\tau = \rho g n^2 |V|^2 / d^{1/3}`, settling back at
    :math:`\beta v_s C`, diffusing between particles and leaving at outlets
    into ``sediment__outflux`` [m^3/s]; the bed moves by ``morphological_factor``
    x net deposit / (1 - porosity) per cell area
    (:mod:`landlab_sph.surface.swe_sediment`,
    :mod:`landlab_sph.components._surface_sediment`).

    Runoff ``water__unit_flux_in`` [m/s] fills a store per node; a store
    holding ``runoff_particle_volume`` gives birth to a particle in its cell,
    or in channel mode at the first channel node down the flow receivers
    (:mod:`landlab_sph.components._runoff`). ``surface_water__depth`` is
    ``inout``, as for OverlandFlow: another component's decrease of it between
    steps takes water from the particles (then the node store), an increase is
    born as particles (:class:`landlab_sph.components._losses.SharedDepth`).
    :attr:`outlet_hydrograph` and :attr:`gauges` are the SPH volume flux
    :math:`\sum_j V_j \mathbf v_j W_j` through gauge lines inside the outlets
    and the user's lines (:mod:`landlab_sph.surface.gauge`,
    :mod:`landlab_sph.surface.hydrograph`).

    Parameters
    ----------
    grid : RasterModelGrid
        Must have ``topographic__elevation`` at nodes; a ``surface_water__depth``
        on it is the initial depth [m] (seeded on the particle lattice). LOOPED
        boundaries and a grid with every node CLOSED are refused.
    particle_spacing : float, optional
        Spacing s of the seeding lattice [m]; default ``grid.dx / 2``.
    mannings_n : float, array or str, optional
        Manning roughness n [s/m^(1/3)], >= 0: a number, an array at nodes or a
        node field's name (read again every step; so for every "float, array or
        str" below), taken at the node under each particle; 0: frictionless.
    cfl : float, optional
        Courant number in (0, 1] of the sub-steps.
    smoothing_factor : float, optional
        :math:`\eta = h / \sqrt{V/d}` in [1, 2] (1.5: ~28 neighbours, 2: ~50).
    artificial_viscosity : float, optional
        Artificial-viscosity coefficient alpha >= 0.
    max_smoothing_length : float, optional
        Largest h [m]; default ``4 * smoothing_factor * particle_spacing``.
    kernel : {"wendland", "cubic"}, optional
        Smoothing kernel.
    neighbour_skin, neighbour_steps : float, optional
        Relative skin s >= 0 of the pair lists and the sub-steps >= 0 they are
        meant to last (:mod:`landlab_sph.surface.swe_pairs`); results depend on
        them only by round-off (near walls, the mirrors of a kept build).
    gravity : float, optional
        g [m/s^2], > 0.
    erosion_coefficient : float, array or str, optional
        K_e [m/s/Pa^a], >= 0; 0 everywhere (default): no erosion.
    critical_shear_stress : float, array, str or None, optional
        tau_c [Pa], >= 0; default from ``grain_size`` (Shields), else 0.
    erosion_exponent : float, optional
        a [-], > 0.
    grain_size : float, optional
        Grain diameter D [m], > 0; gives v_s (Ferguson & Church 2004) and tau_c.
    sediment_density : float, optional
        Grain density [kg/m^3], > 1000.
    settling_velocity : float, optional
        v_s [m/s], >= 0 (default: from ``grain_size``, else 0).
    sediment_diffusivity : float, optional
        Horizontal diffusivity of C [m^2/s], >= 0.
    porosity : float, optional
        Bed porosity in [0, 1); C <= 1 - porosity.
    morphological_factor : float, optional
        Bed change multiplier M >= 1 (a warning when a step's change passes 10%
        of the water depth).
    bed_change_fraction : float or None, optional
        f in (0, 1): steps are shortened (to >= 1/4 of the CFL step), then M
        reduced (within [1, M]), so that a step's bed change stays within f x
        depth; :attr:`morphology` records it. None: always M.
    near_bed_factor : float, optional
        beta >= 1 in the deposition rate :math:`\beta v_s C`.
    bed_exchange : {"node", "footprint"}, optional
        Where a particle erodes and deposits: the open node under it, or the
        open nodes of its kernel footprint, weighted by
        :math:`W(|x_i - x_n|, \max(h_i, \Delta/\sqrt 2))` normalised
        (:mod:`landlab_sph.surface.footprint`).
    channel_area_threshold : float or None, optional
        Drainage area [m^2] from which a node is a channel node; None: births
        where the runoff falls. Routing: the grid's FlowAccumulator fields if
        there at construction (rerun it after a bed change), else a private one.
    runoff_particle_volume : float, optional
        Volume of a runoff birth [m^3]; default ``0.1 m * particle_spacing**2``.
    seed : int or None, optional
        Seed >= 0 of the births' random positions; None: a fresh one.
    infiltration_rate, evaporation_rate : float, array or str, optional
        Loss rates f, e of standing water depth [m/s], >= 0: a column loses
        :math:`\min(V, (f + e) (V/d) \Delta t)`, a node store
        :math:`\min(S, (f + e) \Delta x \Delta y \Delta t)` per step
        (:mod:`landlab_sph.surface.losses`); grains left without water settle.
    gauges : sequence of segments, optional
        Lines ``[(x0, y0), (x1, y1)]`` [m] of :attr:`gauges`, discharge positive
        to the right of (x0, y0) -> (x1, y1).
    refinement : None, bool, dict or Refinement, optional
        Particle splitting and merging (:class:`landlab_sph.surface.refine.Refinement`:
        True its defaults, a dict its fields); None or False (default): off.
        Volume, momentum and sediment are conserved to round-off;
        :attr:`refinement_log` counts them.

    Examples
    --------
    A block of still water in a closed flat box stays where it is and keeps its
    volume to round-off:

    >>> from landlab import RasterModelGrid
    >>> from landlab_sph.components import ShallowWaterSPH
    >>> grid = RasterModelGrid((8, 8), xy_spacing=1.0)
    >>> grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    >>> _ = grid.add_zeros("topographic__elevation", at="node")
    >>> depth = grid.add_zeros("surface_water__depth", at="node")
    >>> depth[grid.core_nodes] = 0.5
    >>> sph = ShallowWaterSPH(grid, mannings_n=0.0)
    >>> sph.run_one_step(1.0)
    >>> round(sph.water_budget["stored"], 12)
    18.0
    >>> abs(sph.water_budget["residual"]) < 1e-12
    True
    """

    _name = "ShallowWaterSPH"

    _unit_agnostic = False

    _cite_as = """
    @misc{landlab_sph,
      title = {landlab_sph: Smoothed Particle Hydrodynamics of rivers and sediment
               as Landlab components},
      note = {After Rychkov (2009), SPH approaches to river modelling of varied
              complexity, and Rodriguez-Paz and Bonet (2005), doi:10.1016/j.compstruc.2004.11.025}
    }
    """

    _info = info(
        topographic__elevation=("inout", False),  # changed by erosion and deposition
        water__unit_flux_in=("in", True),
        surface_water__depth=("inout", False),  # shared: others' changes honoured (_losses.SharedDepth)
        surface_water__velocity=("out", False),
        surface_water__discharge=("out", False),
        soil__depth=("inout", True),
        sediment__erosion_flux=("out", True),
        sediment__deposition_flux=("out", True),
        sediment__outflux=("out", True),  # grains leaving at outlet nodes (_surface_sediment)
    )

    def __init__(
        self, grid, *, particle_spacing=None, mannings_n=0.03, cfl=0.3, smoothing_factor=1.5,
        artificial_viscosity=0.5, max_smoothing_length=None, kernel="wendland", neighbour_skin=0.1,
        neighbour_steps=10, gravity=9.81,
        erosion_coefficient=0.0, critical_shear_stress=None, erosion_exponent=1.0, grain_size=None,
        sediment_density=2650.0, settling_velocity=None, sediment_diffusivity=0.0, porosity=0.4,
        morphological_factor=1.0, bed_change_fraction=None, near_bed_factor=1.0, bed_exchange="node",
        channel_area_threshold=None, runoff_particle_volume=None, seed=0, infiltration_rate=0.0,
        evaporation_rate=0.0, gauges=None, refinement=None,
    ):
        self._parameters = {k: v for k, v in locals().items() if k not in ("self", "grid", "__class__")}
        self._refinement = Refinement.from_keyword(refinement)
        self._parameters["refinement"] = None if self._refinement is None else self._refinement.as_dict()
        self._refinement_log = {"splits": 0, "merges": 0}
        s = shallow_water_settings(grid, self._parameters)  # every check before anything is added to the grid
        for name in ("dx", "dy", "spacing", "mannings", "n_node", "cfl", "eta", "alpha", "h_max", "kind", "skin",
                     "list_steps", "g"):
            setattr(self, "_" + name, s[name])
        self._shape = grid.shape
        self._node_kind = classify_nodes(grid.status_at_node, self._shape)

        with grid_kept_on_failure(grid):
            if "surface_water__depth" not in grid.at_node:  # inout: Landlab's Component requires it
                grid.add_zeros("surface_water__depth", at="node", units="m")
            super().__init__(grid)
            self._x0 = float(grid.x_of_node[0])
            self._y0 = float(grid.y_of_node[0])
            self._geometry = (self._x0, self._y0, self._dx, self._dy, *self._shape)
            self._walls = (self._node_kind, self._x0, self._y0, self._dx, self._dy, wall_clearance(self._node_kind))
            self._status_read = np.array(grid.status_at_node)  # boundaries are fixed at construction
            self._read_bed()
            cells = outlet_gauge_cells(min(self._eta * self._spacing, self._h_max), min(self._dx, self._dy))
            fence = outlet_fence(self._node_kind, self._x0, self._y0, self._dx, self._dy, cells=cells)
            self._record = GaugeRecord(s["gauge_lines"], fence)
            self._store = ParticleStore(_PARTICLE_FIELDS)
            self._time = self._added = self._removed = 0.0
            self._forces = SurfaceForces(
                smoothing_factor=self._eta, kernel=self._kind, max_smoothing_length=self._h_max, skin=self._skin,
                steps=self._list_steps, alpha=self._alpha, g=self._g, walls=self._walls,
                stable_step=self._stable_step, accelerations=self._accelerations,
            )
            self._sediment = SurfaceSedimentExchange(grid, self._node_kind.ravel() == OPEN, self._g, **s["sediment"])
            self._runoff = GridRunoff(grid, self._node_kind, s["threshold"], s["volume"], s["seed"])
            self._losses = StandingWaterLosses(grid, infiltration_rate, evaporation_rate)
            self._shared = SharedDepth(grid, self._node_kind.ravel() == OPEN)
            self.initialize_output_fields()  # an existing surface_water__depth (the initial depth) stays
            restoring = getattr(self, "_restoring", False)  # from_state brings its own particles
            if s["initial_depth"] is not None and np.any(s["initial_depth"] > 0.0) and not restoring:
                self._seed_from_depth(s["initial_depth"])
            self._update_grid_fields()
            self._shared.remember()

    # ------------------------------------------------------------------ input
    def _read_bed(self, reread=True):
        """Fit the bed interpolant and its curvature bound to the elevation (walls filled); ``reread``: it is the
        elevation read at the start of a step (a change from it reroutes the runoff)."""
        z = fill_solid(checks.node_field(self._grid, "topographic__elevation").reshape(self._shape).copy(),
                       self._node_kind == WALL)
        self._coef = bicubic_coefficients(z, self._dx, self._dy)
        self._kappa = curvature_bound(self._coef, self._dx, self._dy)
        if reread:
            self._z_read = np.array(self._grid.at_node["topographic__elevation"], dtype=float)

    def _seed_from_depth(self, depth):
        """Particles on the lattice of spacing ``particle_spacing`` over the wet open cells
        (:func:`landlab_sph.surface.terrain.seeding_lattice`)."""
        x, y, volume = seeding_lattice(depth, self._node_kind, self._x0, self._y0, self._dx, self._dy, self._spacing)
        self.add_particles(x, y, volume)

    # ------------------------------------------------------------ public API
    @documented(
        ADD_PARTICLES, what="",
        positions="x, y : array_like\n    Positions [m]; must be inside open (not wall, not outlet) cells.\n"
                  "volume : array_like or float\n    Water volume of each particle [m^3], > 0.",
        velocity="u, v", switch="; a positive one switches the sediment model on", bad="volumes <= 0, ", below="",
        notes="",
    )
    def add_particles(self, x, y, volume, u=None, v=None, concentration=None):
        p = checks.check_particles(
            self._node_kind, (self._x0, self._y0, self._dx, self._dy), x=x, y=y, volume=volume,
            concentration=concentration, c_max=self._sediment.params.c_max, u=u, v=v,
        )
        x, y, u, v, vol = p["x"], p["y"], p["u"], p["v"], p["volume"]
        if x.size == 0:
            return np.zeros(0, dtype=np.int64)
        sediment = self._sediment.sediment_of(None if concentration is None else p["concentration"], vol)
        h0 = np.minimum(self._eta * self._spacing, self._h_max)
        ids = self._store.add(x=x, y=y, vx=u, vy=v, volume=vol, h=h0, sediment=sediment)
        self._added += float(np.sum(vol))
        self._forces.valid = False
        return ids

    @property
    def time(self):
        """Simulated time [s]."""
        return self._time

    @property
    def number_of_particles(self):
        return len(self._store)

    @property
    @documented(WATER_BUDGET, density="", escaped="", losses="",
                grid=" (:class:`~landlab_sph.components._losses.SharedDepth`)")
    def water_budget(self):
        src = self._runoff.source
        losses, shared = self._losses, self._shared
        return water_budget(with_particles=self._added, runoff=src.added, given_by_grid=shared.given,
                            at_outlets=self._removed + src.passed, infiltrated=losses.infiltrated,
                            evaporated=losses.evaporated, taken_by_grid=shared.taken,
                            in_particles=float(np.sum(self._store["volume"])), in_node_stores=src.stored)

    @property
    def runoff(self):
        """The :class:`~landlab_sph.engine.runoff.RunoffSource` of the births (node stores)."""
        return self._runoff.source

    @property
    def outlet_hydrograph(self):
        """Outflow of each :meth:`run_one_step`, as arrays: ``time`` (end of the step) [s]; ``discharge`` [m^3/s], the
        mean over the step of the flow through the outlets' gauge lines
        (:func:`landlab_sph.surface.gauge.outlet_fence`) plus the runoff that reaches the cells behind them or an
        outlet node (counted when it falls, not when it leaves: early in a storm this leads the water counted out by
        the rain on those cells); ``removal`` [m^3/s], the water counted out at the outlets over the step (what
        ``water_budget["removed"]`` adds up), divided by its length."""
        return self._record.hydrograph()

    @property
    def gauges(self):
        """The ``gauges`` discharges as an :class:`xarray.Dataset`: ``discharge`` (time, gauge) [m^3/s], the mean over
        each :meth:`run_one_step`, with the segments' ends ``x0, y0, x1, y1`` [m]."""
        return self._record.dataset()

    def _gauge_terms(self, since=None):
        """The gauges' terms of now (:meth:`landlab_sph.surface.hydrograph.GaugeRecord.flux_terms`)."""
        if len(self._store):
            self._ensure_forces()
        return self._record.flux_terms(self._store, self._forces.line_flux_terms, since)

    @property
    def particles(self):
        """The particles as an :class:`xarray.Dataset` over dimension ``particle``."""
        st = self._store
        self._ensure_forces()
        return particle_dataset({
            "x": (st["x"], "m", "x coordinate"),
            "y": (st["y"], "m", "y coordinate"),
            "z": (st["b"], "m", "bed elevation under the particle"),
            "u": (st["vx"], "m/s", "x component of the horizontal velocity"),
            "v": (st["vy"], "m/s", "y component of the horizontal velocity"),
            "volume": (st["volume"], "m**3", "water volume"),
            "depth": (st["depth"], "m", "vertical water depth (SPH sum)"),
            "smoothing_length": (st["h"], "m", "smoothing length h"),
            "concentration": (st["sediment"] / st["volume"], "1", "sediment volume concentration C"),
            "from_split": (st["from_split"].astype(bool), "1", "born from a particle split"),
        }, st.ids, attrs={"time": self._time, "time_units": "s"})

    @property
    def refinement_log(self):
        """Counts of particle refinement since creation: ``splits`` (parents each replaced by 7 daughters) and
        ``merges`` (pairs joined into one)."""
        return dict(self._refinement_log)

    @property
    @documented(SEDIMENT_BUDGET, bed="""
The volumes are the hydrodynamic ones; ``bed`` is the grain volume the bed
gained, morphologically scaled (``morphological_factor * (deposited -
eroded)`` with a fixed factor; the sum over steps of each step's factor
times its exchange with ``bed_change_fraction``): the bed's elevation change
times (1 - porosity) times the cell area, summed over nodes, to round-off.""")
    def sediment_budget(self):
        b = self._sediment.budget
        return sediment_budget(with_particles=b["added"], eroded=b["eroded"], at_outlets=b["removed"],
                               deposited=b["deposited"], suspended=float(np.sum(self._store["sediment"])),
                               bed=b["bed"])

    @property
    def morphology(self):
        """The morphological factor's record [-, s]: ``time``, the bed-evolution time represented (sum over
        hydrodynamic steps of factor x step); ``steps``, the steps with sediment exchange; ``limited_steps``, those
        whose factor ``bed_change_fraction`` reduced below ``morphological_factor``; ``short_steps``, those the bed
        change shortened (with ``bed_change_fraction`` a step is first shortened so that it keeps the full factor);
        ``steps_over_guard``, those whose bed change passed the guard fraction of the depth (10%, or
        ``bed_change_fraction``); ``largest_ratio``, the largest bed change / depth of a step; ``bed_rate``, the
        last step's largest bed change / depth per second at factor 1 [1/s]."""
        return dict(self._sediment.record)

    def energy(self):
        """``(kinetic, potential, hydrostatic)`` energy per unit water density [m^5/s^2]."""
        self._ensure_forces()
        st = self._store
        return energy(st["volume"], st["vx"], st["vy"], st["b"], st["bx"], st["by"], st["depth"], self._g)

    def calc_time_step(self):
        """The internal stable step [s] for the current state."""
        self._ensure_forces()
        if len(self._store) == 0:
            return np.inf
        return self._stable_step(*self._accelerations(self._store["vx"], self._store["vy"]))

    def _stable_step(self, ax, ay):
        """The stable step [s] of the store's state with accelerations ``ax, ay``."""
        st = self._store
        kappa = curvature_at(st["x"], st["y"], self._kappa, self._x0, self._y0, self._dx, self._dy)
        return stable_time_step(
            st["h"], st["depth"], st["vx"], st["vy"], st["approach"], ax, ay, st["bx"], st["by"], kappa, self._g,
            self._cfl, self._alpha, min(self._dx, self._dy),
        )

    def run_one_step(self, dt):
        """Advance the water by exactly ``dt`` seconds (sub-stepping internally).

        Raises
        ------
        ValueError
            If dt is not a finite number > 0, ``status_at_node`` changed since construction, or the
            elevation, soil depth, runoff rate or water depth has non-finite (or negative) values; nothing
            is changed.
        landlab_sph.SPHStepError
            If anything fails within the step (a non-finite or unstable state, or an error of the engine,
            its ``__cause__``); particles, budgets, clock and grid fields are then as they were before the
            call. Unstable includes energy from nowhere: a growth, over sub-steps with no energy source
            (outlets, a bed change), by more than ``ENERGY_GUARD`` (0.5) of the call's largest kinetic plus
            hydrostatic energy (:class:`landlab_sph.surface.motion.EnergyGuard`).
        """
        dt = checks.number("dt", dt, lo=0.0, lo_open=True, units="s")
        checks.unchanged_status("ShallowWaterSPH", self._grid.status_at_node, self._status_read)
        checks.node_field(self._grid, "water__unit_flux_in", lo=0.0, units="m/s")
        checks.node_field(self._grid, "surface_water__depth", lo=0.0, units="m")
        self._n_node = self._mannings.at_node()  # parameters given as node fields: read (and checked) again
        self._sediment.read_parameters()
        z = self._grid.at_node["topographic__elevation"]
        if not np.array_equal(z, self._z_read):
            self._read_bed()
            self._forces.valid = False
            self._runoff.reroute()
        restore = self._kept()
        out_before = self._removed + self.runoff.passed
        passed_before = self.runoff.passed
        start = self._time
        # each call starts from a fresh force pass (fresh pair lists, and the
        # sorted particles the gauges read), so that a run restarted from
        # save_state between calls continues bitwise
        self._forces.lists = None
        self._forces.valid = False
        self._record.start()
        with step_kept_on_failure(self, restore):
            # others' changes of surface_water__depth (_losses.SharedDepth), runoff, infiltration and evaporation
            self._drop_columns(self._shared.exchange(self.runoff, self._store, self._geometry, self._ensure_forces))
            self._births(dt)
            self._drop_columns(self._losses.apply(self.runoff, self._store, self._geometry, dt, self._ensure_forces))
            remaining = dt
            guard = EnergyGuard(ENERGY_GUARD)
            while remaining > 1e-12 * dt and len(self._store):
                refined = self._refine()
                stable = self.calc_time_step()
                if not stable > 0.0:  # NaN or 0
                    raise FloatingPointError(f"stable time step is {stable}")
                if not guard.started or refined:  # after the births (not a gain), or a split or merge
                    guard.restart(*self.energy())
                sub = min(stable, remaining, self._sediment.bed_time_step(stable))
                self._record.before_substep(lambda: self._gauge_terms()[:, 0],
                                            (self._store.ids.copy(), self._store["h"].copy()))
                source = self._step(sub)
                guard.check(*self.energy(), source=source)
                q_end, shift = self._gauge_terms(self._record.since).T
                self._record.after_substep(q_end, sub, shift)
                remaining -= sub
            self._sediment.finish(dt, idle=max(remaining, 0.0))
            self._time = start + dt
            self._update_grid_fields()
            self._shared.remember()
            self._record.finish(self._time, dt, self.runoff.passed - passed_before,
                                self._removed + self.runoff.passed - out_before)

    def _kept(self):
        """A function that puts the state of now back: particles, clock, budgets, bed, sediment, runoff,
        losses, hydrograph and refinement log (the forces stay those of the positions; the lists are rebuilt)."""
        saved = {name: copy.copy(getattr(self, name))
                 for name in ("_time", "_removed", "_z_read", "_coef", "_kappa", "_refinement_log")}
        parts = [(self._store.restore, self._store.copy()), (self._sediment.restore, self._sediment.save())] + [
            (part.set_state, part.get_state()) for part in (self._runoff, self._losses, self._shared)]
        forces_valid, n_hydrograph = self._forces.valid, len(self._record)

        def restore():
            for put_back, state in parts:
                put_back(state)
            vars(self).update(saved)
            self._record.trim(n_hydrograph)
            self._forces.valid, self._forces.lists = forces_valid, None  # no new force pass (it would re-sort)

        return restore

    # ------------------------------------------------------------- runoff
    def _births(self, dt):
        """Runoff of ``dt`` [s] into the node stores; full stores give particles, at rest
        (:meth:`~landlab_sph.components._runoff.GridRunoff.column_births`)."""
        x, y, volumes = self._runoff.column_births(dt, self._record, self._node_kind)
        if x.size:
            h = min(self._eta * self._spacing, self._h_max)
            self._store.add(x=x, y=y, volume=volumes, h=h)
            self._record.move(x, y, volumes, np.full(x.size, h), self._kind)
            self._forces.valid = False

    def _drop_columns(self, gone):
        """Strand the grains of the columns ``gone`` (a mask of those whose water was all taken; None: no
        column changed) and of those above the concentration bound, and remove those columns."""
        if gone is None:
            return
        self._forces.valid = False
        self._sediment.strand(self._store, gone)
        if gone.any():
            self._store.remove(gone)

    # ------------------------------------------------------------- the step
    def _accelerations(self, vx, vy):
        """The particles' accelerations [m/s^2] at velocities vx, vy (:func:`landlab_sph.surface.swe.accelerations`)."""
        st = self._store
        return accelerations(st["fx"], st["fy"], st["depth"], st["bx"], st["by"], st["bxx"], st["bxy"], st["byy"],
                             vx, vy, self._g)

    @property
    def _n_manning(self):
        """Manning's n [s/m^(1/3)] of each particle: that of the node under it
        (:meth:`~landlab_sph.components._checks.NodeParameter.at_particles`), or the number given."""
        st = self._store
        return self._mannings.at_particles(st["x"], st["y"], self._geometry, self._n_node)

    def _step(self, dt):
        """One RATTLE sub-step ``dt`` [s] on the bed (:mod:`landlab_sph.surface.motion`).

        Returns whether energy entered or left the water in it other than
        by the forces (particles left at outlets, the bed moved).
        """
        st = self._store
        half_kick(st, self._n_manning, self._g, dt)  # v(n+1/2), tangent at x(n)
        drift_within_walls(st, self._coef, self._node_kind, self._x0, self._y0, self._dx, self._dy, dt, self._g)
        n_before = len(st)
        self._remove_at_outlets()
        moved = self._sediment.bed_due
        if moved:  # bed change of the last sub-steps, seen from here on
            self._move_bed()
        # forces at the new positions (viscosity with the half-step velocity)
        self._compute_forces(sample=moved)
        half_kick(st, self._n_manning, self._g, dt)  # v(n+1), tangent at x(n+1)
        if not (np.all(np.isfinite(st["vx"])) and np.all(np.isfinite(st["vy"]))):
            raise FloatingPointError("non-finite particle velocity")
        self._sediment.substep(st, *self._forces.pairs, self._n_manning, self._g, self._kind, dt)
        return moved or len(st) < n_before

    def _is_open(self, x, y):
        """Whether the points x, y [m] lie in open cells (not walls, outlets or outside)."""
        return node_kinds_at(x, y, self._node_kind, self._x0, self._y0, self._dx, self._dy) == OPEN

    def _remove_at_outlets(self):
        st = self._store
        gone = ~self._is_open(st["x"], st["y"])
        if gone.any():
            self._removed += float(np.sum(st["volume"][gone]))
            self._record.move(st["x"][gone], st["y"][gone], -st["volume"][gone], st["h"][gone], self._kind)
            self._sediment.leave(st["sediment"][gone], nearest_nodes(st["x"][gone], st["y"][gone], *self._geometry))
            self._forces.remove(gone, st.ids)
            st.remove(gone)

    def _refine(self):
        """Split and merge particles (:func:`landlab_sph.surface.refine.refine_store`, between sub-steps, on the
        depths of the current positions); any change invalidates the forces and pair lists."""
        if self._refinement is None or len(self._store) == 0:
            return False
        self._ensure_forces()
        counts = refine_store(self._store, self._refinement, self._spacing, self._g, self._kind, self._is_open,
                              self._h_max)
        self._refinement_log = {key: self._refinement_log[key] + n for key, n in zip(("splits", "merges"), counts)}
        if any(counts):
            self._forces.valid, self._forces.lists = False, None
        return any(counts)

    def _ensure_forces(self):
        if not self._forces.valid:
            self._compute_forces()

    def _compute_forces(self, sample=True):
        """The force pass (:meth:`landlab_sph.surface.forces.SurfaceForces.compute`) on the bed as read."""
        self._forces.compute(self._store, (self._coef, self._x0, self._y0, self._dx, self._dy), sample)

    def _move_bed(self):
        """Move the bed by the sediment exchange so far and re-fit it now; the elevation last read at the start of the
        step is kept, so that the next step also reroutes the runoff (births happen only at the start of a step)."""
        self._sediment.move_bed()
        self._read_bed(reread=False)
        self._forces.valid = False

    # ------------------------------------------------------------ grid output
    def _update_grid_fields(self):
        """Write the cell means of the water at the open nodes, 0 elsewhere (:func:`~._fields.write_water`)."""
        d, ux, uy = (np.zeros(self._grid.number_of_nodes) for _ in range(3))
        if len(self._store):
            self._ensure_forces()
            nodes = np.flatnonzero(self._node_kind.ravel() == OPEN)
            xy = np.column_stack([self._grid.x_of_node[nodes], self._grid.y_of_node[nodes]])
            d[nodes], ux[nodes], uy[nodes] = self._forces.cell_means(self._store, xy, self._dx, self._dy)
        write_water(self._grid, d, np.hypot(ux, uy), self._dx)
