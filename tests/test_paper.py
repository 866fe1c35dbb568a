"""`elastocap paper`: figures beside captions, the claims table, and the page in a real browser."""

import os
import re

import pytest
from browser import chromium_page, needs_browser

from elastocap.figures import FIGURES
from elastocap.paper import CLAIMS, reproduce


@pytest.fixture(scope="module")
def small_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    return reproduce(str(out), quick=True, figures=["2a", "3a", "jones-wilson"], progress=False)


def test_index_lists_figures_with_captions_and_claims(small_report):
    text = open(small_report.index, encoding="utf-8").read()
    assert text.count("<img ") == 3
    for rec in small_report.figures:
        assert rec.file and os.path.getsize(os.path.join(small_report.outdir, rec.file)) > 5000
        assert rec.caption[:30] in text.replace("&amp;", "&")
    # exactly the claims tied to the three figures, in the order of CLAIMS
    tied = [c.text for c in CLAIMS if set(c.figures) & {"2a", "3a", "jones-wilson"}]
    assert [c.text for c in small_report.claims] == tied and len(tied) == 5
    assert not [f for f in os.listdir(small_report.outdir) if f.endswith(".part")]  # no temporaries left
    # the statics claims are computed and agree with the paper
    by_text = {c.text: c for c in small_report.claims}
    assert by_text[CLAIMS[0].text].ok is True
    assert by_text[CLAIMS[1].text].ok is True
    assert by_text[CLAIMS[2].text].ok is True


def test_unknown_figure_is_a_clear_error(tmp_path):
    with pytest.raises(ValueError, match="figures"):
        reproduce(str(tmp_path), figures=["99"])


def test_every_paper_figure_has_a_caption():
    names = list(FIGURES)
    for required in (
        "2a",
        "2b",
        "3a",
        "3b",
        "4",
        "6",
        "7",
        "9a",
        "9b",
        "9d",
        "10",
        "11",
        "12",
        "13",
        "14a",
        "14b",
        "jones-wilson",
    ):
        assert required in names


@needs_browser
def test_index_renders_in_headless_chromium(small_report):
    with chromium_page() as (page, errors):
        page.goto("file://" + os.path.abspath(small_report.index))
        loaded = page.wait_for_function("document.body.getAttribute('data-images-loaded')", timeout=30_000)
        assert loaded.json_value() == "3/3"
        assert errors == []


def test_every_claim_belongs_to_a_paper_figure():
    names = set(FIGURES)
    for claim in CLAIMS:
        assert claim.figures and set(claim.figures) <= names, claim.text


def test_runs_shared_between_figures_and_claims_are_planned_once():
    """14a's rates are among 14b's, and the rate claim asks for two of the same runs."""
    from elastocap.paper import plan

    units, claims = plan(["14a", "14b"])
    yanks = {n: [s for s in units[n] if s.name == "dynamic_yank"] for n in units}
    assert len(yanks["14a"]) == 4 and len(yanks["14b"]) == 9
    assert set(units["14a"]) <= set(units["14b"])
    rate_claim = [c for c in claims if "14b" in c.figures]
    assert len(rate_claim) == 1 and set(rate_claim[0].specs()) <= set(units["14b"])
    # beside the nine yanks 14b reads the optimal quasi-static detachment, which 13 and a claim share
    assert [s.name for s in units["14b"] if s.name != "dynamic_yank"] == ["optimal_detachment"]


def test_quick_claims_read_the_quick_runs_of_their_figures():
    """In --quick the adhesion-test claim reads exactly the quick 9d runs (no full-mesh runs of
    its own), and the rate claim the quick 14b run at rate 1 (rate 100 needs the full mesh: on
    100 cells the sharp model's neck closes in the fast pull); in full mode both read the full runs."""
    from elastocap.paper import claim_parameters, plan

    for quick in (False, True):
        units, claims = plan(["9d", "14b"], quick=quick)
        wait = next(c for c in claims if "9d" in c.figures and c.follows == "9d")
        assert set(wait.specs(claim_parameters(wait, quick))) == set(units["9d"])
        rate = next(c for c in claims if "14b" in c.figures)
        cells = {dict(s.kwargs).get("cells") for s in rate.specs(claim_parameters(rate, quick))}
        assert cells == ({100, None} if quick else {None})


