"""One benchmark episode: build the problem and the world from the kitchen table, run HPN, make its row.

:func:`run_one` is what every sweep runs (:mod:`hpn.bench.sweep`, in this
process, in worker processes or on a cluster); :class:`Row` is its result,
plain data that a results file holds one JSON object per line of.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from typing import Any

from hpn import kitchens
from hpn.errors import HPNError, InvalidConfig
from hpn.executive import HPNConfig, HPNResult, hpn
from hpn.planner import PlannerConfig
from hpn.problems import Problem
from hpn.world.base import World


@dataclass(frozen=True)
class Row:
    """One benchmark run."""

    problem: str
    objects: int | None
    cook: int | None
    seed: int
    mode: str
    solved: bool
    plans: int
    longest_plan: int
    primitive_steps: int
    expansions: int
    plan_seconds: float
    world: str = "kinematic"
    disturb: bool = False
    open_loop: bool = False
    retry_grasp: bool = False
    replans: int = 0
    sim_seconds: float = 0.0
    real_time_factor: float = 0.0
    shoves: int = 0
    slips: int = 0
    bound: int = 0
    np_bound: int = 0
    note: str = ""
    domain: str = "kitchen_1d"
    heuristic: str | None = None
    #: The robot, when one was named (the 2-D kitchen's ``arm`` or ``carrier``; None: the kitchen's default).
    robot: str | None = None
    #: PLAN calls cut by their time budget (:attr:`hpn.executive.HPNResult.timed_out`): where there are
    #: any, the run's outcome depends on the machine's speed.
    timed_out: int = 0

    @property
    def run_kind(self) -> str:
        """The mode, the heuristic and the robot if named, and how execution was monitored
        (``hierarchical``, ``hierarchical h_add``, ``hierarchical carrier``, ``... open-loop +retry``)."""
        return (self.mode + (f" {self.heuristic}" if self.heuristic else "") + (f" {self.robot}" if self.robot else "")
                + (" open-loop" if self.open_loop else "") + (" +retry" if self.retry_grasp else ""))


#: How many more times ``--retry-grasp`` re-executes a transfer whose grasp slipped.
GRASP_RETRIES = 3


def bounds(kitchen: kitchens.Kitchen, p: Problem) -> tuple[int, int]:
    """The row's ``bound`` and ``np_bound`` (0 where the kitchen proves none): see its problems module."""
    no_passing = getattr(kitchen.module("problems"), "no_passing_bound", None)
    return kitchen.lower_bound(p) or 0, int(no_passing(p)) if no_passing is not None else 0


def run_one(name: str, objects: int | None, cook: int | None, seed: int, mode: str,
            budget: float, flat_nodes: int, world: str = "kinematic", disturb: bool = False,
            open_loop: bool = False, retry_grasp: bool = False, problem: Problem | None = None,
            domain: str = "kitchen_1d", heuristic: str | None = None, robot: str | None = None) -> Row:
    """Run HPN once (or replay an undisturbed run's primitives open loop) and return its row.

    ``problem``, if given (from a problem file), is run instead of the named one (``name`` is its name).
    ``heuristic`` names a built-in heuristic (:data:`hpn.heuristic.HEURISTICS`) for every PLAN call
    (None: the mode's default). ``robot`` names the kitchen's robot (None: its default).
    """
    if retry_grasp and not open_loop:
        raise InvalidConfig("--retry-grasp is a variant of --open-loop (HPN itself retries a slipped grasp)")
    kitchen = kitchens.get(domain)
    p = problem if problem is not None else kitchen.make_problem(name, objects=objects, cook=cook, seed=seed,
                                                                 robot=robot)
    if mode == "flat":
        cfg = HPNConfig(planner=PlannerConfig(max_expansions=flat_nodes, max_seconds=budget, heuristic=heuristic),
                        flat=True)
    else:
        cfg = HPNConfig(planner=PlannerConfig(max_seconds=budget, heuristic=heuristic))
    w = kitchen.make_world(p.state, world, disturb=disturb, seed=seed)
    t0 = time.perf_counter()
    bound, np_bound = bounds(kitchen, p)
    base = dict(world=world, disturb=disturb, open_loop=open_loop, retry_grasp=retry_grasp, domain=domain,
                bound=bound, np_bound=np_bound, heuristic=heuristic, robot=robot)
    try:
        if open_loop:
            r, ok, steps = _open_loop(p, w, cfg, GRASP_RETRIES if retry_grasp else 0)
        else:
            r = hpn(w, p.goal, p.domain(), cfg)
            ok = r.solved and p.goal.holds(w.observe())
            steps = r.primitive_steps
    except HPNError as e:
        return Row(name, objects, cook, seed, mode, False, 0, 0, 0, 0, time.perf_counter() - t0,
                   note=f"refused: {e}", **base)  # type: ignore[arg-type]
    sim = float(getattr(w, "sim_seconds", 0.0))
    wall = float(getattr(w, "wall_seconds", 0.0))
    trace = getattr(w, "trace", [])
    shoves = sum(len(e.disturbed) for e in trace)
    slips = sum(1 for e in trace if not e.outcome.ok and e.outcome.fault == "grasp slipped")
    note = "" if ok else ("not solved: " + (r.failure or "the goal does not hold at the end"))
    return Row(name, objects, cook, seed, mode, ok, r.plan_calls, r.longest_plan, steps, r.expansions,
               r.plan_seconds, replans=r.replans, sim_seconds=sim,
               real_time_factor=sim / wall if wall > 0 else 0.0, shoves=shoves, slips=slips, note=note,
               timed_out=r.timed_out, **base)  # type: ignore[arg-type]


def _open_loop(p: Any, world: World, cfg: HPNConfig, retries: int = 0) -> tuple[HPNResult, bool, int]:
    """Replay, unobserved, the primitives of an undisturbed kinematic HPN run in ``world``.

    HPN runs (and plans, as often as it likes) in the undisturbed kinematic
    twin; its executed commands are then sent to ``world`` in order, with no
    observation in between. With ``retries > 0`` a transfer that fails with
    fault ``"grasp slipped"`` is re-executed up to ``retries`` more times.
    Returns the twin's result, whether the goal holds in ``world`` at the end,
    and the number of commands sent.
    """
    twin = kitchens.of(p).make_world(p.state, "kinematic")
    r = hpn(twin, p.goal, p.domain(), cfg)
    sent = 0
    for entry in getattr(twin, "trace", []):  # both kinematic twins record one
        for _ in range(1 + retries):
            out = world.execute(entry.command)
            sent += 1
            if out.fault != "grasp slipped":
                break
    return r, r.solved and p.goal.holds(world.observe()), sent


def fastest(row: Row, again: Row) -> Row:
    """Of two runs of one job, ``row`` with the smaller planning time (``--repeat``).

    The runs must agree on everything but time (the planner is deterministic);
    if they do not, the row says so in its note.
    """
    same = (row.solved, row.plans, row.longest_plan, row.primitive_steps, row.expansions) == (
        again.solved, again.plans, again.longest_plan, again.primitive_steps, again.expansions)
    note = row.note if same else (row.note + "; " if row.note else "") + (
        f"NOT DETERMINISTIC: a repeat gave {again.primitive_steps} steps, {again.expansions} expansions")
    return replace(row, plan_seconds=min(row.plan_seconds, again.plan_seconds), note=note)
