"""The verdicts on the paper's claims follow the numbers they are handed, and say when there are none."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from siro.studies.paper.claim_numbers import ClaimNumbers, VariantNumbers
from siro.studies.paper.claims import (
    NOT_EVALUATED,
    NOT_REPRODUCED,
    PAPER_VARIANT,
    PARTLY,
    REPRODUCED,
    ClaimCheck,
    Part,
    chaos_onset,
    check_claims,
)
from siro.studies.paper.study import DEG, VARIANTS

THETA0 = np.linspace(0.0, 6.0, 13) * DEG  # every 0.5 deg


def paper_numbers(**changes) -> ClaimNumbers:
    """What the paper reports (§4), as siro's numbers: every claim holds on them."""
    variant = VariantNumbers(opening_time=1.4, arm_openings=(1.38, 1.4), small_swing=3.0 * DEG,
                             larger_swing=15.0 * DEG, rate_during_opening=5.0 * DEG, rate_after_impact=50.0 * DEG)
    numbers = ClaimNumbers(
        variants=dict.fromkeys(VARIANTS, variant), paper_model_opening=0.19,
        small_swing_sweep={"independent": 3.0 * DEG, "symmetric": 3.0 * DEG},
        lyapunov_theta0=THETA0, exponent=np.where(THETA0 > 3.2 * DEG, 0.2, 0.0), spread=np.full(13, 0.02),
        largest_tilt_beyond=25.0 * DEG, locked_by=1.5, attenuation=0.4, damped_attenuation=0.3,
        fixed_swing=4.0 * DEG, fixed_theta=2.5 * DEG, stops="rigid", damping=(10.0, 1.0, 0.5), damping_ratio=0.02,
        figure_duration=10.0, damped_duration=60.0)
    return dataclasses.replace(numbers, **changes)


def with_paper_variant(**changes) -> ClaimNumbers:
    """The paper's numbers with the paper's variant (independent arms, compliant stops) changed."""
    numbers = paper_numbers()
    variant = dataclasses.replace(numbers.variants[PAPER_VARIANT], **changes)
    return dataclasses.replace(numbers, variants={**numbers.variants, PAPER_VARIANT: variant})


def verdicts(numbers: ClaimNumbers) -> dict[str, str]:
    return {claim.claim: claim.verdict for claim in check_claims(numbers)}


def claim(numbers: ClaimNumbers, words: str) -> ClaimCheck:
    (found,) = [c for c in check_claims(numbers) if words in c.claim]
    return found


def test_the_papers_own_numbers_reproduce_every_claim():
    claims = check_claims(paper_numbers())
    assert [c.verdict for c in claims] == [REPRODUCED] * len(claims)
    for c in claims:  # one number per part, with its unit
        assert all(part.holds is True and part.value for part in c.parts), c.claim


@pytest.mark.parametrize(("words", "numbers", "expected"), [
    # 1.7 s is 0.3 s off the paper's 1.4 s; 8.4 deg is outside +-5 deg; 21 deg outside 15 +- 5 deg
    ("opening takes", with_paper_variant(opening_time=1.7), NOT_REPRODUCED),
    ("theta0 < 0.5 deg", with_paper_variant(small_swing=8.4 * DEG), NOT_REPRODUCED),
    ("grows to", with_paper_variant(larger_swing=21.0 * DEG), NOT_REPRODUCED),
    ("grows to", with_paper_variant(larger_swing=9.9 * DEG), NOT_REPRODUCED),
    # psi_dot x3 after the impact is no tenfold jump
    ("10x", with_paper_variant(rate_after_impact=15.0 * DEG), NOT_REPRODUCED),
    # no exponent clearly positive: every one is zero, or 0.05 1/s within two spreads of 0.03
    ("chaotic", paper_numbers(exponent=np.zeros(13)), NOT_REPRODUCED),
    ("chaotic", paper_numbers(exponent=np.full(13, 0.05), spread=np.full(13, 0.03)), NOT_REPRODUCED),
    # chaos from 0.5 deg on is no onset at about 3 deg
    ("chaotic", paper_numbers(exponent=np.where(THETA0 > 0.2 * DEG, 0.2, 0.0)), NOT_REPRODUCED),
    ("still stable", paper_numbers(largest_tilt_beyond=120.0 * DEG), NOT_REPRODUCED),
    ("attenuates after", paper_numbers(attenuation=1.01), NOT_REPRODUCED),
    ("damping preset", paper_numbers(damped_attenuation=0.9), NOT_REPRODUCED),
    # Fig 6 has two parts: theta within 1.2 theta0 = 3 deg, |psi| <= 5 deg
    ("fixed arms", paper_numbers(fixed_swing=6.0 * DEG), PARTLY),
    ("fixed arms", paper_numbers(fixed_theta=4.0 * DEG), PARTLY),
    ("fixed arms", paper_numbers(fixed_swing=6.0 * DEG, fixed_theta=4.0 * DEG), NOT_REPRODUCED),
])
def test_a_verdict_follows_its_own_numbers_only(words, numbers, expected):
    before, after = verdicts(paper_numbers()), verdicts(numbers)
    changed = {text for text in after if after[text] != before[text]}
    assert changed == {claim(numbers, words).claim}
    assert claim(numbers, words).verdict == expected


