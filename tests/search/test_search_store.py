"""The results file: rows round-trip, a torn last line and broken rows are dropped on recovery."""

from hybridverify.search.store import ResultsFile, format_row, recover

COLUMNS = ["run", "index", "phase", "x", "outcome", "m_docked", "v_docked", "error"]


def rows():
    return [{"run": f"k{i}", "index": i, "phase": "sample", "x": -50.0 + i / 3,
             "outcome": "docked", "m_docked": None if i == 1 else 0.1 * i, "v_docked": "holds",
             "error": "ValueError: a, b\nsecond line" if i == 2 else ""} for i in range(3)]


def test_rows_round_trip_one_line_each(tmp_path):
    path = tmp_path / "results.csv"
    with ResultsFile(path, COLUMNS) as f:
        for r in rows():
            f.append(r)
    assert len(path.read_text().splitlines()) == 4          # header + 3, newlines flattened
    back, report = recover(path, COLUMNS)
    assert report == {"torn": 0, "bad": 0, "rows": 3}
    assert back[0]["x"] == -50.0 and back[1]["x"] == rows()[1]["x"]   # exact round trip
    assert back[1]["m_docked"] is None and back[2]["index"] == 2
    assert back[2]["error"] == "ValueError: a, b second line"


def test_torn_last_line_is_cut_and_appending_resumes(tmp_path):
    path = tmp_path / "results.csv"
    with ResultsFile(path, COLUMNS) as f:
        for r in rows()[:2]:
            f.append(r)
    whole = path.read_bytes()
    path.write_bytes(whole + format_row(COLUMNS, rows()[2])[:17])    # killed mid-write
    back, report = recover(path, COLUMNS)
    assert report["torn"] == 1 and [r["run"] for r in back] == ["k0", "k1"]
    assert path.read_bytes() == whole                                # the torn tail is gone
    with ResultsFile(path, COLUMNS) as f:
        f.append(rows()[2])
    back, report = recover(path, COLUMNS)
    assert [r["run"] for r in back] == ["k0", "k1", "k2"] and report["torn"] == 0


def test_rows_with_wrong_field_count_are_skipped(tmp_path):
    path = tmp_path / "results.csv"
    with ResultsFile(path, COLUMNS) as f:
        f.append(rows()[0])
    with open(path, "a") as fh:
        fh.write("k9,9,sample\n")
    back, report = recover(path, COLUMNS)
    assert report["bad"] == 1 and len(back) == 1
