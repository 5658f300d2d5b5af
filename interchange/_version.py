"""The project version, single-sourced for packaging and for run metadata."""

__version__ = "0.1.0"
