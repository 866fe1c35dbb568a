"""`elastocap paper`: figures beside captions, the claims table, and the page in a real browser."""

import os
import re
import shutil
import subprocess

import pytest

from elastocap.paper import CLAIMS, PAPER_FIGURES, reproduce


@pytest.fixture(scope="module")
def small_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    return reproduce(str(out), quick=True, figures=["2a", "3a", "jones-wilson"])


def test_index_lists_figures_with_captions_and_claims(small_report):
    text = open(small_report.index, encoding="utf-8").read()
    assert text.count("<img ") == 3
    for rec in small_report.figures:
        assert rec.file and os.path.getsize(os.path.join(small_report.outdir, rec.file)) > 5000
        assert rec.caption[:30] in text.replace("&amp;", "&")
    assert len(small_report.claims) == len(CLAIMS)
    # the statics claims are computed and agree with the paper
    by_text = {c.text: c for c in small_report.claims}
    assert by_text[CLAIMS[0].text].ok is True
    assert by_text[CLAIMS[1].text].ok is True
    assert by_text[CLAIMS[2].text].ok is True


def test_unknown_figure_is_a_clear_error(tmp_path):
    with pytest.raises(ValueError, match="figures"):
        reproduce(str(tmp_path), figures=["99"])


def test_every_paper_figure_has_a_caption():
    names = [f[0] for f in PAPER_FIGURES]
    for required in ("2a", "2b", "3a", "3b", "4", "6", "7", "9a", "9b", "9d", "10", "11", "12", "13", "14a",
                     "14b", "jones-wilson"):
        assert required in names


def _chromium():
    return shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.mark.browser
@pytest.mark.skipif(os.environ.get("CI") != "true" and not _chromium(), reason="needs Debian's chromium")
def test_index_renders_in_headless_chromium(small_report):
    exe = _chromium()
    assert exe, "chromium is required in CI (.ci/run installs it)"
    profile = os.path.join(small_report.outdir, "chrome-profile")
    cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
           "--disable-background-networking", "--disable-component-update", "--disable-sync",
           f"--user-data-dir={profile}", "--allow-file-access-from-files", "--virtual-time-budget=10000",
           "--dump-dom", "file://" + os.path.abspath(small_report.index)]
    dom = subprocess.run(cmd, capture_output=True, text=True, timeout=120).stdout
    m = re.search(r'data-images-loaded="(\d+)/(\d+)"', dom)
    assert m, dom[:500]
    assert m.group(1) == m.group(2) == "3"
