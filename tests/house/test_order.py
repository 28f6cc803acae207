"""The suite's order under xdist: the longest tests start the workers' first shares (conftest.longest_first)."""
from types import SimpleNamespace

from conftest import LONGEST, longest_first


def _items(names):
    return [SimpleNamespace(nodeid=n) for n in names]


def test_the_longest_tests_start_each_workers_share_and_nothing_is_lost():
    names = [f"tests/a/test_{k}.py::t" for k in range(20)]
    names[17] = LONGEST[0] + "test_guest"  # the longest, near the end of the collection
    names[3] = LONGEST[1]
    names[12] = LONGEST[2]
    items = _items(names)
    out = longest_first(items, 2)
    assert sorted(i.nodeid for i in out) == sorted(names)  # a permutation
    # the scheduler's first shares: 10 and 10; the 1st and 3rd longest open the first, the 2nd the second
    assert [i.nodeid for i in out[:2]] == [names[17], names[12]]
    assert out[10].nodeid == names[3]
    rest = [i.nodeid for i in out if i.nodeid not in (names[17], names[12], names[3])]
    assert rest == [n for k, n in enumerate(names) if k not in (17, 12, 3)]  # the others keep their order


def test_more_long_tests_than_a_share_holds_keeps_every_test():
    names = [LONGEST[k] + "x" for k in range(5)] + ["tests/b/test_z.py::t"]
    out = longest_first(_items(names), 4)
    assert sorted(i.nodeid for i in out) == sorted(names)
