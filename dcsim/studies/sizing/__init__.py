"""Sizing the low-pressure source (charge pump and accumulator) by optimal control on the model's own DAE.

Modules by job: setup (the `sizing:` / `design:` sections read and checked), problem (the NLP posed on
collocations, the IDAS checks, the SizingMethod protocol), full (collocation of the whole DAE), staged (the torn
low-pressure source and its fixed-point loop with the whole machine), methods (the method by name), run (size,
size_cycles: the Pareto weights loop), report (sizing.json, format_report, describe_sizing), bench.
"""
from dcsim.studies.sizing.report import SizingResult, describe_sizing, format_report, write_outputs
from dcsim.studies.sizing.run import size, size_cycles
from dcsim.studies.sizing.setup import SIZING_DEFAULTS, SizingError, SizingSetup
from dcsim.studies.sizing.staged import TornSource

__all__ = ["SIZING_DEFAULTS", "SizingError", "SizingResult", "SizingSetup", "TornSource", "describe_sizing",
           "format_report", "size", "size_cycles", "write_outputs"]
