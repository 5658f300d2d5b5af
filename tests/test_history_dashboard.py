"""``interchange history`` and ``interchange dashboard``: a history of 52 real small runs (varied
revisions; three with planted regressions) stays compact, reads back in time order and builds a
self-contained site in which exactly the regressed runs are marked and linked; the site draws in
headless Chromium without a console error; bad stores and inputs are refused cleanly."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from interchange.cli import main
from tests.browser import browser, pixels_near
from tests.conftest import require_module
from tests.small_runs import at_revision, small_run, variant_scenarios

#: Its module fixtures are computed once: on one xdist worker (docs/testing.md).
pytestmark = pytest.mark.xdist_group("history_dashboard")

RUNS = 52
#: Run number (1-based) → the planted regression it carries.
PLANTED = {20: "heavy head", 35: "step", 45: "defect"}


def _time(n: int) -> str:
    return f"2026-11-{1 + (n - 1) // 24:02d}T{(n - 1) % 24:02d}:00:00Z"


@pytest.fixture(scope="module")
def history(tmp_path_factory):
    """52 small MuJoCo runs added to one store, each at its own revision and hour: the three
    planted ones run for real, the clean ones one run recorded at 49 revisions (the bytes a
    rerun of the same code on the same inputs writes: tests/test_conform_cli.py holds that)."""
    require_module("mujoco")
    tmp = tmp_path_factory.mktemp("history")
    store = tmp / "store"
    variants = {"heavy head": {"scenarios": variant_scenarios(tmp / "heavy", 1.01)},
                "step": {"scenarios": variant_scenarios(tmp / "step", fixed_step_s=2e-5)},
                "defect": {"defects": ["torsion_stiffness_minus_5pct@mujoco"]}}
    archives = []
    clean = small_run(tmp, "clean", "0" * 40)  # the 49 clean runs: one run, 49 revisions
    for n in range(1, RUNS + 1):
        if n in PLANTED:
            archive, timings = small_run(tmp, f"run{n:02d}", f"{n:040x}",
                                         **variants[PLANTED[n]])
        else:
            archive, timings = at_revision(*clean, tmp, f"run{n:02d}", f"{n:040x}")
        assert main(["history", "add", str(archive), "--store", str(store), "--timings",
                     str(timings), "--time", _time(n)]) == 0
        archives.append(archive)
    return tmp, store, archives, None


@pytest.fixture(scope="module")
def site(history):
    tmp, store, _archives, _made = history
    out = tmp / "site"
    assert main(["dashboard", "--store", str(store), "-o", str(out)]) == 0
    return out


def test_the_store_is_compact_and_reads_back_in_time_order(history, capsys):
    """One header and one line per run, oldest first, each run's revision; the index is a small
    fraction of the archives it summarises (no trajectories, no poses)."""
    tmp, store, archives, _made = history
    lines = (store / "index.jsonl").read_text(encoding="utf-8").splitlines()
    assert json.loads(lines[0]) == {"history_version": "interchange/history/v1"}
    records = [json.loads(line) for line in lines[1:]]
    assert [r["revision"] for r in records] == [f"{n:040x}" for n in range(1, RUNS + 1)]
    assert [r["time_utc"] for r in records] == sorted(r["time_utc"] for r in records)
    index_bytes = (store / "index.jsonl").stat().st_size
    archive_bytes = sum(a.stat().st_size for a in archives)
    assert index_bytes < archive_bytes / 20
    assert index_bytes / RUNS < 8000     # 7 verdict rows, 5 results, 2 summaries and timings
    timing = records[0]["timings"]
    assert {t["scenario"] for t in timing} == {"modes", "driven_torque"}
    driven = next(t for t in timing if t["scenario"] == "driven_torque")
    assert driven["simulated_s"] == pytest.approx(0.2) and driven["engine_time_s"] > 0
    assert next(t for t in timing if t["scenario"] == "modes")["simulated_s"] is None
    assert main(["history", "list", "--store", str(store), "--format", "json"]) == 0
    listed = json.loads(capsys.readouterr().out)["runs"]
    assert len(listed) == RUNS and listed[44]["failed"] == 1   # the planted GJ defect


def _copy(store: Path, to: Path) -> Path:
    import shutil
    shutil.copytree(store, to)
    return to


def _records(store: Path) -> list[dict]:
    return [json.loads(x) for x in (store / "index.jsonl").read_text().splitlines()[1:]]


def test_a_run_added_out_of_order_is_sorted_in_and_the_latest_keeps_its_trajectories(
        history, tmp_path):
    """Adding an older run does not replace the newest run's trajectories; only the newest
    run's trajectories file is kept."""
    _tmp, store, archives, _made = history
    copy = _copy(store, tmp_path / "store")
    newest = _records(copy)[-1]["run_id"]
    assert [p.stem for p in (copy / "trajectories").iterdir()] == [newest]
    assert main(["history", "add", str(archives[0]), "--store", str(copy), "--time",
                 "2026-10-01T00:00:00Z"]) == 0
    records = _records(copy)
    assert records[0]["time_utc"] == "2026-10-01T00:00:00Z" and records[0]["timings"] is None
    assert [p.stem for p in (copy / "trajectories").iterdir()] == [newest]
    assert main(["history", "add", str(archives[0]), "--store", str(copy), "--time",
                 "2027-01-01T00:00:00Z"]) == 0
    assert [p.stem for p in (copy / "trajectories").iterdir()] == [_records(copy)[-1]["run_id"]]


