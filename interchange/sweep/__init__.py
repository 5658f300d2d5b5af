"""Club sweeps on Dask distributed: a spec of parameters to vary (grids or seeded random
samples) over a baseline club, each point swung in each engine with the player's torques held,
one typed row per point × engine (docs/sweep.md)."""
