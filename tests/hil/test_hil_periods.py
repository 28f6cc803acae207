"""The guard every HIL loop runs in (mrseat.hil.periods.period_run): Ctrl-C once the periods have started keeps
the periods so far, marked interrupted; Ctrl-C before the first period or an error ends the run with nothing to
write; the buses and logs are closed however it ends."""
import pytest
from mrseat.errors import BusError
from mrseat.hil.periods import period_run


def _closers():
    closed = []
    return closed, (lambda: closed.append("bus"), lambda: closed.append("log"))


def test_a_whole_run_is_not_interrupted_and_closes_everything():
    closed, closers = _closers()
    with period_run(*closers) as run:
        done = [k for k in run.periods(5)]
    assert done == [0, 1, 2, 3, 4] and not run.interrupted and closed == ["bus", "log"]


def test_ctrl_c_at_a_period_boundary_keeps_the_periods_so_far():
    closed, closers = _closers()
    done = []
    with period_run(*closers) as run:
        for k in run.periods(10):
            done.append(k)
            if k == 2:
                run.ctrl_c.set()  # what the first SIGINT does
    assert done == [0, 1, 2] and run.interrupted and closed == ["bus", "log"]


def test_a_second_ctrl_c_mid_period_keeps_the_periods_so_far():
    closed, closers = _closers()
    with period_run(*closers) as run:
        for k in run.periods(10):
            if k == 3:
                raise KeyboardInterrupt
    assert run.interrupted and closed == ["bus", "log"]


def test_ctrl_c_while_setting_up_writes_nothing_and_closes_the_buses():
    closed, closers = _closers()
    with pytest.raises(KeyboardInterrupt):
        with period_run(*closers):
            raise KeyboardInterrupt  # e.g. while the nodes are built
    assert closed == ["bus", "log"]
    closed.clear()
    with pytest.raises(KeyboardInterrupt):
        with period_run(*closers) as run:
            run.ctrl_c.set()  # the first SIGINT before the first period
            assert list(run.periods(10)) == []
    assert closed == ["bus", "log"]


def test_an_error_goes_on_and_closes_the_buses():
    closed, closers = _closers()
    with pytest.raises(BusError):
        with period_run(*closers) as run:
            for k in run.periods(10):
                if k == 1:
                    raise BusError("the ECU stopped answering")
    assert closed == ["bus", "log"]
