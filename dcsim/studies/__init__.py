"""Studies built on models: the LS/DC comparison (compare/), parameter sweeps (sweep/), sizing of the
low-pressure source (sizing/), diagnosis against a measured record (diagnosis/), the operating quadrants."""
