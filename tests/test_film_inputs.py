"""Hostile film / adhesion inputs: refused up front with the allowed range, never NaN or a
"completed" run with a film that is not thin."""

import json
import math

import pytest

from elastocap import simulate
from elastocap.cli import main
from elastocap.contact import ADHESION_MAX, ATTRACTION_MAX, FILM_RANGE, ContactModel
from elastocap.dynamics.simulate import run_physics
from elastocap.physics import Physics


def contact_model(film, adhesion=None):
    """The physics ``simulate`` would run with these shorthands (validated for the dynamics)."""
    return run_physics(None, film=film, adhesion=adhesion)


@pytest.mark.parametrize("film", [1e-320, 5e-324])
def test_contact_model_refuses_films_whose_coefficients_overflow(film):
    with pytest.raises(ValueError, match="`film`"):
        ContactModel(film=film)


def test_contact_model_refuses_adhesion_that_overflows():
    with pytest.raises(ValueError, match="`adhesion`"):
        ContactModel(film=1e-3, adhesion=1e308)
    with pytest.raises(ValueError, match="`adhesion`"):
        ContactModel(film=0.1, adhesion=1e301)


def test_contact_model_pressure_is_finite_at_the_smallest_accepted_films():
    m = ContactModel(film=1e-300)
    assert m.disjoining_pressure(5.0) == 0.0 and math.isfinite(m.disjoining_pressure(1e-300))


def test_negative_zero_is_zero():
    m = ContactModel(film=1e-3, adhesion=-0.0)
    assert math.copysign(1.0, m.adhesion) == 1.0 and str(m) == "film 0.001, adhesion 0"


@pytest.mark.parametrize("film", [10.0, 0.2, 1e300, 1e-13, 1e-300])
def test_dynamics_refuse_films_outside_the_range(film):
    with pytest.raises(ValueError, match=r"`film` must be 0 .* from 1e-12 to 0.1"):
        contact_model(film, 0.0)
    with pytest.raises(ValueError, match="`film`"):
        simulate(10, 5, 1.0, film=film)  # refused before anything runs


@pytest.mark.parametrize("film", [0.0, FILM_RANGE[0], 1e-3, FILM_RANGE[1]])
def test_dynamics_accept_the_range_ends(film):
    assert contact_model(film, 0.0).film == film


def test_adhesion_bound_scales_with_the_film():
    assert contact_model(1e-3, 0.999 * ATTRACTION_MAX / 1e-6).adhesion > 0
    with pytest.raises(ValueError, match=r"`adhesion` must be at most 1000 with `film` = 0.001"):
        contact_model(1e-3, 1e6)
    with pytest.raises(ValueError, match="`adhesion`"):
        run_physics(None, Physics(film=1e-2, adhesion=100.0))
    with pytest.raises(ValueError, match=r"at most 1000 with `film` = 1e-12"):
        contact_model(1e-12, 1e21)  # inside W eps^2 <= 1e-3, but ran to a failed step at t = 0.09


def test_physics_object_with_a_nan_adhesion_shorthand_names_adhesion():
    with pytest.raises(ValueError, match="`adhesion`"):
        run_physics(None, Physics(film=1e-3), adhesion=float("nan"))
    assert run_physics(None, Physics(film=1e-3, adhesion=1.0), adhesion=None).adhesion == 1.0
    assert run_physics(None, Physics(film=1e-3, adhesion=1.0), adhesion=0.5).adhesion == 0.5


def test_continuing_with_sharp_film_names_the_inherited_adhesion():
    res = simulate(10, 5, 1e-6, film=1e-3, adhesion=2.0)
    with pytest.raises(ValueError, match="cannot continue a Result with adhesion 2"):
        simulate(10, 5, 1e-6, initial=res, film=0)
    cont = simulate(10, 5, 1e-6, initial=res, film=0, adhesion=0)
    assert cont.params["film"] == 0.0 and cont.params["adhesion"] == 0.0


