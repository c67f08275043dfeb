"""States of the carrier robot, for the tests written for it (the arm robot is State's default)."""

from __future__ import annotations

from typing import Any

from hpn.world.kitchen_2d.state import State as _State


def State(*args: Any, **kw: Any) -> _State:
    """``hpn.world.kitchen_2d.state.State`` with ``arm=None`` (the carrier) unless another is given."""
    kw.setdefault("arm", None)
    return _State(*args, **kw)
