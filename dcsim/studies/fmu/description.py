"""Finishing modelDescription.xml: units defined, start values in full precision, a description for each variable.

CasADi writes start values with six digits and units that no <UnitDefinitions> declares (fmpy's validation refuses
that); dcsim names every variable as `dcsim params` and `dcsim run` do.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET

from dcsim.studies.fmu.build import FmuLayout


def finish_description(path, layout: FmuLayout, parameter_text: dict, tool: str):
    """Rewrite the modelDescription.xml at `path` in place."""
    tree = ET.parse(path)
    root = tree.getroot()
    root.set("generationTool", tool)
    root.set("description", f"dcsim model '{layout.name}': the DAE with its algebraics solved inside (FMI 3.0 ME)")
    units = set()
    variables = root.find("ModelVariables")
    for var in variables:
        name = var.get("name")
        if var.get("unit"):
            units.add(var.get("unit"))
        if name in layout.starts and var.get("start") is not None:
            var.set("start", repr(layout.starts[name]))
        text = parameter_text.get(name) or layout.descriptions.get(name)
        if text:
            var.set("description", text)
        if name.startswith("der(") and name[4:-1] in layout.descriptions:
            var.set("description", f"time derivative of {name[4:-1]}")
        if name.startswith("__assign__der(") and name.endswith(")__"):  # CasADi's name: not a legal FMI name
            var.set("name", f"dcsim_internal.der_assign.{name[14:-3]}")
            var.set("description", f"CasADi's copy of der({name[14:-3]})")
    # a state that is also an output has an exact start: it is not an initial unknown (FMI 3.0, 2.4.8.3)
    exact = {var.get("valueReference") for var in variables if var.get("initial") == "exact"}
    structure = root.find("ModelStructure")
    for entry in list(structure):
        if entry.tag == "InitialUnknown" and entry.get("valueReference") in exact:
            structure.remove(entry)
    if units:
        defs = ET.Element("UnitDefinitions")
        for unit in sorted(units):
            ET.SubElement(defs, "Unit", {"name": unit})
        position = list(root).index(variables)
        for i, child in enumerate(list(root)):
            if child.tag in ("ModelExchange", "CoSimulation", "ScheduledExecution"):
                position = i + 1  # after the interface elements, before ModelVariables (the schema's order)
        root.insert(position, defs)
    ET.indent(tree)
    tree.write(path, encoding="UTF-8", xml_declaration=True)
