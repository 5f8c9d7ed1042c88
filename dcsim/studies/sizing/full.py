"""method: full: the collocation of the whole DAE of the model, one transcription per cycle in one NLP."""
from __future__ import annotations

from dcsim.solve.collocation import Collocation, mesh_check
from dcsim.studies.sizing.problem import WeightSolution, checks, pose


class FullSizing:
    """A SizingMethod (problem.py): every weight a collocation of the whole model, re-simulated by IDAS."""

    name = "full"

    def __init__(self, model, cycles, setup):
        self.model, self.cycles, self.setup = model, cycles, setup
        self.bases = self.warms = None

    def prepare(self, bases) -> dict:
        """The mesh check of the collocation step on the first cycle's run of the initial design. The runs of
        the initial design start every transcription (their initial states are the problem's, so the steady
        start is computed once) and warm-start the first weight."""
        self.bases = self.warms = bases
        cycle = self.cycles[0]
        dt = self.setup.mesh_dt or (cycle.dt if cycle else 0.01)
        return mesh_check(self.model.dae, bases[0], dt, degree=self.setup.degree, n_points=3)

    def begin(self):
        pass

    def restore(self):
        pass

    def solve_weight(self, weight, progress=None) -> WeightSolution:
        setup, cols = self.setup, []
        for cycle, base, warm in zip(self.cycles, self.bases, self.warms):
            cols.append(Collocation.from_model(self.model, cycle, dt=setup.mesh_dt, degree=setup.degree,
                                               free=setup.design, x0=base, warm_start=warm,
                                               shared=cols[0] if cols else None))
        terms = pose(cols, self.model.dae, setup, weight)
        first = cols[0].solve({"max_iter": setup.max_iter})
        return WeightSolution([first] + [c.result_of(first) for c in cols[1:]], cols, terms)

    def confirm(self, solved: WeightSolution):
        """The IDAS re-simulation of every cycle at the optimum: (runs, checks per cycle, entry keys). The next
        weight starts from this optimum."""
        sols, per_cycle = [], []
        for col, r in zip(solved.cols, solved.results):
            s, dev = col.resimulate(r)
            sols.append(s)
            per_cycle.append(checks(s, dev, self.setup))
        self.warms = solved.results
        return sols, per_cycle, {}

    def report(self, entry) -> dict:
        return {}

    def describe(self) -> str:
        return ""