def test_only_3b_computes_what_3b_needs_and_its_claims(tmp_path, monkeypatch):
    """A spy on the dynamic yank (never called) and the list of runs: --only 3b does no dynamics."""
    import elastocap.detachment.dynamic as dynamic

    calls = []
    real = dynamic.dynamic_yank
    monkeypatch.setattr(dynamic, "dynamic_yank", lambda *a, **k: calls.append(a) or real(*a, **k))
    report = reproduce(str(tmp_path), figures=["3b"], jobs=1, progress=False)
    assert calls == []
    assert [label for label, _, _ in report.runs] == ["branch_table(100, hinf_max=20, n=600)"]
    assert {c.text for c in report.claims} == {c.text for c in CLAIMS if "3b" in c.figures}
    assert all(c.ok for c in report.claims)
    assert [f.name for f in report.figures] == ["3b"] and report.figures[0].file == "fig3b.png"


def test_a_run_shared_by_two_figures_is_computed_once(tmp_path):
    report = reproduce(str(tmp_path), figures=["3a", "3b"], jobs=1, progress=False)
    labels = [label for label, _, _ in report.runs]
    assert labels.count("branch_table(100, hinf_max=20, n=600)") == 1
    assert not report.failed


def test_parallel_and_serial_runs_give_the_same_files(tmp_path):
    names = ["3a", "3b", "jones-wilson"]
    serial = reproduce(str(tmp_path / "one"), figures=names, quick=True, jobs=1, progress=False)
    parallel = reproduce(str(tmp_path / "two"), figures=names, quick=True, jobs=2, progress=False)
    assert not serial.failed and not parallel.failed and parallel.jobs == 2
    for a, b in zip(serial.figures, parallel.figures):
        with open(os.path.join(serial.outdir, a.file), "rb") as fa:
            with open(os.path.join(parallel.outdir, b.file), "rb") as fb:
                assert fa.read() == fb.read(), a.name
    assert [(c.value, c.ok) for c in serial.claims] == [(c.value, c.ok) for c in parallel.claims]


def test_a_failed_figure_is_reported_and_the_others_go_on(tmp_path, monkeypatch):
    import elastocap.figures.statics_figs as statics_figs

    def broken(**kwargs):
        raise ArithmeticError("deliberately broken for the test")

    monkeypatch.setattr(statics_figs, "figure_3b", broken)
    report = reproduce(str(tmp_path), figures=["3a", "3b"], jobs=1, progress=False)
    assert report.failed == ["3b"]
    rec = {f.name: f for f in report.figures}
    assert rec["3a"].file and not rec["3b"].file
    text = open(report.index, encoding="utf-8").read()
    assert "ArithmeticError: deliberately broken for the test" in text
    assert all(c.ok for c in report.claims)  # the claims of 3a/3b do not depend on drawing 3b


def test_progress_is_a_line_per_stage_when_stderr_is_not_a_terminal(tmp_path, capsys):
    reproduce(str(tmp_path), figures=["3b"], jobs=1)  # default: detect the terminal
    err = capsys.readouterr().err.splitlines()
    stages = [line for line in err if re.match(r"^\[\s*\d+\.\d s\] .* (done|FAILED) \(\d+\.\d s\)$", line)]
    assert len(stages) == 1 + 1 + 2  # one run, one figure, two claims
    assert any(re.search(r"\] figure 3b done \(", line) for line in stages)


def test_paper_cli_checks_its_options_before_computing(tmp_path, capsys):
    from elastocap.cli import main

    out = tmp_path / "p"
    assert main(["paper", "-o", str(out), "--only", "3b,99"]) == 2
    assert "--only" in capsys.readouterr().err and not out.exists()
    assert main(["paper", "-o", str(out), "--jobs", "0"]) == 2
    assert "--jobs" in capsys.readouterr().err and not out.exists()


