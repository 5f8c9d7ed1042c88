"""dcsim: displacement-controlled hydraulic linear actuators, acausal CasADi models, IDAS simulation."""
from dcsim.api import Cycle, Model, ModelError, SimulationError, load_model
from dcsim.explore import (Comparison, SweepResult, compare, plot_flows, plot_motion, plot_powers, plot_pressures,
                      plot_sankey, size, sweep)

__version__ = "0.1.0"
__all__ = ["Model", "load_model", "Cycle", "ModelError", "SimulationError", "compare", "Comparison", "size", "sweep",
           "SweepResult", "plot_pressures", "plot_flows", "plot_motion", "plot_powers", "plot_sankey"]
