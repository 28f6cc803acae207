"""Every numeric value, whatever its source, is checked (issue 28: "0 accepted nonsense, extended to every
option and file field"): each numeric option of every command refuses a NaN, an infinity and text in one line
with exit status 2, and each numeric field of every shipped preset file (seat, person, tractor, Bouc-Wen and
Spencer dampers, laws) refuses NaN, text, an absurd magnitude and -- where no negative value means anything --
a negative one, with a :class:`mrseat.errors.MrseatError` (the CLI prints it as one line, exit 2).

The option walk covers every option of ``mrseat``'s parser, so a new option with an unchecked ``type=float``
fails here; the file walk covers every number in every shipped preset, so a new field is checked too."""
import argparse
import copy
import json
import math

import pytest

from mrseat import controllers, presets
from mrseat.cli import build_parser
from mrseat.errors import MrseatError
from mrseat.models import spencer
from mrseat.models.bouc_wen import BoucWenParams
from mrseat.models.person import PersonParams
from mrseat.models.seat import SeatParams
from mrseat.models.tractor import TractorParams
from mrseat.scenario import Scenario


def _options(parser, path=()):
    for action in parser._actions:  # argparse has no public walk of a parser's options
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _options(sub, path + (name,))
        elif action.option_strings and action.nargs != 0:
            yield path, action


OPTIONS = list(_options(build_parser()))
NUMERIC = [(p, a) for p, a in OPTIONS if getattr(a.type, "__name__", "") in ("number", "whole number")]


def test_no_option_takes_an_unchecked_number():
    plain = [" ".join(p) + " " + a.option_strings[-1] for p, a in OPTIONS if a.type in (float, int)]
    assert not plain, f"use mrseat.cli.options.real/count for {plain}"
    assert len(NUMERIC) > 100  # the walk found the commands' options


@pytest.mark.parametrize("bad", ["nan", "inf", "-inf", "1e999", "x1"])
def test_every_numeric_option_refuses_nonsense_in_one_line(bad, capsys):
    parser = build_parser()
    accepted = []
    for path, action in NUMERIC:
        opt = action.option_strings[-1]
        with pytest.raises(SystemExit) as exc:
            parser.parse_args([*path, f"{opt}={bad}"])
        err = capsys.readouterr().err.strip().splitlines()
        if exc.value.code != 2 or len(err) != 1 or opt not in err[0]:
            accepted.append((" ".join(path), opt, exc.value.code, err))
    assert not accepted, "\n".join(map(str, accepted))


# --- preset files --------------------------------------------------------------------------------------------

def _law(path):
    """A law preset as ``mrseat simulate --param NAME.preset=FILE`` takes it: its law built on it."""
    law = controllers.law_preset(str(path))["law"]
    sc = Scenario.from_preset("tractor", duration=1.0).validate()
    return controllers.make(law, sensing=sc.sensing, current_max=sc.damper_params().current_max, preset=str(path))


LOADERS = {"seat": SeatParams.preset, "person": PersonParams.preset, "tractor": TractorParams.preset,
           "damper": BoucWenParams.preset, "spencer": spencer.load, "law": _law}
#: fields where a negative number is a valid part: an offset, a curvature of a gain that stays positive, the
#: Bouc-Wen accumulator stiffness that identification leaves free
NEGATIVE_OK = {("damper", "parameters/x0/value"), ("damper", "parameters/alpha_poly/value/2"),
               ("damper", "parameters/k0/value"),  # a fit's stiffness, left free (mrseat.identify)
               ("spencer", "parameters/x0/value")}
#: fields a model never reads (what a file says of itself)
NOT_READ = {"format", "iso5007_class", "tuned"}


def _numbers(doc, path=()):
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield from _numbers(v, path + (k,))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            yield from _numbers(v, path + (i,))
    elif isinstance(doc, (int, float)) and not isinstance(doc, bool) and path[0] not in NOT_READ:
        yield path


def _put(doc, path, value):
    doc = copy.deepcopy(doc)
    node = doc
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    return doc


FIELDS = [(kind, name, path) for kind in LOADERS for name in presets.available(kind)
          for path in _numbers(json.loads(presets.source(kind, name)[1]))]


def test_the_walk_sees_every_kind_of_file():
    assert {k for k, _, _ in FIELDS} == set(LOADERS) and len(FIELDS) > 150


@pytest.mark.parametrize("kind", sorted(LOADERS))
def test_every_preset_field_refuses_nonsense(kind, tmp_path):
    accepted = []
    for k, name, path in FIELDS:
        if k != kind:
            continue
        doc = json.loads(presets.source(kind, name)[1])
        where = "/".join(map(str, path))
        negative_ok = (kind, where) in NEGATIVE_OK or _get(doc, path) < 0  # shipped negative: may be negative
        bad = [math.nan, math.inf, "x", 1e30] + ([] if negative_ok else [-1.0])
        for value in bad:
            f = tmp_path / f"{kind}_{name}.json"
            f.write_text(json.dumps(_put(doc, path, value), allow_nan=True))
            try:
                LOADERS[kind](f)
            except MrseatError as exc:
                assert "\n" not in str(exc)
                continue
            accepted.append((name, where, value))
    assert not accepted, "\n".join(map(str, accepted))


def _get(doc, path):
    for k in path:
        doc = doc[k]
    return doc


def test_the_loaders_still_take_every_shipped_preset(tmp_path):
    for kind, loader in LOADERS.items():
        for name in presets.available(kind):
            f = tmp_path / f"{kind}_{name}.json"
            f.write_bytes(presets.source(kind, name)[1])
            loader(f)


def test_the_parser_and_an_option_error_load_no_numerical_code():
    """``mrseat --help`` and a refused option read only the command line's own modules (they took 1.5 s, most of
    it scipy, pandas and asammdf, when the option help imported the scenario module for its preset names)."""
    import subprocess
    import sys

    code = ("import sys\nfrom mrseat.cli import main\ntry:\n    main(['simulate', '--fs', 'nan'])\n"
            "except SystemExit as exc:\n    rc = exc.code\n"
            "heavy = sorted(m for m in ('numpy', 'scipy', 'numba', 'cffi', 'can', 'cantools', 'pandas', 'matplotlib')"
            " if m in sys.modules)\nprint(rc, heavy)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.stdout.strip() == "2 []", (r.stdout, r.stderr)