def test_paper_cli_only_3b(tmp_path, capsys):
    from elastocap.cli import main

    assert main(["paper", "-o", str(tmp_path / "p"), "--only", "3b", "--jobs", "1"]) == 0
    cap = capsys.readouterr()
    assert cap.out.strip().endswith("index.html")
    assert "figure 3b done" in cap.err


@pytest.mark.parametrize("quick", [False, True])
def test_every_planned_run_survives_the_trip_to_a_worker(quick):
    """Runs go to worker processes by pickling: each spec comes back equal (same memo key)."""
    import pickle

    from elastocap.paper import claim_parameters, plan

    units, claims = plan(quick=quick)
    specs = {s for ss in units.values() for s in ss} | {s for c in claims for s in c.specs(claim_parameters(c, quick))}
    assert len(specs) > 40
    for s in specs:
        back = pickle.loads(pickle.dumps(s))
        assert back == s and hash(back) == hash(s)
        assert len(s.label) < 120, s.label


def test_explorer_page_is_a_task_linked_from_the_index_and_its_failure_reported(tmp_path, monkeypatch, capsys):
    import elastocap.paper as paper
    from elastocap.cli import main

    def fake_explorer(outdir, quick):
        with open(os.path.join(outdir, "explorer.html"), "w") as fh:
            fh.write("<html></html>")
        return "explorer.html"

    import elastocap.explorer.page as explorer_page

    monkeypatch.setattr(paper, "write_explorer_page", fake_explorer)
    monkeypatch.setattr(explorer_page, "explorer_specs", lambda **kw: ([], []))  # only the page is faked
    monkeypatch.setattr(explorer_page, "part_specs", lambda: [])  # (and its parts, which it reads)
    assert main(["paper", "-o", str(tmp_path / "a"), "--only", "3b", "--jobs", "1", "--explorer"]) == 0
    assert 'href="explorer.html"' in (tmp_path / "a" / "index.html").read_text(encoding="utf-8")
    assert "explorer page done" in capsys.readouterr().err

    def broken(outdir, quick):
        raise OverflowError("deliberately broken for the test")

    monkeypatch.setattr(paper, "write_explorer_page", broken)
    assert main(["paper", "-o", str(tmp_path / "b"), "--only", "3b", "--jobs", "1", "--explorer"]) == 1
    assert "explorer not written: OverflowError" in (tmp_path / "b" / "index.html").read_text(encoding="utf-8")
    assert main(["paper", "-o", str(tmp_path / "c"), "--only", "3b", "--jobs", "1"]) == 0  # --only: no explorer
    assert not (tmp_path / "c" / "explorer.html").exists()


@pytest.mark.parametrize("quick", [False, True])
def test_explorer_landscape_tasks_name_their_table_and_cost_what_it_costs(quick, tmp_path):
    """Each explorer landscape task says which table it builds (``W = ...`` for the membrane's,
    ``beta = ...`` for a sheet's, which are at W = 0 and were all labelled "W = 0") and is
    scheduled with the cost of that kind of table (a sheet's 0.6 s, not the membrane's W = 0 0.3 s)."""
    import elastocap.paper as paper
    from elastocap.explorer.page import BENDINGS

    tasks, _ = paper._tasks({}, [], quick, str(tmp_path), True)
    lands = [t for t in tasks if t.label.startswith("explorer landscape")]
    labels = [t.label.removeprefix("explorer landscape ") for t in lands]
    assert len(set(labels)) == len(labels)  # no two tables share a label
    wanted = [f"W = {w:g}" for w in paper.explorer_options(quick)["adhesions"]] + [f"beta = {b:g}" for b in BENDINGS]
    assert labels == wanted
    for task, label in zip(lands, labels):
        bending = dict(task.key.kwargs).get("bending", 0.0)
        assert (bending > 0.0) == label.startswith("beta")
        if bending:
            assert task.cost == paper.BENDING_LANDSCAPE_COST > paper.LANDSCAPE_COSTS[0.0]
        else:
            assert task.cost == paper.LANDSCAPE_COSTS[dict(task.key.kwargs)["adhesion"]]


