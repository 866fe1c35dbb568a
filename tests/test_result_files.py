"""Result files are untrusted input: every edit that breaks one is refused, naming the field.

A file written by ``simulate -o`` (or :meth:`Result.to_netcdf`) records the package version and
every input; :func:`elastocap.dynamics.load` checks it completely before anything is computed
from it, and ``simulate(initial=result)`` checks a Result in memory the same way.  Each edit
below is refused by the API with a ``ValueError`` naming the field and by ``elastocap simulate
--continue FILE`` with one line and exit status 2, nothing written.
"""

from __future__ import annotations

import os

import numpy as np
import pytest
import xarray as xr

import elastocap
from elastocap.cli import main
from elastocap.dynamics import load, simulate
from elastocap.dynamics.result import VERSION_ATTR, Result, validate


@pytest.fixture(scope="module")
def run():
    return simulate(1.0, 5.0, 1e-3, mesh=20)


@pytest.fixture(scope="module")
def written(tmp_path_factory, run):
    path = tmp_path_factory.mktemp("result") / "run.nc"
    run.to_netcdf(path)
    return path


def _dataset(path):
    with xr.open_dataset(path) as ds:
        return ds.load()


def _set(name, k, value):
    def edit(ds):
        arr = ds[name].values.copy()
        arr[k] = value
        if name in ds.coords:
            return ds.assign_coords({name: (ds[name].dims, arr, ds[name].attrs)})
        ds[name] = (ds[name].dims, arr, ds[name].attrs)
        return ds

    return edit


def _attr(key, value):
    def edit(ds):
        if value is None:
            del ds.attrs[key]
        else:
            ds.attrs[key] = value
        return ds

    return edit


def _drop(name):
    return lambda ds: ds.drop_vars(name)


def _transpose(name):
    def edit(ds):
        out = ds.drop_vars(name)
        out[name] = (("xi", "time"), ds[name].values.T.copy())
        return out

    return edit


#: (name, edit of the Dataset, regular expression the message must match)
EDITS = [
    ("deflection +inf", _set("deflection", (-1, 0), np.inf), r"`deflection` must be finite"),
    ("deflection -inf", _set("deflection", (-1, 3), -np.inf), r"`deflection` must be finite"),
    ("deflection inconsistent", _set("deflection", (-1, 0), 0.5), r"`deflection` must equal H_inf - H"),
    ("time NaN", _set("time", -1, np.nan), r"`time` must be finite"),
    ("time 1e300", _set("time", -1, 1e300), r"`time` must end at most at"),
    ("time decreasing", _set("time", 2, 0.0), r"`time` must increase strictly"),
    ("time far negative", _set("time", 0, -1e300), r"`time` must start at t >= -1e\+14"),
    ("force NaN", _set("force", 1, np.nan), r"`force` must be finite"),
    ("r_m above 1", _set("r_m", -1, 1.5), r"`r_m` must be at most 1"),
    ("gamma zero", _set("gamma", -1, 0.0), r"`gamma` must be positive"),
    ("alpha negative", _set("alpha", (-1, 0), -1.0), r"`deflection` must equal|`alpha` must give positive"),
    ("nodes broken", _set("nodes", (0, 2), 2.0), r"`nodes/faces`"),
    ("xi NaN", _set("xi", 3, np.nan), r"`xi`, `xi_face` are not a mesh"),
    ("no status", _attr("status", None), r"`status` attribute is missing"),
    ("no message", _attr("message", None), r"`message` attribute is missing"),
    ("bad status", _attr("status", "exploded"), r"`status` must be one of"),
    ("no param_film", _attr("param_film", None), r"`param_film` attribute is missing"),
    ("no param_adhesion", _attr("param_adhesion", None), r"`param_adhesion` attribute is missing"),
    ("text param_film", _attr("param_film", "thin"), r"`param_film` must be a finite number"),
    ("negative param_film", _attr("param_film", -1e-3), r"`param_film` must be a finite number"),
    ("NaN param_adhesion", _attr("param_adhesion", np.nan), r"`param_adhesion` must be a finite number"),
    ("no version", _attr(VERSION_ATTR, None), rf"`{VERSION_ATTR}` attribute is missing"),
    ("newer version", _attr(VERSION_ATTR, "99.0.0"), rf"`{VERSION_ATTR}` is 99.0.0: .*newer"),
    ("garbage version", _attr(VERSION_ATTR, "latest"), rf"`{VERSION_ATTR}` must be a version"),
    ("array attribute", _attr("status", np.array([1.0, 2.0])), r"`status` attribute must be one value"),
    ("mesh spec text", _attr("mesh_refinement", "abc"), r"`mesh_\*` must be arguments of Mesh.graded"),
    ("mesh spec unknown", _attr("mesh_colour", 1.0), r"`mesh_colour` is not a mesh parameter"),
    ("mesh neck outside", _attr("mesh_neck", "(1.5, 0.03, 15.0)"), r"`mesh_\*` must be arguments"),
    ("mesh neck nested", _attr("mesh_neck", "(" * 3000 + ")" * 3000), r"`mesh_\*` must be arguments"),
    ("no r_m", _drop("r_m"), r"`r_m` variable is missing"),
    ("no deflection", _drop("deflection"), r"`deflection` variable is missing"),
    ("no time", _drop("time"), r"`time` variable is missing"),
    ("h transposed", _transpose("h"), r"`h` must have dims"),
    ("h inconsistent", _set("h", (0, 0), 7.0), r"`h` must equal alpha/r_m\^2"),
    ("h NaN", _set("h", (1, 0), np.nan), r"`h` must equal alpha/r_m\^2"),
]


