"""Re-size a budgets file from a measured run: each entry's ``measured`` becomes the worst error it
judged, and its budget a stated factor of that.

Budgets must be sized from measured errors (docs/conformance.md, "Budgets"). After a change
that moves the errors (an engine's integrator, a scenario's window, a new club document), the
honest way to update them is to measure and write down what was measured::

    interchange conform --backends all --format json > run.json
    python -m interchange.conformance.rebudget run.json -o budgets.toml   # --factor 3

Each entry's ``measured`` becomes the worst error it judged in ``run.json`` (4 significant
figures, in the entry's own terms: error/scale for rel, the error for abs) and its ``rel`` or
``abs`` becomes ``factor`` × that, rounded *up* to two significant figures. Everything else in
the file — comments, the order, each entry's reason — is kept byte for byte; the tool lists the
entries whose measurement moved by more than 10 %, whose reasons (which quote numbers) a person
must then reread. An entry that judged nothing, or only errors of exactly zero, cannot be sized:
the tool refuses, naming it, rather than invent a number. ``--table`` prints the run's budget
table as docs/conformance.md shows it.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from pathlib import Path
from typing import Any

from interchange.atomic_io import atomic_write_text
from interchange.conformance.budgets import default_budgets_path, load_budgets
from interchange.errors import InterchangeError
from interchange.wire.jsonio import read_json_file

__all__ = ["resize", "round_up", "markdown_table", "main", "DEFAULT_FACTOR"]

#: Budget over measured error the bundled budgets use (the loader allows up to max_factor).
DEFAULT_FACTOR = 3.0


def round_up(x: float, digits: int = 2) -> float:
    """``x`` rounded up to ``digits`` significant figures (3.01e-3 → 3.1e-3)."""
    if x <= 0.0:
        raise ValueError("only positive numbers")
    exponent = math.floor(math.log10(x)) - digits + 1
    scaled = x / 10.0 ** exponent
    return math.ceil(scaled - 1e-9) * 10.0 ** exponent


def _number(x: float, digits: int) -> str:
    return f"{x:.{digits - 1}e}".replace("e-0", "e-").replace("e+0", "e")


def resize(budgets_text: str, usage: list[dict[str, Any]], factor: float = DEFAULT_FACTOR
           ) -> tuple[str, list[str]]:
    """The budgets file's text with every entry's value and ``measured`` taken from ``usage``
    (the ``budget_usage`` of ``interchange conform --format json``, in file order); returns
    the text and one line per entry whose measurement moved by more than 10 %."""
    parts = budgets_text.split("\n[[budget]]\n")
    if len(parts) - 1 != len(usage):
        raise InterchangeError(f"the run judged with {len(usage)} budget entries; this file has "
                               f"{len(parts) - 1}: measure with this file (--budgets)")
    notes, out = [], [parts[0]]
    for i, (block, use) in enumerate(zip(parts[1:], usage, strict=True)):
        if use["entry"] != f"/budget/{i}":
            raise InterchangeError(f"the run's budget usage is not in file order at {use['entry']}")
        worst = use["worst"]
        if not use["comparisons"] or worst is None or worst == 0.0:
            raise InterchangeError(f"/budget/{i} ({use['selects']}) judged "
                                   + ("nothing" if not use["comparisons"] else "only exact "
                                      "agreement") + ": it cannot be sized from this run")
        kind = use["kind"]
        value = round_up(factor * worst)
        old = re.search(r"^measured = (\S+)$", block, re.M)
        if old is None or not re.search(rf"^{kind} = \S+$", block, re.M):
            raise InterchangeError(f"/budget/{i}: no '{kind} =' and 'measured =' lines to rewrite")
        before = float(old.group(1))
        block = re.sub(rf"^{kind} = \S+$", f"{kind} = {_number(value, 2)}", block, count=1,
                       flags=re.M)
        block = re.sub(r"^measured = \S+$", f"measured = {_number(worst, 4)}", block, count=1,
                       flags=re.M)
        if abs(worst / before - 1.0) > 0.1:
            notes.append(f"/budget/{i} {use['selects']}: measured {before:.4g} -> {worst:.4g} "
                         f"({use['worst_comparison']}); reread its reason")
        out.append(block)
    return "\n[[budget]]\n".join(out), notes


def markdown_table(usage: list[dict[str, Any]]) -> str:
    """The budget table of docs/conformance.md from a run's ``budget_usage``: every entry, its
    budget, its recorded measurement, the worst error it judged and the ratio."""
    rows = ["| entry | selects (scenario/quantity/backend[~versus]/against) | kind | budget | "
            "measured | worst, this run | budget/worst | comparisons |",
            "|---|---|---|---|---|---|---|---|"]
    for u in usage:
        worst, factor = u["worst"], u["budget_over_worst"]
        rows.append(f"| {u['entry']} | `{u['selects']}` | {u['kind']} | {u['budget']:.2e} | "
                    f"{u['measured']:.2e} | {'-' if worst is None else f'{worst:.2e}'} | "
                    f"{'-' if factor is None else f'{factor:.2f}'} | {u['comparisons']} |")
    return "\n".join(rows) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m interchange.conformance.rebudget",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("run", help="the JSON of interchange conform --format json")
    parser.add_argument("--budgets", help="the budgets file the run was judged with (default: "
                                          "the bundled one)")
    parser.add_argument("--factor", type=float, default=DEFAULT_FACTOR,
                        help="budget over measured error (default: %(default)g)")
    parser.add_argument("-o", "--output", help="write the resized file here (default: stdout)")
    parser.add_argument("--table", action="store_true",
                        help="print the run's budget table (docs/conformance.md) instead")
    args = parser.parse_args(argv)
    if args.table:
        try:
            sys.stdout.write(markdown_table(read_json_file(args.run)["budget_usage"]))
        except (InterchangeError, KeyError, TypeError) as exc:
            print(f"rebudget: error: {exc}", file=sys.stderr)
            return 1
        return 0
    path = Path(args.budgets) if args.budgets else default_budgets_path()
    try:
        budgets = load_budgets(path)
        if not 1.0 < args.factor <= budgets.max_factor:
            raise InterchangeError(f"--factor must be above 1 and at most the file's max_factor "
                                   f"({budgets.max_factor:g})")
        run = read_json_file(args.run)
        text, notes = resize(path.read_text(encoding="utf-8"), run["budget_usage"],
                             args.factor)
    except (InterchangeError, KeyError, TypeError) as exc:
        print(f"rebudget: error: {exc}", file=sys.stderr)
        return 1
    if args.output:
        atomic_write_text(args.output, text)
        load_budgets(args.output)  # the result must load: every budget within its factor
    else:
        sys.stdout.write(text)
    for note in notes:
        print(note, file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
