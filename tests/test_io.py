"""HDF5 files: what the engine computed in memory is what is read back; the layout is
self-describing (dimension scales, units, xarray); writes are atomic."""

from __future__ import annotations

import contextlib
import errno
import os
import signal
import sys
from collections.abc import Iterator
from pathlib import Path

import h5py
import numpy as np
import pytest
from cli_support import decimal_grid, files_in, invoke

import stringsplice as ss
from stringsplice import io as ssio
from stringsplice.io import atomic
from stringsplice.io import solve as solve_io
from stringsplice.io.hdf5 import Sink
from stringsplice.splice import SPLICE_VALUES

CONSTANTS = SPLICE_VALUES


def _solve_file(path: Path, kink: float = 4 / 9, scene: str = "sym", frames: int = 11,
                points: int = 101, names: tuple[str, ...] = ("x", "y", "phi", "sigma",
                                                               "kappa"),
                **kw: object) -> ss.Pseudosolution:
    ps = ss.Pseudosolution.from_kink(kink, scene=scene)
    ssio.write_solve(path, ps, t=ps.snapshot_times(frames),
                     s=np.linspace(0, 1, points), names=names, **kw)  # type: ignore[arg-type]
    return ps


@pytest.mark.parametrize("kink,scene", [(0.0, "sym"), (4 / 9, "sym"), (0.0, "pull"),
                                        (1.2, "none")])
def test_solve_round_trip_equals_engine(tmp_path: Path, kink: float, scene: str) -> None:
    path = tmp_path / "s.h5"
    names = ss.FIELD_NAMES  # every field, accelerations (inf at s = t = 0) included
    ps = _solve_file(path, kink, scene, names=names)
    t = ps.snapshot_times(11)
    s = np.linspace(0, 1, 101)
    want = ps.fields(s, t, names)
    got = ssio.read(path)
    assert got.kind == "solve"
    snap = got.groups["snapshots"]
    np.testing.assert_array_equal(snap["t"], t)
    np.testing.assert_array_equal(snap["s"], s)
    np.testing.assert_array_equal(snap["s_m"], want.s_m)
    for n in names:
        np.testing.assert_array_equal(snap[n], want.values[n], err_msg=n)  # inf == inf
    sol = ss.solve(kink)
    for n in CONSTANTS:
        assert got.attrs[n] == float(getattr(sol, n)), n
    assert (got.attrs["mu"], got.attrs["mu_tilde"], got.attrs["length"]) == (1.0, 16 / 9, 1.0)
    assert got.attrs["scene"] == scene
    assert (got.attrs["scene_vx"], got.attrs["scene_vy"]) == (ps.scene.vx, ps.scene.vy)
    traj = got.groups["splice"]
    sm, x, y = ps.splice_trajectory(traj["t"])
    np.testing.assert_array_equal(traj["s_m"], sm)
    np.testing.assert_array_equal(traj["x"], x)
    np.testing.assert_array_equal(traj["y"], y)
    assert np.all(np.isin(t, traj["t"]))  # every frame time is on the trajectory
    assert traj["t"][0] == -ps.half_window and traj["t"][-1] == ps.half_window
    assert np.all(np.diff(traj["t"]) > 0)


def test_infinities_are_stored(tmp_path: Path) -> None:
    path = tmp_path / "s.h5"
    _solve_file(path, 0.0, names=("kappa", "ax"))
    snap = ssio.read(path).groups["snapshots"]
    assert np.isposinf(snap["kappa"][-1]).any()  # continuous tangents, t = T, at s = L
    assert np.isinf(snap["ax"][5, 0])  # s = 0, t = 0


def test_blocks_do_not_change_the_result(tmp_path: Path,
                                         monkeypatch: pytest.MonkeyPatch) -> None:
    _solve_file(tmp_path / "one.h5")
    monkeypatch.setattr(solve_io, "BLOCK_VALUES", 150)  # one frame (101 points) per block
    _solve_file(tmp_path / "many.h5")
    a, b = ssio.read(tmp_path / "one.h5"), ssio.read(tmp_path / "many.h5")
    for n in ("x", "y", "sigma", "kappa", "phi"):
        np.testing.assert_array_equal(a.groups["snapshots"][n], b.groups["snapshots"][n])


