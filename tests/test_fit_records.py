"""Tests of the force-record files of :mod:`elastocap.lab.records` (read strictly, never evaluated)."""

import numpy as np
import pytest

from elastocap.lab import ForceRecord, read_record, write_record


def _csv(tmp_path, text, name="d.csv"):
    path = tmp_path / name
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    return path


def test_units_of_the_header_convert_to_si(tmp_path):
    path = _csv(
        tmp_path,
        "# balance XS205\ntime [min], gap [um], force [uN], sigma [mN]\n"
        "0, 550, 0, 0.1\n0.5, 560, 1500, 0.1\n1, 570.5, -2e3, 0.2\n",
    )
    rec = read_record(path)
    np.testing.assert_allclose(rec.time, [0.0, 30.0, 60.0], rtol=1e-15)
    np.testing.assert_allclose(rec.gap, [550e-6, 560e-6, 570.5e-6], rtol=1e-15)
    np.testing.assert_allclose(rec.force, [0.0, 1.5e-3, -2e-3], rtol=1e-15)
    np.testing.assert_allclose(rec.sigma, [1e-4, 1e-4, 2e-4], rtol=1e-15)
    assert rec.source == str(path)


def test_write_then_read_round_trip(tmp_path):
    rng = np.random.default_rng(0)
    rec = ForceRecord(
        np.cumsum(rng.uniform(0.1, 1, 50)), rng.uniform(1e-4, 1e-3, 50), rng.normal(0, 1e-3, 50), np.full(50, 1e-5)
    )
    write_record(tmp_path / "r.csv", rec, units={"force": "uN"}, comment="synthetic\nsecond line")
    text = (tmp_path / "r.csv").read_text()
    assert text.startswith("# synthetic\n# second line\ntime [s], gap [mm], force [uN], sigma [mN]\n")
    back = read_record(tmp_path / "r.csv")
    for name in ("time", "gap", "force", "sigma"):
        np.testing.assert_allclose(getattr(back, name), getattr(rec, name), rtol=1e-11, atol=0)


GOOD = "time [s], gap [mm], force [mN]\n"


@pytest.mark.parametrize(
    "text, msg",
    [
        (b"", "holds no header"),
        ("# only a comment\n", "holds no header"),
        ("time, gap, force\n0, 1, 2\n", "header column 1 'time' must be a name and its unit in brackets"),
        ("time [s], gap [mm]\n0, 1\n1, 1\n2, 1\n", "missing column(s) 'force'"),
        ("time [s], gap [mm], force [kg]\n0, 1, 0\n", "column 'force' is the adhesive force, which must be a force"),
        ("time [s], gap [mm], force [10**3 mN]\n0, 1, 0\n", "the unit of column 'force'"),
        ("time [s], gap [mm], force [__import__('os').system('x')]\n0,1,0\n", "the unit of column 'force'"),
        ("time [s], gap [mm], force [mN], torque [N*m]\n", "unknown column 'torque'"),
        ("time [s], gap [mm], force [mN], force [N]\n", "column 'force' appears twice"),
        (GOOD + "0, 0.7, nan\n1, 0.7, 0\n2, 0.7, 0\n", "line 2, column 'force': 'nan' is not a finite decimal number"),
        (GOOD + "0, 0.7, 0\n1, inf, 0\n2, 0.7, 0\n", "line 3, column 'gap': 'inf' is not a finite decimal number"),
        (GOOD + "0, 0.7, 0\n1, 0.7, 1_0\n2, 0.7, 0\n", "'1_0' is not a finite decimal number"),
        (GOOD + "0, 0.7, 0\n1, 0.7\n", "line 3 has 2 fields, the header 3"),
        (GOOD + "0, 0.7, 0\n1, 0.7, 0\n", "has 2 rows; a fit needs at least 3"),
        (GOOD + "0, 0.7, 0\n2, 0.7, 0\n1, 0.7, 0\n", "line 4, column 'time' is 1 s, not after the previous 2 s"),
        (GOOD + "0, 0.7, 0\n1, 0, 0\n2, 0.7, 0\n", "line 3, column 'gap' is 0 (SI), not > 0"),
        (GOOD + "0, 0.7, 0\n1, 0.7, 1e999\n2, 0.7, 0\n", "beyond the floating-point range"),
        (b"\xff\xfe", "is not UTF-8 text"),
    ],
)
def test_bad_records_name_the_file_and_the_line_or_column(tmp_path, text, msg):
    path = _csv(tmp_path, text)
    with pytest.raises(ValueError) as exc:
        read_record(path)
    assert str(exc.value).startswith(f"record file {str(path)!r}: ")
    assert msg in str(exc.value)


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        read_record(tmp_path / "none.csv")
    with pytest.raises(ValueError, match="is a directory"):
        read_record(tmp_path)


def test_force_record_checks_its_arrays():
    with pytest.raises(ValueError, match=r"`force` must be a 1-D array as long as `time` \(3\)"):
        ForceRecord(np.arange(3.0), np.ones(3), np.zeros(2))
    with pytest.raises(ValueError, match="`gap` holds a value that is not finite"):
        ForceRecord(np.arange(3.0), np.array([1.0, np.nan, 1.0]), np.zeros(3))