def test_a_cold_kernel_cache_has_the_dynamics_compiled_once_while_the_statics_run(tmp_path):
    """With the dynamics kernels not in numba's cache, one task compiles them first (the largest
    cost), every run that calls the dynamics waits for it, and the statics runs and the explorer's
    tables do not: the other worker computes them meanwhile instead of compiling the same kernels.
    The warm-up is no run of the count."""
    import elastocap._paper_workers as workers
    import elastocap.paper as paper

    units, claims = paper.plan()
    plain, n_plain = paper._tasks(units, claims, False, str(tmp_path), True)
    tasks, n_runs = paper._tasks(units, claims, False, str(tmp_path), True, warm_up=True)
    assert n_runs == n_plain and len(tasks) == len(plain) + 1
    first = max((t for t in tasks if not t.needs), key=lambda t: t.cost)  # the costliest of those ready
    assert first.key == paper.WARM_UP
    waiting = {t.key.name for t in tasks if paper.WARM_UP in t.needs}
    free = {t.key.name for t in tasks if not isinstance(t.key, tuple) and t.key != paper.WARM_UP} - waiting
    assert free == workers.STATICS_RUNS & free and {"regime_map", "landscape_tables", "page_parts"} <= free
    assert {"adhesion_map_point", "dynamic_yank", "load_test", "dynamic_run"} <= waiting
    assert all(paper.WARM_UP not in t.needs for t in tasks if isinstance(t.key, tuple))  # figures: their runs
    before = {t.key: t.needs for t in plain}
    assert all(set(before[t.key]) <= set(t.needs) for t in tasks if t.key != paper.WARM_UP)
    # the regime map compiles the grid kernels (seconds cold): the costliest statics run, started first
    statics = sorted((t for t in tasks if not t.needs and t.key != paper.WARM_UP), key=lambda t: -t.cost)
    assert statics[0].key.name == "regime_map"


def test_a_cold_statics_cache_is_compiled_last_by_a_worker_with_nothing_else_ready(tmp_path, monkeypatch):
    """With the statics kernels not in numba's cache, one more task compiles them, which a worker takes
    only when no other task is ready (the lowest cost) and which no task waits for; it is no run of
    the count, and with the kernels cached there is no such task."""
    import elastocap._paper_workers as workers
    import elastocap.paper as paper
    from elastocap.statics import compiled

    units, claims = paper.plan()
    plain, n_plain = paper._tasks(units, claims, False, str(tmp_path), True, warm_up=True)
    monkeypatch.setattr(compiled, "kernels_uncached", lambda: True)
    tasks, n_runs = paper._tasks(units, claims, False, str(tmp_path), True, warm_up=True, compile_statics=True)
    assert n_runs == n_plain and len(tasks) == len(plain) + 1
    (extra,) = [t for t in tasks if t.key == workers.STATICS_WARM_UP]
    assert not extra.needs and extra.cost < min(t.cost for t in tasks if t is not extra)
    assert all(workers.STATICS_WARM_UP not in t.needs for t in tasks)
    monkeypatch.setattr(compiled, "kernels_uncached", lambda: False)
    again, _ = paper._tasks(units, claims, False, str(tmp_path), True, warm_up=True, compile_statics=True)
    assert len(again) == len(plain)


