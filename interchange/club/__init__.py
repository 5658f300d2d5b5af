"""The club as a mechanism: shaft profiles, the lumped flexible club model, the head as a rigid
body, the test rigs, the club's part of an engine-neutral multibody tree, and the club-level
plant the conformance procedures drive (docs/club-model.md)."""
