"""The component library. COMPONENT_TYPES maps the `type:` names of model YAML files to classes."""
from .control.position import PositionController, SignalSource
from .hydraulic.basic import FlowSource, Orifice, PressureSource, ShaftSpeed, Tank, Volume
from .hydraulic.cylinder import DifferentialCylinder
from .hydraulic.pump import ServoPump
from .hydraulic.valves import PilotCheckValve, ReliefValve
from .mechanical.basic import Mass, PositionSensor

COMPONENT_TYPES = {
    cls.__name__: cls
    for cls in (Volume, Orifice, PressureSource, Tank, ShaftSpeed, ServoPump, DifferentialCylinder, PilotCheckValve,
                ReliefValve, Mass, PositionSensor, PositionController, FlowSource, SignalSource)
}
