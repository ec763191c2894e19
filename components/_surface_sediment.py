r"""ShallowWaterSPH's sediment exchange with the grid: the glue between
:class:`landlab_sph.surface.swe_sediment.SuspendedSediment` (the 2D sediment
physics, no landlab) and the grid fields it reads and changes
(``topographic__elevation``, ``soil__depth``, ``sediment__erosion_flux``,
``sediment__deposition_flux``, ``sediment__outflux``).

The bed moves by the exchange :math:`\Delta z = M (V_{dep} - V_{ero}) / ((1 - \phi) A)`
(M the morphological factor, A the cell area) whenever
:meth:`SurfaceSedimentExchange.move_bed` is called; the flux fields of a step
are its exchange per unit cell area and time, in bed volume [m/s].
``sediment__outflux`` [m^3/s] (Landlab's name and units, as SPACE writes it)
is the grain volume that particles carried out of the domain over a step at
each node where they left (the outlet nodes; 0 elsewhere), divided by the
step: its time integral is ``sediment_budget``'s at-outlets volume.
"""

import numpy as np

from landlab_sph.components import _checks as checks
from landlab_sph.components._fields import units
from landlab_sph.surface.swe_sediment import WATER_DENSITY, SedimentParameters, SuspendedSediment

__all__ = ["SurfaceSedimentExchange", "sediment_keywords"]

_FLUX_FIELDS = ("sediment__erosion_flux", "sediment__deposition_flux")
_OUTFLUX = "sediment__outflux"


def sediment_keywords(grid, *, erosion_coefficient, critical_shear_stress, erosion_exponent, grain_size,
                      sediment_density, settling_velocity, sediment_diffusivity, porosity, morphological_factor,
                      bed_change_fraction, near_bed_factor, bed_exchange):
    """The sediment keywords of :class:`~landlab_sph.components.ShallowWaterSPH`, checked (units and ranges
    as in its docstring), for :class:`SurfaceSedimentExchange` (K_e and tau_c as
    :class:`~landlab_sph.components._checks.NodeParameter` of ``grid``)."""
    number = checks.number
    return dict(
        erosion_coefficient=checks.NodeParameter("erosion_coefficient", erosion_coefficient, grid,
                                                 units="m/s/Pa**a"),
        critical_shear_stress=None if critical_shear_stress is None else checks.NodeParameter(
            "critical_shear_stress", critical_shear_stress, grid, units="Pa"),
        erosion_exponent=number("erosion_exponent", erosion_exponent, lo=0.0, lo_open=True),
        grain_size=number("grain_size", grain_size, lo=0.0, lo_open=True, units="m", allow_none=True),
        sediment_density=number("sediment_density", sediment_density, lo=WATER_DENSITY, lo_open=True,
                                units="kg/m**3"),
        settling_velocity=number("settling_velocity", settling_velocity, lo=0.0, units="m/s", allow_none=True),
        sediment_diffusivity=number("sediment_diffusivity", sediment_diffusivity, lo=0.0, units="m**2/s"),
        porosity=number("porosity", porosity, lo=0.0, hi=1.0, hi_open=True),
        morphological_factor=number("morphological_factor", morphological_factor, lo=1.0),
        bed_change_fraction=number("bed_change_fraction", bed_change_fraction, lo=0.0, hi=1.0, lo_open=True,
                                   hi_open=True, allow_none=True),
        near_bed_factor=number("near_bed_factor", near_bed_factor, lo=1.0),
        bed_exchange=checks.choice("bed_exchange", bed_exchange, ("node", "footprint")),
    )