@pytest.mark.parametrize(
    "argv, key",
    [
        (["--film", "10"], "`film`"),
        (["--film", "1e-320"], "`film`"),
        (["--film", "1e-3", "--adhesion", "1e6"], "`adhesion`"),
        (["--film", "0", "--adhesion", "1"], "`adhesion`"),
    ],
)
def test_cli_simulate_refuses_bad_films_with_one_line(argv, key, capsys):
    assert main(["simulate", "--gamma", "10", "--hinf", "5", "--t-end", "1", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and key in err and "Traceback" not in err


def test_cli_simulate_help_states_the_ranges(capsys):
    assert main(["simulate", "--help"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "1e-12..0.1" in out and f"W*eps^2 <= {ATTRACTION_MAX:g}" in out and "W <= 1000" in out


def test_cli_negative_zero_adhesion_prints_zero(capsys):
    assert main(["equilibria", "--gamma", "10", "--hinf", "5", "--adhesion", "-0.0", "--json"]) == 0
    out = capsys.readouterr().out
    assert json.loads(out)["adhesion"] == 0.0 and "-0.0" not in out


@pytest.mark.parametrize("value", ['"1 km"', "5.0", "1e-300", '"1e-30 m"'])
def test_protocol_film_outside_the_dynamics_range_is_one_line_exit_2(tmp_path, value, capsys):
    p = tmp_path / "p.toml"
    p.write_text(
        f'steps = ["hold for 1 s"]\n[system]\npreset = "load-test"\nfilm_thickness = {value}\n'
        "[run]\nsamples = 2\ncells = 20\n"
    )
    rc = main(["lab", "run", str(p)])  # a bare 5.0 also warns: read as 5 m
    err = [ln for ln in capsys.readouterr().err.splitlines() if "warning:" not in ln]
    assert rc == 2 and len(err) == 1 and "film_thickness" in err[0] and str(p) in err[0]
    assert "from 1e-12 to 0.1" in err[0] and not (tmp_path / "p.nc").exists()


def test_protocol_adhesion_too_strong_for_the_film(tmp_path, capsys):
    p = tmp_path / "p.toml"
    p.write_text(
        'steps = ["hold for 1 s"]\n[system]\npreset = "load-test"\nfilm_thickness = "1 um"\n'
        'adhesion_energy = "5 J/m^2"\n[run]\nsamples = 2\ncells = 20\n'
    )
    assert main(["lab", "run", str(p)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "adhesion_energy" in err[0] and "J/m^2" in err[0]


@pytest.mark.parametrize("rate", ["1e-300", "5e-324"])
def test_dynamic_pull_too_slow_for_max_time_names_the_rate(rate, capsys):
    # used to fail deep inside with "`t_end` must be at most 1e+100" (or an overflow to inf)
    assert main(["detach", "--gamma", "100", "--hinf", "5", "--strategy", "dynamic", "--rate", rate]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "`rate` must be at least" in err[0] and "t_end" not in err[0]


def test_detach_help_quotes_the_slowest_rate_of_the_code(capsys):
    from elastocap.detachment.dynamic import STAGES
    from elastocap.dynamics.simulate import MAX_TIME

    assert main(["detach", "--help"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert f"at least {max(STAGES) - 1:g} H_inf / {MAX_TIME:g}" in out


def test_cli_import_stays_light():
    import subprocess
    import sys

    code = "import sys, elastocap.cli as c; c.build_parser(); print('elastocap.dynamics.solver' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


@pytest.mark.parametrize("film", [0.1, 0.03, 1e-3, 1e-12, 0.07])
def test_adhesion_bound_itself_is_accepted(film):
    # at eps = 0.1 the bound 1e-3/eps^2 rounds to 0.09999999999999999: W = 0.1 was refused
    # with "must be at most 0.1 ..., got 0.1"
    w = float(f"{min(ADHESION_MAX, ATTRACTION_MAX / film**2):.15g}")
    assert contact_model(film, w).adhesion == w
    with pytest.raises(ValueError, match="`adhesion`"):
        contact_model(film, w * (1 + 1e-9))


def test_protocol_record_keeps_the_film_the_runs_used(tmp_path):
    import xarray as xr

    from elastocap.lab import Protocol, preset

    p = Protocol(["hold for 1 ms"], preset("experiment-2").with_(film_thickness="20 nm"))
    rec = p.run(samples=2, mesh=20, film=2e-3, adhesion=0.5)  # overrides the system's film
    rec.to_netcdf(tmp_path / "r.nc")
    with xr.open_dataset(tmp_path / "r.nc") as ds:
        assert (ds.attrs["dynamics_film"], ds.attrs["dynamics_adhesion"]) == (2e-3, 0.5)
        assert ds.attrs["system_film"] != 2e-3  # the system's own film is kept as well
    plain = p.run(samples=2, mesh=20)
    assert plain.contact_used == (p.system.film, 0.0) and plain.to_dataset().attrs["dynamics_film"] == p.system.film


def test_statics_echo_negative_zero_adhesion_as_zero():
    from elastocap.statics import adhesive_capacity, contact_loss_gamma, equilibria

    for echoed in (
        adhesive_capacity(100.0, -0.0).adhesion,
        contact_loss_gamma(5.0, -0.0).adhesion,
        equilibria(100.0, 5.0, adhesion=-0.0)[0].adhesion,
    ):
        assert math.copysign(1.0, echoed) == 1.0


def test_lab_run_json_names_the_contact_model(tmp_path, capsys):
    p = tmp_path / "p.toml"
    p.write_text(
        'steps = ["hold for 1 ms"]\n[system]\npreset = "experiment-2"\nfilm_thickness = "20 nm"\n'
        'adhesion_energy = "0.3 mJ/m^2"\n[run]\nsamples = 2\ncells = 20\n'
    )
    assert main(["lab", "run", str(p), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["film_thickness_m"] == pytest.approx(2e-8, rel=1e-12)
    from elastocap.lab import preset

    system = preset("experiment-2").with_(film_thickness="20 nm", adhesion_energy="0.3 mJ/m^2")
    assert out["film"] == pytest.approx(system.film, rel=1e-12) and system.film > 0
    assert out["adhesion"] == pytest.approx(system.adhesion, rel=1e-12) and system.adhesion > 0


@pytest.mark.parametrize("value", ["[1, 2]", '["1 mm", "2 mm"]'])
def test_protocol_detach_gap_array_is_bad_input(tmp_path, value, capsys):
    # found by the fuzz test: an internal error (TypeError in float()) with exit 1
    p = tmp_path / "p.toml"
    p.write_text(
        f'steps = ["hold for 0.01 s"]\n[system]\npreset = "experiment-2"\n[run]\ncells = 20\n'
        f"samples = 2\ndetach_gap = {value}\n"
    )
    assert main(["lab", "run", str(p)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "detach_gap" in err[0] and "internal error" not in err[0]
    from elastocap.lab import Protocol, preset

    with pytest.raises(ValueError, match="`detach_gap` must be a single length"):
        Protocol(["hold for 1 ms"], preset("experiment-2")).run(detach_gap=[1e-3, 2e-3])


def test_netcdf_keeps_the_contact_model_and_a_continuation_may_change_the_film(tmp_path):
    import xarray as xr

    from elastocap.dynamics.result import load

    res = simulate(10, 5, 1e-6, film=2e-3, adhesion=0.5)
    res.to_netcdf(tmp_path / "run.nc")
    with xr.open_dataset(tmp_path / "run.nc") as ds:
        assert (ds.attrs["param_film"], ds.attrs["param_adhesion"]) == (2e-3, 0.5)
    back = load(tmp_path / "run.nc")
    same = simulate(10, 5, 1e-6, initial=back)  # inherits film and adhesion
    assert (same.params["film"], same.params["adhesion"]) == (2e-3, 0.5)
    other = simulate(10, 5, 1e-6, initial=back, film=1e-2)  # keeps the adhesion, new film
    assert (other.params["film"], other.params["adhesion"]) == (1e-2, 0.5)
    with pytest.raises(ValueError, match="`film`"):
        simulate(10, 5, 1e-6, initial=back, film=10.0)