def test_provenance_and_no_bool_attributes(tmp_path: Path) -> None:
    path = tmp_path / "s.h5"
    _solve_file(path, attrs={"command_line": "stringsplice solve --kink 4/9 -o s.h5"})
    with h5py.File(path, "r") as f:
        a = f.attrs
        assert a["format"] == "stringsplice" and a["kind"] == "solve"
        assert a["format_version"] == ssio.FORMAT_VERSION
        assert a["stringsplice_version"] == ss.__version__
        assert a["command_line"] == "stringsplice solve --kink 4/9 -o s.h5"
        assert a["history"].endswith(a["command_line"])
        assert a["created"].endswith("+00:00")

        def no_bools(name: str, obj: h5py.HLObject) -> None:
            for k, v in obj.attrs.items():
                assert not isinstance(v, (bool, np.bool_)), (name, k)
                if isinstance(v, np.ndarray):
                    assert v.dtype != bool, (name, k)

        no_bools("/", f)
        f.visititems(no_bools)


def test_every_axis_has_a_dimension_scale_and_units(tmp_path: Path) -> None:
    _solve_file(tmp_path / "s.h5")
    invoke("sweep", "--num", "5", "-o", tmp_path / "w.h5")
    for name in ("s.h5", "w.h5"):
        with h5py.File(tmp_path / name, "r") as f:
            def check(path: str, obj: h5py.HLObject) -> None:
                if not isinstance(obj, h5py.Dataset):
                    return
                assert "units" in obj.attrs and "long_name" in obj.attrs, path
                if obj.is_scale:
                    return
                for i, dim in enumerate(obj.dims):
                    assert len(dim) == 1, (path, i)  # exactly one scale on every axis
            f.visititems(check)


def test_xarray_opens_snapshots_with_named_dims(tmp_path: Path) -> None:
    xr = pytest.importorskip("xarray")
    pytest.importorskip("h5netcdf")
    path = tmp_path / "s.h5"
    ps = _solve_file(path, frames=7, points=33)
    with xr.open_dataset(path, engine="h5netcdf", group="snapshots") as ds:
        assert ds["x"].dims == ("t", "s")
        assert dict(ds.sizes) == {"t": 7, "s": 33}
        assert ds["sigma"].attrs["units"] == "M L tau^-2"
        assert ds["s_m"].dims == ("t",)
        np.testing.assert_array_equal(ds["t"].values, ps.snapshot_times(7))
        np.testing.assert_array_equal(ds["y"].values,
                                      ps.fields(np.linspace(0, 1, 33), ps.snapshot_times(7)).y)
    with xr.open_dataset(path, engine="h5netcdf", group="splice") as ds:
        assert ds["x"].dims == ("t",)
    tree = xr.open_datatree(path, engine="h5netcdf")
    try:
        assert tree.attrs["kind"] == "solve"
        assert set(tree.children) == {"snapshots", "splice"}
    finally:
        tree.close()


def test_xarray_opens_sweep(tmp_path: Path) -> None:
    xr = pytest.importorskip("xarray")
    pytest.importorskip("h5netcdf")
    invoke("sweep", "--num", "9", "-o", tmp_path / "w.h5")
    with xr.open_dataset(tmp_path / "w.h5", engine="h5netcdf", group="sweep") as ds:
        assert ds["E"].dims == ("kink",)
        np.testing.assert_array_equal(ds["kink"].values, np.linspace(0, 1.5, 9))
        np.testing.assert_array_equal(ds["E"].values, ss.solve(np.linspace(0, 1.5, 9)).E)


def test_sweep_file_round_trip(tmp_path: Path, reference: dict) -> None:
    invoke("sweep", "--from", "0.2", "--to", "1.4", "--num", "25", "-o", tmp_path / "w.h5")
    got = ssio.read(tmp_path / "w.h5")
    assert got.kind == "sweep"
    k = decimal_grid("0.2", "1.4", 25)
    sol = ss.solve(k)
    g = got.groups["sweep"]
    np.testing.assert_array_equal(g["kink"], k)
    for n in ssio.SWEEP_COLUMNS:
        np.testing.assert_array_equal(g[n], getattr(sol, n), err_msg=n)
    a = got.attrs
    assert abs(a["minimum_kink"] - float(reference["error_minimum"]["kink"])) < 1e-10
    assert a["minimum_E"] == float(ss.error_minimum().E)
    assert a["minimum_converged"] == 1 and a["minimum_in_range"] == 1
    assert (a["kink_from"], a["kink_to"], a["num"]) == (0.2, 1.4, 25)


