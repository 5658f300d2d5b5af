"""The cross-engine conformance harness, installed as ``interchange.conformance``: scenarios,
the rig procedures every backend runs, the oracles' answers, normalisation to delivery
trajectories, budgets and verdicts (:mod:`.runner`), the suite as one library call
(:mod:`.suite`), planted defects, the MCAP archive and JUnit (docs/conformance.md)."""
