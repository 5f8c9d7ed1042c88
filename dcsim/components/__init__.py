"""The component library. COMPONENT_TYPES maps the `type:` names of model YAML files to classes."""
from .control.position import PositionController, SignalSource
from .hydraulic.basic import FlowSource, Orifice, PressureSource, ShaftSpeed, Tank, Volume
from .hydraulic.cylinder import DifferentialCylinder
from .hydraulic.pump import ServoPump
from .hydraulic.valves import PilotCheckValve, ReliefValve, ShutOffValve
from .hydraulic.line import Line
from .hydraulic.accumulator import Accumulator
from .hydraulic.charge_pump import ChargePump
from .hydraulic.servo_unit import ServoPumpUnit
from .hydraulic.load_sensing import LSNetwork, LSPump, LSValveSection, VelocityToSpool
from .mechanical.basic import Mass, PositionSensor
from .mechanical.linkage import PlanarLinkage

COMPONENT_TYPES = {
    cls.__name__: cls
    for cls in (Volume, Orifice, PressureSource, Tank, ShaftSpeed, ServoPump, DifferentialCylinder, PilotCheckValve,
                ReliefValve, Mass, PositionSensor, PositionController, FlowSource, SignalSource,
                ServoPumpUnit, PlanarLinkage, Line, Accumulator, ChargePump, ShutOffValve,
                LSPump, LSValveSection, LSNetwork, VelocityToSpool)
}
