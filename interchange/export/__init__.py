"""Model export: the engine-neutral multibody tree of a club (and golfer) written as each
engine's own model file — MJCF, URDF, SDF and OpenSim's ``.osim`` (docs/export.md)."""
