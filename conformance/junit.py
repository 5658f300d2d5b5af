"""JUnit XML of a conformance run (and of a comparison of two runs, :func:`regression_junit_xml`):
one test case per scenario × backend × reference × quantity,
one test suite per scenario, so CI systems list every comparison and show failures with the
error, the budget and the budget's reason. Deterministic (no timestamps, times 0)."""

from __future__ import annotations

from typing import TYPE_CHECKING
from xml.etree import ElementTree as ET

from interchange.conformance.runner import Verdict

if TYPE_CHECKING:
    from interchange.conformance.regression import RunComparison

__all__ = ["junit_xml", "regression_junit_xml"]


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


def regression_junit_xml(comparison: RunComparison) -> bytes:
    """JUnit XML of ``interchange compare``: a suite 'verdicts' with one case per comparison
    (failing when it regressed), a suite 'drift' with one case per engine quantity (failing
    when it moved beyond its regression budget) and a suite 'runs' with a case that fails when
    NEW did not finish and one per run of BASE that NEW lacks (failing unless removals are
    allowed). Deterministic."""
    verdicts = comparison.verdicts
    drifts = comparison.drifts
    removed = comparison.runs_removed
    removals_failing = 0 if comparison.removals_allowed else len(removed)
    run_failures = len(comparison.incomplete) + removals_failing
    failures = sum(c.regression for c in verdicts) + sum(not d.passed for d in drifts) \
        + run_failures
    suites = ET.Element("testsuites", name="interchange compare",
                        tests=str(len(verdicts) + len(drifts) + 1 + len(removed)),
                        failures=str(failures), errors="0", time="0")
    suite = ET.SubElement(suites, "testsuite", name="runs", tests=str(1 + len(removed)),
                          failures=str(run_failures), errors="0", skipped="0", time="0")
    case = ET.SubElement(suite, "testcase", classname="interchange.compare.runs",
                         name="NEW finished", time="0")
    if comparison.incomplete:
        ET.SubElement(case, "failure", type="incomplete",
                      message=comparison.incomplete[0]).text = comparison.incomplete[0]
    for run in removed:
        case = ET.SubElement(suite, "testcase", classname="interchange.compare.runs",
                             name=f"{run} still run", time="0")
        if comparison.removals_allowed:
            ET.SubElement(case, "system-out").text = "removed (expected: --allow-removed)"
        else:
            message = f"{run}: BASE finished it and NEW does not hold it"
            ET.SubElement(case, "failure", type="removed", message=message).text = message
    suite = ET.SubElement(suites, "testsuite", name="verdicts", tests=str(len(verdicts)),
                          failures=str(sum(c.regression for c in verdicts)), errors="0",
                          skipped="0", time="0")
    for c in verdicts:
        scenario, backend, reference, quantity = c.key
        case = ET.SubElement(suite, "testcase", classname=f"interchange.compare.{scenario}",
                             name=f"{backend} vs {reference}: {quantity}", time="0")
        row = c.to_json()
        ET.SubElement(case, "system-out").text = (
            f"{c.status}: error {_fmt(row['error']['base'])} -> {_fmt(row['error']['new'])} "
            f"{c.unit}, margin {_fmt(row['margin']['base'])} -> {_fmt(row['margin']['new'])}")
        if c.regression:
            ET.SubElement(case, "failure", type=c.status,
                          message=f"{c.status}: error {_fmt(row['error']['new'])} {c.unit} > "
                                  f"budget {_fmt((c.new or {}).get('budget'))}"
                          ).text = row["reason"] or ""
    suite = ET.SubElement(suites, "testsuite", name="drift", tests=str(len(drifts)),
                          failures=str(sum(not d.passed for d in drifts)), errors="0",
                          skipped="0", time="0")
    for d in drifts:
        case = ET.SubElement(suite, "testcase",
                             classname=f"interchange.compare.drift.{d.scenario}",
                             name=f"{d.backend}: {d.quantity}", time="0")
        ET.SubElement(case, "system-out").text = (
            f"moved {_fmt(d.move)} {d.unit} of {_fmt(d.scale)}, budget {_fmt(d.budget)}")
        if not d.passed:
            ET.SubElement(case, "failure", type="moved", message=d.reason).text = d.reason
    ET.indent(suites)
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(suites, encoding="utf-8") \
        + b"\n"