def test_sweep_file_minimum_attribute_types(tmp_path: Path) -> None:
    invoke("sweep", "--num", "3", "-o", tmp_path / "d.h5")
    with h5py.File(tmp_path / "d.h5", "r") as f:
        a = f.attrs
        for k in ("minimum_converged", "minimum_in_range"):
            assert a[k].dtype == np.int8 and a[k] == 1, k  # as docs/hdf5-format.md says
        for k in ("minimum_iterations", "minimum_function_calls"):
            assert a[k].dtype == np.int64 and a[k] > 0, k


def test_high_precision_sweep_file(tmp_path: Path) -> None:
    import mpmath

    r = invoke("sweep", "--num", "3", "--precision", "high", "--digits", "30",
               "-o", tmp_path / "hs.h5")
    assert "Traceback" not in r.stderr
    best = ss.error_minimum(precision="high", digits=30)
    with h5py.File(tmp_path / "hs.h5", "r") as f:
        a = f.attrs
        assert a["precision"] == "high" and a["digits"] == 30
        assert a["minimum_kink_decimal"] == mpmath.nstr(best.kink, 30, strip_zeros=False)
        assert a["minimum_E_decimal"] == mpmath.nstr(best.E, 30, strip_zeros=False)
        assert a["minimum_kink"] == float(best.kink)
        assert a["minimum_rtol"] == best.rtol  # findroot's tolerance, not 10^-digits
        assert a["minimum_converged"].dtype == np.int8 and a["minimum_converged"] == 1
        # mpmath's findroot reports no counts: the attributes are absent, not made up
        assert "minimum_iterations" not in a and "minimum_function_calls" not in a
        np.testing.assert_array_equal(f["sweep/kink"][()], np.linspace(0, 1.5, 3))
    assert files_in(tmp_path) == ["hs.h5"]


def test_high_precision_values_as_string_attributes(tmp_path: Path) -> None:
    invoke("solve", "--kink", "4/9", "--precision", "high", "--digits", "30", "-o",
           tmp_path / "h.h5", "--frames", "3", "--points", "5")
    a = ssio.read(tmp_path / "h.h5").attrs
    hp = ss.solve("0.4444444444444444444444444444444444444444444444444", precision="high",
                  digits=30, exact_params={"mu": "1", "mu_tilde": "16/9", "length": "1"})
    import mpmath

    assert a["precision"] == "high" and a["digits"] == 30
    for n in CONSTANTS:
        assert a[f"{n}_decimal"] == mpmath.nstr(getattr(hp, n), 30, strip_zeros=False), n
        assert a[n] == float(getattr(hp, n)), n


# ---------------------------------------------------------------------------- atomic writes


def test_failure_inside_leaves_nothing(tmp_path: Path) -> None:
    target = tmp_path / "a.h5"
    with pytest.raises(RuntimeError), ssio.atomic_path(target) as tmp:
        tmp.write_bytes(b"partial")
        raise RuntimeError("boom")
    assert files_in(tmp_path) == []


def test_interrupt_inside_keeps_the_old_file(tmp_path: Path) -> None:
    target = tmp_path / "a.h5"
    target.write_bytes(b"old")
    with pytest.raises(KeyboardInterrupt), ssio.atomic_path(target, force=True) as tmp:
        tmp.write_bytes(b"new, half written")
        raise KeyboardInterrupt
    assert target.read_bytes() == b"old"
    assert files_in(tmp_path) == ["a.h5"]


@pytest.fixture
def interrupts() -> Iterator[None]:
    """The interrupt flag is process-wide: start and end each test without one."""
    atomic.clear_interrupts()
    yield
    atomic.clear_interrupts()


@pytest.mark.parametrize("sig,exc,code", [(signal.SIGTERM, SystemExit, 143),
                                          (signal.SIGINT, KeyboardInterrupt, None)])
def test_a_lost_interrupt_still_stops_the_replace(tmp_path: Path, interrupts: None,
                                                  sig: int, exc: type, code: int | None
                                                  ) -> None:
    target = tmp_path / "a.h5"
    target.write_bytes(b"old")
    with pytest.raises(exc) as info, ssio.atomic_path(target, force=True) as tmp:
        tmp.write_bytes(b"new, complete")
        try:
            atomic.on_signal(sig, None)
        except BaseException:  # discarded, as Python discards it in a weakref callback
            pass
    if code is not None:
        assert info.value.code == code
    assert target.read_bytes() == b"old"
    assert files_in(tmp_path) == ["a.h5"]
    assert atomic.interrupt_exit_code() == (code or 1)