@pytest.fixture(scope="module")
def base(written):
    return _dataset(written)


@pytest.fixture(scope="module")
def edited(tmp_path_factory, base):
    """Files of the edits the command line is tried with (writing a file takes ~0.5 s)."""
    root = tmp_path_factory.mktemp("edited")
    paths = {}
    for name, edit, _ in EDITS[::3]:
        path = root / (name.replace(" ", "_") + ".nc")
        edit(base.copy(deep=True)).to_netcdf(path)
        paths[name] = path
    return paths


def test_every_file_written_records_the_version_and_loads_back(written, run):
    ds = _dataset(written)
    assert ds.attrs[VERSION_ATTR] == elastocap.__version__
    back = load(written)
    for name in ("t", "force", "alpha", "deflection", "nodes", "faces", "hinf"):
        # identity: the file is a lossless copy of the same arrays
        np.testing.assert_array_equal(getattr(back, name), getattr(run, name))
    assert back.params == run.params and back.status == run.status


@pytest.mark.parametrize("name, edit, match", EDITS, ids=[e[0] for e in EDITS])
def test_an_edited_dataset_is_refused_naming_the_field(name, edit, match, base):
    with pytest.raises(ValueError, match=match) as info:
        Result.from_dataset(edit(base.copy(deep=True)), source="result file 'x.nc'")
    assert str(info.value).startswith("result file 'x.nc': ")


@pytest.mark.parametrize("name", [e[0] for e in EDITS[::3]])
def test_load_names_the_file(name, edited):
    match = dict((e[0], e[2]) for e in EDITS)[name]
    with pytest.raises(ValueError, match=match) as info:
        load(edited[name])
    assert repr(str(edited[name])) in str(info.value)


