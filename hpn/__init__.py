"""hpn: Hierarchical Planning in the Now (Kaelbling & Lozano-Pérez, ICRA 2011) in a 1D kitchen.

``import hpn`` loads neither pymunk nor networkx nor matplotlib nor numpy:
the physics names (``PhysicsKitchen``, ``PhysicsConfig``, ``Disturbances``,
``Shove``), the kinematic world (``KinematicKitchen``, ``Faults``, ``Nudge``)
and ``problems`` are imported on first use (PEP 562), networkx when a plan
tree is turned into a graph, matplotlib when something is drawn.

>>> from hpn import problems, KinematicKitchen, hpn
>>> p = problems.make("cook", objects=4, cook=1, seed=0)
>>> result = hpn(KinematicKitchen(p.state), p.goal, p.domain())
>>> result.solved
True
"""

import importlib
from typing import TYPE_CHECKING, Any

from hpn.domain import Domain
from hpn.errors import (
    ExecutionFault,
    HPNError,
    InconsistentGoal,
    InvalidConfig,
    InvalidDomain,
    InvalidInput,
    InvalidProblem,
    InvalidTrace,
    PlanningFailure,
)
from hpn.executive import HPNConfig, HPNResult, hpn
from hpn.fluents.base import Fluent, Goal, fluent_class
from hpn.fluents.kitchen import ClearX, Clean, Cooked, In, ObjLoc, Overlaps
from hpn.geometry import Interval, snap, swept_volume
from hpn.hierarchy import Levels, next_level
from hpn.operators.base import REJECT, Bindings, Choose, Operator, OperatorInstance, Pre
from hpn.operators.kitchen import kitchen_domain
from hpn.memory import Failure, Memory
from hpn.plan_tree import PlanRecord, PlanTree
from hpn.planner import Evaluations, Plan, PlannerConfig, Step, plan
from hpn.regression import Rejected, regress
from hpn.state import Obj, ObjectState, State
from hpn.world.base import World
from hpn.world.generic import FunctionWorld
from hpn.world.commands import Outcome, RunCook, RunWash, Transfer
from hpn.world.trace import BodyPose, Frame, load_frames, save_frames

if TYPE_CHECKING:
    from hpn import problems
    from hpn.world.kinematic import Faults, KinematicKitchen, Nudge
    from hpn.world.physics import Disturbances, PhysicsConfig, PhysicsKitchen, Shove

#: Names loaded on first access, and the module that defines them (kept out of ``import hpn``:
#: pymunk for the physics world, numpy for the kinematic world and the problems).
_LAZY = {
    "Disturbances": "hpn.world.physics",
    "PhysicsConfig": "hpn.world.physics",
    "PhysicsKitchen": "hpn.world.physics",
    "Shove": "hpn.world.physics",
    "Faults": "hpn.world.kinematic",
    "KinematicKitchen": "hpn.world.kinematic",
    "Nudge": "hpn.world.kinematic",
    "problems": "hpn.problems",  # the module itself
}

__all__ = [
    "REJECT", "Bindings", "BodyPose", "Choose", "Disturbances", "Frame", "PhysicsConfig", "PhysicsKitchen",
    "Shove", "load_frames", "save_frames", "Clean", "ClearX", "Cooked", "Domain", "ExecutionFault", "Failure", "Faults",
    "Evaluations", "Fluent", "FunctionWorld", "Goal", "HPNConfig", "HPNError", "HPNResult", "In", "InconsistentGoal", "Interval",
    "InvalidConfig", "InvalidDomain", "InvalidInput", "InvalidProblem", "InvalidTrace", "KinematicKitchen", "Levels", "Memory", "Nudge", "Obj", "ObjLoc",
    "ObjectState", "Operator", "OperatorInstance", "Outcome", "Overlaps", "Plan", "PlanRecord",
    "PlanTree", "PlannerConfig", "PlanningFailure", "Pre", "Rejected", "RunCook", "RunWash", "State",
    "Step", "Transfer", "World", "fluent_class", "hpn", "kitchen_domain", "next_level", "plan", "problems", "regress",
    "snap", "swept_volume",
]


def __getattr__(name: str) -> Any:
    """Import a lazily loaded public name (physics, the kinematic world, problems) on first access."""
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'hpn' has no attribute {name!r}")
    mod = importlib.import_module(module)
    value = mod if module == f"hpn.{name}" else getattr(mod, name)
    globals()[name] = value  # later lookups do not come here
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
