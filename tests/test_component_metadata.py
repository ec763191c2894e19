"""Both components pass the metadata checks Landlab applies to its own
(landlab's tests/components/test_components.py: test_component_metadata and
test_consistent_doc_names), and their fields come from one catalogue."""

import numpy as np
import pytest
from landlab import RasterModelGrid

import landlab.components as landlab_components
from landlab_sph.components import ShallowWaterSPH, WaterSedimentSPH3D

COMPONENTS = [ShallowWaterSPH, WaterSedimentSPH3D]
KEYS = {"dtype", "intent", "optional", "units", "mapping", "doc"}


def landlab_docs():
    docs = {}
    for comp in landlab_components.COMPONENTS:
        for field, info in comp._info.items():
            docs.setdefault(field, set()).add(info["doc"])
    return docs


@pytest.mark.parametrize("cls", COMPONENTS)
def test_info_is_complete(cls):
    assert isinstance(cls._name, str) and cls._name == cls.__name__
    assert isinstance(cls._unit_agnostic, bool)
    assert isinstance(cls._cite_as, str) and cls._cite_as.strip()
    assert cls._info, "empty _info"
    for field, info in cls._info.items():
        assert set(info) == KEYS, field
        assert info["intent"] in ("in", "out", "inout"), field
        assert info["mapping"] in ("node", "link", "patch", "corner", "face", "cell", "grid"), field
        assert isinstance(info["optional"], bool), field
        assert isinstance(info["doc"], str) and info["doc"].strip(), field
        assert isinstance(info["units"], str), field
        np.dtype(info["dtype"])  # a real dtype


@pytest.mark.parametrize("cls", COMPONENTS)
def test_docs_match_landlab_for_fields_landlab_defines(cls):
    docs = landlab_docs()
    for field, info in cls._info.items():
        if field in docs:
            assert info["doc"] in docs[field], (field, info["doc"], docs[field])


@pytest.mark.parametrize("cls", COMPONENTS)
def test_outputs_created_on_a_10x10_raster(cls):
    grid = RasterModelGrid((10, 10))
    grid.add_zeros("topographic__elevation", at="node")
    comp = cls(grid)
    for field in comp.output_var_names:
        mapping = cls._info[field]["mapping"]
        assert field in grid[mapping], field
        assert grid[mapping][field].shape == (grid.number_of_elements(mapping),)
    assert set(comp.input_var_names) >= {"topographic__elevation"}


@pytest.mark.parametrize("cls", COMPONENTS)
def test_landlab_component_contract(cls):
    """Landlab's own check, verbatim in substance: every field with "in" in its
    intent zero-filled on a 10 x 10 raster, the component built with its
    defaults, every non-optional out-field created with its dtype, the exact
    _info keys, mappings among Landlab's grid locations."""
    grid = RasterModelGrid((10, 10))
    assert cls._unit_agnostic in (True, False)
    for name, info in cls._info.items():
        if "in" in info["intent"]:
            grid.add_zeros(name, at=cls.var_loc(name), dtype=cls.var_type(name))
    cls(grid)
    for name, info in cls._info.items():
        if "out" in info["intent"] and not info["optional"]:
            assert name in grid[info["mapping"]], name
            assert grid[info["mapping"]][name].dtype == info["dtype"], name
        assert sorted(info) == sorted(["doc", "mapping", "dtype", "intent", "optional", "units"]), name
        assert info["mapping"] in ("grid", "node", "link", "patch", "corner", "face", "cell"), name


def test_docs_identical_to_landlab_and_between_the_components():
    """Landlab's test_consistent_doc_names over Landlab's components and ours:
    one doc string per field name (and for our fields, one unit)."""
    docs = landlab_docs()
    ours = {}
    for cls in COMPONENTS:
        for field, info in cls._info.items():
            ours.setdefault(field, set()).add((info["doc"], info["units"]))
    for field, values in ours.items():
        assert len(values) == 1, (field, values)
        doc = next(iter(values))[0]
        if field in docs:
            assert docs[field] == {doc}, (field, docs[field], doc)


def test_fields_come_from_the_catalogue():
    """Each component's _info and the job layer's units read components/_fields.py."""
    from landlab_sph.components._fields import FIELDS, WATER_OUTPUTS, units
    from landlab_sph.job import output, scene

    for cls in COMPONENTS:
        for field, info in cls._info.items():
            assert (info["units"], info["doc"]) == FIELDS[field], field
        assert set(WATER_OUTPUTS) <= set(cls._info)
    assert scene.SPH_FIELDS == WATER_OUTPUTS
    assert not hasattr(output, "_UNITS")  # no second table of units
    assert units("surface_water__discharge") == "m**3/s"


@pytest.mark.parametrize("cls", COMPONENTS)
def test_initial_depth_given_by_the_user_is_kept(cls):
    """initialize_output_fields creates surface_water__depth only when it is
    missing: a depth the user put on the grid is the initial condition (its
    volume is in the particles) and stays the same field."""
    grid = RasterModelGrid((6, 6), xy_spacing=1.0)
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    grid.add_zeros("topographic__elevation", at="node")
    depth = grid.add_zeros("surface_water__depth", at="node")
    depth[grid.core_nodes] = 0.5
    comp = cls(grid, particle_spacing=0.25)
    assert grid.at_node["surface_water__depth"] is depth
    assert comp.water_budget["stored"] == pytest.approx(16 * 0.5, rel=1e-12)


@pytest.mark.parametrize("cls", [ShallowWaterSPH, WaterSedimentSPH3D])
def test_shared_docstrings_name_every_argument_and_every_budget_key(cls):
    """The texts written once for both components (components._docs) are filled in
    for each: add_particles names each of its arguments, the budgets each of their keys."""
    import inspect
    import re

    doc = cls.add_particles.__doc__
    for name in list(inspect.signature(cls.add_particles).parameters)[1:]:
        assert re.search(rf"^{name}\b|, {name}\b", doc, re.M), name
    grid = RasterModelGrid((5, 5), xy_spacing=0.1)
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    grid.add_zeros("topographic__elevation", at="node")
    sph = cls(grid)
    for prop in ("water_budget", "sediment_budget"):
        text = getattr(cls, prop).__doc__
        assert "{" not in text
        for key in getattr(sph, prop):
            assert re.search(rf"``{key}\b", text), (prop, key)
