"""The regression dashboard: a static, self-contained site of a history of conformance runs
(``interchange dashboard``): :mod:`.site` assembles it, :mod:`.charts` draws the Plotly figures,
:mod:`.tables` writes the HTML tables and the per-run comparison pages."""
