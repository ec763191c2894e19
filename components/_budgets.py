"""The water and sediment budgets of both components: one set of keys and one
arithmetic (issue 15, "one vocabulary").

Each component gathers its volumes [m^3] and hands them to
:func:`water_budget` and :func:`sediment_budget`; the keys are described in
:data:`landlab_sph.components._docs.WATER_BUDGET` and ``SEDIMENT_BUDGET``.
"""

__all__ = ["water_budget", "sediment_budget"]


def water_budget(*, with_particles, runoff, given_by_grid, at_outlets, infiltrated, evaporated, taken_by_grid,
                 in_particles, in_node_stores):
    """The water budget dict [m^3] (:data:`~landlab_sph.components._docs.WATER_BUDGET`)."""
    added = with_particles + runoff + given_by_grid
    removed = at_outlets + infiltrated + evaporated + taken_by_grid
    stored = in_particles + in_node_stores
    return {
        "added": added,
        "removed": removed,
        "stored": stored,
        "residual": added - removed - stored,
        "runoff": runoff,
        "at_outlets": at_outlets,
        "infiltrated": infiltrated,
        "evaporated": evaporated,
        "in_particles": in_particles,
        "in_node_stores": in_node_stores,
        "given_by_grid": given_by_grid,
        "taken_by_grid": taken_by_grid,
    }


def sediment_budget(*, with_particles, eroded, at_outlets, deposited, suspended, **splits):
    """The sediment budget dict [m^3] (:data:`~landlab_sph.components._docs.SEDIMENT_BUDGET`), with the model's own ``splits`` last."""
    added = with_particles + eroded
    removed = at_outlets + deposited
    return {
        "added": added,
        "removed": removed,
        "stored": suspended,
        "residual": added - removed - suspended,
        "eroded": eroded,
        "deposited": deposited,
        "suspended": suspended,
        **splits,
    }
