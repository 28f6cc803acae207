"""The live view (mrseat.hil.feed, mrseat.hil.view): the feed in shared memory, and the page in a real headless
browser (the distribution's Chromium driven by Selenium) while a real-time run goes."""
import fcntl
import json
import os
import re
import socket
import struct
import subprocess
import sys
import termios
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import need
from mrseat.hil.feed import COL, FIELDS, ROWS, Feed


def test_the_feed_hands_the_rows_written_to_a_reader_in_order_and_wraps():
    f = Feed.create(1000.0, 10, {"missed_share": 0.001, "latency_p99_us": 500.0})
    try:
        r = Feed.attach(f.name)
        assert (r.fs, r.every, r.goal, r.count, r.done) == (1000.0, 10, {"missed_share": 0.001,
                                                                          "latency_p99_us": 500.0}, 0, False)
        assert r.new_rows().shape == (0, len(FIELDS))
        for k in range(5):
            f.put([k] * len(FIELDS))
        got = r.new_rows()
        assert got[:, COL["t"]].tolist() == [0, 1, 2, 3, 4] and len(r.new_rows()) == 0
        for k in range(5, 5 + ROWS + 7):  # more than the ring holds since the last read: its last ROWS rows
            f.put([k] * len(FIELDS))
        got = r.new_rows()[:, COL["periods"]]
        assert len(got) == ROWS and got[0] == 5 + 7 and got[-1] == 5 + ROWS + 6 and np.all(np.diff(got) == 1)
        f.finish()
        assert r.done
        r.close()
    finally:
        f.close()
    with pytest.raises(FileNotFoundError):  # the run that made it removed it
        Feed.attach(f.name)


def test_a_lockstep_feed_has_no_goal():
    f = Feed.create(2000.0, 20)
    try:
        assert f.goal is None and f.every == 20
    finally:
        f.close()


def test_the_status_line_says_whether_the_run_is_valid():
    need(modules=["bokeh"])
    from mrseat.hil.view import status_line  # bokeh: only where it is installed (need above)

    f = Feed.create(1000.0, 10, {"missed_share": 0.001, "latency_p99_us": 500.0})
    try:
        row = np.zeros(len(FIELDS))
        row[COL["periods"]], row[COL["missed"]], row[COL["latency_us"]], row[COL["e2e_last"]] = 1000, 0, 123, 0
        ok = status_line(f, row)
        assert "periods <span id='periods'>1000</span>" in ok and "NOT VALID" not in ok and "123 µs" in ok
        assert "driver E2E OK" in ok and "running" in ok
        row[COL["missed"]] = 5
        f.finish()
        bad = status_line(f, row)
        assert "NOT VALID for comfort figures" in bad and "0.500 %" in bad and "run ended" in bad
    finally:
        f.close()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.slow
def test_the_live_view_shows_a_real_time_run_in_a_headless_browser(tmp_path):
    need("chromium", "chromedriver", modules=["selenium", "bokeh"])
    from selenium import webdriver  # selenium: only where it is installed (need above)
    from selenium.webdriver.common.by import By  # (the same)

    port = _free_port()
    run = subprocess.Popen([sys.executable, "-m", "mrseat", "hil", "run", "--bus", "virtual", "--realtime", "--fs",
                            "1000", "--duration", "45", "--view", "--view-port", str(port), "--no-progress",
                            "--out", str(tmp_path / "out")], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = run.stdout.readline()
        assert line.strip() == f"live view: http://127.0.0.1:{port}/", (line, run.stderr.read() if run.poll() else "")
        opts = webdriver.ChromeOptions()
        opts.binary_location = "/usr/bin/chromium"
        for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1400,1600",
                    "--disable-dev-shm-usage"):
            opts.add_argument(arg)
        drv = webdriver.Chrome(service=webdriver.ChromeService(executable_path="/usr/bin/chromedriver"), options=opts)
        try:
            drv.get(f"http://127.0.0.1:{port}/")
            # Bokeh draws in shadow DOM: the status line is read from the page's Bokeh document
            js = ("const d = window.Bokeh && Bokeh.documents[0]; const m = d && d.get_model_by_name('status');"
                  "return m ? m.text : null;")

            def periods():
                m = re.search(r"id='periods'>(\d+)<", drv.execute_script(js) or "")
                return int(m.group(1)) if m else None

            t_end = time.monotonic() + 30
            while time.monotonic() < t_end and periods() is None:
                time.sleep(0.1)
            # the values move: sample the period count until it has changed 3 times (10 s at most). The view pushes
            # every UPDATE_MS (90 ms); how many arrive depends on the machine's load (the browser, the run and the
            # other tests share two cores), so this asks for a live view, not a rate (docs/benchmarks.md has it).
            # The run lasts 45 s so that it cannot end inside the window after a slow browser start (with 20 s it
            # did once in CI: the count stopped at the run's end)
            seen, t_end = [], time.monotonic() + 10.0
            while time.monotonic() < t_end and sum(1 for a, b in zip(seen, seen[1:]) if b != a) < 3:
                p = periods()
                if p is not None:
                    seen.append(p)
                time.sleep(0.02)
            changes = sum(1 for a, b in zip(seen, seen[1:]) if b != a)
            assert seen and all(b >= a for a, b in zip(seen, seen[1:])), seen[:5]
            state = "still running" if run.poll() is None else f"ended with {run.poll()}: {run.stderr.read()[-400:]}"
            assert changes >= 3, f"{changes} updates in 10 s (periods {seen[0]} to {seen[-1]}; the run {state})"
            # nothing fetched from outside the machine: every script the page loads is the server's
            srcs = [s.get_attribute("src") for s in drv.find_elements(By.TAG_NAME, "script")]
            assert all(not s or s.startswith(f"http://127.0.0.1:{port}/") for s in srcs), srcs
            assert drv.title == "mrseat HIL live view"
            n_figs = drv.execute_script("return Array.from(Bokeh.documents[0].all_models)"
                                        ".filter(m => m.constructor.__name__ === 'Figure').length")
            assert n_figs == 6
            time.sleep(1.0)  # the plots drawn
            shot = tmp_path / "view.png"
            drv.save_screenshot(str(shot))
            assert shot.stat().st_size > 20_000 and shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        finally:
            drv.quit()
        out, err = run.communicate(timeout=90)
    finally:
        if run.poll() is None:
            run.kill()
    assert run.returncode == 0, err
    st = json.loads((tmp_path / "out" / "hil.json").read_text())
    assert st["periods"] == 45000 and "verdict" in st
    assert not re.search(r"Traceback", err)


