"""Docstring texts that both components share, written once.

:func:`documented` gives a method or property its text, completed by each
component's own words (``{...}`` fields).
"""

__all__ = ["ADD_PARTICLES", "SEDIMENT_BUDGET", "WATER_BUDGET", "documented"]


def documented(text, **fields):
    """A decorator giving its function the docstring ``text.format(**fields)``."""

    def decorate(function):
        function.__doc__ = text.format(**fields)
        return function

    return decorate


ADD_PARTICLES = """Add water particles{what}.

Parameters
----------
{positions}
{velocity} : array_like or float, optional
    Velocity components [m/s] (default 0).
concentration : array_like or float, optional
    Sediment volume concentration C [-], in [0, 1 - porosity] (default 0){switch}.

Returns
-------
ndarray of int
    The ids of the new particles.

Raises
------
ValueError
    Naming the argument (:func:`landlab_sph.components._checks.check_particles`):
    non-numbers, 2-D arrays, lengths unlike x's, non-finite values,
    {bad}concentrations out of range, positions outside the open cells{below}.
    Nothing is added then.
{notes}"""

WATER_BUDGET = """Water volumes [m^3]{density}: ``added`` (particles added or seeded, plus
``runoff`` into the node stores and ``given_by_grid``), ``removed``
(``at_outlets``: particles that left at outlets{escaped}, and runoff that
fell on outlet nodes; plus ``infiltrated`` and ``evaporated``{losses}, and
``taken_by_grid``), ``stored`` (``in_particles`` plus ``in_node_stores``,
the runoff not yet born) and ``residual = added - removed - stored``
(round-off); ``given_by_grid`` and ``taken_by_grid`` are the water that
other components added to or took from ``surface_water__depth`` between
steps{grid}. The same keys in both components."""

SEDIMENT_BUDGET = """Sediment (grain) volumes [m^3]: ``added`` (with particles, plus
``eroded`` from the bed), ``removed`` (in particles that left at outlets,
plus ``deposited`` on the bed), ``stored`` (``suspended`` in particles) and
``residual = added - removed - stored`` (round-off).{bed}"""