class SurfaceSedimentExchange:
    """The sediment model of a ShallowWaterSPH and its exchange with the grid.

    Parameters
    ----------
    grid : RasterModelGrid
        The component's grid.
    open_node : (n_nodes,) bool array
        True at the open nodes (the only ones whose bed exchanges grains).
    g : float
        Gravitational acceleration [m/s^2].
    erosion_coefficient : NodeParameter
        K_e [m/s/Pa^a] at the nodes (:class:`~landlab_sph.components._checks.NodeParameter`).
    critical_shear_stress : NodeParameter or None
        tau_c [Pa] at the nodes; None: from the grain size (Shields) or 0.
    **keywords
        The other sediment parameters of :class:`~landlab_sph.surface.swe_sediment.SedimentParameters`.
    """

    def __init__(self, grid, open_node, g, *, erosion_coefficient, critical_shear_stress, **keywords):
        self._grid = grid
        self._mapped = {"k_e": erosion_coefficient, "tau_c": critical_shear_stress}
        self.params = SedimentParameters(
            g=g, erosion_coefficient=erosion_coefficient.at_node(),
            critical_shear_stress=None if critical_shear_stress is None else critical_shear_stress.at_node(),
            **keywords,
        )
        x0, y0 = float(grid.x_of_node[0]), float(grid.y_of_node[0])
        self.model = SuspendedSediment(self.params, grid.shape, x0, y0, float(grid.dx), float(grid.dy),
                                       open_node=open_node)
        self.active = False
        """True once erosion or suspended sediment switched the model on."""
        self.bed_due = False
        """A bed change waits for the next force pass."""
        self._run_exchange = None
        self.check_soil()
        if self.params.erodes:
            self.switch_on()

    def read_parameters(self):
        """Read the parameters given as node fields again (at the start of a
        step; the user or another component may have changed them) and switch
        the model on if K_e has become > 0 somewhere."""
        for key, parameter in self._mapped.items():
            if parameter is not None and parameter.field is not None:
                setattr(self.params, key, parameter.at_node())
        if self.params.erodes and not self.active:
            self.switch_on()

    @property
    def budget(self):
        """The hydrodynamic grain volumes [m^3] (the model's running budget, a live dict)."""
        return self.model.budget

    @property
    def record(self):
        """The morphological factor's record (see ``ShallowWaterSPH.morphology``)."""
        return self.model.record

    def switch_on(self):
        """Start the exchange (and create the flux fields)."""
        self.active = True
        n = self._grid.number_of_nodes
        self._run_exchange = [np.zeros(n), np.zeros(n)]
        self._run_out = np.zeros(n)
        for name in _FLUX_FIELDS + (_OUTFLUX,):
            if name not in self._grid.at_node:
                self._grid.add_zeros(name, at="node", units=units(name))

    def check_soil(self):
        """``soil__depth``, if on the grid, must be finite and >= 0 [m]."""
        checks.node_field(self._grid, "soil__depth", lo=0.0)

    def sediment_of(self, concentration, volume):
        """Grain volume [m^3] of new particles of water ``volume`` [m^3] at the
        checked concentration C [-] (an array, or None for none; counted as
        added; a positive C switches the model on)."""
        if concentration is None:
            return 0.0
        c = concentration  # checked by add_particles (_checks.check_particles): in [0, c_max]
        sediment = c * volume
        self.model.budget["added"] += float(np.sum(sediment))
        if np.any(c > 0.0) and not self.active:
            self.switch_on()
        return sediment

    def strand(self, store, gone):
        """Grains left behind by water that infiltrated or evaporated settle on
        the bed under their particle: all those of the particles ``gone`` (a
        mask: their water is used up) and, of the others, those above the
        concentration bound C = 1 - porosity. Counted as deposited, at a
        factor of 1 (the grains are on the bed as they are)."""
        if not self.active or len(store) == 0:
            return
        grains = store["sediment"]
        excess = np.where(gone, grains, np.maximum(grains - self.params.c_max * store["volume"], 0.0))
        if not np.any(excess > 0.0):
            return
        store["sediment"] = grains - excess
        self.model.settle(store["x"], store["y"], excess)

    def leave(self, sediment, nodes):
        """Grains [m^3] of particles leaving at outlets, at the nodes where they left
        (for ``sediment__outflux``)."""
        self.model.budget["removed"] += float(np.sum(sediment))
        if self.active:
            np.add.at(self._run_out, nodes, sediment)

    def bed_time_step(self, cfl_step):
        """The hydrodynamic step [s] the bed allows (inf while off; see
        :meth:`landlab_sph.surface.swe_sediment.SuspendedSediment.bed_time_step`)."""
        return self.model.bed_time_step(cfl_step) if self.active else np.inf

    def substep(self, store, pairs, slots, n_sorted, n_manning, g, kind, dt):
        """Diffusion, erosion and deposition of one sub-step ``dt`` [s] (pairs of its force pass)."""
        if not self.active:
            return
        soil = self._grid.at_node["soil__depth"] if "soil__depth" in self._grid.at_node else None
        self.model.substep(store, pairs, slots, n_sorted, n_manning, g, kind, dt, soil)
        # re-fit the bed before the next force pass once it has moved by half the guard
        self.bed_due = self.model.pending_ratio() > 0.5 * self.model.guard_fraction

    def move_bed(self):
        """Move the bed (and soil) by the exchange so far."""
        self.bed_due = False
        dz, eroded, deposited = self.model.take_bed_change()
        self._run_exchange[0] += eroded
        self._run_exchange[1] += deposited
        at = self._grid.at_node
        at["topographic__elevation"][:] += dz
        if "soil__depth" in at:
            at["soil__depth"][:] = np.maximum(at["soil__depth"] + dz, 0.0)

    def finish(self, dt, idle=0.0):
        """End of a step of ``dt`` [s]: the bed change of the step and the flux
        fields [m/s]; ``idle`` [s] of the step had no water (bed time passes at
        the full factor)."""
        if not self.active:
            return
        self.model.idle(idle)
        self.move_bed()
        scale = self.model.bed_scale() / dt
        for name, exchange in zip(_FLUX_FIELDS, self._run_exchange):
            self._grid.at_node[name][:] = exchange * scale
            exchange[:] = 0.0
        self._grid.at_node[_OUTFLUX][:] = self._run_out / dt
        self._run_out[:] = 0.0
        self.model.warn_if_fast_bed()

    # ------------------------------------------------- a failed step's undo
    def save(self):
        """What a failed step must undo (None while the model is off)."""
        if not self.active:
            return None
        self.check_soil()
        at = self._grid.at_node
        fields = {name: at[name].copy() for name in ("topographic__elevation", "soil__depth") if name in at}
        return self.model.copy_state(), fields

    def restore(self, saved):
        """Undo to a :meth:`save`."""
        if saved is None:
            return
        state, fields = saved
        self.model.restore_state(state)
        self.bed_due = False
        for name, values in fields.items():
            self._grid.at_node[name][:] = values
        for a in self._run_exchange:
            a[:] = 0.0
        self._run_out[:] = 0.0

    # ---------------------------------------------------------- checkpoints
    def get_state(self):
        """The model's state outside the particle columns, as a dict of arrays
        and numbers (empty while the model is off)."""
        if not self.active:
            return {}
        budget, eroded, deposited, worst, record = self.model.copy_state()
        state = {f"budget_{key}": value for key, value in budget.items()}
        state.update({f"record_{key}": value for key, value in record.items()})
        state.update(node_eroded=eroded, node_deposited=deposited, worst_step_ratio=worst,
                     run_eroded=self._run_exchange[0], run_deposited=self._run_exchange[1],
                     run_outflux=self._run_out)
        return state

    def set_state(self, state):
        """Restore a :meth:`get_state` (a no-op for an empty one)."""
        if not state:
            return
        if not self.active:
            self.switch_on()

        def entries(prefix, kind):
            return {key[len(prefix):]: kind(v) for key, v in state.items() if key.startswith(prefix)}

        budget = entries("budget_", float)
        record = {**self.model.record, **entries("record_", float)}
        for key in ("steps", "limited_steps", "short_steps", "steps_over_guard"):
            record[key] = int(record[key])
        self.model.restore_state((budget, np.array(state["node_eroded"]), np.array(state["node_deposited"]),
                                  float(state["worst_step_ratio"]), record))
        self._run_exchange = [np.array(state["run_eroded"], dtype=float),
                              np.array(state["run_deposited"], dtype=float)]
        self._run_out = np.array(state["run_outflux"], dtype=float)