def test_an_interrupt_in_a_weakref_callback_is_not_lost(
        tmp_path: Path, interrupts: None, monkeypatch: pytest.MonkeyPatch) -> None:
    # what h5py does: its objects are closed in callbacks whose exceptions Python discards
    import weakref

    seen: list[BaseException] = []
    monkeypatch.setattr(sys, "unraisablehook", lambda info: seen.append(info.exc_value))
    monkeypatch.setattr(sys, "unraisablehook", atomic._quiet_lost_interrupts(sys.unraisablehook))

    class Obj:
        pass

    with pytest.raises(SystemExit) as info, ssio.atomic_path(tmp_path / "a.h5") as tmp:
        tmp.write_bytes(b"x")
        obj = Obj()
        ref = weakref.ref(obj, lambda _: atomic.on_signal(signal.SIGTERM, None))
        del obj  # the callback runs; its SystemExit goes to sys.unraisablehook
        assert ref() is None
    assert info.value.code == 143
    assert seen == []  # the lost interrupt printed nothing (no traceback on stderr)
    assert files_in(tmp_path) == []


def test_a_lost_interrupt_stops_a_chunked_write(tmp_path: Path, interrupts: None,
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(solve_io, "BLOCK_VALUES", 101)  # one frame per block
    ps = ss.Pseudosolution.from_kink(0.0)
    real = ps.fields
    blocks = []

    def fields(*args: object, **kw: object) -> object:
        blocks.append(1)
        if len(blocks) == 2:
            with contextlib.suppress(BaseException):
                atomic.on_signal(signal.SIGTERM, None)
        return real(*args, **kw)  # type: ignore[arg-type]

    monkeypatch.setattr(ps, "fields", fields)
    with pytest.raises(SystemExit):
        ssio.write_solve(tmp_path / "a.h5", ps, t=ps.snapshot_times(11),
                         s=np.linspace(0, 1, 101), names=("x", "y"))
    assert len(blocks) == 2  # stopped at the next block, not at the end
    assert files_in(tmp_path) == []


def _disk_fills_after(monkeypatch: pytest.MonkeyPatch, limit: int) -> list[int]:
    """Make every HDF5 write past ``limit`` bytes of file fail as on a full disk (ENOSPC);
    returns the list of the write sizes attempted after that."""
    real = Sink._write_raw
    failed: list[int] = []

    def write_raw(self: Sink, view: memoryview) -> None:
        if self.tell() + len(view) > limit:
            failed.append(len(view))
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        real(self, view)

    monkeypatch.setattr(Sink, "_write_raw", write_raw)
    return failed


@pytest.mark.parametrize("limit", [0, 5_000, 200_000])
def test_full_disk_solve_is_one_line_and_no_file(tmp_path: Path, limit: int,
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(solve_io, "BLOCK_VALUES", 4_000)  # ten frames per block
    failed = _disk_fills_after(monkeypatch, limit)
    r = invoke("solve", "--kink", "4/9", "--frames", "201", "--points", "401", "-o",
               tmp_path / "s.h5", ok=False)
    assert r.exit_code == 1
    assert r.stderr == f"Error: cannot write '{tmp_path / 's.h5'}': No space left on device\n"
    assert r.stdout == ""
    assert failed  # the failure was met (and not passed on to HDF5)
    assert files_in(tmp_path) == []


def test_full_disk_sweep_stops_at_the_next_chunk(tmp_path: Path,
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    from stringsplice.cli import sweep as sweep_module

    # a small chunk cache, as for a sweep far bigger than HDF5's: chunks reach the disk early
    real_file = h5py.File
    monkeypatch.setattr(h5py, "File", lambda *a, **k: real_file(*a, rdcc_nbytes=1 << 16, **k))
    monkeypatch.setitem(sweep_module.CHUNK, "double", 20_000)
    _disk_fills_after(monkeypatch, 50_000)
    written: list[int] = []
    real = ssio.SweepWriter.write
    monkeypatch.setattr(ssio.SweepWriter, "write",
                        lambda self, i, sp: (written.append(i), real(self, i, sp))[-1])
    target = tmp_path / "w.h5"
    target.write_bytes(b"old")
    r = invoke("sweep", "--num", "1000000", "-o", target, "--force", ok=False)
    assert r.exit_code == 1 and "No space left on device" in r.stderr
    assert len(r.stderr.splitlines()) == 1
    assert len(written) < 20  # of 50 chunks: it stopped soon after the disk filled
    assert target.read_bytes() == b"old"
    assert files_in(tmp_path) == ["w.h5"]


def test_write_error_inside_atomic_path_names_the_target(tmp_path: Path) -> None:
    target = tmp_path / "f.png"
    with pytest.raises(ssio.OutputWriteError) as info, ssio.atomic_path(target) as tmp:
        tmp.write_bytes(b"x")
        raise OSError(errno.EDQUOT, os.strerror(errno.EDQUOT), str(tmp))
    assert str(info.value) == f"cannot write '{target}': {os.strerror(errno.EDQUOT)}"
    assert info.value.errno == errno.EDQUOT
    assert files_in(tmp_path) == []


def test_replace_and_mode(tmp_path: Path) -> None:
    target = tmp_path / "a.bin"
    with ssio.atomic_path(target) as tmp:
        tmp.write_bytes(b"one")
    mask = os.umask(0o022)
    os.umask(mask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~mask
    with pytest.raises(ssio.OutputPathError, match="exists; pass --force"):
        with ssio.atomic_path(target):
            pass
    with ssio.atomic_path(target, force=True) as tmp:
        tmp.write_bytes(b"two")
    assert target.read_bytes() == b"two"
    assert files_in(tmp_path) == ["a.bin"]


def test_output_path_checks(tmp_path: Path) -> None:
    with pytest.raises(ssio.OutputPathError, match="does not exist"):
        ssio.check_output_path(tmp_path / "nope" / "a.h5")
    with pytest.raises(ssio.OutputPathError, match="is a directory"):
        ssio.check_output_path(tmp_path)
    with pytest.raises(ssio.OutputPathError, match="does not exist"):
        ssio.check_output_dir(tmp_path / "nope")
    if os.geteuid() != 0:  # root writes anywhere
        ro = tmp_path / "ro"
        ro.mkdir(mode=0o500)
        with pytest.raises(ssio.OutputPathError, match="cannot be written"):
            ssio.check_output_path(ro / "a.h5")


def test_read_refuses_what_stringsplice_did_not_write(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        ssio.read(tmp_path / "missing.h5")
    (tmp_path / "t.h5").write_text("text")
    with pytest.raises(ssio.NotAStringspliceFile, match="not an HDF5 file"):
        ssio.read(tmp_path / "t.h5")
    with h5py.File(tmp_path / "f.h5", "w") as f:
        f.attrs["format"] = "something else"
    with pytest.raises(ssio.NotAStringspliceFile, match="did not write"):
        ssio.read(tmp_path / "f.h5")
    with h5py.File(tmp_path / "v.h5", "w") as f:
        f.attrs["format"] = "stringsplice"
        f.attrs["kind"] = "solve"
        f.attrs["format_version"] = ssio.FORMAT_VERSION + 1
    with pytest.raises(ssio.NotAStringspliceFile, match="format_version"):
        ssio.read(tmp_path / "v.h5")


def test_fields_choose_what_is_written(tmp_path: Path) -> None:
    invoke("solve", "--kink", "0", "-o", tmp_path / "a.h5", "--fields", "splice",
           "--frames", "3", "--points", "5")
    a = ssio.read(tmp_path / "a.h5")
    assert set(a.groups) == {"splice"}
    invoke("solve", "--kink", "0", "-o", tmp_path / "b.h5", "--fields", "stress,velocity",
           "--frames", "3", "--points", "5")
    b = ssio.read(tmp_path / "b.h5")
    assert set(b.groups) == {"snapshots"}
    assert set(b.groups["snapshots"]) == {"t", "s", "s_m", "sigma", "vx", "vy"}
    invoke("solve", "--kink", "0", "-o", tmp_path / "c.h5", "--frames", "3", "--points", "5")
    c = ssio.read(tmp_path / "c.h5")
    assert set(c.groups["snapshots"]) == {"t", "s", "s_m", "x", "y", "sigma", "kappa"}
    assert c.attrs["fields"] == "x,y,sigma,kappa,splice"
