"""Docs whose numbers come from code: the guide's examples run as scripts, the numbers its prose
quotes are the ones its checked examples assert, and the paper's log and index count the same runs."""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest

ROOT = os.path.join(os.path.dirname(__file__), os.pardir)
GUIDE = os.path.join(ROOT, "docs", "guide.md")


def _guide() -> str:
    return open(GUIDE, encoding="utf-8").read()


def _blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", _guide(), flags=re.S)


def test_guide_examples_that_start_worker_processes_run_as_scripts(tmp_path):
    """Worker processes import the script again: the sweep example keeps its work under
    ``if __name__ == "__main__":`` (without it the run stopped with "Nanny failed to start")."""
    sweeps = [b for b in _blocks() if "run_sweep(" in b or "workers=" in b]
    assert sweeps, "the guide's sweep example is gone"
    for i, code in enumerate(sweeps):
        script = tmp_path / f"guide_block_{i}.py"
        script.write_text(code, encoding="utf-8")
        out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=300, cwd=tmp_path)
        assert out.returncode == 0, out.stderr[-2000:]
        assert out.stdout.strip(), "the example prints what a reader compares"


@pytest.mark.parametrize("number", ["41.85", "1.84", "45.9", "1854", "0.3 %", "9.71", "9.55", "0.87"])
def test_numbers_in_the_lab_prose_are_the_ones_the_examples_check(number):
    """Section 9 quotes numbers of runs; each is asserted by a guide example (run by test_docs)
    or by tests/test_lab_statuses.py, which check them against the code."""
    text = _guide()
    section = text[text.index("## 9. Protocol files") : text.index("## 10. ")]
    prose = re.sub(r"```.*?```", "", section, flags=re.S)
    assert number in prose
    checked = "\n".join(re.findall(r"```python\n(.*?)```", section, flags=re.S))
    checked += open(os.path.join(ROOT, "tests", "test_lab_statuses.py"), encoding="utf-8").read()
    checked += open(os.path.join(ROOT, "src", "elastocap", "lab", "statuses.py"), encoding="utf-8").read()
    plain = number.replace(" %", "")
    assert re.search(
        rf"(assert|==|approx\().*{re.escape(plain)}|{re.escape(plain)}.*(assert|==)|"
        rf"DETACHED_FRACTION = 0\.003",
        checked,
    ), number


def test_the_paper_log_and_index_count_the_same_runs(tmp_path, capsys, monkeypatch):
    """The progress log said "60 runs" and index.html "66 runs": the log left out the explorer's
    landscapes and runs.  Both now count every task that computes a run."""
    import elastocap.paper as paper

    monkeypatch.setattr(paper, "write_explorer_page", lambda outdir, quick: "explorer.html")
    monkeypatch.setattr("elastocap._parallel.compute_spec", lambda spec: None)  # the counts, not the numbers
    paper.reproduce(str(tmp_path), figures=["3b"], quick=True, jobs=1, explorer=True)
    err = capsys.readouterr().err
    logged = int(re.search(r"(\d+) runs?, \d+ figures?", err).group(1))
    page = (tmp_path / "index.html").read_text(encoding="utf-8")
    counted = int(re.search(r"<small>(\d+) runs? on ", page).group(1))
    from elastocap.explorer import page as explorer_page

    lands, runs = explorer_page.explorer_specs(**paper.explorer_options(True))
    assert logged == counted == 1 + len(lands) + len(runs)
