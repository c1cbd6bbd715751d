"""The paper's study on coarse settings: the claims' numbers are the study's own, the maps' file keeps them."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
import xarray as xr

from siro.description import default_robot
from siro.description.silo import default_silo
from siro.presentation.document import to_markdown
from siro.studies.paper.claim_numbers import attenuation_ratio, claim_numbers
from siro.studies.paper.claims import (
    NOT_EVALUATED,
    NOT_REPRODUCED,
    PAPER_VARIANT,
    PARTLY,
    REPRODUCED,
    check_claims,
    variant_name,
)
from siro.studies.paper.report import build_document
from siro.studies.paper.silo_figures import maps_figure
from siro.studies.paper.study import (
    ARM_MODES,
    DEG,
    FIGURE_THETA0,
    MAP_AXES,
    VARIANTS,
    Case,
    figure_cases,
    quick_settings,
    run_study,
)


@pytest.fixture(scope="module")
def study():
    return run_study(default_robot(), quick_settings())


def test_every_figure_case_is_run_in_free_space_and_the_rigid_body_ones_in_the_silo_too(study):
    assert set(study.runs) == set(figure_cases())
    assert set(study.silo_runs) == {case for case in figure_cases() if case.model == "rigid-body"}
    for runs, silo in ((study.runs, None), (study.silo_runs, study.silo)):
        for case, result in runs.items():
            assert result.arms == case.arms and result.model == case.model
            assert result.robot.contact.model == case.contact
            assert result.initial.theta == case.theta0
            assert result.silo == silo
    assert study.silo == default_silo()


def test_claim_numbers_are_read_from_the_runs(study):
    numbers = claim_numbers(study)
    for arms, contact in VARIANTS:
        variant = numbers.variants[arms, contact]
        # the later arm's first shoulder hit, read here from the events rather than the metrics
        run = study.runs[Case(FIGURE_THETA0[0], arms, contact)]
        first_hits = {arm: min(e.time for e in run.events if e.kind == "stop_hit" and e.stop == "shoulder"
                               and e.involves(arm)) for arm in (1, 2)}
        assert variant.opening_time == max(first_hits.values())
        assert variant.arm_openings == (first_hits[1], first_hits[2])
        larger = study.runs[Case(FIGURE_THETA0[1], arms, contact)]
        hit = next(e for e in larger.events if e.kind == "stop_hit" and e.stop == "shoulder")
        assert variant.rate_after_impact == abs(hit.state_after["psi_dot"])
        # psi_dot starts at 0 and moves during the opening
        assert 0.0 < variant.rate_during_opening < math.inf
    # the fixed-arm run starts at theta0 at rest: its largest |theta| is at least that
    assert numbers.fixed_theta >= FIGURE_THETA0[1] - 1e-12
    np.testing.assert_array_equal(numbers.exponent, study.lyapunov.exponent.values)
    assert numbers.stops == study.robot.contact.model == "rigid"


def test_each_claim_is_judged_on_the_papers_variant(study):
    for claim in check_claims(claim_numbers(study)):
        assert claim.parts and claim.reason and claim.run
        assert claim.verdict in (REPRODUCED, NOT_REPRODUCED, PARTLY, NOT_EVALUATED)
        if claim.variants:
            assert set(claim.variants) == {variant_name(*variant) for variant in VARIANTS}
            assert claim.variants[variant_name(*PAPER_VARIANT)] == claim.parts


def test_sweeps_and_maps_cover_the_requested_grids(study):
    settings = study.settings
    assert study.theta_sweep.theta0.size == settings.theta0_values.size
    assert list(study.theta_sweep.arms.values) == list(ARM_MODES)
    assert list(study.free_theta_sweep.arms.values) == list(study.psi_sweep.arms.values) == ["independent",
                                                                                           "symmetric"]
    # the silo's runs measure a clearance, the free ones none
    assert np.isfinite(study.theta_sweep.min_wall_clearance.sel(arms="independent")).all()
    assert np.isnan(study.free_theta_sweep.min_wall_clearance).all()
    robot = study.robot.to_dict()
    for key, data in study.maps.items():
        section, _, name = key.rpartition(".")
        own = robot[section][name]
        # the map's grid holds the robot's own value beside the requested range
        expected = np.union1d(np.linspace(*MAP_AXES[key][1], settings.map_points), [own])
        np.testing.assert_array_equal(data[key].values, expected)
        assert data.peak_psi_after_opening.shape == (settings.map_points, expected.size)
        assert own in data[key].values
        assert (data.error == "").all(), key
    assert study.lyapunov.exponent.size == settings.lyapunov_theta0.size
    assert all(math.isfinite(float(v)) for v in study.lyapunov.exponent)


def test_damping_preset_attenuates_the_swing(study):
    assert attenuation_ratio(study.damped_runs["damped"]) < 0.7 < attenuation_ratio(study.damped_runs["undamped"])


def test_maps_file_holds_each_map_over_its_two_grids(study, tmp_path):
    maps_figure(study, tmp_path)
    points = study.settings.map_points
    with xr.open_dataset(tmp_path / "data" / "maps.nc") as written:
        assert len(written.data_vars) == 2 * len(MAP_AXES)
        np.testing.assert_allclose(written.theta0, np.linspace(0.0, 6.0, points) * DEG, rtol=1e-12)
        assert written.theta0.attrs["units"] == "rad"
        for key in MAP_AXES:
            dim = key.replace(".", "_")
            for name, unit in (("peak_psi_after_opening", "rad"), ("wall_contacts", "1")):
                written_map = written[f"{name}_by_{dim}"]
                assert written_map.dims == ("theta0", dim) and written_map.attrs["units"] == unit
                # the design grid in robot file units: degrees for the release angle, metres, a ratio
                np.testing.assert_allclose(written_map[dim], study.maps[key][key], rtol=1e-12)
                assert written_map[dim].attrs["units"] == {"arms_release_angle": "deg", "cable_length": "m",
                                                           "contact_restitution": "1"}[dim]
                computed = study.maps[key][name].transpose("theta0", key)
                np.testing.assert_array_equal(written_map.values, computed.values)


def test_report_text_prints_its_numbers_with_their_units(study, tmp_path):
    markdown = to_markdown(build_document(study, tmp_path, animation=None, elapsed=0.0))
    # the modes text gives the lower mode's frequency at release and at the stop, not "the amount shown"
    lower = study.modes_alpha.frequency.sel(mode=0)
    assert f"from {float(lower[0]):.3f} Hz at release to {float(lower[-1]):.3f} Hz at the stop" in markdown
    assert "amount shown" not in markdown
    # a ratio prints bare, a length and an angle with their units
    restitution = study.maps["contact.restitution"]["contact.restitution"].values
    assert f"| restitution = {restitution[2]:.3g} |" in markdown
    assert not re.search(r"restitution = [\d.]+ 1\b", markdown)
    assert "| cable length = 1 m |" in markdown and "| release angle = 0.5 deg |" in markdown
    # every verdict is one of the four words
    claims = markdown[markdown.index("| paper (§4) | criterion | siro's run"):]
    rows = claims[:claims.index("\n\n")].splitlines()[2:]
    assert len(rows) == len(check_claims(claim_numbers(study)))
    assert {row.split(" | ")[4] for row in rows} <= {REPRODUCED, NOT_REPRODUCED, PARTLY, NOT_EVALUATED}


def test_a_robot_whose_arms_open_after_the_figure_runs_leaves_their_claims_unjudged():
    # 120 N m s/rad at the arm hinges slows the opening from 1.5 s to past the quick
    # figure runs' 6 s; the 20 s damped runs and the sweeps still open.
    robot = default_robot().replace(**{"damping.arms": 120.0})
    slow = run_study(robot, quick_settings())
    assert math.isnan(slow.run_metrics[Case(FIGURE_THETA0[0], *PAPER_VARIANT)].opening_time)
    claims = {claim.claim: claim for claim in check_claims(claim_numbers(slow))}
    unjudged = {text for text, claim in claims.items() if claim.verdict == NOT_EVALUATED}
    assert unjudged == {text for text in claims if "opening takes" in text or "Fig 4" in text or "Fig 5" in text
                        or "Fig 7" in text}
    for text in unjudged:
        assert claims[text].parts[0].value == "not computed: an arm does not reach its shoulder within the 6 s run"
    # the others are still judged on runs that open
    assert claims["... and attenuates after several periods of oscillations."].parts[0].holds is not None


def test_report_opens_with_the_summary_and_names_its_silo(study, tmp_path):
    from siro.studies.paper.summary import summary_numbers, summary_sentences

    markdown = to_markdown(build_document(study, tmp_path, animation=None, elapsed=0.0))
    sections = markdown.split("\n## ")[1:]
    assert sections[0].startswith("1. The answer first")
    paragraphs = [block.strip() for block in sections[0].split("\n\n")[1:] if block.strip()]
    assert paragraphs == list(summary_sentences(summary_numbers(study)))
    silo = study.silo
    wall = next(section for section in sections if section.startswith("2. The robot against the silo wall"))
    for words in (f"cylinder.diameter = {silo.cylinder.diameter:g} m",
                  f"lifting_arm.pivot_offset = {silo.lifting_arm.pivot_offset:g} m",
                  f"restitution {silo.wall.restitution:g} (wall.restitution)",
                  f"Coulomb friction {silo.cylinder.wall_friction:g} (cylinder.wall_friction)",
                  "its ADAMS model had no wall"):
        assert words in wall, words
    # the paper's own sections say they are in free space
    for title in ("Figures 4-7", "The paper's claims", "Chaos", "Damping"):
        section = next(section for section in sections if title in section.splitlines()[0])
        assert "In free space, as the paper (its ADAMS model had no wall)" in section, title
