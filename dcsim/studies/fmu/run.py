"""An FMI 3.0 Model Exchange FMU integrated by CVode (fmpy's wrapper of SUNDIALS), its inputs set at every
right-hand-side evaluation.

Why not fmpy.simulate_fmu: for Model Exchange it sets continuous inputs only at its communication points and holds
them in between (its CVode right-hand side sets the time and the states, never the inputs), so an input that moves
arrives as a staircase, half a step late. Here the time callback CVode calls before each right-hand side also sets
the inputs, from a function of time: the FMU sees the same continuous input as dcsim's IDAS run (check.py passes
dcsim's own cubic B-spline of the cycle, solve/inputs.py).
"""
from __future__ import annotations

import contextlib
import ctypes
import shutil
from dataclasses import dataclass

import numpy as np

from dcsim.core.component import ModelError


class FmuRunError(ModelError):
    """The FMU failed during a run: the message says when and why; `partial` holds the outputs up to then."""

    def __init__(self, message, partial=None):
        super().__init__(message)
        self.partial = partial


@dataclass
class FmuRun:
    t: np.ndarray
    values: dict  # name -> values at t (SI): the outputs asked for, and the inputs as the FMU saw them
    n_rhs: int  # right-hand-side evaluations (with CVode's difference-quotient Jacobian columns)
    partial: bool = False


def _cvode_class():
    from fmpy.sundials import CVodeSolver

    class CheckedCVode(CVodeSolver):
        """CVode whose right-hand side turns an FMI error into a CVode failure: fmpy's own callback cannot raise
        through ctypes, so a derivative the FMU refused would otherwise go on as whatever was in the buffer."""

        error = None

        def f(self, t, y, ydot, user_data):
            try:
                return super().f(t, y, ydot, user_data)
            except Exception as exc:  # FMICallException from the FMU, or an input function's error
                self.error = f"{exc} (t = {t:.6g} s)"
                return -1  # unrecoverable: CVode stops and reports CV_RHSFUNC_FAIL

    return CheckedCVode


def nominals_from(md):
    """CVode's absolute tolerance is rtol x nominal of each state: the nominals as modelDescription.xml declares
    them (dcsim's), since CasADi's generated fmi3GetNominalsOfContinuousStates returns 1 for every state (1 Pa on
    a pressure would be a far tighter test than IDAS's, 1 m on a position a far looser one)."""
    values = [float(d.variable.derivative.nominal or 1.0) for d in md.derivatives]

    def get_nominals(buffer, n):
        for i in range(n):
            buffer[i] = values[i]

    return get_nominals


def run_fmu(path, t_out, input_fn, input_names, outputs, start_values=None, rtol=1e-6, max_steps=100000) -> FmuRun:
    """Integrate the FMU at `path` from t_out[0] to t_out[-1], sampled at t_out. input_fn(t) -> values of
    `input_names` (SI); start_values: name -> value set before initialisation (parameters, states)."""
    from fmpy import extract, read_model_description
    from fmpy.fmi3 import FMU3Model

    md = read_model_description(str(path))
    if not md.fmiVersion.startswith("3.") or md.modelExchange is None:
        raise ModelError(f"{path}: not an FMI 3.0 Model Exchange FMU")
    refs = {v.name: v.valueReference for v in md.modelVariables}
    for name in [*input_names, *outputs, *(start_values or {})]:
        if name not in refs:
            raise ModelError(f"{path}: no variable '{name}' in the FMU")
    folder = extract(str(path))
    fmu = FMU3Model(guid=md.guid, unzipDirectory=folder, modelIdentifier=md.modelExchange.modelIdentifier,
                    instanceName="dcsim_check")
    t_out = np.asarray(t_out, dtype=float)
    u_refs, y_refs = [refs[n] for n in input_names], [refs[n] for n in outputs]
    rows, inputs_seen, n_rhs, log = [], [], [0], []

    def keep_message(env, status, category, message):  # the FMU's own words on a failure, for the error line
        if status >= 2:  # fmi3Discard, fmi3Error, fmi3Fatal
            text = message.decode("utf-8", "replace") if isinstance(message, bytes) else str(message)
            log.append(text.strip())

    def why(exc):
        said = "; ".join(dict.fromkeys(m for m in log[-3:] if m))
        if said:
            return said
        if "status 3" in str(exc):  # fmi3Error, and the FMU gave no message
            return (f"{exc} A dcsim FMU refuses a derivative when its inner Newton did not solve the algebraic "
                    f"equations (residual_norm at or above its tolerance) or when the derivative is not finite.")
        return str(exc)

    def set_inputs(t):
        if u_refs:
            fmu.setFloat64(u_refs, [float(v) for v in input_fn(t)])

    def set_time(t):  # CVode calls this before every right-hand side
        n_rhs[0] += 1
        fmu.setTime(t)
        set_inputs(t)

    def sample(t):
        set_time(t)
        rows.append(fmu.getFloat64(y_refs))
        inputs_seen.append(fmu.getFloat64(u_refs) if u_refs else [])

    def collected(partial):
        n = len(rows)
        values = {name: np.array([r[k] for r in rows]) for k, name in enumerate(outputs)}
        values.update({name: np.array([r[k] for r in inputs_seen]) for k, name in enumerate(input_names)})
        return FmuRun(t_out[:n], values, n_rhs[0], partial)

    try:
        fmu.instantiate(loggingOn=True, logMessage=keep_message)
        try:
            for name, value in (start_values or {}).items():
                fmu.setFloat64([refs[name]], [float(value)])
            fmu.enterInitializationMode(startTime=float(t_out[0]), stopTime=float(t_out[-1]))
            set_inputs(float(t_out[0]))
            fmu.exitInitializationMode()
            fmu.updateDiscreteStates()
            fmu.enterContinuousTimeMode()
            nx = md.numberOfContinuousStates
            # the derivative at the start, before CVode is set up: an FMU that refuses it fails here, cleanly
            fmu.getContinuousStateDerivatives((ctypes.c_double * max(nx, 1))(), nx)
            solver = _cvode_class()(
                nx=nx, nz=0, get_x=fmu.getContinuousStates, set_x=fmu.setContinuousStates,
                get_dx=fmu.getContinuousStateDerivatives, get_z=fmu.getEventIndicators,
                get_nominals=nominals_from(md), set_time=set_time, input=None,
                startTime=float(t_out[0]), relativeTolerance=rtol, maxNumSteps=max_steps)
            sample(float(t_out[0]))
        except Exception as exc:
            raise FmuRunError(f"{path}: the FMU failed to initialise: {why(exc)}") from None
        for t_next in t_out[1:]:
            try:
                _, _, t_reached = solver.step(float(t_out[len(rows) - 1]), float(t_next))
                sample(t_reached)
            except Exception as exc:
                reason = why(Exception(solver.error)) if solver.error else why(exc)
                raise FmuRunError(f"{path}: the FMU failed between t = {t_out[len(rows) - 1]:.6g} s and "
                                  f"{t_next:.6g} s: {reason}", collected(True)) from None
        return collected(False)
    finally:
        with contextlib.suppress(Exception):
            fmu.terminate()
        with contextlib.suppress(Exception):
            fmu.freeInstance()
        shutil.rmtree(folder, ignore_errors=True)
