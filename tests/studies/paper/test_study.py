"""The paper's study on coarse settings: every claim is computed from the study's own runs."""

from __future__ import annotations

import math

import pytest

from siro.description import default_robot
from siro.studies.paper.claims import VARIANTS, check_claims
from siro.studies.paper.study import (
    DEG,
    FIGURE_THETA0,
    Case,
    figure_cases,
    quick_settings,
    run_study,
)


@pytest.fixture(scope="module")
def study():
    return run_study(default_robot(), quick_settings())


def test_every_figure_case_is_run(study):
    assert set(study.runs) == set(figure_cases())
    for case, result in study.runs.items():
        assert result.arms == case.arms and result.model == case.model
        assert result.robot.contact.model == case.contact
        assert result.initial.theta == case.theta0


def test_claim_values_are_the_studys_numbers(study):
    claims = {claim.claim.split(" ")[1]: claim for claim in check_claims(study)}
    opening = claims["arms'"]
    for arms, contact in VARIANTS:
        expected = study.run_metrics[Case(FIGURE_THETA0[0], arms, contact)].opening_time
        assert opening.values[f"{arms} / {contact}"] == f"{expected:.2f} s"
        assert opening.agrees[f"{arms} / {contact}"] == (abs(expected - 1.4) <= 0.2)


def test_verdicts_summarise_the_variants(study):
    for claim in check_claims(study):
        assert set(claim.values) == set(claim.agrees)
        answers = set(claim.agrees.values())
        assert claim.verdict == ("yes" if answers == {True} else "no" if answers == {False} else "partly")
        assert claim.reason


def test_fixed_arm_claim_uses_the_fixed_arm_run(study):
    fixed = next(c for c in check_claims(study) if "fixed arms" in c.claim)
    peak = study.run_metrics[Case(FIGURE_THETA0[1], "fixed", "rigid")].peak_psi_after_opening / DEG
    assert fixed.values["fixed arms"] == f"{peak:.1f} deg"
    assert fixed.agrees["fixed arms"] == (peak <= 5.0)


def test_sweeps_and_maps_cover_the_requested_grids(study):
    settings = study.settings
    assert study.theta_sweep.theta0.size == settings.theta0_values.size
    assert list(study.theta_sweep.arms.values) == ["independent", "symmetric"]
    for key, data in study.maps.items():
        assert data.peak_psi_after_opening.shape == (settings.map_points, settings.map_points)
        assert (data.error == "").all(), key
    assert study.lyapunov.exponent.size == settings.lyapunov_theta0.size
    assert all(math.isfinite(float(v)) for v in study.lyapunov.exponent)


def test_damping_preset_attenuates_the_swing(study):
    from siro.studies.paper.claims import attenuation_ratio

    assert attenuation_ratio(study.damped_runs["damped"]) < 0.7 < attenuation_ratio(study.damped_runs["undamped"])


def test_maps_file_holds_each_map_over_its_two_grids(study, tmp_path):
    import numpy as np
    import xarray as xr

    from siro.studies.paper.figures import maps_figure
    from siro.studies.paper.study import MAP_AXES

    maps_figure(study, tmp_path)
    points = study.settings.map_points
    with xr.open_dataset(tmp_path / "data" / "maps.nc") as written:
        assert len(written.data_vars) == len(MAP_AXES)
        np.testing.assert_allclose(written.theta0, np.linspace(0.0, 6.0, points) * DEG, rtol=1e-12)
        assert written.theta0.attrs["units"] == "rad"
        for key, (_, (low, high)) in MAP_AXES.items():
            dim = key.replace(".", "_")
            peak = written[f"peak_psi_after_opening_by_{dim}"]
            assert peak.dims == ("theta0", dim) and peak.attrs["units"] == "rad"
            # the design grid in robot file units: degrees for the release angle, metres, a ratio
            np.testing.assert_allclose(peak[dim], np.linspace(low, high, points), rtol=1e-12)
            assert peak[dim].attrs["units"] == {"arms_release_angle": "deg", "cable_length": "m",
                                                 "contact_restitution": "1"}[dim]
            computed = study.maps[key].peak_psi_after_opening.transpose("theta0", key)
            np.testing.assert_array_equal(peak.values, computed.values)
