"""Engine adapters, one module per engine, behind the Plant protocol and registry of
:mod:`interchange.backends.base`. Engine modules are imported only when a backend is asked for, so a missing
engine never breaks the core or the other backends.
"""
