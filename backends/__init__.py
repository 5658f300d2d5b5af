"""Engine adapters (one module per engine) behind one Plant protocol, and their registry.

Filled by the club-model issue; the core never imports this package.
"""
