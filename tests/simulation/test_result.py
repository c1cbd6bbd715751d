"""Result files: exact columns, round trips, atomic writes."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from siro.description import default_robot
from siro.simulation import COLUMNS, read_result, simulate


@pytest.fixture(scope="module")
def result():
    return simulate(default_robot(), theta0=math.radians(2.5), duration=2.0, sample_rate=100.0)


@pytest.mark.parametrize("suffix", [".csv", ".nc", ".parquet"])
def test_write_and_read_back(result, tmp_path, suffix):
    path = tmp_path / f"run{suffix}"
    events_path = result.write(path)
    assert events_path == tmp_path / "run.events.json"
    back = read_result(path)
    rtol = 1e-11 if suffix == ".csv" else 0.0
    np.testing.assert_allclose(back.states, result.states, rtol=rtol, atol=1e-12 if rtol else 0.0)
    np.testing.assert_allclose(back.time, result.time, rtol=rtol)
    assert back.events == result.events
    assert back.robot == result.robot
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([path.name, events_path.name])


def test_csv_has_exactly_the_documented_columns(result, tmp_path):
    path = tmp_path / "run.csv"
    result.write(path)
    assert path.read_text().splitlines()[0] == ",".join(COLUMNS)
    table = np.loadtxt(path, delimiter=",", skiprows=1)
    assert np.array_equal(table[:, 0], np.arange(201) / 100.0)


def test_events_file_describes_each_event(result, tmp_path):
    path = tmp_path / "run.csv"
    document = json.loads(result.write(path).read_text())
    kinds = {e["kind"] for e in document["events"]}
    assert kinds <= {"stop_hit", "lock", "unlock"} and "stop_hit" in kinds
    first = document["events"][0]
    assert set(first) == {"time", "kind", "arm", "stop", "state_before", "state_after", "energy_lost"}
    assert document["robot"]["cable"]["length"] == 5.0


def test_unknown_extension_writes_nothing(result, tmp_path):
    with pytest.raises(ValueError, match="extension"):
        result.write(tmp_path / "run.xlsx")
    assert list(tmp_path.iterdir()) == []


def test_dataset_carries_units_and_the_robot(result):
    dataset = result.to_dataset()
    assert dataset["psi"].attrs["units"] == "rad"
    assert dataset["energy"].attrs["units"] == "J"
    assert "hinge_depth" in dataset.attrs["robot_toml"]
