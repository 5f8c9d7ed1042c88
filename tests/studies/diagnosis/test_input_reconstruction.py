"""The record's sampling leaves its inputs unknown between samples (reconstruction.py): a load step whose corners
fall between samples must not count as a model error, and nothing else may be widened."""
from __future__ import annotations

import shutil

import numpy as np

from dcsim.studies.diagnosis import DEFAULT_MODEL, make_hidden_effect_record
from dcsim.studies.diagnosis.fit import Problem
from dcsim.studies.diagnosis.reconstruction import reconstruction_sigma
from dcsim.studies.diagnosis.run import probe_data


def decimated(fine, out, every):
    """The record `fine` sampled every `every`-th row (comment lines and header kept), with its sidecar."""
    lines = fine.read_text().splitlines()
    head = [ln for ln in lines if ln.startswith("#")]
    body = [ln for ln in lines if not ln.startswith("#")]
    out.write_text("\n".join(head + body[:1] + body[1::every]) + "\n")
    shutil.copy(fine.with_suffix(".yaml"), out.with_suffix(".yaml"))
    return out


def test_a_load_step_between_samples_widens_the_noise_there_and_nowhere_else(tmp_path):
    # the truth: the model itself, its inputs drawn straight between 5 ms samples; the excitation's 50 ms load
    # steps at 11.90-11.95 s and 12.40-12.45 s then have corners (11.95, 12.45 s) between the 20 ms samples
    fine = tmp_path / "fine.csv"
    make_hidden_effect_record(fine, "none", noise=1.0, seed=5, dt=0.005)
    coarse = decimated(fine, tmp_path / "coarse.csv", 4)
    data = probe_data(DEFAULT_MODEL, coarse, None, False, None)
    assert abs(data.dt - 0.02) < 1e-9
    prob = Problem((), DEFAULT_MODEL, data)
    E_plain = prob.evaluate(prob.theta)
    sigma, info = reconstruction_sigma(prob)
    assert info["estimated"] and info["share_of_samples_widened"] < 0.05
    E_wide = E_plain * prob.sigma / sigma  # the same residuals over the widened noise
    t = data.t
    steps = (np.abs(t - 11.95) < 0.1) | (np.abs(t - 12.45) < 0.1)
    calm = (t > 1.0) & (t < 11.5)
    # at the steps the straight replay is off by many times the noise; widened, the residual is noise again
    assert np.sqrt(np.nanmean(E_plain[:, steps] ** 2)) > 2.0
    assert np.sqrt(np.nanmean(E_wide[:, steps] ** 2)) < 1.5
    # where the sampling resolves the inputs the noise is the sensor's, to a few per cent
    assert np.nanmedian(sigma[:, calm] / prob.sigma) < 1.01
    assert np.sqrt(np.nanmean(E_wide[:, calm] ** 2)) > 0.9  # not inflated: the residual stays at the noise floor
