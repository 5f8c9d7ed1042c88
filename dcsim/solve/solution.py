"""Results of a simulation, read by name: sol["boom.cyl.pA"] (SI), sol.unit(name), CSV, plots, energy ledger."""
from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from dcsim.core.component import nearest
from dcsim.core.ledger import ledger_from_terms
from dcsim.foundations.units import to_display


class Trajectory:
    """The variables of a run read by name (SI): what an IDAS Solution and a collocation result share.

    dae the frozen DAE, t the times, Y (n_y, len(t)) its outputs (dae.out_fun) at t, p the full parameter vector."""

    kind = "solution"  # how a lookup error names the object

    def __init__(self, dae, t, Y, p):
        self.dae = dae
        self.t = np.asarray(t)
        self.Y = Y
        self.p = p
        self._index = {n: i for i, n in enumerate(dae.y_names)}

    @property
    def names(self) -> list[str]:
        return list(self.dae.y_names)

    def __contains__(self, name):
        return name in self._index

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "time" or name == "t":
            return self.t
        if name not in self._index:
            raise KeyError(f"no variable '{name}' in the {self.kind}{nearest(name, self._index)}")
        return self.Y[self._index[name]]

    def unit(self, name: str) -> str:
        return "s" if name in ("t", "time") else self.dae.y_units[self._index[name]]

    def param(self, name: str) -> float:
        return float(self.p[self.dae.p_names.index(name)])

    def find(self, pattern: str) -> list[str]:
        """Names containing `pattern` (e.g. sol.find('.pA'))."""
        return [n for n in self.dae.y_names if pattern in n]


class Solution(Trajectory):
    def __init__(self, dae, t, Y, Q, p, solver: dict):
        super().__init__(dae, t, Y, p)
        self._Q = Q  # cumulative quadratures, (n_t, n_powers + 1)
        self.solver = solver

    def head(self, n: int) -> "Solution":
        """The first n output points: a run cut where it stopped being valid (kept as a partial result)."""
        cut = Solution(self.dae, self.t[:n], self.Y[:, :n], self._Q[:n], self.p,
                       {**self.solver, "cut_at_s": float(self.t[min(n, len(self.t)) - 1])})
        for name in ("cycle", "model"):  # what a run attached (its cycle and model), so the cut writes the same
            if hasattr(self, name):
                setattr(cut, name, getattr(self, name))
        return cut

    # ------------------------------------------------------------------ access
    def evaluate(self, exprs) -> np.ndarray:
        """(len(exprs), len(t)) values of expressions of the model's symbols (e.g. port.Q) along the run."""
        dae = self.dae
        f = dae.expression_function(exprs).map(len(self.t))
        rows = [np.array([self[n] for n in names]) if names else np.zeros((0, len(self.t)))
                for names in (dae.x_names, dae.z_names, dae.u_names)]
        return np.array(f(*rows, np.tile(np.asarray(self.p, float)[:, None], (1, len(self.t)))))

    # ------------------------------------------------------------------ energy
    def energy_terms(self):
        """[(PowerTerm, cumulative energy over time in J)] for every declared power term."""
        return [(pt, self._Q[:, i]) for i, pt in enumerate(self.dae.powers)]

    def ledger(self) -> dict:
        """Energy over the run in J: what came in, went out, was lost (by kind and by component), was stored.

        closure_rel = (in - out - losses - stored) / gross input, where the gross input integrates |P_in| so that
        a cycle that recovers energy (net input near zero) still has a meaningful scale.
        """
        gross_in = float(self._Q[-1, -1]) if len(self._Q) else 0.0
        return ledger_from_terms([(pt, float(e[-1])) for pt, e in self.energy_terms()], gross_in)

    # ------------------------------------------------------------------ output
    def to_csv(self, path, names: list[str] | None = None, display_units: bool = True):
        """Write `time [s]` then one column per variable, header 'dotted.name [unit]' (display units: bar, L/min)."""
        names = names or self.names
        cols, headers = [self.t], ["time [s]"]
        for n in names:
            v, u = to_display(self[n], self.unit(n)) if display_units else (self[n], self.unit(n))
            cols.append(np.asarray(v, dtype=float))
            headers.append(f"{n} [{u}]")
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(headers)
            w.writerows(np.column_stack(cols).tolist())
        return path

    def plot(self, names, path=None, title=None, ax=None):
        """Plot variables against time in display units; several names with the same unit share an axis."""
        from dcsim.plots.timeseries import plot_signals

        return plot_signals(self, names, path=path, title=title, ax=ax)

    def summary_text(self) -> str:
        led = self.ledger()
        return (f"{self.dae.name}: t = {self.t[0]:.3g}..{self.t[-1]:.3g} s, {self.solver['steps']} IDAS steps in "
                f"{self.solver['wall_s']:.2f} s; energy in {led['in_total'] / 1e3:.3f} kJ, out "
                f"{led['out_total'] / 1e3:.3f} kJ, losses {led['loss_total'] / 1e3:.3f} kJ, closure "
                f"{led['closure_rel']:.2e}")

    def ledger_rows(self) -> list[tuple[str, str, float, float]]:
        """(role, name, energy kJ, share of the gross input %) rows of the energy balance, losses by kind."""
        led = self.ledger()
        gross = max(led["gross_in"], 1e-12)
        rows = [("in", k, v) for k, v in led["in"].items()] + [("out", k, v) for k, v in led["out"].items()]
        rows += [("loss", k, v) for k, v in sorted(led["losses"].items(), key=lambda kv: -kv[1])]
        rows += [("loss", "total", led["loss_total"]), ("stored", "change over the run", led["stored"]),
                 ("residual", "in - out - losses - stored", led["residual"])]
        return [(role, name, e / 1e3, 100 * e / gross) for role, name, e in rows]

    def _repr_html_(self):
        """Jupyter: the run's summary and its energy balance by loss kind in kJ."""
        import html

        led = self.ledger()
        head = (f"<b>{html.escape(self.dae.name)}</b>: t = {self.t[0]:.3g} .. {self.t[-1]:.3g} s, "
                f"{len(self.t)} output points, {self.solver['steps']} IDAS steps in {self.solver['wall_s']:.2f} s; "
                f"{len(self.names)} variables (<code>sol.find('.pA')</code>, <code>sol['name']</code> in SI, "
                f"<code>sol.unit(name)</code>); ledger closure {led['closure_rel']:.1e}")
        body = "".join(
            f"<tr><td>{role}</td><td style='text-align:left'>{html.escape(name)}</td>"
            f"<td style='text-align:right'>{kj:.3f}</td><td style='text-align:right'>{pct:.1f}</td></tr>"
            for role, name, kj, pct in self.ledger_rows())
        return (f"<div>{head}<table><thead><tr><th>role</th><th>kind</th><th>energy [kJ]</th>"
                f"<th>share of gross input [%]</th></tr></thead><tbody>{body}</tbody></table></div>")

    def __repr__(self):
        return f"<Solution {self.summary_text()}>"
