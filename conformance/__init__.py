"""Conformance scenarios, tolerance budgets, analytic oracles and the cross-engine runner.

Filled by the club-model and conformance issues.
"""