def test_the_attenuation_with_the_preset_is_its_own_row():
    # The paper's claim is not reproduced without losses even where the preset attenuates.
    numbers = paper_numbers(attenuation=1.0, damped_attenuation=0.04)
    assert claim(numbers, "attenuates after").verdict == NOT_REPRODUCED
    assert claim(numbers, "damping preset").verdict == REPRODUCED
    assert "not the paper's" in claim(numbers, "damping preset").claim


def test_other_variants_are_shown_but_do_not_judge():
    symmetric = dataclasses.replace(paper_numbers().variants["symmetric", "rigid"], small_swing=8.4 * DEG)
    numbers = paper_numbers(variants={**paper_numbers().variants, ("symmetric", "rigid"): symmetric})
    small = claim(numbers, "theta0 < 0.5 deg")
    assert small.verdict == REPRODUCED
    assert small.variants["symmetric arms, rigid stops"] == (Part(small.parts[0].criterion, "8.4 deg", False),)
    assert small.variants["independent arms, compliant stops"] == small.parts


def test_the_fig7_ratio_is_one_figure():
    # 109 deg/s after the impact over at most 14.4 deg/s during the opening: x7.6
    numbers = with_paper_variant(rate_after_impact=109.0 * DEG, rate_during_opening=14.4 * DEG)
    (part,) = claim(numbers, "10x").parts
    assert part.value == "x7.6" and part.holds


@pytest.mark.parametrize(("words", "numbers", "why"), [
    ("opening takes", with_paper_variant(opening_time=math.nan), "within the 10 s run"),
    ("grows to", with_paper_variant(larger_swing=math.nan), "within the 10 s run"),
    ("10x", with_paper_variant(rate_after_impact=math.nan, rate_during_opening=math.nan), "within the 10 s run"),
    ("chaotic", paper_numbers(exponent=np.full(13, math.nan)), "exponents only up to"),
    ("chaotic", paper_numbers(lyapunov_theta0=THETA0[:5], exponent=np.zeros(5), spread=np.zeros(5)),
     "up to theta0 = 2.0 deg"),
    ("still stable", paper_numbers(largest_tilt_beyond=math.nan), "no theta0 above 3 deg"),
    ("attenuates after", paper_numbers(attenuation=math.nan), "60 s run is not open for 10 s"),
])
def test_a_claim_the_study_cannot_compute_says_so(words, numbers, why):
    checked = claim(numbers, words)
    assert checked.verdict == NOT_EVALUATED
    assert checked.parts[0].holds is None and "not computed" in checked.parts[0].value and why in checked.parts[0].value
    assert "nan" not in checked.reason


def test_partly_needs_parts_that_hold_and_parts_that_fail():
    def verdict(*holds):
        return ClaimCheck("c", "r", tuple(Part("k", "v", h) for h in holds), "").verdict

    assert verdict(True, False) == PARTLY
    assert verdict(True, True) == REPRODUCED and verdict(False, False) == verdict(False) == NOT_REPRODUCED
    assert verdict(True, None) == verdict(False, None) == NOT_EVALUATED


@pytest.mark.parametrize(("positive_from", "strays", "onset"), [
    (3.5, (), 3.5),
    (3.5, (1.0,), 3.5),          # one stray positive point below moves no onset
    (0.0, (), 0.0),              # chaotic everywhere
    (6.0, (), 6.0),              # only the last point
    (math.inf, (), math.nan),    # none at all
    (math.inf, (2.0,), math.nan),  # a lone positive point is no onset: splitting there misplaces 8
])
def test_chaos_onset_is_the_best_split(positive_from, strays, onset):
    degrees = THETA0 / DEG
    positive = (degrees >= positive_from) | np.isin(degrees, strays)
    found = chaos_onset(THETA0, np.where(positive, 0.1, 0.0), np.full(13, 0.01))
    assert found / DEG == pytest.approx(onset, nan_ok=True)


def test_chaos_onset_leaves_out_points_without_an_exponent():
    exponent = np.where(THETA0 >= 3.0 * DEG, 0.1, 0.0)
    exponent[6:8] = math.nan  # 3.0 and 3.5 deg did not compute
    assert chaos_onset(THETA0, exponent, np.full(13, 0.01)) == pytest.approx(4.0 * DEG)