def test_an_interrupted_add_leaves_the_store_as_it_was(history, tmp_path, monkeypatch):
    """The index is the commit: a failure while writing it leaves the old index and the old
    run's trajectories in place, and the store reads as before."""
    _tmp, store, archives, _made = history
    copy = _copy(store, tmp_path / "store")
    before = (copy / "index.jsonl").read_bytes()
    from interchange.conformance import history as module
    real = module.atomic_write_bytes

    def failing(path, data):
        if Path(path).name == "index.jsonl":
            raise OSError(28, "No space left on device", str(path))
        return real(path, data)
    monkeypatch.setattr(module, "atomic_write_bytes", failing)
    assert main(["history", "add", str(archives[0]), "--store", str(copy), "--time",
                 "2027-01-01T00:00:00Z"]) == 1
    assert (copy / "index.jsonl").read_bytes() == before
    monkeypatch.undo()
    loaded = module.read_history(copy)
    assert loaded.trajectories["run_id"] == loaded.records[-1]["run_id"]


def test_an_accepted_change_becomes_the_baseline(history, tmp_path):
    """Run 1 is clean; runs 2 and 3 carry a 1 % heavier head. Without --accept both are
    flagged (each moved from the last good run, run 1); with run 2 accepted (CI's rebaseline)
    only run 2 is, and run 3, which agrees with it, is not."""
    tmp, _store, _archives, _made = history
    from interchange.conformance.history import read_history
    from interchange.dashboard.site import regressions_between_runs
    heavy = small_run(tmp_path, "heavy", "h" * 40,
                      variant_scenarios(tmp_path / "heavy", 1.01))[0]
    flagged = {}
    for accept in (False, True):
        store = tmp_path / f"store-{accept}"
        for n in range(1, 4):
            archive = tmp / f"run{n:02d}.mcap" if n == 1 else heavy
            options = ["--accept"] if accept and n == 2 else []
            assert main(["history", "add", str(archive), "--store", str(store), "--time",
                         _time(n), *options]) == 0
        flagged[accept] = [n for n, *_ in regressions_between_runs(
            read_history(store).records)]
    assert flagged == {False: [2, 3], True: [2]}


def test_the_same_archive_at_the_same_time_is_refused(history, capsys):
    _tmp, store, archives, _made = history
    before = (store / "index.jsonl").read_bytes()
    assert main(["history", "add", str(archives[0]), "--store", str(store), "--time",
                 _time(1)]) == 1
    assert "already in" in capsys.readouterr().err
    assert (store / "index.jsonl").read_bytes() == before


