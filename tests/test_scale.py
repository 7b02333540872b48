"""The pieces that keep a large catalogue search fast and small: the CSV writer,
the columnar row blocks and the pre-encoded journal lines."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from sbwopt.search.journal import Journal, RowBlock, record_line, rows_frame
from sbwopt.search.result import _csv, _csv_chunks, _write_csv


def _pandas_csv(df: pd.DataFrame) -> str:
    return df.to_csv(index=False, float_format="%.10g", lineterminator="\n")


def _awkward() -> pd.DataFrame:
    return pd.DataFrame(
        {
            "x": [1.5, np.nan, -0.0, np.inf, -np.inf, 1e-300, 123456789012.0, 0.1, 2.0 / 3.0],
            "text": ["x,y", 'q"u', "l\nm", "r\rs", "", None, "plain", "a|b", "N·m"],
            "flag": [True, False, True, False, True, False, True, False, True],
            "count": [1, 2, 3, 4, 5, 6, 7, -8, 0],
            "maybe": [None, True, False, None, True, True, False, None, False],
            "f32": np.array([1.5, 2.5, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7], dtype=np.float32),
            "a, b": [0.0] * 9,
            "s": pd.array(["a", None, "b,c", "d", "e", "f", "g", "h", '"'], dtype="str"),
        }
    )


def test_the_csv_writer_gives_pandas_text_byte_for_byte():
    df = _awkward()
    assert _csv(df) == _pandas_csv(df)
    assert _csv(df.iloc[:0]) == _pandas_csv(df.iloc[:0])
    # a lone column: csv quotes an empty cell there, so pandas writes it
    assert _csv(df[["text"]]) == _pandas_csv(df[["text"]])


def test_the_csv_writer_joins_its_chunks_into_the_same_text():
    df = pd.concat([_awkward()] * 5, ignore_index=True)
    assert "".join(_csv_chunks(df, chunk_rows=4)) == _pandas_csv(df)


def test_a_float_column_with_few_values_formats_each_bit_pattern():
    # 0.0 and -0.0 compare equal but print differently; NaN is an empty cell
    x = np.array([0.0, -0.0, np.nan, 0.1] * 50)
    df = pd.DataFrame({"x": x, "y": np.arange(x.size)})
    lines = _csv(df).splitlines()
    assert lines[:5] == ["x,y", "0,0", "-0,1", ",2", "0.1,3"]


def test_write_csv_replaces_the_file_whole(tmp_path):
    path = tmp_path / "designs.csv"
    path.write_text("old\n")
    _write_csv(path, _awkward())
    assert path.read_bytes().decode("utf-8") == _pandas_csv(_awkward())
    assert [p.name for p in tmp_path.iterdir()] == ["designs.csv"]


def _rows() -> list[dict]:
    return [
        {"design_index": 3, "design_id": "S1+M1", "x": 1.0, "n": 2, "ok": True, "pi": None},
        {"design_index": 4, "design_id": "S1+M2", "x": math.nan, "n": 5, "ok": False, "pi": True},
    ]


def test_a_row_block_gives_back_the_rows_it_was_given():
    rows = _rows()
    block = RowBlock(rows)
    assert len(block) == 2
    back = block.to_rows()
    assert back[0] == rows[0]
    assert back[1]["design_id"] == "S1+M2" and math.isnan(back[1]["x"])
    assert type(back[0]["n"]) is int and type(back[0]["ok"]) is bool
    assert isinstance(block.columns["x"], np.ndarray) and block.columns["x"].dtype == np.float64


def test_rows_frame_infers_what_a_frame_of_the_rows_would():
    a = _rows()
    b = [{"design_index": 5, "design_id": "S2", "x": 3, "n": 7, "ok": True, "pi": False}]
    c = [{"design_index": 6, "design_id": "S3", "n": 1, "ok": True, "pi": None}]  # no "x"
    got = rows_frame([RowBlock(a), RowBlock(b), c])
    want = pd.DataFrame(a + b + c)
    pd.testing.assert_frame_equal(got, want)
    assert got["x"].dtype == np.float64 and got["n"].dtype == np.int64


def test_rows_frame_takes_the_blocks_columns():
    block = RowBlock(_rows())
    rows_frame([block])
    assert block.columns == {}


def test_the_journal_writes_a_worker_line_as_given_and_reads_it_back(tmp_path):
    rows = [{"design_index": 0, "v": math.nan, "s": "a·b"}]
    line = record_line("g", rows)
    # the journal's format, written out by hand
    assert line == b'{"group": "g", "rows": [{"design_index": 0, "v": NaN, "s": "a\\u00b7b"}]}\n'
    path = tmp_path / "j.jsonl"
    with Journal(path, "key") as j:
        j.append("g", RowBlock(rows), line)
        j.append("h", [{"design_index": 1, "v": 2.5, "s": ""}])
    lines = path.read_bytes().split(b"\n")
    assert json.loads(lines[0]) == {"version": 1, "fingerprint": "key"}
    assert lines[1] + b"\n" == line
    assert json.loads(lines[2]) == {"group": "h", "rows": [{"design_index": 1, "v": 2.5, "s": ""}]}
    with Journal(path, "key") as again:
        assert again.done("g") and again.done("h")
        frame = again.take_frame().sort_values("design_index").reset_index(drop=True)
        assert again.done("g")
    assert frame["design_index"].tolist() == [0, 1]
    assert math.isnan(frame["v"][0]) and frame["v"][1] == 2.5
    assert frame["s"].tolist() == ["a·b", ""]


def test_a_damaged_line_is_dropped_and_the_others_kept(tmp_path):
    path = tmp_path / "j.jsonl"
    with Journal(path, "key") as j:
        j.append("g1", [{"design_index": 0}])
        j.append("g2", [{"design_index": 1}])
    good = path.read_bytes()
    path.write_bytes(good + b'{"group": "g3", "rows": [{"desi\n')
    with Journal(path, "key") as j2:
        assert j2.dropped == 1
        assert j2.done("g1") and j2.done("g2") and not j2.done("g3")
    assert path.read_bytes() == good  # rewritten without the damaged line


@pytest.mark.parametrize("n", [0, 1])
def test_rows_frame_of_nothing_or_one_row(n):
    rows = _rows()[:n]
    got = rows_frame([RowBlock(rows)])
    assert len(got) == n
    if n:
        pd.testing.assert_frame_equal(got, pd.DataFrame(rows))
