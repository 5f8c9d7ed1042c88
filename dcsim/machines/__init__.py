"""Machine builders: a model YAML with `builder: NAME` is turned into a System by BUILDERS[NAME]."""


def _excavator(data, path):
    from dcsim.machines.excavator import Excavator

    return Excavator(data, path)


BUILDERS = {"excavator": _excavator}
