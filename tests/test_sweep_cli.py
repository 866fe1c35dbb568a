"""``elastocap sweep`` command line."""

import json

import numpy as np
import pytest

from elastocap.cli import main
from elastocap.sweep import load_sweep


def test_cli_run_json_and_resume(tmp_path, capsys):
    store = str(tmp_path / "s")
    rc = main(["sweep", "selftest", "--param", "x=linspace:-1:2:4", "--param", "y=1,10", "--set", "sleep=0",
               "-o", store, "--workers", "2", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert rc == 1  # x = -1 fails on purpose: exit status 1, the others ran
    assert out["n_total"] == 8 and out["n_run"] == 8 and out["n_failed"] == 2 and out["workers"] == 2
    ds = load_sweep(store)
    np.testing.assert_array_equal(ds.x.values, np.linspace(-1, 2, 4))
    np.testing.assert_array_equal(ds.y.values, [1, 10])
    assert ds.attrs["n_ok"] == 6 and json.loads(ds.attrs["fixed"]) == {"sleep": 0}
    rc = main(["sweep", "--resume", "-o", store, "--workers", "1"])
    table = capsys.readouterr().out
    assert rc == 0 and "already done  8" in table and "run now       0" in table


@pytest.mark.parametrize("argv, match", [
    (["sweep", "selftest", "-o", "X"], "--param"),
    (["sweep", "-o", "X"], "FUNCTION is required"),
    (["sweep", "selftest", "--param", "x", "-o", "X"], "NAME=SPEC"),
    (["sweep", "selftest", "--param", "x=1", "--set", "oops", "-o", "X"], "NAME=VALUE"),
    (["sweep", "selftest", "--param", "x=1", "-o", "X", "--retry-failed"], "needs --resume"),
    (["sweep", "selftest", "--param", "x=1", "-o", "X", "--scheduler", "nowhere"], "tcp://HOST:PORT"),
])
def test_cli_usage_errors(tmp_path, monkeypatch, capsys, argv, match):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert match in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "X" / "sweep.json").exists()
