"""Tests of ``elastocap asymptotics`` (parses, one library call, table or JSON)."""

import json

import pytest

from elastocap.asymptotics import dimple_prediction, jones_wilson
from elastocap.cli import main


def test_json_constants_and_point(capsys):
    assert main(["asymptotics", "--gamma", "10", "--hinf", "2.5", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    jw = jones_wilson()
    assert out["jones_wilson"]["k"] == pytest.approx(jw.k, rel=1e-15)
    assert out["jones_wilson"]["A"] == pytest.approx((2**9 * jw.k) ** -0.25, rel=1e-14)
    p = dimple_prediction(10.0, 2.5)
    for key in ("force_inf", "f1", "v_coef", "d_r_m", "d_h_m", "d_c"):
        assert out["dimple"][key] == pytest.approx(getattr(p, key), rel=1e-15)


def test_table_without_point(capsys):
    assert main(["asymptotics"]) == 0
    text = capsys.readouterr().out
    assert "1.20984" in text and "Dimple" not in text


def test_errors_exit_2(capsys):
    assert main(["asymptotics", "--gamma", "10"]) == 2
    assert "together" in capsys.readouterr().err
    assert main(["asymptotics", "--gamma", "1", "--hinf", "5"]) == 2
    assert "contacting" in capsys.readouterr().err
    assert main(["asymptotics", "--gamma", "-1", "--hinf", "5"]) == 2
