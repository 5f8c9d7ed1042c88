"""Parameter sweeps on dask: a grid or a spec file (spec.py) of model parameters simulated on worker processes
(engine.py, on foundations/parallel.py), the metrics of each point (metrics.py, expressions.py), the rows
(result.py), results.csv and sweep.json as points finish (store.py, study.py) and the design-space plot (plot.py)."""
from dcsim.studies.sweep.metrics import default_metrics
from dcsim.studies.sweep.result import SweepResult
from dcsim.studies.sweep.spec import SpecError, load_spec
from dcsim.studies.sweep.study import run_spec, sweep

__all__ = ["sweep", "run_spec", "load_spec", "SpecError", "SweepResult", "default_metrics"]