def test_a_job_of_statics_figures_compiles_nothing_in_a_cold_cache(tmp_path, monkeypatch):
    """``--only 3a`` (statics only) with both caches cold: no dynamics compilation (it used to compile
    ~56 s of dynamics kernels no run calls) and so no statics one beside it (a second worker started
    only to compile, which the job would wait for)."""
    import elastocap._paper_workers as workers
    import elastocap.paper as paper
    from elastocap.statics import compiled

    monkeypatch.setattr(compiled, "kernels_uncached", lambda: True)
    units, claims = paper.plan(["3a"])
    plain, _ = paper._tasks(units, claims, False, str(tmp_path), False)
    tasks, _ = paper._tasks(units, claims, False, str(tmp_path), False, warm_up=True, compile_statics=True)
    assert [t.key for t in tasks] == [t.key for t in plain]
    assert not {workers.WARM_UP, workers.STATICS_WARM_UP} & {t.key for t in tasks}
    units, claims = paper.plan(["9a"])  # a dynamics figure: both, as in the whole job
    tasks, _ = paper._tasks(units, claims, False, str(tmp_path), False, warm_up=True, compile_statics=True)
    assert {workers.WARM_UP, workers.STATICS_WARM_UP} <= {t.key for t in tasks}


@pytest.mark.slow
def test_the_statics_warm_up_fills_an_empty_cache_and_switches_its_process(tmp_path):
    """:func:`compile_statics` in a fresh numba cache: the statics kernels are cached afterwards (a
    new process finds them) and the process that compiled them takes the compiled path at once."""
    import subprocess
    import sys

    code = (
        "from elastocap.statics import compiled; a = compiled.kernels_uncached(); "
        "from elastocap import _paper_workers; _paper_workers.compile_statics(); "
        "print(a, compiled.kernels_uncached(), compiled.compiled_active())"
    )
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path), "NUMBA_CACHE_DIR": str(tmp_path)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
    assert out.stdout.split() == ["True", "False", "True"]
    code = "from elastocap.statics import compiled; print(compiled.kernels_uncached())"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
    assert out.stdout.split() == ["False"]


def test_an_empty_numba_cache_is_a_cold_one_for_the_dynamics(tmp_path):
    """:func:`dynamics_uncached`: True where numba's cache directory is empty; False in this process
    once a simulation has run (its kernels compiled into, or loaded from, the cache)."""
    import subprocess
    import sys

    import elastocap.paper as paper
    from elastocap.dynamics import simulate

    code = "import elastocap.paper as p; print(p.dynamics_uncached())"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path), "NUMBA_CACHE_DIR": str(tmp_path)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
    assert out.stdout.split() == ["True"]
    simulate(100.0, 5.0, 1.0, mesh=20)
    simulate(100.0, 5.0, 1.0, mesh=20, bending=1e-4)
    assert paper.dynamics_uncached() is False


@pytest.mark.slow
def test_the_warm_up_compiles_every_dynamics_kernel_of_the_main_job(tmp_path):
    """After :func:`compile_dynamics` in a fresh numba cache, the paper's kinds of dynamic run (the
    adhesion-test map point, the load test from an approach, the yank, the sheet's protocol)
    compile nothing more: no new cache entry."""
    import subprocess
    import sys

    code = (
        "import glob, sys; from elastocap import _paper_workers; _paper_workers.compile_dynamics(); "
        "n = lambda: len(glob.glob(sys.argv[1] + '/**/*.nbi', recursive=True)); a = n(); "
        "from elastocap.lab.adhesion_map import adhesion_map_point; adhesion_map_point(1, 200, 4, 0.03, cells=80); "
        "from elastocap.paperdata import lab; lab.load_test('approach', 1.0, 3600.0, None); "
        "from elastocap.detachment.dynamic import dynamic_yank; dynamic_yank(100, 5, 1.0, cells=None, film=0); "
        "lab.experiment_protocol_run('experiment-3', None, None, sheet_model='bending'); print(a > 10, n() - a)"
    )
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path), "NUMBA_CACHE_DIR": str(tmp_path)}
    out = subprocess.run(
        [sys.executable, "-c", code, str(tmp_path)], capture_output=True, text=True, check=True, env=env
    )
    assert out.stdout.split() == ["True", "0"]
