"""The job's outputs read by other tools (CF fields.nc, a grid Landlab reads back, maps) and its command line
(--version, --set, plain help, output.fields, Poisson storms over run.duration_s)."""

import json

import numpy as np
import pytest
import xarray as xr
import yaml
from landlab import NodeStatus
from landlab.io.netcdf import read_netcdf
from test_cli import dem_file, tiny_scene  # noqa: F401 (a fixture)

from landlab_sph.job.cli import main, make_parser, run_scene
from landlab_sph.job.driver import FloodRun
from landlab_sph.job.forcing import storm_sequence
from landlab_sph.job.output import read_grid_snapshot
from landlab_sph.job.scene import SceneError, _model_fields, load_scene, validate_scene

SEDIMENT = {"erosion_coefficient": 5e-5, "grain_size": 2e-4}
FIELDS = ["surface_water__depth", "surface_water__velocity", "sediment__erosion_flux", "topographic__elevation_change"]


@pytest.fixture
def sediment_run(tmp_path, dem_file):  # noqa: F811
    out = tmp_path / "out"
    scene = tiny_scene(dem_file, sph=SEDIMENT, output={"interval_s": 100.0, "fields": FIELDS})
    result, run = run_scene(scene, out, quiet=True)
    return out, run


def test_fields_nc_follows_the_cf_conventions_and_round_trips_through_xarray(sediment_run):
    out, run = sediment_run
    grid = run.grid
    with xr.open_dataset(out / "fields.nc", decode_times=False) as ds:
        assert ds.attrs["Conventions"] == "CF-1.8"
        for name, var in ds.variables.items():
            assert "units" in var.attrs and var.attrs.get("long_name"), name
        assert ds["time"].attrs["units"].startswith("seconds since ")
        assert ds["time"].values.tolist() == [0.0, 100.0, 200.0, 300.0, 400.0]
        np.testing.assert_array_equal(ds["x"].values, grid.x_of_node[: grid.shape[1]])
        np.testing.assert_array_equal(ds["y"].values, grid.y_of_node[:: grid.shape[1]])
        assert ds["x"].attrs["units"] == ds["y"].attrs["units"] == "m"
        assert ds["x"].attrs["standard_name"] == "projection_x_coordinate"
        assert ds["surface_water__depth"].attrs["standard_name"] == "flood_water_thickness"
        assert ds["surface_water__velocity"].attrs["standard_name"] == "flood_water_speed"
        assert ds["topographic__elevation"].attrs["standard_name"] == "ground_level_altitude"
        assert ds["sediment__erosion_flux"].attrs["units"] == "m/s"
        status = ds["status_at_node"]
        assert status.attrs["flag_values"].tolist() == [0, 1, 2, 3, 4]
        assert status.attrs["flag_meanings"].split() == ["core", "fixed_value", "fixed_gradient", "looped", "closed"]
        np.testing.assert_array_equal(status.values.ravel(), grid.status_at_node)
        # the bed at the start plus the recorded change is the bed at the end
        change = ds["topographic__elevation_change"].values[-1].ravel()
        end = ds["topographic__elevation"].values.ravel() + change
        np.testing.assert_allclose(end, grid.at_node["topographic__elevation"], rtol=0, atol=1e-6)
        assert np.any(change < 0.0) and np.any(change > 0.0)  # it eroded and deposited
    with xr.open_dataset(out / "fields.nc") as ds:  # decoded: datetimes from the run's start
        seconds = (ds["time"].values - ds["time"].values[0]) / np.timedelta64(1, "s")
        assert seconds.tolist() == [0.0, 100.0, 200.0, 300.0, 400.0]


def test_landlab_reads_the_grid_snapshot_back(sediment_run):
    out, run = sediment_run
    grid = run.grid
    back = read_netcdf(str(out / "grid.nc"))
    assert back.shape == grid.shape and back.dx == grid.dx
    assert tuple(back.xy_of_lower_left) == tuple(grid.xy_of_lower_left)
    for name in ("topographic__elevation", "surface_water__depth", "sediment__erosion_flux"):
        np.testing.assert_array_equal(back.at_node[name], grid.at_node[name])
    again = read_grid_snapshot(out / "grid.nc")
    np.testing.assert_array_equal(again.status_at_node, grid.status_at_node)
    assert "status_at_node" not in again.at_node


def test_erosion_and_deposition_are_drawn_when_sediment_is_on_only(sediment_run, tmp_path, dem_file):  # noqa: F811
    out, _ = sediment_run
    assert (out / "erosion_deposition.png").stat().st_size > 0
    plain = tmp_path / "plain"
    run_scene(tiny_scene(dem_file, run={"duration_s": 40.0, "coupling_step_s": 20.0}), plain, quiet=True)
    assert (plain / "peak_depth.png").exists() and not (plain / "erosion_deposition.png").exists()


@pytest.mark.parametrize("model", ["shallow_water", "water_sediment_3d"])
def test_output_fields_accepts_every_field_the_model_writes(model):
    fields = _model_fields(model)
    assert {"surface_water__depth", "sediment__erosion_flux", "sediment__deposition_flux", "topographic__elevation",
            "topographic__elevation_change"} <= set(fields)
    scene = validate_scene({"model": model, "dem": {"path": "x.asc"}, "output": {"fields": fields}})
    assert scene["output"]["fields"] == fields
    with pytest.raises(SceneError, match=r"output\.fields\[0\]: expected one of"):
        validate_scene({"model": model, "dem": {"path": "x.asc"}, "output": {"fields": ["water__unit_flux_in"]}})


