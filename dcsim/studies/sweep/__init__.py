"""Parameter sweeps: a grid of model parameters simulated in worker processes (engine.py), the metrics of each
point (metrics.py) and the rows with a table view, CSV and plots (result.py)."""
from dcsim.studies.sweep.engine import sweep
from dcsim.studies.sweep.metrics import default_metrics
from dcsim.studies.sweep.result import SweepResult

__all__ = ["sweep", "SweepResult", "default_metrics"]
