"""Engine-free references and procedures: analytic oracles, the rig procedures every backend
runs (static, modal, free vibration), modal analysis of the chain, and convergence studies.
The cross-engine runner and tolerance budgets build on these.
"""
