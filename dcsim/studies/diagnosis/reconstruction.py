"""What the record's sampling leaves unknown: the inputs between their samples.

A record holds its inputs (commands, load forces) only at the sample instants. The replay draws them straight
between samples; a load step of 50 ms sampled every 20 ms has its corners between samples, and the replay's
response after it is then off by many times the sensor noise although the model is right. No effect can or should
explain that. Its size is estimated by replaying the model as it is a second time with another reconstruction of
the same samples (a C2 spline through them, solve/inputs.py): where the two replays differ the record does not fix
the model's response, and that difference is added to the sensor noise as a variance,
sigma_eff^2 = sigma^2 + (Y_linear - Y_spline)^2, for every candidate alike. Where the inputs are resolved by the
sampling (slow ramps, samples on the corners) the two agree and sigma_eff = sigma.
"""
from __future__ import annotations

import dataclasses

import numpy as np


def reconstruction_sigma(prob) -> tuple[np.ndarray, dict]:
    """(sigma_eff (n_signals, n_t), summary) for the model as it is (a Problem with its Replay). The summary says
    how much of the record the reconstruction uncertainty affects; sigma_eff is the sensor noise alone when the
    second replay fails."""
    replay = prob.replay
    sigma = np.broadcast_to(prob.sigma, prob.meas.shape).astype(float)
    base = prob.solution(prob.theta)  # the straight replay, as evaluated (cached)
    opts = replay.opts
    replay.opts = dataclasses.replace(opts, inputs="spline")
    try:
        alt = replay.run(prob.values(prob.theta))
    finally:
        replay.opts = opts
    if base is None or alt is None:
        return sigma, {"estimated": False, "reason": "the second replay did not run"}
    delta = np.abs(base.Y - alt.Y)
    eff = np.sqrt(sigma ** 2 + delta ** 2)
    widened = eff > 1.5 * sigma  # samples where the sampling, not the sensor, limits what the record says
    return eff, {"estimated": True, "share_of_samples_widened": round(float(widened.mean()), 4),
                 "largest_factor": round(float(np.max(eff / sigma)), 2),
                 "method": "replay with straight and C2-spline inputs through the same samples; the difference "
                           "is added to the sensor noise as a variance"}


__all__ = ["reconstruction_sigma"]
