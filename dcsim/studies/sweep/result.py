"""The rows of a sweep: a list of dicts with a table view (Jupyter), CSV in display units and a line plot."""
from __future__ import annotations

import csv
import html
import math
from pathlib import Path

import numpy as np

from dcsim.foundations.units import display_unit, to_display
from dcsim.plots import finish


class SweepResult(list):
    """The rows of a sweep (a list of dicts, one per point, in grid order), with a table view and CSV.

    Each row: 'point', the parameter columns (SI values as the model used them), the metrics, 'error' (None or
    the message), 'status' ('ok' or 'failed') and 'point_s' (wall time of the point). `units` holds the SI unit
    of the parameter columns and string metrics; metric names end in their unit (_J, _ml, _s)."""

    def __init__(self, rows, params, units, linked=None):
        super().__init__(rows)
        self.params = list(params)
        self.units = dict(units)
        self.linked = dict(linked or {})

    @property
    def columns(self) -> list[str]:
        cols = ["point", *self.params]
        for r in self:
            cols += [k for k in r if k not in cols and k not in ("status", "error", "point_s")]
        return cols + ["point_s", "status", "error"]

    @property
    def errors(self) -> list[dict]:
        """The rows with a message: the point failed (status 'failed') or one of its metrics did."""
        return [r for r in self if r.get("error")]

    def column(self, name) -> np.ndarray:
        """One column over all points (NaN where a point has no value)."""
        return np.array([_as_float(r.get(name)) for r in self])

    def _display(self, name, value):
        """(header, shown value) in display units: parameters and string metrics by their unit, _J in kJ."""
        if name in self.units:
            unit = self.units[name]
            du = display_unit(unit)
            if isinstance(value, (int, float)) and not isinstance(value, bool) and du != unit:
                value = float(to_display(np.asarray(value, dtype=float), unit)[0])
            return f"{name} [{du}]", value
        if name.endswith("_J"):
            return f"{name[:-2]} [kJ]", value / 1e3 if isinstance(value, (int, float)) else value
        return name, value

    def to_csv(self, path, display_units: bool = True):
        """One line per point; headers carry the display units ('acc.V0 [L]', 'E_loss [kJ]') unless
        display_units=False (SI values, the row keys as headers)."""
        cols = self.columns
        heads = [self._display(c, 0.0)[0] if display_units else c for c in cols]
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(heads)
            for r in self:
                w.writerow([_csv_value(self._display(c, r[c])[1] if display_units else r[c]) if r.get(c) is not None
                            else "" for c in cols])
        return path

    def plot(self, x: str, y: str, by: str | None = None, path=None, ax=None):
        """y against parameter x, one line per value of parameter `by`, in display units; failed points left out."""
        import matplotlib.pyplot as plt  # only here: a sweep that is not plotted needs no matplotlib

        own = ax is None
        if own:
            fig, ax = plt.subplots(figsize=(6.5, 4))
        else:
            fig = ax.figure
        groups: dict = {}
        for r in self:
            if r.get("error") or not isinstance(r.get(y), (int, float)):
                continue
            groups.setdefault(r.get(by) if by else None, []).append((self._display(x, r[x])[1],
                                                                    self._display(y, r[y])[1]))
        for g, pts in groups.items():
            pts.sort()
            label = None if by is None else f"{self._display(by, g)[0]} = {self._display(by, g)[1]:.4g}"
            ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=label)
        ax.set_xlabel(self._display(x, 0.0)[0])
        ax.set_ylabel(self._display(y, 0.0)[0])
        ax.grid(True, alpha=0.3)
        if by is not None:
            ax.legend(fontsize=8)
        if own:
            fig.tight_layout()
            return finish(fig, path)
        return fig

    def _repr_html_(self):
        cols = self.columns
        def head(c):
            text = self._display(c, 0.0)[0]
            n = len(self.linked.get(c, ()))
            return text + (f" (and {n - 1} set with it)" if n > 1 else "")

        heads = "".join(f"<th>{html.escape(head(c))}</th>" for c in cols)

        def fmt(c, v):
            if v is None:
                return ""
            if isinstance(v, float):
                return "nan" if math.isnan(v) else f"{v:.4g}"
            return html.escape(str(v))

        body = "".join("<tr>" + "".join(f"<td>{fmt(c, self._display(c, r[c])[1] if c in r else None)}</td>"
                                        for c in cols) + "</tr>" for r in self)
        failed = len(self.errors)
        return (f"<div><b>sweep</b>: {len(self)} points, {failed} failed<table><thead><tr>{heads}</tr></thead>"
                f"<tbody>{body}</tbody></table></div>")

    def __repr__(self):
        return f"<SweepResult {len(self)} points over {', '.join(self.params)}, {len(self.errors)} failed>"


def _csv_value(v):
    return f"{v:.10g}" if isinstance(v, float) else v


def _as_float(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan
