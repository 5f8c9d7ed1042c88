"""The diagnosis's thresholds, the rig it was made for (default model, cycle, sensor noise), and its error."""
from __future__ import annotations

import os

from dcsim.foundations import resources
from dcsim.foundations.parallel import default_workers

SIG_MARGIN = 10.0  # BIC units: "very strong" evidence (Kass & Raftery)
AMBIG_MARGIN = 10.0  # two candidates closer than this are not told apart by the record
NOMINAL_MARGIN = 30.0  # an effect against a nominal alternative (a value known only to its tolerance)
EXPLAINED_RMS = 1.5  # normalised RMS after, in multiples of the noise floor
EXPLAINED_SHARE = 0.7  # share of the excess chi^2 an explaining effect removes
FORM_SHARE = 0.85  # share of the excess chi^2 a right effect of another form removes (graded verdict)
# share below which a form mismatch is not claimed: at 85-95 % an effect outside the library that drains or loads
# the circuit like a library one (a rod-seal leak to tank read as pump slip, 90 %) is not told from a right effect
# of another form (a Gaussian Stribeck curve read as exponential, 90 %); both are reported as partial, not named
FORM_CLAIM_SHARE = 0.95
FORM_OVERLAP = 0.6  # share of the residue that must sit where that effect acts (else another effect is left)
HOLDOUT_BLOCK = 0.05  # s; every third block is held out of the fit (short: a valve event lasts 0.1-0.3 s)
N_FULL = 3  # candidates fitted fully after screening
# the screening (one linearised step per candidate: which few to fit) integrates at this multiple of the fit's rtol,
# as does the current model it is compared with. 1: the screening's runs are the fit's first ones (cached). 10 halves
# each screening run's IDAS steps but costs every fitted candidate 1 + k runs again, about as much as it saves on the
# rig's record, and it lost one record of the study set (fittings_175: line_losses not claimed)
SCREEN_RTOL_FACTOR = 1.0
# IDAS's relative tolerance of a replay, with its error test on the states only (replay.py says why). On the shipped
# rig record (13 s, 10 ms) against an rtol 1e-8 run with the algebraics in the test: 8 600 IDAS steps and at most
# 0.006 x the sensor noise off; rtol 1e-6 with the algebraics in the test took 16 300 steps for 0.06 x the noise
REPLAY_RTOL = 1e-7
# and its absolute tolerance on the scaled variables (atol x each variable's nominal: 1e-6 x 100 bar = 10 Pa, 1e-6 x
# 0.1 m = 0.1 um, far below any sensor's noise); a looser rtol loosens it with it. At 1e-7 instead the same
# replay takes 12 800 steps for a worst deviation of 0.003 instead of 0.006 x the noise
REPLAY_ATOL = 1e-6
LOWPASS_S = 0.3  # s, moving average of the residuals in the first stage of a multimodal fit
MAX_DEFAULT_WORKERS = 2  # a diagnosis fits 2-3 candidates a round: more processes would mostly wait
DEFAULT_MODEL = resources.shipped("models/diagnosis_rig.yaml")
DEFAULT_CYCLE = resources.shipped("cycles/diagnosis_excitation.yaml")

# what the diagnosis rig measures, with the sensor noise (standard deviation, SI) of the synthetic records
SENSOR_NOISE = {
    "load.x": 0.02e-3,  # linear encoder, 0.02 mm
    "cyl.pA": 0.2e5, "cyl.pB": 0.2e5,  # 400 bar transducers, 0.05 % FS
    "pump.A.p": 0.2e5, "pump.B.p": 0.2e5,
    "acc.p": 0.05e5,  # 40 bar transducer on the low-pressure line
    "pump.eps": 0.002,  # swash angle sensor, 0.2 % of full displacement
    "shaft.M": 0.2,  # torque meter, 0.2 N m
}


class DiagnosisError(ValueError):
    """A diagnosis that cannot run: the message says what is missing."""


def diagnosis_workers() -> int:
    """Processes for the candidate fits: DCSIM_WORKERS if set, else the cores, at most MAX_DEFAULT_WORKERS."""
    if os.environ.get("DCSIM_WORKERS"):
        return default_workers()
    return min(MAX_DEFAULT_WORKERS, default_workers())
