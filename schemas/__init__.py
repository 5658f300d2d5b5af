"""The JSON Schemas (Draft 2020-12) of the three v1 wire formats, shipped as package data.

Installed as ``interchange.schemas``; read them through :mod:`interchange.wire`.
"""
