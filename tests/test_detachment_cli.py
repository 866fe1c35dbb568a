"""`elastocap detach`: JSON keys, table, usage errors."""

import json

import pytest

from elastocap.cli import main
from elastocap.detachment import peel_then_yank, yank


def test_detach_json_keys_and_values(capsys):
    assert main(["detach", "--gamma", "100", "--hinf", "5", "--strategy", "peel", "--delta-gamma", "30", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"work", "parts", "strategy", "saving_vs_yank"} <= set(out)
    ref = peel_then_yank(100, 5, 30)
    assert out["strategy"] == "peel"
    assert out["work"] == pytest.approx(ref.work, rel=1e-12)
    assert set(out["parts"]) == {"before_snap", "lost_in_snap", "after_snap"}
    assert out["path"]["pieces"][-1]["hinf_end"] is None  # strict JSON: no Infinity literal (null)


def test_detach_yank_table(capsys):
    assert main(["detach", "--gamma", "100", "--hinf", "5"]) == 0
    text = capsys.readouterr().out
    assert "strategy yank" in text and "snap at Gamma = 100" in text
    assert f"{yank(100, 5).work:.8g}" in text


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["--strategy", "peel"], "--delta-gamma"),
        (["--strategy", "peel", "--delta-gamma", "100"], "delta_gamma"),
        (["--strategy", "dynamic"], "--rate"),
        (["--strategy", "yank", "--rate", "1"], "--rate"),
        (["--strategy", "dynamic", "--rate", "-1"], "--rate must be a finite positive"),
    ],
)
def test_detach_usage_errors(capsys, argv, needle):
    assert main(["detach", "--gamma", "100", "--hinf", "5", *argv]) == 2
    assert needle in capsys.readouterr().err


def test_detach_start_not_in_contact(capsys):
    assert main(["detach", "--gamma", "100", "--hinf", "10"]) == 2
    assert "`hinf`" in capsys.readouterr().err


def test_detach_dynamic_json(capsys, monkeypatch):
    import elastocap.detachment.dynamic as dyn

    monkeypatch.setattr(dyn, "CELL_LADDER", (100,))  # coarse mesh: a quick CLI check
    assert main(["detach", "--gamma", "100", "--hinf", "5", "--strategy", "dynamic", "--rate", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["strategy"] == "dynamic" and out["status"] == "detached"
    assert out["work"] == pytest.approx(out["parts"]["dynamic_to_h_star"] + out["parts"]["quasi_static_tail"])
    assert out["saving_vs_yank"] < 0  # a dynamic pull costs more than the quasi-static yank
    assert out["h_star"] >= 25.0
