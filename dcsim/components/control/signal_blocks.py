"""Elementary signal blocks: a gain, a weighted sum of two signals, an integrator (a PI controller is built
from them, as in Hopsan's Position Servo example: Subtract -> GainP and Integrator -> GainI -> Add).

Each block reads its inputs from signal ports and gives its output on a signal port `y`; a signal port carries a
value and no flow, so a connection only equates values. Gain and sum report their output as `value`. The blocks
are continuous (an integrator is a state), unlike Hopsan's, which update once per time step (its integrator is a
trapezoidal one-step filter): with the signals varying slowly over a step the two agree to the step's order.
"""
from __future__ import annotations

from dcsim.core.component import Component, Param
from dcsim.core.ports import SIGNAL


class SignalGain(Component):
    """y = k u (Hopsan's SignalGain)."""

    params = {"k": Param("1", 1.0, "gain (unit: the output's per the input's)")}
    ports_doc = {"u": "input signal", "y": "output signal"}

    def build(self):
        u = self.port("u", SIGNAL)
        self.port("y", SIGNAL, s=self.output("value", self.par("k") * u.s, "1"))


class SignalSum(Component):
    """y = k1 u1 + k2 u2: Hopsan's SignalAdd with k2 = +1, its SignalSubtract (in1 - in2) with k2 = -1."""

    params = {"k1": Param("1", 1.0, "weight of u1"),
              "k2": Param("1", -1.0, "weight of u2 (-1: a difference, the control error ref - measurement)")}
    ports_doc = {"u1": "first input", "u2": "second input", "y": "weighted sum"}

    def build(self):
        u1, u2 = self.port("u1", SIGNAL), self.port("u2", SIGNAL)
        self.port("y", SIGNAL, s=self.output("value", self.par("k1") * u1.s + self.par("k2") * u2.s, "1"))


class SignalIntegrator(Component):
    """y = y0 + integral of u dt: its state is the output (Hopsan's SignalIntegrator2, continuous)."""

    params = {"y0": Param("1", 0.0, "initial output"),
              "y_nominal": Param("1", 1.0, "typical magnitude of the output (scales the solver's error test)",
                                 bounds=(1e-12, None))}
    ports_doc = {"u": "input signal", "y": "its integral"}

    def build(self):
        u = self.port("u", SIGNAL)
        y = self.state("y", "1", start=self.par("y0"), nominal=self.value("y_nominal"))
        self.der(y, u.s)
        self.port("y", SIGNAL, s=y)