@pytest.mark.parametrize("name, edit, match", EDITS[::3], ids=[e[0] for e in EDITS[::3]])
def test_cli_continue_refuses_an_edited_file_with_one_line_and_exit_2(name, edit, match, edited, tmp_path, capsys):
    out = tmp_path / "more.nc"
    assert main(["simulate", "--continue", str(edited[name]), "--t-end", "1e-3", "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("elastocap: error:"), err
    assert not out.exists()


def test_cli_continue_runs_from_a_file_and_keeps_its_model(written, run, tmp_path, capsys):
    out = tmp_path / "more.nc"
    assert main(["simulate", "--continue", str(written), "--t-end", "1e-2", "-o", str(out), "--json"]) == 0
    more = load(out)
    assert more.t[0] == run.t[-1] and more.t[-1] == pytest.approx(run.t[-1] + 1e-2, rel=1e-15)
    assert more.params["film"] == run.params["film"] and more.mesh.n == run.mesh.n
    direct = simulate(1.0, 5.0, 1e-2, initial=run)
    # identity: the same continuation from a lossless copy of the same state, same machine
    np.testing.assert_array_equal(more.force, direct.force)
    assert main(["simulate", "--continue", str(written), "--t-end", "1e-3", "--cells", "40"]) == 2
    assert "--cells" in capsys.readouterr().err


def test_a_file_that_would_expand_beyond_any_result_is_refused_before_reading(tmp_path, monkeypatch):
    from elastocap.dynamics import result

    path = tmp_path / "x.nc"
    simulate(1.0, 5.0, 1e-4, mesh=10).to_netcdf(path)
    monkeypatch.setattr(result, "MAX_VALUES", 50)  # instead of a crafted compressed file
    with pytest.raises(ValueError, match="larger than any result"):
        load(path)


@pytest.mark.parametrize("kind", ["text", "fifo", "directory", "missing"])
def test_something_that_is_not_a_result_file_is_refused(kind, tmp_path, capsys):
    path = tmp_path / "x.nc"
    if kind == "text":
        path.write_text("not a NetCDF file\n")
    elif kind == "fifo":
        os.mkfifo(path)  # reading it would block
    elif kind == "directory":
        path.mkdir()
    with pytest.raises(ValueError, match="result file"):
        load(path)
    assert main(["simulate", "--continue", str(path), "--t-end", "1"]) == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_a_result_in_memory_is_checked_before_continuing(run):
    bare = Result(**{**_fields(run), "params": {k: v for k, v in run.params.items() if k != "film"}})
    with pytest.raises(ValueError, match=r"`initial`: `params\['film'\]` is missing"):
        simulate(1.0, 5.0, 1e-3, initial=bare)  # formerly ran the sharp model silently
    late = Result(**{**_fields(run), "t": np.concatenate([run.t[:-1], [1e300]])})
    with pytest.raises(ValueError, match=r"`t` must end at most at"):
        simulate(1.0, 5.0, 1.0, initial=late)  # formerly 'completed' without a step
    bad = Result(
        **{**_fields(run), "deflection": np.where(run.deflection == run.deflection[-1, 0], np.inf, run.deflection)}
    )
    with pytest.raises(ValueError, match="`deflection` must be finite"):
        simulate(1.0, 5.0, 1e-3, initial=bad)  # formerly a ZeroDivisionError
    assert validate(run) is run


def _fields(res):
    names = (
        "t",
        "force",
        "r_m",
        "h_m",
        "h_center",
        "h_min",
        "volume_error",
        "gamma",
        "hinf",
        "alpha",
        "mesh",
        "status",
        "message",
        "params",
        "stats",
        "nodes",
        "faces",
        "deflection",
    )
    return {name: getattr(res, name) for name in names}


@pytest.mark.parametrize(
    "edit, match",
    [
        (_attr("param_bending", None), r"`param_bending` attribute is missing"),
        (_attr("param_edge", "welded"), r"`param_edge` must be one of clamped, pinned"),
        (_attr("param_poisson_ratio", np.nan), r"`param_poisson_ratio` must be a finite number"),
    ],
    ids=["no param_bending", "unknown param_edge", "NaN param_poisson_ratio"],
)
def test_a_sheet_field_edited_out_is_refused_not_read_as_a_membrane(edit, match, base):
    """A file without its bending stiffness used to continue silently as the paper's membrane."""
    with pytest.raises(ValueError, match=match):
        Result.from_dataset(edit(base.copy(deep=True)), source="result file 'x.nc'")
