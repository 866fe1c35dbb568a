"""Small output defects: sweep rate and bar counts, the optimal path table, NetCDF units, CI notice."""

import json
import os
import re

from elastocap.cli import main

ROOT = os.path.join(os.path.dirname(__file__), os.pardir)


def _frames(err):
    """(n, total, done, failed, remaining) of every tqdm frame drawn with the counts."""
    pat = re.compile(r"\| (\d+)/(\d+) \[[^\r\n]*?done=(\d+), failed=(\d+), remaining=(\d+)\]")
    return [tuple(map(int, m.groups())) for m in pat.finditer(err)]


def test_sweep_bar_counts_match_its_position_and_resume_has_no_nan_rate(tmp_path, capsys):
    from elastocap.sweep import run_sweep

    store = tmp_path / "store"
    grid = {"x": [-1.0, 0.5, 1.0, 2.0], "sleep": [0.25]}
    report = run_sweep("selftest", grid=grid, store=store, workers=1, batch_size=1, progress=True)
    assert report.n_run == 4 and report.n_failed == 1
    frames = _frames(capsys.readouterr().err)
    assert len(frames) >= 3, "the bar was drawn while the sweep ran"
    for n, total, done, failed, remaining in frames:
        assert done + failed == n and remaining == total - n, (n, done, failed, remaining)

    assert main(["sweep", "--resume", "-o", str(store)]) == 1  # nothing ran, but x = -1 is still failed
    out = capsys.readouterr().out
    assert "nan" not in out.lower()
    assert re.search(r"^tasks/s\s+- \(nothing to run\)$", out, flags=re.M)
    assert main(["sweep", "--resume", "-o", str(store), "--json"]) == 1

    def no_constants(name):
        raise AssertionError(f"invalid JSON constant {name}")

    d = json.loads(capsys.readouterr().out, parse_constant=no_constants)
    assert d["rate"] is None and d["n_run"] == 0 and d["n_skipped"] == 4


def test_optimal_detachment_table_has_no_zero_length_piece(capsys):
    assert main(["detach", "--gamma", "100", "--hinf", "5", "--strategy", "optimal"]) == 0
    out = capsys.readouterr().out
    rows = re.findall(r"^\s+\d+ (gamma|hinf)\s+(\S+)\s+(\S+) ->\s+(\S+)\s+(\S+)\s", out, flags=re.M)
    assert len(rows) >= 2
    for _var, g0, h0, g1, h1 in rows:
        assert (g0, h0) != (g1, h1), f"zero-length piece printed: {g0} {h0} -> {g1} {h1}"
    assert main(["detach", "--gamma", "100", "--hinf", "5", "--strategy", "optimal", "--json"]) == 0
    pieces = json.loads(capsys.readouterr().out)["path"]["pieces"]
    assert len(pieces) == len(rows) + 1  # the JSON keeps every piece, the table hides the hair


def test_simulate_netcdf_has_units_on_every_variable_and_coordinate(tmp_path, capsys):
    import xarray as xr

    path = tmp_path / "run.nc"
    assert main(["simulate", "--gamma", "1", "--hinf", "5", "--t-end", "1e-3", "--cells", "40", "-o", str(path)]) == 0
    capsys.readouterr()
    assert sorted(os.listdir(tmp_path)) == ["run.nc"]  # written atomically, no temporary left
    with xr.open_dataset(path, decode_times=False) as ds:
        for name in (*ds.data_vars, *ds.coords):
            assert "units" in ds[name].attrs, name
        assert ds.time.attrs["units"] == "1" and "t*" in ds.time.attrs["long_name"]


def test_ci_script_states_what_happens_without_chromium():
    text = open(os.path.join(ROOT, ".ci", "run"), encoding="utf-8").read()
    notice = re.search(r'echo "warning: could not install chromium; ([^"]*)"', text).group(1)
    paper_test = open(os.path.join(ROOT, "tests", "browser.py"), encoding="utf-8").read()  # the browser tests' marks
    # the browser test is skipped unless CI=true: the notice must say exactly that
    assert 'os.environ.get("CI") != "true"' in paper_test
    assert "CI=true" in notice and "skipped" in notice