def test_view_options_are_checked_before_anything_is_written(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    (out / "mine.txt").write_text("kept")
    base = [sys.executable, "-m", "mrseat", "hil", "run", "--bus", "virtual", "--duration", "0.2", "--no-progress",
            "--out", str(out)]
    for extra, says in ((["--view-hold", "5"], "--view"), (["--view", "--view-port", "80"], "--view-port"),
                        (["--view", "--view-port", "x"], "--view-port"), (["--cpu", "0"], "--realtime"),
                        (["--realtime", "--cpu", "4095"], "--cpu 4095"), (["--realtime", "--cpu", "-1"], "--cpu")):
        r = subprocess.run(base + extra, capture_output=True, text=True, timeout=60)
        assert r.returncode != 0 and len(r.stderr.strip().splitlines()) == 1 and says in r.stderr, (extra, r.stderr)
    assert sorted(p.name for p in out.iterdir()) == ["mine.txt"]


def test_a_view_that_cannot_serve_stops_the_run_with_one_line(tmp_path):
    need(modules=["bokeh"])
    with socket.socket() as busy:  # the port taken
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        out = tmp_path / "o"
        r = subprocess.run([sys.executable, "-m", "mrseat", "hil", "run", "--bus", "virtual", "--duration", "0.2",
                            "--view", "--view-port", str(port), "--no-progress", "--out", str(out)],
                           capture_output=True, text=True, timeout=120)
    assert r.returncode != 0 and "Traceback" not in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "live view did not start" in r.stderr, r.stderr
    assert str(port) in r.stderr and not out.exists()


def test_a_run_on_a_terminal_shows_its_status_once_a_second(tmp_path):
    """On a terminal (a pseudo-terminal here) the progress bar carries the run's status: periods, time, the
    missed share against the goal, the driver's E2E outcome, the ECU's state."""
    master, slave = os.openpty()
    # a new pseudo-terminal is 0 columns wide, where tqdm draws nothing: give it a terminal's size
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 200, 0, 0))
    try:
        p = subprocess.Popen([sys.executable, "-m", "mrseat", "hil", "run", "--bus", "virtual", "--realtime", "--fs",
                              "1000", "--duration", "3", "--no-plots", "--out", str(tmp_path / "o")],
                             stdout=subprocess.DEVNULL, stderr=slave, stdin=subprocess.DEVNULL)
        os.close(slave)
        seen = b""
        while True:
            try:
                chunk = os.read(master, 4096)
            except OSError:  # the terminal's other side has gone: the run has ended
                break
            if not chunk:
                break
            seen += chunk
        assert p.wait(timeout=60) == 0
    finally:
        os.close(master)
    text = seen.decode("utf-8", "replace")
    lines = [ln for ln in text.replace("\r", "\n").splitlines() if "E2E OK" in ln]
    assert lines, text[-2000:]
    assert re.search(r"t \d+\.\d s, missed \d+\.\d{3} % \(goal 0\.1 %\)", lines[-1]), lines[-1]
    assert "ECU 1/0x" in lines[-1], lines[-1]
    assert len(lines[-1].rstrip()) <= 200


def test_a_killed_run_takes_its_view_down(tmp_path):
    """kill -9 of a run cannot stop its view: the view sees its run gone and ends, so the port is free again."""
    need(modules=["bokeh"])
    port = _free_port()
    run = subprocess.Popen([sys.executable, "-m", "mrseat", "hil", "run", "--bus", "virtual", "--duration", "300",
                            "--view", "--view-port", str(port), "--no-progress", "--out", str(tmp_path / "o")],
                           stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        assert run.stdout.readline().startswith("live view:")
        kids = [int(c) for t in Path(f"/proc/{run.pid}/task").glob("*") for c in (t / "children").read_text().split()]
        views = [k for k in kids if b"mrseat.hil.view" in Path(f"/proc/{k}/cmdline").read_bytes()]
        assert len(views) == 1
    finally:
        run.kill()
        run.wait()
    def alive(pid):
        try:
            return b"zombie" not in Path(f"/proc/{pid}/status").read_bytes().lower()
        except FileNotFoundError:
            return False

    t_end = time.monotonic() + 10
    while time.monotonic() < t_end and alive(views[0]):
        time.sleep(0.1)
    assert not alive(views[0])
    with socket.socket() as s:
        s.bind(("127.0.0.1", port))  # free again
