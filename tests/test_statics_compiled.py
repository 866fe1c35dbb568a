"""The compiled path of one point gives the equilibria of the Python path bit for bit, and the
policy of elastocap.statics.compiled keeps a single call in Python (numba not imported) and
switches once the account of saved time reaches the cost of loading the kernels."""

import os
import subprocess
import sys

import pytest
from test_statics_grid import special_points

from elastocap.physics import Physics
from elastocap.statics import compiled, equilibria
from elastocap.statics.solve import find_equilibria

FIELDS = ("gamma", "hinf", "r_m", "h_m", "c", "contact", "force", "stable", "energy", "branch_parameter")


def exact(eqs):
    """Every field of every equilibrium, in a form that tells -0.0 from 0.0 and float from numpy."""
    return [
        tuple((type(v).__name__, v.hex() if isinstance(v, float) else v) for v in (getattr(e, k) for k in FIELDS))
        + (e.physics,)
        for e in eqs
    ]


@pytest.fixture
def mode():
    """Restore the policy and empty the caches after a test that fixes the path."""
    previous = compiled.mode()
    yield compiled.set_mode
    compiled.set_mode(previous)
    compiled.clear_caches()


def solve_all(path, points, physics, set_mode):
    set_mode(path)
    compiled.clear_caches()
    first = [exact(find_equilibria(float(g), float(h), physics)) for g, h in points]
    again = [exact(find_equilibria(float(g), float(h), physics)) for g, h in points]  # cached structures
    return first, again


@pytest.mark.parametrize("adhesion", [0.0, 0.01, 1.0])
def test_compiled_point_is_the_python_point_bit_for_bit(adhesion, mode):
    g, h = special_points(adhesion, seed=5, n_random=150)
    points = list(zip(g, h))
    physics = Physics(film=0.0, adhesion=adhesion).statics
    py_first, py_again = solve_all("python", points, physics, mode)
    c_first, c_again = solve_all("compiled", points, physics, mode)
    assert py_first == py_again == c_first == c_again
    counts = [len(x) for x in py_first]
    assert sum(counts) > len(points) and max(counts) >= 3  # folds, contact and flooding are in the sample
    assert any(n == 0 for n in counts)


def test_a_failed_kernel_falls_back_to_the_python_path(mode, monkeypatch):
    mode("python")
    reference = exact(equilibria(100.0, 8.0))
    mode("compiled")
    compiled.clear_caches()
    kernels = compiled._point_kernels()

    class Failing:
        @staticmethod
        def sharp_point(gamma, hinf):
            rows, _, table, n = kernels.sharp_point(gamma, hinf)
            return rows, 1, table, n

    monkeypatch.setitem(compiled._state, "kernels", Failing)
    assert exact(equilibria(100.0, 8.0)) == reference


def test_the_account_switches_after_the_cost_of_loading(mode, monkeypatch):
    mode("auto")
    compiled.clear_caches()
    monkeypatch.setitem(compiled._state, "on", False)
    monkeypatch.setitem(compiled._state, "cold", False)  # the kernels in numba's disk cache
    for key in compiled.SWITCH_COST_US:
        monkeypatch.setitem(compiled.SWITCH_COST_US, key, 10 * compiled.SAVING_US["fresh"])
    calls = 0
    while not compiled.compiled_active():
        assert calls < 10
        equilibria(100.0 + calls, 8.0)  # a new Gamma each call
        calls += 1
    assert calls == 10
    assert compiled._state["on"]


def test_without_cached_kernels_the_account_must_pay_for_their_compilation(mode, monkeypatch):
    """Where numba's disk cache lacks the kernels (a fresh clone), switching costs their compilation
    (:data:`COMPILE_COST_US`, seconds), not their loading: the account that would have switched
    stays in Python, and switches once it reaches the compilation's cost."""
    mode("auto")
    compiled.clear_caches()
    monkeypatch.setitem(compiled._state, "on", False)
    monkeypatch.setitem(compiled._state, "cold", None)
    monkeypatch.setattr(compiled, "kernels_uncached", lambda: True)
    for key in compiled.SWITCH_COST_US:
        monkeypatch.setitem(compiled.SWITCH_COST_US, key, 10 * compiled.SAVING_US["fresh"])
    for k in range(30):
        equilibria(100.0 + k, 8.0)
        assert not compiled.compiled_active()
    assert compiled._state["cold"] is True
    monkeypatch.setitem(compiled._state, "account", compiled.COMPILE_COST_US)
    assert compiled.compiled_active()


def test_an_empty_numba_cache_is_cold_and_one_holding_the_kernels_is_not(mode, tmp_path):
    """:func:`kernels_uncached`: True in a process whose numba cache directory is empty, False here
    once the kernels have run compiled (numba wrote them to its cache)."""
    code = "from elastocap.statics import compiled; print(compiled.kernels_uncached())"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path), "NUMBA_CACHE_DIR": str(tmp_path)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
    assert out.stdout.split() == ["True"]
    mode("compiled")
    equilibria(100.0, 8.0)
    equilibria(100.0, 8.0, bending=1e-4)
    assert compiled.kernels_uncached() is False


def test_modes_are_checked():
    with pytest.raises(ValueError, match="`mode` must be one of"):
        compiled.set_mode("fast")


def test_a_single_call_does_not_import_numba():
    code = (
        "import sys, elastocap; e = elastocap.equilibria(100.0, 8.0); elastocap.equilibria(100.0, 8.0, 0.1); "
        "print(len(e), 'numba' in sys.modules)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        check=True,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
    )
    assert out.stdout.split() == ["3", "False"]
