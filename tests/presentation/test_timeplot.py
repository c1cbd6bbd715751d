"""The time plot leaves the user's matplotlib backend alone and draws where it is told."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

import siro


@pytest.fixture(scope="module")
def run():
    return siro.simulate(siro.default_robot(), theta0=math.radians(2.5), duration=2.0, sample_rate=200.0)


def test_plotting_and_importing_every_figure_module_keep_the_backend():
    code = (
        "import matplotlib\n"
        "matplotlib.use('pdf')\n"
        "import siro, siro.presentation.animation, siro.studies.paper.figures, siro.studies.operation.figures\n"
        "import siro.cli.app\n"
        "siro.simulate(siro.default_robot(), theta0=0.04, duration=0.5).plot()\n"
        "assert matplotlib.get_backend() == 'pdf', matplotlib.get_backend()\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_one_axes_gets_theta_and_psi(run):
    from matplotlib.figure import Figure

    axis = Figure().subplots()
    figure = run.plot(ax=axis)
    assert figure is axis.figure
    theta, psi = axis.get_lines()[:2]
    np.testing.assert_array_equal(theta.get_ydata(), np.rad2deg(run["theta"]))
    np.testing.assert_array_equal(psi.get_ydata(), np.rad2deg(run["psi"]))


def test_three_axes_get_the_angles_the_rate_and_the_arms(run):
    from matplotlib.figure import Figure

    axes = Figure().subplots(3, 1)
    run.plot(ax=axes)
    np.testing.assert_array_equal(axes[1].get_lines()[0].get_ydata(), np.rad2deg(run["psi_dot"]))
    np.testing.assert_array_equal(axes[2].get_lines()[1].get_ydata(), np.rad2deg(run["alpha2"]))
    impacts = sum(event.kind == "stop_hit" for event in run.events)
    assert impacts > 0
    # one vertical line per impact, after the two arm curves
    assert len(axes[2].get_lines()) == 2 + impacts


def test_two_axes_are_refused(run):
    from matplotlib.figure import Figure

    with pytest.raises(ValueError, match="one Axes or three"):
        run.plot(ax=Figure().subplots(2, 1))


def test_a_file_figure_stays_out_of_pyplot(run, tmp_path):
    import matplotlib.pyplot as plt

    before = plt.get_fignums()
    run.plot(tmp_path / "run.png")
    assert plt.get_fignums() == before
    assert (tmp_path / "run.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
