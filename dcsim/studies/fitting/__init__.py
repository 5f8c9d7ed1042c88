"""Fitting the loss models to measurements: CSV in, fitted YAML and plot out (`dcsim fit`).

The loss equations themselves (pump map Eq. 1-3, friction Eq. 4-8, check valve Eq. 11) are dcsim.losses; this
package finds their coefficients and writes the YAML files that models include.
"""
from dcsim.studies.fitting.check_valve import fit_check_valve, write_check_valve_yaml
from dcsim.studies.fitting.files import fit_check_valve_file, fit_friction_file, fit_pump_file, format_report
from dcsim.studies.fitting.friction import fit_stribeck, friction_from_measurement, write_stribeck_yaml
from dcsim.studies.fitting.pump import fit_pump_map, write_pump_map_yaml

__all__ = ["fit_check_valve", "fit_check_valve_file", "fit_friction_file", "fit_pump_file", "fit_pump_map",
           "fit_stribeck", "format_report", "friction_from_measurement", "write_check_valve_yaml",
           "write_pump_map_yaml", "write_stribeck_yaml"]
