"""Results for the Python ecosystem: xarray datasets (with NetCDF through xarray) and inline
rendering in a notebook.

Independent checks: every variable of a dataset against the array or method it came from
(``Trajectory.q``, ``angular_momentum("inertial")``, ``energy()``, the batch fields), its units
and frames against docs/conventions.md, a NetCDF round trip read back by xarray; the notebook's
HTML against the viewer page it must embed, rendered by a real IPython shell.
"""
from __future__ import annotations

import html
import re
import sys

import numpy as np
import pytest

import polhode
from polhode import batch
from polhode.models.spring_mass_damper import SpringMassDamper
from polhode.units import rpm

xr = pytest.importorskip("xarray")


@pytest.fixture(scope="module")
def dual_spin_run():
    sc = polhode.Spacecraft([12.0, 30.0, 20.0], name="dual spin",
                            wheels=[polhode.Wheel([0, 0, 1], 2.0, rpm(400))],
                            damper=polhode.FuelBall(1.0, 0.5))
    return polhode.simulate(sc, [0.05, 0.02, 1.0], 30.0, sample_dt=0.05)


def test_trajectory_dataset_holds_the_run(dual_spin_run, tmp_path):
    tr = dual_spin_run
    ds = tr.to_xarray()
    assert ds.sizes["time"] == len(tr)
    assert ds["time"].attrs["units"] == "s"
    assert np.array_equal(ds["q"].values, tr.q)
    assert list(ds["quaternion_component"].values) == ["q0", "q1", "q2", "q3"]
    assert np.array_equal(ds["omega"].sel(axis=3).values, tr.omega[:, 2])
    assert ds["omega"].attrs == {"units": "rad/s", "long_name": "body rate omega_BN_B",
                                 "frame": "B"}
    assert np.array_equal(ds["angular_momentum"].values, tr.angular_momentum("inertial"))
    assert ds["angular_momentum"].attrs["frame"] == "N"
    assert np.array_equal(ds["energy"].values, tr.energy())
    assert np.array_equal(ds["wheel_speed"].sel(wheel=1).values, tr.wheel_speed[:, 0])
    assert np.array_equal(ds["damper_rate"].values, tr.damper_rate)
    assert np.array_equal(ds["dissipated"].values, tr.dissipated())
    assert "gimbal_angle" not in ds and "device_states" not in ds
    assert ds.attrs["spacecraft"] == "dual spin" and ds.attrs["method"] == "dop853"
    assert "scalar first" in ds.attrs["conventions"]
    ds.to_netcdf(tmp_path / "t.nc", engine="scipy")
    with xr.open_dataset(tmp_path / "t.nc", engine="scipy") as back:
        assert np.array_equal(back["omega"].values, tr.omega)
        assert back["omega"].attrs["frame"] == "B"


def test_trajectory_dataset_names_device_states():
    sc = polhode.Spacecraft([12.0, 30.0, 20.0], devices=[
        SpringMassDamper((1, 0, 0), (0, 0.5, 0.2), 2.0, 30.0, 0.4, x0=0.01)])
    tr = polhode.simulate(sc, [0.0, 0.0, 0.6], 2.0, sample_dt=0.5)
    ds = tr.to_xarray()
    assert list(ds["device_state"].values) == ["device1_x", "device1_v"]
    assert np.array_equal(ds["device_states"].values, tr.device_states)


def test_batch_dataset():
    sc = polhode.Spacecraft([12.0, 30.0, 20.0])
    omega0 = np.array([[0.1, 0.0, 1.0], [0.0, 0.1, 1.0], [0.2, 0.1, 0.9]])
    res = batch.simulate(sc, omega0, 5.0, dt=0.01)
    ds = res.to_xarray()
    assert ds.sizes["run"] == 3
    for k, v in res.data.items():
        assert np.array_equal(ds[k].values, v, equal_nan=True)
        assert ds[k].attrs["units"] is not None
    assert "scalar first" in ds.attrs["conventions"]


def test_missing_xarray_is_named(dual_spin_run, monkeypatch):
    monkeypatch.setitem(sys.modules, "xarray", None)       # import xarray -> ImportError
    with pytest.raises(ImportError, match=r"Trajectory.to_xarray needs the optional package "
                                          r"'xarray' \(pip install 'polhode\[xarray\]'\)"):
        dual_spin_run.to_xarray()


# ------------------------------------------------------------------------------ notebook
def _shell():
    pytest.importorskip("IPython")
    from IPython.core.interactiveshell import InteractiveShell

    return InteractiveShell.instance()


def test_trajectory_renders_as_its_viewer_in_ipython(dual_spin_run):
    from polhode import notebook, viewer

    shell = _shell()
    assert notebook.register(shell)
    formats, _ = shell.display_formatter.format(dual_spin_run)
    page = formats["text/html"]
    assert "<table>" in page and "dual spin" in page
    srcdoc = re.search(r'<iframe [^>]*sandbox="allow-scripts"[^>]*srcdoc="([^"]*)"', page)
    assert srcdoc is not None
    assert html.unescape(srcdoc.group(1)) == viewer.html(dual_spin_run)
    assert "text/markdown" in formats           # the plain table stays for other front ends


def test_undersampled_trajectory_says_why_there_is_no_view():
    from polhode import notebook

    sc = polhode.Spacecraft([10.0, 12.0, 15.0])      # a tumble sampled too coarsely
    tr = polhode.simulate(sc, [0.5, 3.0, 0.5], 20.0, method="exact", sample_dt=1.0)
    out = notebook.trajectory_html(tr)
    assert "<iframe" not in out and "No 3-D view:" in out and "sample step of at most" in out


def test_report_renders_its_summary():
    from polhode import report

    rep = report.build(simulations=False)
    out = rep._repr_html_()
    assert out.startswith('<div class="polhode-report">')
    assert "Stability report:" in out and "<b>verdict</b>" in out   # the assessment's
    assert "<script" not in out and "<img" not in out
