"""The logs of `ommpc sim` as other tools read them (docs/logs.md): the CSV as PlotJuggler and
pandas want it (one header of distinct names, the same number of numeric fields on every line, a
time column that increases), and the HDF5 file of --hdf5: the same columns, in the same order,
with the same values (the CSV's 9 significant digits) and the units the docs give."""

import csv
import math

import pytest

h5py = pytest.importorskip("h5py")  # python3-h5py, installed by scripts/setup.sh

UNITS = {"t": "s", "p.x": "m", "v.z": "m/s", "R.qw": "1", "omega.y": "rad/s",
         "u.a_T": "m/s^2", "att_err_deg": "deg", "solve_us": "us", "iterations": "",
         "yaw": "rad", "u.w_z": "rad/s", "speed_err": "m/s"}


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    assert len(set(header)) == len(header), header
    assert body, "no rows"
    for line in body:
        assert len(line) == len(header), line
    cols = {name: [float(line[j]) for line in body] for j, name in enumerate(header)}
    assert all(math.isfinite(v) for c in cols.values() for v in c)
    t = cols["t"]
    assert all(b > a for a, b in zip(t, t[1:])), "time does not increase"
    return header, cols


@pytest.mark.parametrize("args,stem", [
    (["sim", "quadrotor", "-t", "polynomial", "--plant", "realistic"], "polynomial"),
    (["sim", "ugv", "-s", "hills", "-p", "s-curve", "--plant", "ideal"], "s-curve_on_hills"),
])
def test_hdf5_log_equals_the_csv(cli, tmp_path, args, stem):
    cli(*args, "-q", "--hdf5", "--out", str(tmp_path))
    header, cols = read_csv(tmp_path / f"{stem}.csv")
    with h5py.File(tmp_path / f"{stem}.h5", "r") as f:
        assert f.attrs["columns"] == ",".join(header)  # str: variable-length UTF-8
        assert f.attrs["ommpc_version"]
        assert f.attrs["controller"] == "ommpc"
        assert sorted(f.keys()) == sorted(header)
        for name in header:
            d = f[name]
            assert d.shape == (len(cols[name]),), name
            for a, b in zip(d[()], cols[name]):
                assert a == pytest.approx(b, rel=1e-8, abs=1e-300), name
            if name in UNITS:
                assert d.attrs["units"] == UNITS[name], name
        assert f["iterations"].dtype.kind == "i"
        assert f["t"].dtype == "float64"

