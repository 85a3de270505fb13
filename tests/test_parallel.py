"""Blocks worked on every core come back in their order, and an error comes at its block."""

import time

import pytest

from arms_animation.core.writers import parallel


def slow_square(item: int) -> int:
    time.sleep(0.002 * (item % 3))  # later items often finish first
    if item == 7:
        raise ValueError("block 7")
    return item * item


def test_results_come_in_the_items_order_and_an_error_at_its_item():
    got = []
    with pytest.raises(ValueError, match="block 7"):
        for value in parallel.in_order(slow_square, range(20)):
            got.append(value)
    assert got == [k * k for k in range(7)]


def test_one_core_works_in_the_callers_thread(monkeypatch):
    import threading

    monkeypatch.setattr(parallel, "cores", lambda: 1)
    names = list(parallel.in_order(lambda _: threading.current_thread().name, range(3)))
    assert names == [threading.current_thread().name] * 3


def test_at_most_one_item_more_than_the_cores_is_taken_ahead():
    taken = []

    def items():
        for k in range(30):
            taken.append(k)
            yield k

    for k, value in enumerate(parallel.in_order(lambda x: x, items())):
        assert value == k
        assert len(taken) <= k + 2 + parallel.cores()
