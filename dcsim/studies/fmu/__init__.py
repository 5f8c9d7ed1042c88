"""Exchange with other tools: a model's DAE as an FMI 3.0 Model Exchange FMU (export.py), its algebraics solved
inside by Newton (build.py), checked by simulating it with fmpy against dcsim's IDAS run (check.py)."""
