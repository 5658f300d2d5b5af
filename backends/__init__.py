"""Engine adapters, installed as ``interchange.backends``: one module per engine, each building
an engine-neutral multibody tree behind the ``Engine`` protocol of :mod:`.plant`, and the
registry of :mod:`.base`. Engine modules are imported only when a backend is asked for, so a
missing engine never breaks the core or the other backends (docs/multibody.md)."""
