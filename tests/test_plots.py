"""``--plot DIR``: the error over time and the stick-figure strip, as PNG files."""

import sys

import numpy as np
import pytest

from arms_animation.cli import plots
from arms_animation.core import pipeline
from arms_animation.core.errors import ArmsAnimationError


def trial(up_axis=2, frames=120):
    """A lifting motion walking along a horizontal axis, measured with a little noise."""
    a = pipeline.build("lifting", frames=frames)
    fitted = a.positions.copy()
    if up_axis == 1:  # a Y-up lab: (x, y, z) -> (x, z, -y)
        fitted = np.stack([fitted[..., 0], fitted[..., 2], -fitted[..., 1]], axis=-1)
    fitted[..., 0] += np.linspace(0, 1.5, frames)[:, None]
    measured = fitted + np.random.default_rng(3).normal(0, 0.003, fitted.shape)
    measured[40:50, 8] = np.nan  # the head lost for a while
    return fitted, measured


@pytest.mark.parametrize(("up", "axis"), [("+Z", 2), ("+Y", 1)])
def test_two_pngs_are_written_into_a_new_directory(tmp_path, up, axis):
    pytest.importorskip("matplotlib")
    from matplotlib.image import imread

    fitted, measured = trial(axis)
    written = plots.write_plots(tmp_path / "plots", fitted, measured, 100.0, up=up,
                                title="walk")
    assert [p.name for p in written] == ["error.png", "sticks.png"]
    for path in written:
        image = imread(path)
        assert image.shape[0] > 400 and image.shape[1] > 600
        assert image[..., :3].std() > 0.05  # something is drawn, not a blank canvas
    assert sorted(p.name for p in (tmp_path / "plots").iterdir()) == ["error.png", "sticks.png"]


def test_a_trial_with_nothing_measured_still_plots(tmp_path):
    pytest.importorskip("matplotlib")
    fitted, measured = trial()
    fitted[:] = np.nan
    measured[:] = np.nan
    assert len(plots.write_plots(tmp_path, fitted, measured, 50.0)) == 2


def test_missing_matplotlib_is_one_clear_line_and_nothing_is_written(tmp_path, monkeypatch):
    for name in [m for m in sys.modules if m == "matplotlib" or m.startswith("matplotlib.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib fails
    fitted, measured = trial()
    with pytest.raises(ArmsAnimationError) as error:
        plots.write_plots(tmp_path / "plots", fitted, measured, 100.0)
    message = str(error.value)
    assert "matplotlib" in message and "arms-animation[plot]" in message and "\n" not in message
    assert not (tmp_path / "plots").exists()


def test_an_unknown_vertical_is_refused(tmp_path):
    pytest.importorskip("matplotlib")
    fitted, measured = trial()
    with pytest.raises(ArmsAnimationError, match="up axis 'up'"):
        plots.write_plots(tmp_path / "plots", fitted, measured, 100.0, up="up")
    assert not (tmp_path / "plots").exists()


def test_segments_to_unmeasured_joints_are_drawn_apart_from_measured_ones(tmp_path):
    pytest.importorskip("matplotlib")
    from matplotlib.image import imread

    fitted, measured = trial()
    measured[:, 7:9] = np.nan  # neck and head never measured: the fit's guess
    grey = []
    for name, seen in (("all", trial()[1]), ("guessed", measured)):
        (sticks,) = [p for p in plots.write_plots(tmp_path / name, fitted, seen, 100.0)
                     if p.name == "sticks.png"]
        pixels = np.round(imread(sticks)[..., :3] * 255)
        grey.append(int(np.all(pixels == 153, axis=-1).sum()))  # #999999
    assert grey[1] > grey[0] + 200


def test_the_error_plot_names_both_rmse_figures_as_fit_prints_them(tmp_path, trial):
    """One figure, one name: error.png's title says what ``fit`` says, limb joints and all."""
    import subprocess

    from arms_animation.core.c3d import read_c3d
    from arms_animation.core.fit import fit

    printed = subprocess.run([sys.executable, "-m", "arms_animation", "fit", str(trial), "-o",
                              str(tmp_path / "fit.c3d")], capture_output=True, text=True,
                             timeout=120)
    assert printed.returncode == 0, printed.stderr
    (line,) = [row for row in printed.stdout.splitlines() if row.startswith("RMSE ")]
    result = fit(read_c3d(trial))
    error_mm = 1000.0 * np.linalg.norm(result.animation.positions - result.centres.positions,
                                       axis=-1)
    assert plots.rmse_summary(error_mm) == line
    assert "over the limb joints" in line and "over all" in line
