"""Registered figures: drawn from real computations, labelled with symbols and units."""
import numpy as np
import pytest

from polhode import cli, gallery


@pytest.mark.parametrize("name", sorted(gallery.FIGURES))
def test_figure_content(name):
    fig = gallery.draw(name)
    axes = fig.get_axes()
    assert axes
    assert all(ax.get_ylabel() for ax in axes) and any(ax.get_xlabel() for ax in axes)
    if name != "cones":                       # cones are drawn in unit directions of frame L
        labelled = [ax for ax in axes if "[" in ax.get_xlabel() or "[" in ax.get_ylabel()]
        assert labelled, "axis labels carry units"
    data = [ln.get_xydata() for ax in axes for ln in ax.get_lines()]
    assert data and all(np.all(np.isfinite(d)) for d in data)
    # curves with many samples, or surfaces (the cones, the ellipsoids)
    assert any(len(d) > 10 for d in data) or any(ax.collections for ax in axes)


def test_figure_cli(tmp_path, capsys):
    out = tmp_path / "cones.svg"
    assert cli.main(["figure", "cones", "-o", str(out)]) == 0
    assert out.read_text().lstrip().startswith("<?xml")
    assert cli.main(["figure", "--list"]) == 0
    assert "polhodes" in capsys.readouterr().out
    assert cli.main(["figure", "nonexistent"]) == 2
