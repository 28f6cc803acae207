"""Measured floor records (``--input FILE.csv``): reading, checks with one clear line, resampling."""
import subprocess
import sys

import numpy as np
import pytest
from mrseat.models import floor_record
from mrseat.models.floor_record import FloorRecordError


def _write(path, t, a, z=None, header="t,a_floor"):
    cols = [t, a] + ([z] if z is not None else [])
    lines = [header] if header else []
    lines += [",".join(f"{v:.9g}" for v in row) for row in zip(*cols)]
    path.write_text("\n".join(lines) + "\n")
    return path


def _sine_record(fs=256.0, T=10.0, f=2.5, amp=1.0):
    t = np.arange(int(T * fs) + 1) / fs
    return t, amp * np.sin(2 * np.pi * f * t)


def test_acceleration_record_is_integrated_and_resampled(tmp_path):
    t, a = _sine_record()
    ex, info = floor_record.load(_write(tmp_path / "f.csv", t, a), fs=2000.0)
    assert ex.fs == 2000.0 and ex.duration == pytest.approx(10.0, abs=1e-3)
    acc = np.diff(ex.z0, 2) * 2000.0**2
    mid = slice(4000, 16000)  # away from the ends
    ref = np.sin(2 * np.pi * 2.5 * np.arange(len(ex.z0))[1:-1] / 2000.0)
    assert np.sqrt(np.mean((acc[mid] - ref[mid]) ** 2)) < 0.02
    assert info["rate_hz"] == pytest.approx(256.0) and "integrated" in info["displacement"]


def test_displacement_column_drives_the_seat(tmp_path):
    t, a = _sine_record(fs=500.0)
    w = 2 * np.pi * 2.5
    z = -np.sin(w * t) / w**2
    ex, info = floor_record.load(_write(tmp_path / "f.csv", t, a, z, "time_s,acc,z_floor"), fs=1000.0)
    assert info["displacement"] == "displacement column" and not info["warnings"]
    assert np.max(np.abs(ex.z0[::2][:len(z)] - (z - z[0])[: len(ex.z0[::2])])) < 1e-4


def test_no_header_takes_columns_in_order(tmp_path):
    t, a = _sine_record()
    ex, _ = floor_record.load(_write(tmp_path / "f.csv", t, a, header=None), fs=1000.0)
    assert ex.duration == pytest.approx(10.0, abs=2e-3)


@pytest.mark.parametrize("mutate, msg", [
    (lambda t, a: (np.delete(t, 300), np.delete(a, 300)), "a gap of"),
    (lambda t, a: (t, np.where(np.arange(len(a)) == 77, np.nan, a)), "not finite"),
    (lambda t, a: (t[::4], a[::4]), "below 100 Hz"),
    (lambda t, a: (t[:200], a[:200]), "at least 2 s"),
    (lambda t, a: (np.where(np.arange(len(t)) == 50, t[49], t), a), "does not increase"),
])
def test_bad_records_are_refused(tmp_path, mutate, msg):
    t, a = mutate(*_sine_record())
    with pytest.raises(FloorRecordError, match=msg):
        floor_record.load(_write(tmp_path / "f.csv", t, a), fs=2000.0)


def test_text_in_the_data_names_the_line(tmp_path):
    t, a = _sine_record()
    p = _write(tmp_path / "f.csv", t, a)
    lines = p.read_text().splitlines()
    lines[10] = "0.1,oops"
    p.write_text("\n".join(lines))
    with pytest.raises(FloorRecordError, match="line 11: not a number"):
        floor_record.load(p, fs=2000.0)


def test_a_duration_longer_than_the_record_is_refused(tmp_path):
    t, a = _sine_record()
    with pytest.raises(FloorRecordError, match="longer than the record"):
        floor_record.load(_write(tmp_path / "f.csv", t, a), fs=2000.0, duration=30.0)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "mrseat", "simulate", *args], capture_output=True, text=True)


def test_cli_runs_a_measured_floor(tmp_path):
    t, a = _sine_record(T=4.0)
    rec = _write(tmp_path / "floor.csv", t, 0.8 * a)
    r = _cli("--input", str(rec), "--controllers", "passive,skyhook", "--no-references", "--no-plots",
             "--jobs", "1", "--out", str(tmp_path / "out"))
    assert r.returncode == 0, r.stderr
    assert "measured floor floor.csv" in r.stdout and "every seed runs the same floor" in r.stdout


@pytest.mark.parametrize("content, msg", [
    ("t,a\n0,1\n0.001,nan\n", "not finite"),
    ("t,a\n" + "".join(f"{k * 0.05:g},0\n" for k in range(100)), "below 100 Hz"),
    ("speed,rpm\n1,2\n", "needs a time column"),
])
def test_cli_bad_record_gives_one_line(tmp_path, content, msg):
    p = tmp_path / "bad.csv"
    p.write_text(content)
    r = _cli("--input", str(p), "--controllers", "passive", "--no-references", "--out", str(tmp_path / "o"))
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and msg in lines[0] and "Traceback" not in r.stderr, r.stderr
