"""Bad input: clear messages with file, pointer, constraint and value; exit codes; atomicity."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from interchange import atomic_io, wire
from interchange.cli import main
from interchange.errors import DocumentError, JsonSyntaxError, UnknownWireVersionError
from tests.conftest import set_at

GOLDEN = Path(__file__).parent / "golden"
FD = "golf-club/fitting-document/v1"


def _write(tmp_path: Path, name: str, content) -> Path:
    path = tmp_path / name
    path.write_text(content if isinstance(content, str) else json.dumps(content), "utf-8")
    return path


def test_malformed_json_reports_line_and_column(tmp_path):
    path = _write(tmp_path, "bad.json", '{\n  "wire_version": "x",\n  "a": [1, 2,,]\n}')
    with pytest.raises(JsonSyntaxError) as info:
        wire.load(path)
    assert (info.value.line, info.value.column) == (3, 14)
    assert str(info.value).startswith(f"{path}:3:14: malformed JSON")


@pytest.mark.parametrize("text, reason", [
    ('{"a": NaN}', "NaN is not a JSON number"),
    ('{"a": -Infinity}', "-Infinity is not a JSON number"),
    ('{"a": 1, "a": 2}', "duplicate key 'a'"),
])
def test_json_extensions_are_refused(tmp_path, text, reason):
    with pytest.raises(JsonSyntaxError) as info:
        wire.load(_write(tmp_path, "x.json", text))
    assert reason in str(info.value)


def test_overflowing_number_is_reported_by_pointer(tmp_path, fitting_example):
    text = json.dumps(fitting_example).replace('"mass_grams": 198.5', '"mass_grams": 1e999')
    with pytest.raises(DocumentError) as info:
        wire.load(_write(tmp_path, "big.json", text))
    assert info.value.pointer == "/head/mass_grams"
    assert "finite" in str(info.value)


def test_unknown_wire_version_lists_supported(tmp_path, fitting_example):
    doc = set_at(fitting_example, "/wire_version", "golf-club/fitting-document/v9")
    with pytest.raises(UnknownWireVersionError) as info:
        wire.load(_write(tmp_path, "v9.json", doc))
    message = str(info.value)
    assert "golf-club/fitting-document/v9" in message and "/wire_version" in message
    for version in wire.SUPPORTED_VERSIONS:
        assert version in message


def test_document_error_names_file_pointer_constraint_and_value(tmp_path, fitting_example):
    doc = set_at(fitting_example, "/head/coefficient_of_restitution", 1.2)
    path = _write(tmp_path, "cor.json", doc)
    with pytest.raises(DocumentError) as info:
        wire.load(path)
    assert str(info.value) == (f"{path}: invalid document (1 problem(s))\n"
                               "  at /head/coefficient_of_restitution: must be < 1 (found 1.2)")


def test_atomic_write_leaves_no_partial_file_on_failure(tmp_path, monkeypatch):
    target = tmp_path / "out.json"
    target.write_bytes(b"old\n")

    def boom(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(atomic_io.os, "replace", boom)
    with pytest.raises(OSError):
        atomic_io.atomic_write_bytes(target, b"new content")
    assert target.read_bytes() == b"old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.json"]


def test_atomic_write_replaces_and_keeps_mode(tmp_path):
    target = tmp_path / "out.json"
    target.write_bytes(b"old")
    os.chmod(target, 0o640)
    atomic_io.atomic_write_bytes(target, b"new")
    assert target.read_bytes() == b"new" and (target.stat().st_mode & 0o777) == 0o640


# ------------------------------------------------------------------------------------ CLI

def test_validate_json_of_valid_example(capsys):
    path = str(Path(__file__).parent / "golden" / "fitting-document.canonical.json")
    assert main(["validate", "--format", "json", path]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"file", "wire_version", "valid", "findings"}
    assert out["valid"] is True and out["wire_version"] == FD
    assert {f["code"] for f in out["findings"] if f["severity"] == "warning"} == {
        "BALANCE_POINT", "FREQUENCY"}
    for f in out["findings"]:
        assert {"code", "severity", "pointer", "message"} <= set(f)


def test_validate_exit_1_with_error_findings(tmp_path, capsys, fitting_example):
    bad = _write(tmp_path, "bad.json", set_at(fitting_example, "/head/mass_grams", -1))
    assert main(["validate", "--format", "json", str(bad)]) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["valid"] is False
    assert out["findings"][0]["pointer"] == "/head/mass_grams"
    assert out["findings"][0]["severity"] == "error"


def test_validate_several_files_prints_a_list(tmp_path, capsys, fitting_example):
    good = _write(tmp_path, "good.json", fitting_example)
    broken = _write(tmp_path, "broken.json", "{")
    missing = tmp_path / "missing.json"
    assert main(["validate", "--format", "json", str(good), str(broken), str(missing)]) == 1
    out = json.loads(capsys.readouterr().out)
    assert [r["valid"] for r in out] == [True, False, False]
    assert out[1]["findings"][0]["code"] == "JSON_SYNTAX"
    assert out[2]["findings"][0]["code"] == "FILE_UNREADABLE"


def test_canonicalize_writes_golden_bytes(tmp_path):
    out = tmp_path / "c.json"
    example = Path(sys.modules["interchange"].__file__).parent / "examples" / "fitting-report.json"
    assert main(["canonicalize", str(example), "-o", str(out)]) == 0
    assert out.read_bytes() == (GOLDEN / "fitting-report.canonical.json").read_bytes()


def test_canonicalize_bad_input_writes_nothing(tmp_path, capsys, fitting_example):
    bad = _write(tmp_path, "bad.json", set_at(fitting_example, "/grip/length_mm", 2000))
    out = tmp_path / "c.json"
    assert main(["canonicalize", str(bad), "-o", str(out)]) == 1
    assert not out.exists()
    err = capsys.readouterr().err
    assert "/grip/length_mm" in err and "Traceback" not in err


def test_canonicalize_into_missing_directory_is_a_usage_error(tmp_path, capsys):
    example = Path(sys.modules["interchange"].__file__).parent / "examples" / "fitting-report.json"
    assert main(["canonicalize", str(example), "-o", str(tmp_path / "no" / "c.json")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_schema_command(capsys):
    assert main(["schema", "fitting-document"]) == 0
    schema = json.loads(capsys.readouterr().out)
    assert schema["$id"] == "https://affinedrift.com/schemas/golf-club/fitting-document/v1.json"
    assert main(["schema", "swing-sim/delivery-trajectory/v1"]) == 0
    capsys.readouterr()
    assert main(["schema", "nope"]) == 2
    assert "known:" in capsys.readouterr().err


def test_examples_copy(tmp_path, capsys):
    assert main(["examples", "--copy", str(tmp_path / "ex"), "--format", "json"]) == 0
    listing = json.loads(capsys.readouterr().out)
    assert sorted(i["name"] for i in listing) == ["delivery-trajectory.json",
                                                 "fitting-document.json", "fitting-report.json"]
    for item in listing:
        assert wire.load(item["path"]).wire_version == item["wire_version"]
    assert main(["examples", "--copy", str(tmp_path / "ex")]) == 2  # refuses to overwrite
    assert main(["examples", "--copy", str(tmp_path / "ex"), "--force"]) == 0


def test_version_command(capsys):
    assert main(["version", "--format", "json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["interchange"] and FD in info["wire_versions"]


def test_usage_error_exits_2(capsys):
    with pytest.raises(SystemExit) as info:
        main(["validate"])
    assert info.value.code == 2


def test_console_script_prints_no_traceback(tmp_path):
    bad = _write(tmp_path, "bad.json", '{"wire_version": 3}')
    proc = subprocess.run([sys.executable, "-m", "interchange", "canonicalize", str(bad)],
                          capture_output=True, text=True)
    assert proc.returncode == 1
    assert "Traceback" not in proc.stderr
    assert "unknown wire version 3" in proc.stderr and str(bad) in proc.stderr


def test_invalid_utf8_reports_line_and_column(tmp_path):
    path = tmp_path / "latin1.json"
    path.write_bytes(b'{\n  "name": "caf\xe9"\n}')
    with pytest.raises(JsonSyntaxError) as info:
        wire.load(path)
    assert (info.value.line, info.value.column) == (2, 15)  # the 'é' after '  "name": "caf'
    assert "not valid UTF-8" in str(info.value)
