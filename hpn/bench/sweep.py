"""Run a benchmark sweep's episodes through an executor, rows in a deterministic order.

A sweep is a list of :class:`Episode` (problem × size × seed × mode × world ...).
:func:`run` executes them one after another (``workers=1``), in local worker
processes (:class:`concurrent.futures.ProcessPoolExecutor`), or on a Dask
distributed cluster (``scheduler="tcp://host:8786"``, the optional extra
``pip install -e '.[cluster]'``; Dask because it is a pip-installable,
well-kept scheduler whose ``Client`` takes the address of an existing
cluster or starts a local one, with no service of ours). Results come back as
each episode ends; :func:`in_order` releases them in the sweep's order as soon
as every earlier one is in, so a file written from it is the same whatever
the executor. An episode that raises, or whose worker dies, is a row whose
note says so: a sweep never loses its other rows.

>>> eps = [Episode("cook", 4, 2, seed, "hierarchical") for seed in (0, 1)]
>>> rows = [r for _, r in in_order(run(eps), len(eps))]
>>> len(rows), all(r.solved for r in rows)
(2, True)
"""

from __future__ import annotations

import asyncio
import json
import math
from collections import Counter
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor, as_completed
from dataclasses import MISSING, dataclass, fields, replace
from pathlib import Path
from typing import Any, get_args, get_type_hints

from hpn import kitchens
from hpn.bench import episode
from hpn.bench.episode import Row, fastest
from hpn.errors import HPNError, InvalidConfig
from hpn.files import read_text_file, show_value, unique_keys

#: The fields that identify an episode in a results file (``--resume`` skips those already there).
KEY_FIELDS = ("problem", "objects", "cook", "seed", "mode", "world", "disturb", "open_loop", "retry_grasp", "domain",
              "heuristic", "robot")
#: The value of a key field in rows written before the field existed.
KEY_DEFAULTS = {"domain": "kitchen_1d", "heuristic": None, "robot": None}


@dataclass(frozen=True)
class Episode:
    """One run of a sweep: everything :func:`hpn.episode.run_one` needs (picklable, for workers)."""

    problem: str
    objects: int | None
    cook: int | None
    seed: int
    mode: str
    budget: float = 30.0
    flat_nodes: int = 20000
    world: str = "kinematic"
    disturb: bool = False
    open_loop: bool = False
    retry_grasp: bool = False
    repeat: int = 1
    problem_file: str | None = None
    domain: str = "kitchen_1d"
    heuristic: str | None = None
    robot: str | None = None

    def key(self) -> tuple:
        """What identifies this episode's row in a results file."""
        return tuple(getattr(self, f) for f in KEY_FIELDS)


def row_key(row: dict[str, Any]) -> tuple:
    """The :meth:`Episode.key` of a row read back from a results file."""
    return tuple(row.get(f, KEY_DEFAULTS.get(f)) for f in KEY_FIELDS)


def run_episode(ep: Episode) -> Row:
    """Run one episode; anything it raises becomes a row whose note starts with ``crashed:``."""
    try:
        custom = None
        if ep.problem_file is not None:
            from hpn.kitchens import load_problem

            custom = load_problem(ep.problem_file)
        if ep.mode == PEER:
            return _peer_row(ep, custom)
        args = (ep.problem, ep.objects, ep.cook, ep.seed, ep.mode, ep.budget, ep.flat_nodes, ep.world, ep.disturb,
                ep.open_loop, ep.retry_grasp, custom, ep.domain, ep.heuristic, ep.robot)
        row = episode.run_one(*args)  # looked up on the module each time (tests may wrap it)
        for _ in range(ep.repeat - 1):
            row = fastest(row, episode.run_one(*args))
        return row
    except Exception as e:  # noqa: BLE001 - a sweep records the failure and goes on
        return crashed(ep, f"{type(e).__name__}: {e}")


