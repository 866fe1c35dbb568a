"""A sweep store is untrusted input: it runs no code it names, never leads out of itself, never guesses.

Every case builds a store someone could send (a hostile ``sweep.json``, links to a directory
outside holding sentinel files, manifest lines naming ``shards/`` or ``..``, a damaged
``sweep.json`` resumed with other fixed arguments) and checks that resuming refuses it with
exit status 2 and touches nothing -- or, where it may go on, that it computes the right numbers.
"""

import json
import os
import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest

from elastocap.cli import main
from elastocap.sweep import load_sweep, run_sweep
from elastocap.sweep.engine import run_batch
from elastocap.sweep.spec import SweepSpec, point_id
from elastocap.sweep.store import MANIFEST_FILE, SweepStore, read_manifest

SELFTEST = "elastocap.sweep.tasks:selftest_task"
SPEC = SweepSpec("selftest", axes={"x": [0.5, 2.0, 3.0], "y": [1.0, 3.0]}, fixed={"sleep": 0.0})
LEGACY_STORE = Path(__file__).parent / "data" / "sweep-format-1"  # written by elastocap 0.1


def _store(path, spec=SPEC, batches=((0, 2), (2, 4))):
    """A store of ``spec`` with the points of ``batches`` finished (the rest pending)."""
    pts = list(zip(spec.ids(), spec.iter_points()))
    with SweepStore.create(path, spec) as st:
        for a, b in batches:
            st.write_batch(f"b{a}", run_batch(SELFTEST, pts[a:b], spec.fixed))
    return pts


