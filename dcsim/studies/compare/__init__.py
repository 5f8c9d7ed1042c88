"""The paper's LS against DC comparison: both systems on one cycle (run.py), Eq. 14/15 (fuel.py), and the
notebook object Comparison (comparison.py, not imported here: it draws with matplotlib)."""
from dcsim.studies.compare.fuel import FuelConstants, fuel_figures
from dcsim.studies.compare.run import format_table, run_comparison, table_rows

__all__ = ["FuelConstants", "fuel_figures", "format_table", "run_comparison", "table_rows"]