def test_timings_of_another_run_are_refused(history, capsys, tmp_path):
    tmp, _store, archives, _made = history
    assert main(["history", "add", str(archives[1]), "--store", str(tmp_path / "s"),
                 "--timings", str(tmp / "run01.timings.json")]) == 1
    err = capsys.readouterr().err
    assert "/archive_sha256" in err and "another archive" in err
    assert not (tmp_path / "s").exists()


@pytest.mark.parametrize("damage, fragment", [
    (lambda text: text.replace('"revision":', '"revisio":', 1), ":2: invalid"),
    (lambda text: text + "{not json\n", ":54"),
    (lambda text: '{"history_version": "x"}\n', ":1: /history_version"),
])
def test_a_damaged_index_is_refused_naming_the_line(history, tmp_path, capsys, damage,
                                                    fragment):
    _tmp, store, archives, _made = history
    bad = tmp_path / "bad"
    bad.mkdir()
    damaged = damage((store / "index.jsonl").read_text(encoding="utf-8"))
    (bad / "index.jsonl").write_text(damaged, encoding="utf-8")
    assert main(["dashboard", "--store", str(bad), "-o", str(tmp_path / "site")]) == 1
    err = capsys.readouterr().err
    assert f"index.jsonl{fragment}" in err and "Traceback" not in err
    assert not (tmp_path / "site").exists()
    assert main(["history", "add", str(archives[0]), "--store", str(bad)]) == 1
    assert (bad / "index.jsonl").read_text(encoding="utf-8") == damaged


def test_usage_errors(history, tmp_path, capsys):
    _tmp, store, archives, _made = history
    assert main(["dashboard", "-o", str(tmp_path / "x")]) == 2
    assert main(["dashboard", "--store", str(store), str(archives[0]), "-o",
                 str(tmp_path / "x")]) == 2
    assert main(["history", "add", str(archives[0]), "--store", str(archives[1])]) == 2
    assert main(["history", "add", str(archives[0]), "--store", str(tmp_path / "s"),
                 "--time", "yesterday"]) == 2
    assert main(["history", "add", str(archives[0]), "--store", str(tmp_path / "s"),
                 "--time", "2026-12-01T10:00:00"]) == 2   # no time zone
    for moment in ("0001-01-01T00:00:00+01:00", "0999-06-01T00:00:00Z"):   # out of range
        assert main(["history", "add", str(archives[0]), "--store", str(tmp_path / "s"),
                     "--time", moment]) == 2
        assert "year must be between 1000 and 9999" in capsys.readouterr().err
    site_with_store = tmp_path / "site-with-store"
    _copy(store, site_with_store / "history")
    assert main(["dashboard", "--store", str(site_with_store / "history"), "-o",
                 str(site_with_store)]) == 2
    assert "an input of this dashboard, is inside it" in capsys.readouterr().err
    assert (site_with_store / "history" / "index.jsonl").is_file()
    keep = tmp_path / "mine"
    keep.mkdir()
    (keep / "notes.txt").write_text("precious", encoding="utf-8")
    assert main(["dashboard", "--store", str(store), "-o", str(keep)]) == 2
    assert "not a dashboard site" in capsys.readouterr().err
    assert (keep / "notes.txt").read_text(encoding="utf-8") == "precious"
    assert main(["dashboard", "--store", str(tmp_path / "none"), "-o",
                 str(tmp_path / "y")]) == 1
    assert "not a history store" in capsys.readouterr().err


def test_other_regression_budgets_judge_the_dashboard(history, tmp_path):
    """With every quantity allowed to move by half its magnitude, only the verdict that failed
    (run 45) is a regression: the drift of runs 20 and 35 is within those budgets."""
    _tmp, store, _archives, _made = history
    lenient = tmp_path / "lenient.toml"
    lenient.write_text('regression_budgets_version = "interchange/conformance-regression-'
                       'budgets/v1"\n[[budget]]\nscenario = "*"\nquantity = "*"\nrel = 0.5\n'
                       'measured = 0.0\nreason = "a test: anything moves"\n', encoding="utf-8")
    out = tmp_path / "site"
    assert main(["dashboard", "--store", str(store), "--budgets", str(lenient), "-o",
                 str(out)]) == 0
    assert [p.stem for p in (out / "comparisons").iterdir()] == \
        [_records(store)[44]["run_id"]]


