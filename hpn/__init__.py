"""hpn: Hierarchical Planning in the Now (Kaelbling & Lozano-Pérez, ICRA 2011).

This package exports the core: fluents and goals, operators and generators'
contracts, regression, the A* planner over goals, the hierarchy, failure
memory, the HPN executive, the plan tree, the ``World`` protocol and the
shared placement geometry. The core imports no kitchen. Each kitchen is a
set of modules named after it (``hpn.world.kitchen_1d``,
``hpn.operators.kitchen_2d``, ``hpn.problems.kitchen_1d`` ...), and
:mod:`hpn.kitchens` is the one table that names them all.

``import hpn`` loads neither pymunk nor networkx nor matplotlib nor numpy.

>>> from hpn import hpn
>>> from hpn.problems import kitchen_1d
>>> from hpn.world.kitchen_1d.kinematic import KinematicWorld
>>> p = kitchen_1d.make("cook", objects=4, cook=1, seed=0)
>>> result = hpn(KinematicWorld(p.state), p.goal, p.domain())
>>> result.solved
True
"""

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
    ReplayError,
)
from hpn.executive import HPNConfig, HPNResult, hpn
from hpn.fluents.base import Fluent, Goal, fluent_class
from hpn.fluents.placement import ClearX, In, ObjLoc, Overlaps, Space
from hpn.geometry.line import Interval, swept_volume
from hpn.heuristic import CountFalse, GoalRegressionHeuristic, Heuristic, HeuristicInputs
from hpn.hierarchy import Levels, next_level
from hpn.memory import Failure, Memory
from hpn.numbers import snap
from hpn.operators.base import REJECT, Bindings, Choose, Operator, OperatorInstance, Pre, Reject
from hpn.plan_tree import PlanRecord, PlanTree
from hpn.planner import Evaluations, Plan, PlannerConfig, Step, plan
from hpn.regression import Rejected, regress
from hpn.world.base import World
from hpn.world.commands import Outcome
from hpn.world.generic import FunctionWorld
from hpn.world.trace import BodyPose, Frame, load_frames, save_frames

__all__ = [
    "Bindings",
    "BodyPose",
    "Choose",
    "ClearX",
    "CountFalse",
    "Domain",
    "Evaluations",
    "ExecutionFault",
    "Failure",
    "Fluent",
    "Frame",
    "FunctionWorld",
    "Goal",
    "GoalRegressionHeuristic",
    "HPNConfig",
    "HPNError",
    "HPNResult",
    "Heuristic",
    "HeuristicInputs",
    "In",
    "InconsistentGoal",
    "Interval",
    "InvalidConfig",
    "InvalidDomain",
    "InvalidInput",
    "InvalidProblem",
    "InvalidTrace",
    "Levels",
    "Memory",
    "ObjLoc",
    "Operator",
    "OperatorInstance",
    "Outcome",
    "Overlaps",
    "Plan",
    "PlanRecord",
    "PlanTree",
    "PlannerConfig",
    "PlanningFailure",
    "Pre",
    "REJECT",
    "Reject",
    "Rejected",
    "ReplayError",
    "Space",
    "Step",
    "World",
    "fluent_class",
    "hpn",
    "load_frames",
    "next_level",
    "plan",
    "regress",
    "save_frames",
    "snap",
    "swept_volume",
]
