"""Data of the fitting session: the launch-monitor column map (``columns.toml``)."""