def test_a_revision_with_a_unicode_line_separator_keeps_the_store_readable(tmp_path, capsys):
    """U+2028 and U+0085 are line breaks to str.splitlines: the index is written in ASCII and
    split on newlines only, so such a string in a record cannot split it."""
    require_module("mujoco")
    archive, timings = small_run(tmp_path, "odd", "rev\u2028with\x85breaks", ["modes"])
    store = tmp_path / "store"
    for n in (1, 2):
        assert main(["history", "add", str(archive), "--store", str(store), "--time",
                     _time(n)]) == 0
    capsys.readouterr()
    assert main(["history", "list", "--store", str(store), "--format", "json"]) == 0
    runs = json.loads(capsys.readouterr().out)["runs"]
    assert [r["revision"] for r in runs] == ["rev\u2028with\x85breaks"] * 2


def test_exactly_the_planted_regressions_are_marked_and_linked(history, site):
    """Each run is compared with the last good run before it: the three planted runs regress
    (a heavier head and a changed step move the results within their conformance budgets; the
    GJ defect fails a verdict), and the clean runs after each are not flagged."""
    _tmp, store, _archives, _made = history
    from interchange.conformance.history import read_history
    from interchange.dashboard.site import regressions_between_runs
    found = regressions_between_runs(read_history(store).records)
    assert [n for n, *_ in found] == sorted(PLANTED)
    by_run = {n: c for n, _r, _b, c in found}
    assert any("torsion_1 regressed" in r for r in by_run[45].regressions)
    assert not any("regressed" in r for r in by_run[20].regressions)   # verdicts still pass
    assert any("bending_x_1 moved" in r for r in by_run[20].regressions)
    index = (site / "index.html").read_text(encoding="utf-8")
    for _n, record, baseline, _c in found:
        page = site / "comparisons" / f"{record['run_id']}.html"
        assert page.is_file()
        assert f"comparisons/{record['run_id']}.html" in index
        assert baseline["revision"] in page.read_text(encoding="utf-8")
    assert len(list((site / "comparisons").iterdir())) == len(PLANTED)


def test_the_site_is_self_contained_and_the_same_history_gives_the_same_bytes(history, site,
                                                                            tmp_path):
    _tmp, store, _archives, _made = history
    index = (site / "index.html").read_text(encoding="utf-8")
    assert "<script src=" not in index and "<link " not in index
    assert index.count("* plotly.js v") == 1                 # the library, embedded once
    assert index.count("Plotly.newPlot(") == 4               # one call per chart
    again = tmp_path / "again"
    assert main(["dashboard", "--store", str(store), "-o", str(again)]) == 0
    files = sorted(p.relative_to(site) for p in site.rglob("*") if p.is_file())
    assert files == sorted(p.relative_to(again) for p in again.rglob("*") if p.is_file())
    for name in files:
        assert (site / name).read_bytes() == (again / name).read_bytes(), name
    assert main(["dashboard", "--store", str(store), "-o", str(again)]) == 0  # rebuilt in place


def test_a_dashboard_of_archives_needs_no_store(history, tmp_path):
    """Archives named on the command line, oldest first: the same verdict table; the latest
    run's trajectories come from its archive."""
    _tmp, _store, archives, _made = history
    out = tmp_path / "site"
    assert main(["dashboard", *map(str, archives[43:46]), "-o", str(out)]) == 0
    index = (out / "index.html").read_text(encoding="utf-8")
    assert 'id="trajectory-driven_torque"' in index
    assert len(list((out / "comparisons").iterdir())) == 1   # run 45 of the history


def _charts(driver) -> list[dict]:
    return driver.execute_script("""
        return [...document.querySelectorAll('div.chart')].map(c => {
          const plot = c.querySelector('.js-plotly-plot');
          return {id: c.dataset.chart, expected: Number(c.dataset.traces),
                  traces: plot && plot.data ? plot.data.length : -1,
                  svg: c.querySelectorAll('.main-svg').length,
                  drawn: c.querySelectorAll('.scatterlayer .trace').length,
                  points: c.querySelectorAll('.scatterlayer .point').length,
                  lines: [...c.querySelectorAll('.scatterlayer path.js-line')]
                           .filter(p => (p.getAttribute('d') || '').length > 20).length};
        });""")


