"""The live view of a HIL run: a Bokeh server on 127.0.0.1 showing the run's feed (:mod:`.feed`) as it goes.

    python -m mrseat.hil.view FEED_NAME [--port 5006]       (``mrseat hil run --view`` starts it)

Why Bokeh: a server that pushes new points to the page over its websocket (ColumnDataSource.stream), serves
BokehJS from itself (nothing is fetched from outside the machine at run time), and runs in a process of its
own beside the run, reading the feed's shared memory every UPDATE_MS (90 ms: a little over ten times a second,
so that a page whose updates come a little late still gets ten); the run's loop never waits for it.

The page: seat and floor acceleration, suspension travel, commanded and applied current, the ECU's state and
fault flags with the driver's safe-current periods, the CURRENT frames the driver did not use (E2E) and its
last outcome, and in real time the command latency and the deadlines missed; a status line above (periods,
simulated time, missed share against the goal, the last E2E outcome, "run ended" at the end). The window
shows the last :data:`WINDOW_S` seconds of simulated time.
"""
from __future__ import annotations

import argparse
import os
import sys

import numpy as np
from bokeh.application import Application
from bokeh.application.handlers.function import FunctionHandler
from bokeh.layouts import column, gridplot
from bokeh.models import ColumnDataSource, Div
from bokeh.plotting import figure
from bokeh.server.server import Server
from mrseat.hil.feed import COL, FIELDS, Feed, status_parts
from tornado.ioloop import PeriodicCallback

#: simulated seconds the plots show
WINDOW_S = 10.0
#: how often the page is brought up to date [ms] (the goal: at least 10 Hz; callbacks come a little late)
UPDATE_MS = 90
#: how often the view checks that the run that started it is still there [ms]
ORPHAN_CHECK_MS = 500
#: the plots: (title, y label, [(field, legend, colour)])
PLOTS = (
    ("Acceleration", "m/s²", [("a_floor", "floor", "#7f7f7f"), ("a_seat", "seat (operator)", "#1f77b4")]),
    ("Suspension travel", "mm", [("x_rel_mm", "travel", "#2ca02c")]),
    ("Damper current", "A", [("i_applied", "applied (driver)", "#d62728"), ("i_cmd", "commanded (ECU)", "#ff7f0e")]),
    ("ECU and driver", "state / flag", [("ecu_state", "ECU state (0 init, 1 run, 2 fail-safe)", "#9467bd"),
                                        ("plant_safe", "driver on its safe current", "#8c564b"),
                                        ("ecu_fault", "ECU fault flags set", "#e377c2")]),
    ("E2E at the driver", "frames", [("e2e_bad", "CURRENT frames not used", "#17becf")]),
    ("Real time", "µs / count", [("latency_us", "command latency [µs]", "#bcbd22"),
                                 ("missed", "deadlines missed", "#d62728")]),
)


def _columns(rows: np.ndarray) -> dict:
    """The plots' columns from feed rows."""
    c = {name: rows[:, COL[name]] for name in FIELDS}
    c["x_rel_mm"] = c["x_rel"] * 1e3
    c["ecu_fault"] = (c["ecu_faults"] != 0).astype(float)
    return {k: v.tolist() for k, v in c.items()}


def status_line(feed: Feed, last: np.ndarray | None) -> str:
    """The line above the plots (HTML), from the last row read (:func:`mrseat.hil.feed.status_parts`)."""
    if last is None:
        return "<b>waiting for the run's first period</b>"
    return " · ".join(status_parts(feed, last, html=True))


def make_document(feed: Feed):
    """The Bokeh document of one browser session on ``feed``."""

    def build(doc):
        src = ColumnDataSource(_columns(np.zeros((0, len(FIELDS)))))
        status = Div(text=status_line(feed, None), name="status", sizing_mode="stretch_width",
                     styles={"font-size": "14px"})
        figs = []
        for title, ylabel, lines in PLOTS:
            f = figure(title=title, height=210, sizing_mode="stretch_width", x_axis_label="t [s]",
                       y_axis_label=ylabel, tools="pan,wheel_zoom,box_zoom,reset,save")
            for field, legend, colour in lines:  # the command dashed over the applied current: both seen
                f.line("t", field, source=src, legend_label=legend, color=colour, line_width=1.5,
                       line_dash="dashed" if field == "i_cmd" else "solid")
            f.legend.location, f.legend.label_text_font_size, f.legend.background_fill_alpha = \
                "top_left", "9pt", 0.6
            figs.append(f)
        for f in figs[1:]:
            f.x_range = figs[0].x_range
        rollover = max(1, int(WINDOW_S * feed.fs / max(feed.every, 1)))
        feed_here = Feed.attach(feed.name)  # each session reads the feed from its start
        state = {"last": None}

        def update():
            rows = feed_here.new_rows()
            if len(rows):
                src.stream(_columns(rows), rollover=rollover)
                state["last"] = rows[-1]
            status.text = status_line(feed_here, state["last"])

        grid = gridplot([[f] for f in figs], sizing_mode="stretch_width", toolbar_location="right")
        doc.add_root(column(status, grid, sizing_mode="stretch_width"))
        doc.title = "mrseat HIL live view"
        doc.add_periodic_callback(update, UPDATE_MS)
        doc.on_session_destroyed(lambda ctx: feed_here.close())

    return build


def serve(feed_name: str, port: int) -> None:
    """Serve the view of ``feed_name`` on 127.0.0.1:``port`` until the process is stopped, or until the run that
    started it has gone (killed: it could not stop its view), checked every :data:`ORPHAN_CHECK_MS`."""
    parent = os.getppid()
    feed = Feed.attach(feed_name)
    origins = [f"127.0.0.1:{port}", f"localhost:{port}"]
    server = Server({"/": Application(FunctionHandler(make_document(feed)))}, port=port, address="127.0.0.1",
                    allow_websocket_origin=origins)
    server.start()

    def orphaned():
        if os.getppid() != parent:
            server.io_loop.stop()

    PeriodicCallback(orphaned, ORPHAN_CHECK_MS).start()
    print(f"live view: http://127.0.0.1:{port}/", flush=True)
    server.io_loop.start()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m mrseat.hil.view", description=__doc__.splitlines()[0])
    ap.add_argument("feed", help="the run's feed (shared memory name)")
    ap.add_argument("--port", type=int, default=5006, help="port on 127.0.0.1 [5006]")
    a = ap.parse_args(argv)
    try:
        serve(a.feed, a.port)
    except FileNotFoundError:
        print(f"mrseat hil view: no feed {a.feed!r} (the run has ended?)", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"mrseat hil view: cannot serve on 127.0.0.1:{a.port}: {e.strerror or e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