#: The mode of an episode solved by the classical peer (:mod:`hpn.bench.peer_kitchen_1d`) instead of HPN.
PEER = "fast-downward"


def _peer_row(ep: Episode, custom: Any) -> Row:
    """Solve the episode's problem with Fast Downward on the discretised kitchen (same budget as HPN)."""
    kitchen = kitchens.get(ep.domain)
    p = custom if custom is not None else kitchen.make_problem(ep.problem, objects=ep.objects, cook=ep.cook,
                                                               seed=ep.seed, robot=ep.robot)
    r = kitchen.module("peer").solve(p.state, p.goal, ep.budget)
    bound, np_bound = episode.bounds(kitchen, p)
    return Row(ep.problem, ep.objects, ep.cook, ep.seed, PEER, r.solved, 1 if r.solved else 0, r.steps, r.steps,
               0, r.seconds, world="kinematic", bound=bound, np_bound=np_bound,
               note="" if r.solved else f"not solved: {r.note}", heuristic=ep.heuristic, robot=ep.robot)


def crashed(ep: Episode, why: str) -> Row:
    """The row of an episode that did not finish."""
    return Row(ep.problem, ep.objects, ep.cook, ep.seed, ep.mode, False, 0, 0, 0, 0, 0.0, world=ep.world,
               disturb=ep.disturb, open_loop=ep.open_loop, retry_grasp=ep.retry_grasp, note=f"crashed: {why}",
               domain=ep.domain, heuristic=ep.heuristic, robot=ep.robot)


def run(episodes: Sequence[Episode], workers: int = 1, scheduler: Any = None) -> Iterator[tuple[int, Row]]:
    """Yield ``(index, row)`` for every episode, in the order they finish.

    ``workers=1`` runs them here, one after another; more runs them in that many
    local processes. ``scheduler`` (a Dask scheduler address, or a
    ``distributed.Client``) runs them on that cluster instead.
    """
    if not isinstance(workers, int) or isinstance(workers, bool) or workers < 1:
        raise InvalidConfig(f"workers must be an int >= 1, got {workers!r}")
    if scheduler is not None:
        yield from _on_dask(episodes, scheduler)
    elif workers == 1 or len(episodes) <= 1:
        for i, ep in enumerate(episodes):
            yield i, run_episode(ep)
    else:
        pool = ProcessPoolExecutor(max_workers=min(workers, len(episodes)))
        try:
            futures = {pool.submit(run_episode, ep): i for i, ep in enumerate(episodes)}
            for fut in as_completed(futures):
                i = futures[fut]
                try:
                    yield i, fut.result()
                except Exception as e:  # noqa: BLE001 - a worker that died (BrokenProcessPool) or failed to pickle
                    yield i, crashed(episodes[i], f"worker failed: {type(e).__name__}: {e}")
        finally:  # also on Ctrl-C: the queued episodes are dropped, not run for nothing
            pool.shutdown(wait=True, cancel_futures=True)


def rounds(episodes: Sequence[Episode], workers: int = 1, scheduler: Any = None,
           done: Callable[[int], None] | None = None) -> Iterator[tuple[int, Row]]:
    """Like :func:`run`, but each episode's ``repeat`` runs are spread over rounds.

    Round r runs every episode once; an episode's row (its fastest run, see
    :func:`hpn.bench.fastest`) is yielded when its last round is in. Repeats
    run back to back share whatever slowed the machine down at that moment;
    spread out, a slow spell costs one run of many jobs instead of every run
    of a few, so the fastest of N is a fair time for each job and sizes
    measured in one sweep stay comparable. ``done(r)`` is called as round
    ``r`` (from 1) completes, so a long sweep can say how far it is.
    """
    reps = [max(1, ep.repeat) for ep in episodes]
    singles = [replace(ep, repeat=1) for ep in episodes]
    order = [(r, i) for r in range(max(reps, default=0)) for i in range(len(episodes)) if r < reps[i]]
    best: dict[int, Row] = {}
    seen: dict[int, int] = {}
    left = Counter(r for r, _ in order)
    for j, row in run([singles[i] for _, i in order], workers, scheduler):
        r, i = order[j]
        best[i] = row if i not in best else fastest(best[i], row)
        seen[i] = seen.get(i, 0) + 1
        left[r] -= 1
        if left[r] == 0 and done is not None:
            done(r + 1)
        if seen[i] == reps[i]:
            yield i, best.pop(i)