def test_the_dashboard_draws_in_a_headless_browser(history, site, tmp_path):
    """Chromium opens the page from disk: no console error; every chart has its SVG and has
    drawn every trace (lines with points, not just a frame); the verdict filter works; a
    regression link opens its comparison page; screenshots are saved."""
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select, WebDriverWait
    tmp, _store, _archives, _made = history
    driver = browser()
    try:
        driver.get((site / "index.html").as_uri())
        WebDriverWait(driver, 90).until(lambda d: d.execute_script(
            "return [...document.querySelectorAll('div.chart')].every("
            "c => c.querySelector('.main-svg'))"))
        charts = _charts(driver)
        ids = [c["id"] for c in charts]
        assert ids == ["ratio-modes", "ratio-driven_torque", "speed",
                       "trajectory-driven_torque"]
        for c in charts:
            assert c["traces"] == c["expected"] > 0, c
            assert c["svg"] >= 1 and c["drawn"] == c["traces"], c
            assert c["lines"] >= c["traces"] * (0.5 if c["id"].startswith("trajectory") else 1)
        ratio = next(c for c in charts if c["id"] == "ratio-modes")
        assert ratio["traces"] == 5 and ratio["points"] >= 5 * (RUNS - 1)
        errors = [e for e in driver.get_log("browser") if e["level"] == "SEVERE"]
        assert not errors, errors
        total = len(driver.find_elements(By.CSS_SELECTOR, "#verdicts tbody tr"))
        assert total == 7     # modes: 5 against the FE oracle; driven_torque: 2 momenta
        Select(driver.find_element(By.ID, "filter-scenario")).select_by_value("modes")
        assert driver.find_element(By.ID, "verdict-count").text == "5"
        Select(driver.find_element(By.ID, "filter-status")).select_by_value("fail")
        assert driver.find_element(By.ID, "verdict-count").text == "0"
        Select(driver.find_element(By.ID, "filter-scenario")).select_by_value("")
        Select(driver.find_element(By.ID, "filter-status")).select_by_value("")
        assert driver.find_element(By.ID, "verdict-count").text == str(total)
        shot = driver.find_element(By.ID, "ratio-modes").screenshot_as_png
        (tmp / "dashboard-ratio-modes.png").write_bytes(shot)
        driver.set_window_size(1400, 5200)
        driver.save_screenshot(str(tmp / "dashboard.png"))
        links = driver.find_elements(By.CSS_SELECTOR, "#regressed a")
        assert len(links) == len(PLANTED)
        links[-1].click()
        WebDriverWait(driver, 30).until(lambda d: d.find_elements(By.ID, "findings"))
        findings = driver.find_element(By.ID, "findings").text
        assert "torsion_1 regressed" in findings
        assert not [e for e in driver.get_log("browser") if e["level"] == "SEVERE"]
    finally:
        driver.quit()
    assert pixels_near(shot, "#1f77b4") > 200    # MuJoCo's lines drawn in its colour
    saved = Path(tmp / "dashboard.png")
    assert saved.stat().st_size > 50_000


@pytest.mark.parametrize("content, fragment", [
    (b"[1, 2]", "/runs: expected an object"),
    (b'{"runs": {"modes": {}}}', "/runs/modes: expected scenario/backend"),
    (b"\xff\xfe", "not UTF-8"),
])
def test_damaged_trajectories_are_refused_naming_the_file(history, tmp_path, capsys, content,
                                                          fragment):
    _tmp, store, _archives, _made = history
    copy = _copy(store, tmp_path / "store")
    (target,) = (copy / "trajectories").iterdir()
    target.write_bytes(content)
    assert main(["dashboard", "--store", str(copy), "-o", str(tmp_path / "site")]) == 1
    err = capsys.readouterr().err
    assert str(target) in err and fragment in err and "Traceback" not in err
