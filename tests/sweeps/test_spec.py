"""SPEC files: axes, units, seeded draws, one-line errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from siro.description.silo import default_silo
from siro.simulation.metric_layout import WALL_METRIC_NAMES
from siro.sweeps.spec import SpecError, load_spec, spec_from_text

#: After the opening: four random axes, three of them robot keys, sharing one dimension of 50 samples.
RANDOM_AXES = """
[axes."cable.length"]
uniform = [3.0, 7.0]
[axes."platform.mass"]
normal = [80.0, 2.0]
[axes."arms.release_angle"]
latin_hypercube = [1.0, 5.0]
[axes."arms.length"]
latin_hypercube = [1.0, 2.0]
[random]
samples = 50
seed = 3
"""


@pytest.fixture(scope="module")
def base(sweep_spec_text):
    """Eight runs of 3 s: theta0 on 4 points, psi0 on 2."""
    return sweep_spec_text(duration=3.0, theta0_points=4, psi0=(-10.0, 10.0))


@pytest.fixture(scope="module")
def random_text(base):
    return base + RANDOM_AXES


def test_grid_and_list_axes_form_a_product_in_radians(base):
    spec = spec_from_text(base)
    assert spec.dims == ("theta0", "psi0") and spec.shape == (4, 2) and spec.n_runs == 8
    theta0, psi0 = spec.axes
    assert np.allclose(theta0.values, np.radians([0.0, 2.0, 4.0, 6.0]), rtol=0, atol=1e-15)
    assert theta0.unit == "rad"
    last = spec.run_spec(7)
    assert last.theta0 == theta0.values[3] and last.psi0 == psi0.values[1]
    assert spec.run_spec(1).theta0 == 0.0 and spec.run_spec(1).psi0 == psi0.values[1]
    assert last.duration == 3.0 and last.sample_rate == 100.0
    # atol follows rtol as on the command line
    assert last.solver.rtol == 1e-9 and last.solver.atol == min(1e-12, 1e-9 * 1e-2)


def test_random_axes_share_one_sample_dimension_and_are_reproducible(random_text):
    spec = spec_from_text(random_text)
    assert spec.dims == ("theta0", "psi0", "sample") and spec.shape == (4, 2, 50)
    again = spec_from_text(random_text)
    for axis, other in zip(spec.random_axes, again.random_axes):
        assert np.array_equal(axis.values, other.values)
    other_seed = spec_from_text(random_text.replace("seed = 3", "seed = 4"))
    assert not np.array_equal(spec.random_axes[0].values, other_seed.random_axes[0].values)
    assert spec.digest == again.digest != other_seed.digest
    length, mass, release, arm = spec.random_axes
    assert length.values.min() >= 3.0 and length.values.max() <= 7.0
    assert abs(mass.values.mean() - 80.0) < 4 * 2.0 / math.sqrt(50)
    # a Latin hypercube puts exactly one draw in each of the 50 strata, on every axis
    for axis, (low, high) in ((release, (1.0, 5.0)), (arm, (1.0, 2.0))):
        strata = np.floor((axis.values - low) / (high - low) * 50).astype(int)
        assert sorted(strata) == list(range(50))
    run = spec.run_spec(spec.n_runs - 1)
    assert dict(run.changes) == {"cable.length": length.values[-1], "platform.mass": mass.values[-1],
                                 "arms.release_angle": release.values[-1], "arms.length": arm.values[-1]}


def test_robot_keys_stay_in_robot_file_units_and_text_keys_take_lists():
    spec = spec_from_text('[axes."arms.stop_angle"]\nvalues = [90.0, 100.0]\n'
                          '[axes."contact.model"]\nvalues = ["rigid", "compliant"]\n')
    assert dict(spec.run_spec(3).changes) == {"arms.stop_angle": 100.0, "contact.model": "compliant"}
    assert spec.axes[0].unit == "robot file units"


def test_a_relative_robot_path_is_taken_from_the_spec_folder(base, tmp_path, robot_file):
    robot_file("r.toml", **{"cable.length": 4.0})
    (tmp_path / "s.toml").write_text('robot = "r.toml"\n' + base)
    assert load_spec(tmp_path / "s.toml").robot.cable.length == 4.0


def test_the_silo_is_read_from_the_spec_folder_and_its_content_decides_the_digest(base, tmp_path, silo_text):
    narrow = silo_text(**{"cylinder.diameter": 3.8})
    (tmp_path / "narrow.toml").write_text(narrow)
    (tmp_path / "s.toml").write_text('silo = "narrow.toml"\n' + base)
    spec = load_spec(tmp_path / "s.toml")
    assert spec.template.silo.cylinder.diameter == 3.8 and spec.template.wall
    # a comment is not content; a key is
    (tmp_path / "narrow.toml").write_text("# the same silo\n" + narrow)
    assert load_spec(tmp_path / "s.toml").digest == spec.digest
    (tmp_path / "narrow.toml").write_text(silo_text(**{"cylinder.diameter": 3.8, "cylinder.wall_friction": 0.6}))
    assert load_spec(tmp_path / "s.toml").digest != spec.digest
    # the built-in silo, named or by default, and free space
    default, free = spec_from_text(base), spec_from_text("wall = false\n" + base)
    assert default.template.silo == default_silo() and free.template.silo is None and not free.template.wall
    (tmp_path / "default.toml").write_text(default_silo().to_toml())
    (tmp_path / "d.toml").write_text('silo = "default.toml"\n' + base)
    assert load_spec(tmp_path / "d.toml").digest == default.digest
    assert len({spec.digest, default.digest, free.digest}) == 3


def test_the_default_metrics_include_the_wall_metrics_and_names_select_them(base):
    assert set(WALL_METRIC_NAMES) <= set(spec_from_text(base).metrics)
    chosen = spec_from_text(base + '[metrics]\nnames = ["min_wall_clearance", "peak_wall_force"]\n')
    assert chosen.metrics == ("min_wall_clearance", "peak_wall_force")


def test_metrics_and_outputs(base):
    spec = spec_from_text(base + '[metrics]\nnames = ["opening_time", "lyapunov"]\nimpacts = 2\n'
                          '[metrics.lyapunov]\nduration = 5.0\ninterval = 1.0\n[output]\ntrajectories = true\n')
    assert spec.metrics == ("opening_time", "lyapunov")
    assert spec.outputs.impacts == 2 and spec.outputs.trajectories
    assert spec.outputs.lyapunov.duration == 5.0 and spec.outputs.lyapunov.perturbation == 1e-8
    assert spec_from_text(base).outputs.lyapunov is None


@pytest.mark.parametrize("edit, key, words", [
    (lambda base: "bogus = 1\n" + base, "bogus", "unknown key"),
    (lambda base: base.replace("duration = 3.0", "duration = -3.0"), "duration", "positive"),
    (lambda base: base.replace("grid = [0.0, 6.0, 4]", "grid = [0.0, 6.0, 0]"), "axes.theta0.grid", "integer >= 1"),
    (lambda base: base.replace("grid = [0.0, 6.0, 4]", "grid = [0.0, 6.0]"), "axes.theta0.grid", "[start, stop"),
    (lambda base: base.replace("values = [-10.0, 10.0]", "values = [1.0, 1.0]"), "axes.psi0.values", "distinct"),
    (lambda base: base.replace("values = [-10.0, 10.0]", "uniform = [1.0, 0.0]"), "axes.psi0.uniform",
     "low must be below"),
    (lambda base: base + '[axes.cable.length]\ngrid = [1, 2, 3]\n', 'axes."cable"', "quote robot keys"),
    (lambda base: base + '[axes."arms.colour"]\nvalues = [1.0]\n', 'axes."arms.colour"', "nor a robot key"),
    (lambda base: base + '[axes."contact.model"]\ngrid = [0, 1, 2]\n', 'axes."contact.model".grid', "takes text"),
    (lambda base: base + '[axes."cable.length"]\nnormal = [5.0, 0.0]\n[random]\nsamples = 4\n',
     'axes."cable.length".normal', "standard deviation"),
    (lambda base: base + '[axes."cable.length"]\nuniform = [3.0, 7.0]\n', "random.samples", ">= 1"),
    (lambda base: base.replace("rtol = 1e-9", "rtol = 1e-20"), "solver", "solver.rtol"),
    (lambda base: base.replace("rtol = 1e-9", "steps = 3"), "solver.steps", "unknown key"),
    (lambda base: 'arms = "both"\n' + base, "arms", "independent"),
    (lambda base: 'model = "paper"\n' + base, "arms", "symmetric"),
    (lambda base: base + '[metrics]\nnames = ["speed"]\n', "metrics.names", "not a metric"),
    (lambda base: base + '[metrics.lyapunov]\nduration = 5.0\n', "metrics.lyapunov", "needs"),
    (lambda base: base + '[output]\ntrajectories = "yes"\n', "output.trajectories", "true or false"),
    (lambda base: "[solver]\nrtol = 1e-9\n", "axes", "at least one axis"),
    (lambda base: 'robot = "missing.toml"\n' + base, "robot", "missing.toml"),
])
def test_a_broken_rule_is_one_line_naming_key_value_and_rule(base, edit, key, words):
    with pytest.raises(SpecError) as caught:
        spec_from_text(edit(base))
    message = str(caught.value)
    assert caught.value.key == key
    assert "\n" not in message and words in message and "=" in message


def test_unreadable_and_invalid_toml(tmp_path):
    with pytest.raises(SpecError, match="cannot be read"):
        load_spec(tmp_path / "none.toml")
    (tmp_path / "bad.toml").write_text("x = [")
    with pytest.raises(SpecError, match="not valid TOML"):
        load_spec(tmp_path / "bad.toml")


def test_the_example_spec_is_valid():
    import pathlib

    spec = load_spec(pathlib.Path(__file__).parents[2] / "examples" / "sweep_spec.toml")
    assert spec.dims == ("theta0", "psi0", "sample") and spec.n_runs == 13 * 3 * 8
    assert spec.template.duration == 20.0 and spec.template.solver.rtol == 1e-9
