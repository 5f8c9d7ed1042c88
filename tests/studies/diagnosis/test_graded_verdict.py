"""The graded verdict (decide.grade) on constructed residuals: a candidate that explains the gap is 'high'; one that
removes >= FORM_CLAIM_SHARE of it with the residue where it acts is a claimed form mismatch ('medium'); one that
removes only FORM_SHARE..FORM_CLAIM_SHARE is 'low' and not claimed (an effect outside the library that acts alike
removes as much); a residue elsewhere is not a form mismatch."""
from __future__ import annotations

import numpy as np

from dcsim.studies.diagnosis.decide import grade
from dcsim.studies.diagnosis.fit import Fitted
from dcsim.studies.diagnosis.settings import FORM_CLAIM_SHARE, FORM_SHARE

N_T = 2000
rng = np.random.default_rng(0)
NOISE = rng.normal(size=(2, N_T))
ACTS = np.zeros((2, N_T), bool)
ACTS[0, 800:1200] = True  # where the effect acts: signal 0, samples 800..1199


def fitted(E, label):
    chi2 = float(np.sum(E ** 2))
    return Fitted((label,), [], np.zeros(0), E, chi2, 0.0, chi2, 0, "fit")


def case(share, residue_where_it_acts=True):
    """The model as is leaves a gap (amplitude 20 noise) where the effect acts; the candidate removes `share` of the
    excess chi^2. Its residue is left where it acts (a form mismatch), or it removes its own part entirely and the
    residue is another difference, on the other signal, that the model as is had as well."""
    gap = np.where(ACTS, 20.0, 0.0)
    if residue_where_it_acts:  # the excess 400 per sample, of which (1 - share) is left
        base = fitted(NOISE + gap, "base")
        best = fitted(NOISE + np.where(ACTS, np.sqrt((1 - share) * 400.0), 0.0), "effect")
    else:  # the base's excess is 400 + left^2 per sample, the residue's left^2
        left = np.sqrt(400.0 * (1 - share) / share)
        other = np.roll(np.where(ACTS, left, 0.0), 1, axis=0)  # the same samples on the other signal
        base = fitted(NOISE + gap + other, "base")
        best = fitted(NOISE + other, "effect")
    return best, base


def test_most_of_the_gap_with_the_residue_where_the_effect_acts_is_a_claimed_form_mismatch():
    best, base = case(0.5 * (FORM_CLAIM_SHARE + 1.0))
    g = grade(best, base, base, explained=False)
    assert g["form_mismatch"] and g["confidence"] == "medium"
    assert g["residue_where_effect_acts"] > 0.8


def test_a_partial_candidate_is_graded_low_and_not_claimed():
    best, base = case(0.5 * (FORM_SHARE + FORM_CLAIM_SHARE))
    g = grade(best, base, base, explained=False)
    assert g["confidence"] == "low" and not g["form_mismatch"]


def test_a_residue_where_the_effect_does_not_act_is_no_form_mismatch():
    best, base = case(0.5 * (FORM_CLAIM_SHARE + 1.0), residue_where_it_acts=False)
    g = grade(best, base, base, explained=False)
    assert not g["form_mismatch"] and g["confidence"] is None and g["residue_where_effect_acts"] < 0.1


def test_an_explaining_candidate_is_high():
    best, base = case(1.0)
    assert grade(best, base, base, explained=True)["confidence"] == "high"
