"""design_space.envelope: only the motors and brakes whose catalogue dimensions fit.

The thesis catalogue gives every part's envelope (thesis Tables 6-7): the LORD
RD-2069-01 brake is 97 mm across and 59 mm long; the Moog BN34-25/-35/-45 motors
are 86.3 mm across and 63.5, 88.9 and 114.3 mm long.
"""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

import pytest

from sbwopt.search.preflight import preflight
from sbwopt.study import StudyError, load_study

ROOT = Path(__file__).resolve().parents[1]

EXTRA_MOTOR = """\
motors:
  - {id: NODIM, peak_torque_nm: 2.0, torque_constant_nm_per_a: 0.03, resistance_ohm: 0.1,
     mass_kg: 1.0, cost_usd: 100}
"""


def _study(tmp_path: Path, envelope: str, extra_catalog: bool = False) -> Path:
    catalogs = [str(ROOT / "catalogs" / "thesis.yaml")]
    if extra_catalog:
        (tmp_path / "extra.yaml").write_text(EXTRA_MOTOR, encoding="utf-8")
        catalogs.append(str(tmp_path / "extra.yaml"))
    text = textwrap.dedent(
        f"""\
        name: env
        problems: [{ROOT / "problems" / "thesis" / "highway-lane-change_97kph_run1.csv"}]
        catalogs: {json.dumps(catalogs)}
        allocation: {{strategy: heuristic}}
        objectives: [cost_usd, energy_j]
        output: out
        design_space:
          springs: none
          envelope: {envelope}
        """
    )
    path = tmp_path / "s.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def test_length_limit_leaves_out_the_longest_motor(tmp_path):
    study = load_study(_study(tmp_path, "{max_length_mm: 100}"))
    assert [m.id for m in study.motors] == ["BN34-25EN-01LH", "BN34-35EN-01LH"]
    assert [b.id for b in study.brakes] == ["LORD-RD-2069-01"]  # 59 mm long
    assert study.envelope_excluded == (("BN34-45EN-01LH", "length_mm 114.3 > 100"),)
    # (brake options 2) × (motor options 3) − 1
    assert study.n_designs == 5


def test_diameter_limit_as_a_quantity_string(tmp_path):
    # 3.6 in = 91.44 mm: the motors (86.3 mm) fit, the brake (97 mm) does not
    study = load_study(_study(tmp_path, '{max_diameter_mm: "3.6 in"}'))
    assert study.brakes == ()
    assert len(study.motors) == 3
    assert study.envelope_excluded == (("LORD-RD-2069-01", "diameter_mm 97 > 91.44"),)
    pre = preflight(study, timing=False)
    assert "The envelope leaves out 1 parts: LORD-RD-2069-01 (diameter_mm 97 > 91.44)." in (
        pre.text()
    )
    assert pre.to_dict()["envelope_excluded"] == [["LORD-RD-2069-01", "diameter_mm 97 > 91.44"]]


def test_a_limit_equal_to_the_dimension_fits(tmp_path):
    study = load_study(_study(tmp_path, "{max_length_mm: 114.3, max_diameter_mm: 97}"))
    assert study.envelope_excluded == ()
    assert len(study.motors) == 3 and len(study.brakes) == 1


def test_a_part_without_the_dimension_needs_a_decision(tmp_path):
    with pytest.raises(StudyError) as err:
        load_study(_study(tmp_path, "{max_length_mm: 100}", extra_catalog=True))
    e = err.value
    assert e.where.endswith("design_space.envelope")
    assert "1 selected motors have no length_mm" in e.what and "'NODIM'" in e.what
    assert "envelope.unknown: keep" in e.fix and "envelope.unknown: drop" in e.fix
    kept = load_study(_study(tmp_path, "{max_length_mm: 100, unknown: keep}", True))
    assert [m.id for m in kept.motors] == ["BN34-25EN-01LH", "BN34-35EN-01LH", "NODIM"]
    dropped = load_study(_study(tmp_path, "{max_length_mm: 100, unknown: drop}", True))
    assert [m.id for m in dropped.motors] == ["BN34-25EN-01LH", "BN34-35EN-01LH"]
    assert ("NODIM", "no length_mm (envelope.unknown: drop)") in dropped.envelope_excluded


@pytest.mark.parametrize(
    "envelope, what",
    [
        ("{}", "an envelope needs max_diameter_mm, max_length_mm or both"),
        ("{max_length_mm: 0}", "must be a length within 0.1..10000 mm, got 0"),
        ('{max_length_mm: "3 kg"}', "cannot be converted to mm"),
        ("{max_length_mm: 100, unknown: maybe}", "unknown"),
        ("{max_width_mm: 100}", "max_width_mm"),
    ],
)
def test_bad_envelopes_are_refused(tmp_path, envelope, what):
    with pytest.raises(StudyError) as err:
        load_study(_study(tmp_path, envelope))
    assert "design_space.envelope" in err.value.where
    assert what in str(err.value)


def test_nothing_fits_says_the_envelope_left_everything_out(tmp_path):
    path = _study(tmp_path, "{max_diameter_mm: 50}")
    with pytest.raises(StudyError) as err:
        load_study(path)
    assert "the envelope leaves out 4 parts" in err.value.what
    assert "widen design_space.envelope" in err.value.fix


def test_the_search_runs_on_the_parts_that_fit(tmp_path):
    from sbwopt.search import run_search

    study = load_study(_study(tmp_path, "{max_length_mm: 100}"))
    res = run_search(study)
    motors = set(res.designs["motor_id"]) - {""}
    assert motors == {"BN34-25EN-01LH", "BN34-35EN-01LH"}
    assert len(res.designs) == 5
    assert res.summary["envelope_excluded"] == [
        {"id": "BN34-45EN-01LH", "reason": "length_mm 114.3 > 100"}
    ]
