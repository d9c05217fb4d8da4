"""bulk_loading: the collector paused while a world is built, what a big load built frozen, nothing kept for ever."""

from __future__ import annotations

import gc
import weakref

from avoidd.files.reader import FREEZE_AFTER_OBJECTS, bulk_loading


class Thing:
    """A container the collector tracks, that a weak reference can watch."""


def test_a_big_load_is_frozen_and_still_freed() -> None:
    assert gc.isenabled()
    try:
        with bulk_loading():
            assert not gc.isenabled()
            with bulk_loading():  # nested: the outer one restores
                pass
            assert not gc.isenabled()
            built = [[Thing()] for _ in range(FREEZE_AFTER_OBJECTS + 1)]
        assert gc.isenabled()
        assert gc.get_freeze_count() > FREEZE_AFTER_OBJECTS
        watch = weakref.ref(built[0][0])
        del built
        assert watch() is None  # reference counting frees a frozen object when its last reference goes
    finally:
        gc.unfreeze()


def test_a_small_load_is_not_frozen() -> None:
    before = gc.get_freeze_count()
    with bulk_loading():
        small = [[Thing()] for _ in range(100)]
    assert gc.get_freeze_count() == before and gc.isenabled() and len(small) == 100