def test_a_sediment_field_without_sediment_names_the_keyword(dem_file):  # noqa: F811
    scene = load_scene(tiny_scene(dem_file, output={"fields": ["sediment__deposition_flux"]}))
    with pytest.raises(SceneError, match=r"sediment__deposition_flux \(made only when sediment is on: give "
                                         r"sph\.erosion_coefficient > 0\)"):
        FloodRun(scene)


# ------------------------------------------------------------ the command line
def test_version_and_plain_help(capsys):
    from landlab_sph import __version__

    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0 and capsys.readouterr().out.strip() == f"landlab-sph {__version__}"
    parser = make_parser()
    helps = [parser.format_help()]
    for action in parser._subparsers._group_actions:
        helps += [p.format_help() for p in action.choices.values()]
    for text in helps:
        for markup in ("``", ":class:", ":func:", ":mod:", "~landlab"):
            assert markup not in text


def test_set_overrides_a_scene_value_and_is_checked_like_the_file(tmp_path, dem_file, capsys):  # noqa: F811
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump(tiny_scene(dem_file)))
    assert main(["check", str(path), "--set", "sph.mannings_n=-1"]) == 2
    assert "in scene: sph.mannings_n: expected a value >= 0.0, got -1" in capsys.readouterr().err
    assert main(["check", str(path), "--set", "sph.manings_n=0.04"]) == 2
    assert "sph.manings_n: unknown key" in capsys.readouterr().err
    assert main(["check", str(path), "--set", "sph.mannings_n"]) == 2
    assert "expected KEY=VALUE" in capsys.readouterr().err
    assert main(["check", str(path), "--set", "storm=3"]) == 2
    assert "storm: expected a mapping of keys" in capsys.readouterr().err
    out = tmp_path / "o"
    args = ["run", str(path), "--out", str(out), "--quiet", "--set", "run.duration_s=60",
            "--set", "sph.mannings_n=0.04", "--set", "infiltration.hydraulic_conductivity_m_per_s=1e-6"]
    assert main(args) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["simulated_time_s"] == 60.0 and 0.0 < summary["infiltrated_m3"] < summary["rain_m3"]
    scene = load_scene(path, ["sph.mannings_n=0.04", ("runoff.seed", 7)])
    assert scene["sph"]["mannings_n"] == 0.04 and scene["runoff"]["seed"] == 7


@pytest.mark.parametrize("duration", [1800.0, 3600.0 * 30, 3600.0 * 24 * 20])
def test_a_poisson_storm_sequence_spans_run_duration(duration):
    storm = {"kind": "poisson", "mean_storm_duration_h": 1.0, "mean_interstorm_duration_h": 24.0,
             "mean_storm_depth_mm": 10.0, "seed": 3}
    seq = storm_sequence(storm, duration)
    assert sum(s.duration + s.interstorm for s in seq) == pytest.approx(duration, rel=1e-12)
    assert all(s.duration >= 0.0 and s.interstorm >= 0.0 for s in seq)
    assert seq[0].rate > 0.0  # it starts with a storm
    with pytest.raises(SceneError, match=r"storm\.total_time_h: unknown key"):
        validate_scene({"dem": {"path": "x.asc"}, "storm": dict(storm, total_time_h=10.0)})


def test_a_poisson_run_lasts_run_duration(dem_file):  # noqa: F811
    scene = tiny_scene(dem_file, storm={"kind": "poisson", "mean_storm_duration_h": 0.01,
                                        "mean_interstorm_duration_h": 0.5, "mean_storm_depth_mm": 2.0, "seed": 1},
                       run={"duration_s": 7200.0, "coupling_step_s": 60.0, "flow_after_storm_s": 120.0})
    run = FloodRun(load_scene(scene))
    budget = run.run()
    assert run.time == pytest.approx(7200.0, rel=1e-12)
    assert abs(budget["relative_residual"]) < 1e-12
    assert np.count_nonzero(run.grid.status_at_node == NodeStatus.CLOSED) > 0


def test_a_cold_numba_cache_is_announced_before_the_first_step(tmp_path, dem_file, capsys, monkeypatch):  # noqa: F811
    from landlab_sph.engine._numba import is_cached
    from landlab_sph.job import cli
    from landlab_sph.surface import swe

    scene = tiny_scene(dem_file, run={"duration_s": 100.0, "coupling_step_s": 20.0})
    result, _ = run_scene(scene, None, quiet=True)  # compiled (or loaded) and cached by now
    assert result["particles_born"] > 0
    assert cli.kernels_cached("shallow_water")
    build = swe._solve_first.serial  # the build a scene below PARALLEL_FROM particles runs
    index = build._cache._cache_file._index_path
    monkeypatch.setattr(build._cache._cache_file, "_index_path", str(tmp_path / "none.nbi"))
    assert not is_cached(swe._solve_first) and not cli.kernels_cached("shallow_water")
    run_scene(scene, None, quiet=False)
    assert cli.COMPILING in capsys.readouterr().err
    monkeypatch.setattr(build._cache._cache_file, "_index_path", index)
    run_scene(scene, None, quiet=False)
    assert cli.COMPILING not in capsys.readouterr().err