def _on_dask(episodes: Sequence[Episode], scheduler: Any) -> Iterator[tuple[int, Row]]:
    try:
        from distributed import Client
        from distributed import as_completed as dask_completed
    except ImportError:
        raise InvalidConfig("--scheduler needs Dask: pip install -e '.[cluster]'") from None
    own = not isinstance(scheduler, Client)
    client = connect(scheduler) if own else scheduler
    try:
        futures = client.map(run_episode, list(episodes), pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        for fut in dask_completed(futures):
            i = index[fut.key]
            try:
                yield i, fut.result()
            except Exception as e:  # noqa: BLE001 - a worker lost with its task
                yield i, crashed(episodes[i], f"worker failed: {type(e).__name__}: {e}")
    finally:
        if own:
            client.close()


def connect(address: str, timeout: float = 10.0) -> Any:
    """Return a ``distributed.Client`` of the Dask scheduler at ``address``.

    Every failure is one :class:`~hpn.errors.InvalidConfig` line naming the
    address, within about ``timeout`` seconds: nothing listening there, a
    service that is not Dask (whose bytes Dask would read as a message of
    any length, e.g. 3 EiB), or one that accepts the connection and never
    answers (Dask's own handshake waits for it without a time limit, so it
    is tried first here, bounded).
    """
    try:
        from distributed import Client
        from distributed.comm.addressing import resolve_address
    except ImportError:
        raise InvalidConfig("--scheduler needs Dask: pip install -e '.[cluster]'") from None
    try:
        resolve_address(address)
    except ValueError as e:
        raise InvalidConfig(f"--scheduler {address}: not a scheduler address ({e}; e.g. tcp://10.0.0.5:8786)") from None
    except Exception as e:  # noqa: BLE001 - e.g. a host name that does not resolve (socket.gaierror)
        raise InvalidConfig(f"--scheduler {address}: cannot reach a Dask scheduler there "
                            f"({type(e).__name__}: {e})") from None
    try:
        # In a thread of its own: asyncio.run needs a thread with no running loop (a notebook's has one).
        with ThreadPoolExecutor(1) as pool:
            pool.submit(asyncio.run, _handshake(address, timeout)).result()
        return Client(address, timeout=timeout)
    except TimeoutError:  # also asyncio's: the same class since Python 3.11
        raise InvalidConfig(f"--scheduler {address}: no Dask scheduler answered within {timeout:g} s") from None
    except Exception as e:  # noqa: BLE001 - whatever the far end did, the flag is what is wrong
        first = str(e).splitlines()[0][:160] if str(e) else "no detail"
        why = "" if isinstance(e, OSError) else ": what answers does not speak Dask's protocol"
        raise InvalidConfig(f"--scheduler {address}: cannot reach a Dask scheduler there{why} "
                            f"({type(e).__name__}: {first})") from None


async def _handshake(address: str, timeout: float) -> None:
    """Open a Dask connection to ``address`` and close it; TimeoutError if that takes over ``timeout`` s."""
    from distributed.comm import connect as dask_connect

    comm = await asyncio.wait_for(dask_connect(address, timeout=timeout), timeout)
    comm.abort()


def in_order(results: Iterable[tuple[int, Row]], total: int) -> Iterator[tuple[int, Row]]:
    """Release ``(index, row)`` pairs in index order, each as soon as all earlier ones have come."""
    waiting: dict[int, Row] = {}
    nxt = 0
    for i, row in results:
        waiting[i] = row
        while nxt in waiting:
            yield nxt, waiting.pop(nxt)
            nxt += 1
    if nxt != total or waiting:
        raise HPNError(f"a sweep of {total} episodes returned {nxt + len(waiting)} rows")


def to_json(row: Row) -> str:
    """One results-file line."""
    return json.dumps({**row.__dict__, "run": row.run_kind})


#: The largest results file ``--resume`` reads (256 MiB: some 400 000 rows).
MAX_RESULTS_BYTES = 256 * 2**20


def _field_kinds() -> dict[str, tuple[type, ...]]:
    """The JSON types each field of a :class:`Row` may have in a results file (from its type hints)."""
    kinds: dict[str, tuple[type, ...]] = {}
    for name, hint in get_type_hints(Row).items():
        options = get_args(hint) or (hint,)  # ``int | None`` -> (int, NoneType)
        kinds[name] = tuple(options)
    return kinds


def _check_field(name: str, value: Any, kinds: tuple[type, ...]) -> Any:
    """``value`` as field ``name`` of a Row (a float field also takes an int); TypeError saying why not."""
    if value is None and type(None) in kinds:
        return None
    if isinstance(value, bool):  # a JSON true is not the integer 1, nor the float 1.0
        if bool in kinds:
            return value
    elif isinstance(value, int) and int in kinds:
        return value
    elif isinstance(value, (int, float)) and float in kinds:
        try:
            if math.isfinite(value):
                return float(value)
        except OverflowError:  # an integer too large for a float
            pass
        raise TypeError(f"field {name!r}: expected a finite number, got {_show(value)}")
    elif isinstance(value, str) and str in kinds:
        return value
    names = " or ".join({bool: "true or false", int: "an integer", float: "a number", str: "a string",
                         type(None): "null"}[k] for k in kinds)
    raise TypeError(f"field {name!r}: expected {names}, got {_show(value)}")


def _show(value: Any) -> str:
    """A row's value as the results file wrote it (JSON for text and containers), cut short."""
    if isinstance(value, (str, list, dict)):
        text = json.dumps(value)
        return text if len(text) <= 60 else text[:57] + "..."
    return show_value(value)


def read_rows(path: str | Path) -> list[Row]:
    """Read the rows of a results file (JSON lines, as :func:`to_json` writes them).

    Every field of a row must have its :class:`Row` type (``true`` is not an
    integer, ``null`` only where a field may be None, a float finite); keys
    that are not fields (``run``) are ignored. Anything else is an
    :class:`~hpn.errors.InvalidConfig` naming the file (and the line and
    field): a file that is not a regular file or is larger than
    :data:`MAX_RESULTS_BYTES`, text that is not UTF-8, a line that is not a
    JSON object, is nested too deeply or gives a key twice.
    """
    kinds = _field_kinds()
    required = {f.name for f in fields(Row) if f.default is MISSING}
    text = read_text_file(path, limit=MAX_RESULTS_BYTES, what="results file", error=InvalidConfig)
    rows = []
    for n, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        try:
            d = json.loads(line, object_pairs_hook=unique_keys)
            if not isinstance(d, dict):
                raise TypeError(f"a JSON {type(d).__name__}, not an object")
            missing = sorted(required - set(d))
            if missing:
                raise TypeError(f"field {missing[0]!r} is missing")
            rows.append(Row(**{k: _check_field(k, v, kinds[k]) for k, v in d.items() if k in kinds}))
        except RecursionError:
            raise InvalidConfig(f"{path}:{n}: not a benchmark row (nested too deeply)") from None
        except (ValueError, TypeError) as e:  # JSONDecodeError, a duplicate key, an int of 4300+ digits
            raise InvalidConfig(f"{path}:{n}: not a benchmark row ({e})") from None
    return rows