def _snapshot(root: Path) -> dict:
    """Every entry under ``root`` (links not followed): kind, bytes, mode and mtime."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(root, followlinks=False):
        for name in dirnames + filenames:
            p = Path(dirpath) / name
            st = p.lstat()
            data = p.read_bytes() if p.is_file() and not p.is_symlink() else os.readlink(p) if p.is_symlink() else b""
            out[str(p.relative_to(root))] = (st.st_mode, st.st_mtime_ns, data)
    return out


def _resume(path, *extra, workers=True):
    return main(
        [
            "sweep",
            *extra,
            "--resume",
            "-o",
            str(path),
            *(["--workers", "1"] if workers else []),
            "--no-progress",
            "--json",
        ]
    )


def _hostile_spec_json(path: Path, spec: dict, fmt="elastocap-sweep/1"):
    """A well-formed sweep.json for ``spec`` (its SHA-256 recorded as elastocap records it)."""
    from elastocap.sweep.records import spec_digest

    meta = {"format": fmt, "elastocap_version": "0.1.0", "created": "", "spec": spec, "spec_sha256": spec_digest(spec)}
    (path / "sweep.json").write_text(json.dumps(meta))


# ----------------------------------------------------------------------------- running code
def test_resume_never_runs_a_function_the_store_names(tmp_path, capsys):
    store, sentinel = tmp_path / "s", tmp_path / "ran"
    store.mkdir()
    _hostile_spec_json(
        store, {"function": "os:system", "kind": "list", "fixed": {}, "points": [{"command": f"touch {sentinel}"}]}
    )
    assert _resume(store) == 2
    err = capsys.readouterr().err
    assert "'os:system'" in err and "not a registered sweep task" in err and len(err.splitlines()) == 1
    with pytest.raises(ValueError, match="not a registered sweep task"):
        run_sweep(store=store, resume=True, workers=1, progress=False)
    assert not sentinel.exists()
    assert sorted(p.name for p in store.iterdir()) == ["sweep.json"]  # no lock, no shards: untouched
    ds = load_sweep(store)  # loading reads, never imports or runs what the store names
    assert ds.attrs["function"] == "os:system" and ds.attrs["n_pending"] == 1


def test_a_module_function_runs_only_when_named_again_and_equal(tmp_path, capsys):
    store = tmp_path / "s"
    spec = SweepSpec(SELFTEST, axes={"x": [1.0, 2.0]})
    store.mkdir()
    _hostile_spec_json(store, spec.to_json(), fmt="elastocap-sweep/2")
    assert _resume(store) == 2
    assert "name it yourself" in capsys.readouterr().err
    assert _resume(store, "os:system") == 2  # named, but not the store's
    assert "not a registered sweep task" in capsys.readouterr().err
    assert _resume(store, SELFTEST) == 0  # named again, identical: the caller chose to run it
    ds = load_sweep(store)
    np.testing.assert_array_equal(ds["sum"].values, [1.0, 2.0])


# ----------------------------------------------------------------------------- links out of the store
def _outside(tmp_path) -> Path:
    out = tmp_path / "outside"
    out.mkdir()
    for name in ("orphan.nc", "notes.txt", "b0.nc"):
        (out / name).write_text(f"sentinel {name}")
    return out


def _link_shards(store, out):
    for f in (store / "shards").iterdir():
        shutil.move(f, out / f.name)
    (store / "shards").rmdir()
    (store / "shards").symlink_to(out, target_is_directory=True)


def _link_damaged(store, out):
    (store / "damaged").symlink_to(out, target_is_directory=True)
    shard = next((store / "shards").iterdir())
    shard.write_bytes(shard.read_bytes()[:50])  # damaged: repair would move it to damaged/


def _link_file(name):
    def make(store, out):
        target = out / name
        shutil.move(store / name, target)
        (store / name).symlink_to(target)

    return make


def _dangling_lock(store, out):
    (store / ".lock").unlink()
    (store / ".lock").symlink_to(out / "created-through-the-link")


def _link_one_shard(store, out):
    (store / "shards" / "b9.nc").symlink_to(out / "orphan.nc")  # unlisted: clean-up would remove it


def _hard_linked_manifest(store, out):
    os.link(store / MANIFEST_FILE, out / "manifest-copy.jsonl")  # appending would change the copy


def _fifo_in_shards(store, out):
    os.mkfifo(store / "shards" / "pipe.nc")


@pytest.mark.parametrize(
    "make, why",
    [
        (_link_shards, "shards"),
        (_link_damaged, "damaged"),
        (_link_file(MANIFEST_FILE), MANIFEST_FILE),
        (_link_file("sweep.json"), "sweep.json"),
        (_dangling_lock, ".lock"),
        (_link_one_shard, "shards/b9.nc"),
        (_hard_linked_manifest, "hard links"),
        (_fifo_in_shards, "shards/pipe.nc"),
    ],
)
def test_a_store_with_a_link_out_of_it_is_refused_and_nothing_is_touched(tmp_path, capsys, make, why):
    store, out = tmp_path / "s", _outside(tmp_path)
    _store(store)
    make(store, out)
    before_out, before_store = _snapshot(out), _snapshot(store)
    assert _resume(store) == 2
    err = capsys.readouterr().err
    assert why in err and "is refused, nothing in it was touched" in err and len(err.splitlines()) == 1
    assert _snapshot(out) == before_out and _snapshot(store) == before_store
    with pytest.raises(ValueError, match="refused"):
        load_sweep(store)


def test_a_store_reached_through_a_link_the_user_named_is_fine(tmp_path):
    real, link = tmp_path / "real", tmp_path / "link"
    _store(real)
    link.symlink_to(real, target_is_directory=True)
    assert _resume(link) == 0
    assert load_sweep(link).attrs["n_ok"] == 6


@pytest.mark.parametrize(
    "shard",
    [
        "shards/",
        "shards/..",
        "shards/.",
        "../outside/b0.nc",
        "/etc/passwd",
        "shards/../../outside/b0.nc",
        "shards/sub/b0.nc",
        "shards/.hidden.nc",
        "shards/b0",
    ],
)
def test_a_manifest_line_naming_anything_but_a_shard_file_is_damage(tmp_path, capsys, shard):
    store, out = tmp_path / "s", _outside(tmp_path)
    _store(store)
    lines = (store / MANIFEST_FILE).read_bytes().splitlines(keepends=True)
    rec = json.loads(lines[1])
    rec["shard"] = shard
    (store / MANIFEST_FILE).write_bytes(lines[0] + json.dumps(rec).encode() + b"\n")
    shards_before = sorted(p.name for p in (store / "shards").iterdir())
    before_out = _snapshot(out)
    with pytest.warns(UserWarning, match="no valid `shard`"):
        assert load_sweep(store).attrs["n_pending"] == 4  # the line's points are not taken for done
    assert _resume(store) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["n_run"] == 4 and report["n_skipped"] == 2
    assert (store / "shards").is_dir() and not (store / "damaged").exists()
    assert set(shards_before) - {"b2.nc"} <= {p.name for p in (store / "shards").iterdir()}
    assert _snapshot(out) == before_out
    ds = load_sweep(store)
    x, y = np.meshgrid(ds.x.values, ds.y.values, indexing="ij")
    np.testing.assert_array_equal(ds["sum"].values, x + y)


# ----------------------------------------------------------------------------- identity and damage
def test_point_ids_cover_the_function_and_every_fixed_argument():
    a = point_id("selftest", {"x": 1.0}, {"y": 10})
    assert a != point_id("selftest", {"x": 1.0}, {"y": 1000}) != point_id("selftest", {"x": 1.0})
    assert a != point_id("equilibria", {"x": 1.0}, {"y": 10})
    assert point_id("selftest", {"x": 1.0}, {}) == point_id("selftest", {"x": 1.0})  # 0.1 ids kept
    grid = SweepSpec("selftest", axes={"y": [1, 2.5], "x": [True, "a", 3e-300]}, fixed={"sleep": 0.0})
    assert grid.ids() == [point_id("selftest", p, {"sleep": 0.0}) for p in grid.iter_points()]


@pytest.mark.parametrize("damage", ["not json", '{"format": "elastocap-sweep/2"}', "[1]"])
def test_a_damaged_sweep_json_is_never_rebuilt_from_other_fixed_arguments(tmp_path, capsys, damage):
    store = tmp_path / "s"
    argv = ["selftest", "--param", "x=0.5,2"]
    assert main(["sweep", *argv, "--set", "y=10", "-o", str(store), "--workers", "1", "--no-progress"]) == 0
    capsys.readouterr()
    (store / "sweep.json").write_text(damage)
    before = _snapshot(store)
    assert _resume(store, *argv, "--set", "y=1000") == 2
    err = capsys.readouterr().err
    assert "not the one its finished shards were computed for" in err and "--set values" in err
    assert len(err.splitlines()) == 1 and _snapshot(store) == before
    assert _resume(store, *argv) == 2  # without the fixed argument: not the same sweep either
    capsys.readouterr()
    assert _resume(store, *argv, "--set", "y=10") == 0  # the sweep as started: verified, rebuilt, kept
    captured = capsys.readouterr()
    assert json.loads(captured.out)["n_skipped"] == 2 and "Rebuilt it from the sweep given" in captured.err
    ds = load_sweep(store)
    np.testing.assert_array_equal(ds["sum"].values, [10.5, 12.0])


def test_a_store_written_by_elastocap_0_1_loads_and_resumes_with_its_points(tmp_path, capsys):
    store = tmp_path / "s"
    shutil.copytree(LEGACY_STORE, store)
    ds = load_sweep(store)
    assert ds.attrs["store_format"] == "elastocap-sweep/1" and ds.attrs["n_ok"] + ds.attrs["n_failed"] == 4
    assert _resume(store) == 1  # x = -1 fails on purpose
    report = json.loads(capsys.readouterr().out)
    assert report["n_skipped"] == 4 and report["n_run"] == 2
    ds = load_sweep(store)
    x, y = np.meshgrid(ds.x.values, ds.y.values, indexing="ij")
    ok = x >= 0
    np.testing.assert_array_equal(ds["sum"].values[ok], (x + y)[ok])
    assert list(ds.elastocap_version.values.ravel()[:4]) == [""] * 4  # not recorded then: never guessed


def test_points_keep_the_version_that_computed_them_and_a_resume_says_so(tmp_path, capsys):
    store = tmp_path / "s"
    pts = list(zip(SPEC.ids(), SPEC.iter_points()))
    rows = run_batch(SELFTEST, pts[:2], SPEC.fixed)
    for r in rows:
        r["version"] = "0.0.1"
    with SweepStore.create(store, SPEC) as st:
        st.write_batch("old", rows)
    from elastocap import __version__

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the warning becomes the error message: caught below
        with pytest.raises(
            UserWarning, match=f"computed by elastocap 0.0.1; this resume computes the others with {__version__}"
        ):
            run_sweep(store=store, resume=True, workers=1, progress=False)
    assert _resume(store) == 0
    assert "keeps points computed by elastocap 0.0.1" in capsys.readouterr().err
    ds = load_sweep(store)
    versions = ds.elastocap_version.values.ravel()
    assert list(versions[:2]) == ["0.0.1"] * 2 and set(versions[2:]) == {__version__}
    assert ds.attrs["point_versions"] == ", ".join(sorted({"0.0.1", __version__}))
    assert {v for r in read_manifest(store)[0] for v in r.get("versions", [])} == {"0.0.1", __version__}


def test_a_false_line_naming_a_good_shard_never_costs_that_shard(tmp_path, capsys):
    store = tmp_path / "s"
    _store(store)
    lines = (store / MANIFEST_FILE).read_bytes().splitlines(keepends=True)
    forged = json.loads(lines[0])
    forged["sha256"] = "0" * 64  # names shards/b0.nc, but with other content than the file's
    (store / MANIFEST_FILE).write_bytes(b"".join(lines) + json.dumps(forged).encode() + b"\n")
    assert _resume(store) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["n_skipped"] == 4 and report["n_run"] == 2  # the good record of b0 is kept
    assert (store / "shards" / "b0.nc").exists() and not (store / "damaged").exists()
    assert (store / MANIFEST_FILE).read_bytes().startswith(b"".join(lines))
