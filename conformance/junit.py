"""JUnit XML of a conformance run: one test case per scenario × backend × reference × quantity,
one test suite per scenario, so CI systems list every comparison and show failures with the
error, the budget and the budget's reason. Deterministic (no timestamps, times 0)."""

from __future__ import annotations

from xml.etree import ElementTree as ET

from interchange.conformance.runner import Verdict

__all__ = ["junit_xml"]


def _fmt(x: float | None) -> str:
    return "none" if x is None else f"{x:.6g}"


def junit_xml(verdicts: list[Verdict]) -> bytes:
    suites = ET.Element("testsuites", name="interchange conform", tests=str(len(verdicts)),
                        failures=str(sum(not v.passed for v in verdicts)), errors="0", time="0")
    by_scenario: dict[str, list[Verdict]] = {}
    for v in verdicts:
        by_scenario.setdefault(v.scenario, []).append(v)
    for scenario, items in by_scenario.items():
        suite = ET.SubElement(suites, "testsuite", name=scenario, tests=str(len(items)),
                              failures=str(sum(not v.passed for v in items)), errors="0",
                              skipped="0", time="0")
        for v in items:
            case = ET.SubElement(suite, "testcase", classname=f"interchange.conform.{scenario}",
                                 name=f"{v.backend} vs {v.reference}: {v.quantity}", time="0")
            ET.SubElement(case, "system-out").text = (
                f"error {_fmt(v.error)} {v.unit} (rms {_fmt(v.rms)}), budget {_fmt(v.budget)}")
            if not v.passed:
                failure = ET.SubElement(case, "failure", type="over_budget",
                                        message=f"error {_fmt(v.error)} {v.unit} > budget "
                                                f"{_fmt(v.budget)} {v.unit}")
                failure.text = v.reason
    ET.indent(suites)
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(suites, encoding="utf-8") \
        + b"\n"
