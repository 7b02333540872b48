"""``sbwopt catalog check`` run in-process through :func:`sbwopt.cli.main`."""

from __future__ import annotations

from pathlib import Path

import pytest

import sbwopt.cli as cli

ROOT = Path(__file__).resolve().parents[1]
THESIS = ROOT / "catalogs" / "thesis.yaml"
THESIS_POLY5 = ROOT / "catalogs" / "thesis-poly5.yaml"
EXAMPLES = sorted((ROOT / "catalogs" / "examples").glob("*.csv"))


@pytest.fixture
def main():
    """The CLI entry point, run in-process."""
    return cli.main


def test_check_thesis(main, capsys):
    assert main(["catalog", "check", str(THESIS)]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    assert f"{THESIS}: 5 entries (1 spring, 1 brake, 3 motors)" in out
    assert "OK: 5 entries in 1 file" in out
    for text in (
        "springs (1):",
        "brakes (1):",
        "motors (3):",
        "spring-0.102",
        "k 5.844 N*m/rad (0.102 N*m/deg)",
        "LORD-RD-2069-01",
        "T_b 5.75 N*m at 1.5 A, drag 0 N*m, R 21 ohm",
        "BN34-35EN-01LH",
        "peak 4.93 N*m, Kt 0.0424 N*m/A (116 A peak), R 0.05 ohm, 24 V, 1.76 kg",
    ):
        assert text in out, text
    entry_lines = [ln for ln in out.splitlines() if ln.startswith("  ")]
    assert len(entry_lines) == 5


def test_check_several_files_with_csv(main, capsys):
    assert main(["catalog", "check", str(THESIS), str(THESIS_POLY5), *map(str, EXAMPLES)]) == 0
    out = capsys.readouterr().out
    assert f"{THESIS_POLY5}: 1 entry (1 brake)" in out
    assert f"[{THESIS_POLY5}]" in out and "model poly5" in out


def test_check_csv_with_kind_flag(main, capsys, tmp_path):
    path = tmp_path / "rig.csv"
    path.write_text("id,rate_nm_per_rad,mass_kg,cost_usd\nS9,0.2 N*m/deg,0.3,2\n")
    assert main(["catalog", "check", "--kind", "spring", str(path)]) == 0
    assert "S9" in capsys.readouterr().out


def test_broken_file_exits_2_with_one_line(main, capsys, tmp_path):
    path = tmp_path / "x.yaml"
    path.write_text(
        "motors:\n  - id: BN23\n    peak_torque_nm: 2\n    torque_constant_nm_per_a: "
        "0.03\n    resistance_ohm: -0.1\n    mass_kg: 1\n    cost_usd: 1\n"
    )
    assert main(["catalog", "check", str(path)]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err == f"error: {path}: motors[0] 'BN23': resistance_ohm must be > 0.0, got -0.1\n"


def test_duplicate_across_files_exits_2(main, capsys, tmp_path):
    path = tmp_path / "more.yaml"
    path.write_text(
        "springs:\n  - id: spring-0.102\n    rate_nm_per_rad: 1\n    mass_kg: 0\n    cost_usd: 0\n"
    )
    assert main(["catalog", "check", str(THESIS), str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {path}: springs[0] 'spring-0.102': duplicate id")
    assert f"already used by {THESIS}: springs[0] 'spring-0.102'" in err


def test_missing_file_and_csv_kind(main, capsys, tmp_path):
    assert main(["catalog", "check", str(tmp_path / "none.yaml")]) == 2
    assert "catalogue file not found" in capsys.readouterr().err
    path = tmp_path / "parts.csv"
    path.write_text("id,mass_kg\nx,1\n")
    assert main(["catalog", "check", str(path)]) == 2
    assert "cannot tell the kind" in capsys.readouterr().err


def test_usage_errors(main, capsys):
    assert main(["catalog"]) == 2
    assert "required: ACTION" in capsys.readouterr().err
    assert main(["catalog", "check"]) == 2
    assert "error:" in capsys.readouterr().err
    assert main(["catalog", "check", "--kind", "gear", str(THESIS)]) == 2
    assert "invalid choice: 'gear'" in capsys.readouterr().err
