"""dcsim: displacement-controlled hydraulic linear actuators, acausal CasADi models, IDAS simulation."""
from .api import Cycle, Model, ModelError, SimulationError, load_model

__version__ = "0.1.0"
__all__ = ["Model", "load_model", "Cycle", "ModelError", "SimulationError"]
