"""Replay for any domain: a FunctionWorld records frames and takes a seeded disturbance hook; a Drawing
(the domain's draw(state, ax) and legend) makes its PNG, GIF, MP4 and inline player."""

from __future__ import annotations

import random
import sys
from pathlib import Path
from typing import Any

import imageio_ffmpeg
import numpy as np
import pytest
from matplotlib.lines import Line2D
from matplotlib.patches import Rectangle
from PIL import Image

from hpn import FunctionWorld, hpn
from hpn.errors import InvalidConfig, InvalidDomain, InvalidInput, InvalidProblem
from hpn.replay import movie
from hpn.replay.generic import Drawing, Scene, as_frames, caption, draw_frame, render
from hpn.world.generic import StateFrame, command_label

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
sys.path.insert(0, str(EXAMPLES))
sys.path.insert(0, str(EXAMPLES / "dish_rack"))
import dish_rack
import replay_custom as boxes

del sys.path[:2]


def _run(seed: int = 3, rate: float = 0.3) -> tuple[FunctionWorld, Any]:
    w = boxes.world(nudge_rate=rate, seed=seed)
    return w, hpn(w, boxes.goal(), boxes.domain())


def _hex(col: str) -> np.ndarray:
    return np.array([int(col[k:k + 2], 16) for k in (1, 3, 5)])


def _pixel(scene: Scene, x: float, y: float) -> tuple[int, int]:
    px, py = scene.ax.transData.transform((x, y))
    height = scene.fig.get_size_inches()[1] * scene.fig.dpi
    return int(round(height - py)), int(round(px))


# ----------------------------------------------------------------------------- frames from a FunctionWorld
def test_a_function_world_records_the_state_after_each_primitive_with_its_step_and_command() -> None:
    w, r = _run()
    assert r.solved and w.disturbances == [1]  # seed 3: c is nudged off its place as soon as it is set down
    assert len(w.frames) == r.primitive_steps + 1 == len(w.trace) + 1 == 5
    assert [f.step for f in w.frames] == list(range(5))
    assert w.frames[0] == StateFrame(0, "start", boxes.START)
    for f, (command, outcome) in zip(w.frames[1:], w.trace, strict=True):
        head, *rest = f.label.split("\n")
        assert head == command_label(command) and outcome.ok
        assert rest[0].startswith("Slide(box=") and rest[1].startswith("subgoal: At(")  # what the executive said
        assert f.disturbed == (f.step in w.disturbances)
    # the frame after step 1 shows c nudged off its place; step 2 slides it back
    assert w.frames[1].label.startswith("slide('c', 3.7)") and abs(w.frames[1].state["c"] - 3.7) > boxes.TOL
    assert w.frames[2].label.startswith("slide('c', 3.7)") and w.frames[2].state["c"] == 3.7
    assert w.frames[-1].state == w.observe() and boxes.goal().holds(w.frames[-1].state)
    w.frames[-1].state["a"] = 0.0  # a frame's state is a copy: changing it changes nothing in the world
    assert w.observe()["a"] == 2.4


def test_the_same_seed_gives_the_same_frames_and_another_seed_other_ones() -> None:
    (w1, _), (w2, _), (w3, _) = _run(3), _run(3), _run(9)
    assert w1.frames == w2.frames and w1.disturbances == w2.disturbances
    assert w3.disturbances != w1.disturbances and w3.frames != w1.frames


def test_the_hook_runs_after_every_primitive_refused_or_not_with_the_worlds_own_stream() -> None:
    calls: list[tuple[int, dict, float]] = []

    def hook(state: dict, step: int, rng: random.Random) -> dict | None:
        calls.append((step, dict(state), rng.random()))
        if step == 2:
            state["n"] += 10
            return state
        return None

    w = FunctionWorld({"n": 0}, {"inc": lambda s: s.update(n=s["n"] + 1), "no": lambda s: "stuck"},
                      record_frames=True, disturb=hook, seed=5)
    w.annotate("Inc@0")
    for command in (("inc",), ("no",), ("inc",)):
        w.execute(command)
    stream = random.Random(5)
    assert calls == [(1, {"n": 1}, stream.random()), (2, {"n": 1}, stream.random()),
                     (3, {"n": 12}, stream.random())]
    assert w.observe() == {"n": 12} and w.disturbances == [2]
    assert [(f.label, f.state["n"], f.disturbed) for f in w.frames] == [
        ("start", 0, False), ("inc()\nInc@0", 1, False), ("no()  refused: stuck", 11, True), ("inc()", 12, False)]
    quiet = FunctionWorld({"n": 0}, {"inc": lambda s: None})
    quiet.execute(("inc",))
    assert quiet.frames == [] and quiet.disturbances == []  # frames only when asked


def test_a_function_worlds_bad_hook_or_options_are_refused_naming_them() -> None:
    prims = {"inc": lambda s: None}
    for kw, field in (({"disturb": 3}, "disturb"), ({"seed": "1"}, "seed"), ({"seed": True}, "seed"),
                      ({"record_frames": 1}, "record_frames")):
        with pytest.raises(InvalidProblem, match=f"FunctionWorld {field} must"):
            FunctionWorld({"n": 0}, prims, **kw)
    w = FunctionWorld({"n": 0}, prims, disturb=lambda s, step, rng: 42)
    with pytest.raises(InvalidDomain, match="disturb returned 42 after step 1"):
        w.execute(("inc",))


# ----------------------------------------------------------------------------- pictures and movies of them
def test_png_gif_and_mp4_of_a_disturbed_run_have_one_picture_per_frame(tmp_path: Path) -> None:
    w, _ = _run()
    d = boxes.drawing()
    size = (round(d.figsize[0] * d.dpi), round(d.figsize[1] * d.dpi))
    png = movie.save_png(tmp_path / "last.png", w.frames[-1], d)
    with Image.open(png) as im:
        assert im.format == "PNG" and im.size == size
    gif = movie.save_movie(tmp_path / "run.gif", w.frames, d, fps=4)
    with Image.open(gif) as im:
        assert im.n_frames == len(w.frames) == 5 and im.size == size
        im.seek(1)
        nudged = np.asarray(im.convert("RGB"))
    assert not (nudged == nudged[0, 0]).all()
    mp4 = movie.save_movie(tmp_path / "run.mp4", w.frames, d, fps=5)
    count, seconds = imageio_ffmpeg.count_frames_and_secs(str(mp4))
    assert count == 5 and seconds == pytest.approx(1.0, abs=0.01)
    html = movie.html_animation(w.frames, d)
    assert "<script" in html and html.count("data:image/png;base64") == 5
    # the same seed, the same movie, byte for byte
    again, _ = _run()
    assert movie.save_movie(tmp_path / "again.gif", again.frames, d, fps=4).read_bytes() == gif.read_bytes()


def test_each_box_is_drawn_where_its_frame_puts_it_and_nothing_is_left_of_the_frame_before() -> None:
    w, _ = _run()
    scene = Scene(boxes.drawing(), w.frames)
    first = scene.picture(w.frames[0])
    moved = scene.picture(w.frames[1])  # c slid from 1.7 to (about) 3.7, then nudged
    for img, frame in ((first, w.frames[0]), (moved, w.frames[1])):
        for box, x in frame.state.items():
            width, height = boxes.SIZES[box]
            r, c = _pixel(scene, x - width * 0.3, height * 0.8)  # inside the box, off its name
            home = boxes.At(box, boxes.PLACES[box]).holds(frame.state)
            want = boxes.COLOURS["at its place" if home else "elsewhere"]
            assert np.abs(img[r, c].astype(int) - _hex(want)).max() <= 3, (frame.step, box, img[r, c])
    r, c = _pixel(scene, 1.7 - 0.4 * 0.3, 0.3 * 0.8)  # where c stood at the start
    assert np.abs(first[r, c].astype(int) - _hex(boxes.COLOURS["elsewhere"])).max() <= 3
    assert (moved[r, c] > 240).all()  # background now: the start's rectangle is gone
    # the axes hold the background and one frame: the places dashed, then the three boxes and their names
    assert len(scene.ax.patches) == len(boxes.PLACES) + len(boxes.START) and len(scene.ax.texts) == len(boxes.START)
    # a blitted picture is the fully drawn frame, pixel for pixel
    assert (render(w.frames[1], boxes.drawing()) == moved).all()
    scene.close()


def test_the_caption_and_the_legend_are_the_domains_own() -> None:
    w, _ = _run()
    fig = draw_frame(w.frames[1], boxes.drawing())
    texts = [t.get_text() for t in fig.texts]
    assert texts == [caption(w.frames[1], width=104)]  # 8 inches of 9-point monospace
    assert texts[0].startswith("step 1: slide('c', 3.7)   (then disturbed)\nSlide(box='c', x=3.7)@0  [plan 0")
    assert texts[0].endswith("\nsubgoal: At(box='c', x=3.7)")
    (legend,) = [a.get_legend() for a in fig.axes]
    assert [t.get_text() for t in legend.get_texts()] == ["at its place", "elsewhere", "its place"]
    words = " ".join(t.get_text() for a in fig.axes for t in a.texts)
    assert "dirty" not in words and "counter" not in words and "cabinets" not in words
    assert caption(StateFrame(4, "a\nb", None), width=10) == "step 4: a\nb"
    assert caption(StateFrame(4, "x" * 30, None), width=10) == "step 4:..."


def test_plain_states_are_frames_too_and_the_view_holds_every_one_of_them(tmp_path: Path) -> None:
    def draw(state: list[float], ax: Any) -> Any:
        return [Rectangle((x, 0.0), 1.0, 1.0, color="#1f77b4") for x in state]

    states = [[0.0], [3.0], [0.0, 9.0]]
    d = Drawing(draw, legend={"crate": "#1f77b4", "path": Line2D([], [], color="red")})
    scene = Scene(d, states)
    lo, hi = scene.ax.get_xlim()
    assert lo <= 0.0 and hi >= 10.0  # fitted to all the frames, not the first
    assert [(f.step, f.label) for f in as_frames(states)] == [(0, ""), (1, ""), (2, "")]
    gif = movie.save_movie(tmp_path / "plain.gif", states, d)
    with Image.open(gif) as im:
        assert im.n_frames == 3
    assert [t.get_text() for t in draw_frame(states[2], d).texts] == ["step 0"]


def test_long_runs_are_subsampled_before_drawing() -> None:
    drawn: list[float] = []

    def draw(state: float, ax: Any) -> None:
        drawn.append(state)
        ax.add_patch(Rectangle((state, 0.0), 1.0, 1.0))

    d = Drawing(draw, xlim=(0.0, 100.0), ylim=(0.0, 1.0))
    html = movie.html_animation([float(i) for i in range(100)], d, max_frames=4)
    assert html.count("data:image/png;base64") == 4 and set(drawn) == {0.0, 33.0, 66.0, 99.0}  # only those


def test_a_drawings_bad_fields_are_refused_naming_them() -> None:
    def ok(s: Any, ax: Any) -> None:
        return None

    for kw, field in (({"legend": {"x": "not-a-colour"}}, "legend\\['x'\\]"), ({"legend": ["x"]}, "legend"),
                      ({"xlim": (1.0, 0.0)}, "xlim"), ({"ylim": (0.0, float("nan"))}, "ylim"),
                      ({"figsize": (0.0, 3.0)}, "figsize"), ({"dpi": 0}, "dpi"), ({"aspect": "tall"}, "aspect"),
                      ({"background": 1}, "background"), ({"caption": "x"}, "caption")):
        with pytest.raises(InvalidConfig, match=f"Drawing {field}"):
            Drawing(ok, **kw)
    with pytest.raises(InvalidConfig, match="Drawing draw must be a function"):
        Drawing("boxes")  # type: ignore[arg-type]
    with pytest.raises(InvalidConfig, match="draw returned 7"):
        render({}, Drawing(lambda s, ax: [7]))
    with pytest.raises(InvalidConfig, match="use a .png"):
        movie.save_png("x.gif", {}, Drawing(ok))
    with pytest.raises(InvalidInput, match="record_frames=True"):
        movie.save_movie("x.gif", FunctionWorld({}, {"a": lambda s: None}).frames, Drawing(ok))
    with pytest.raises(InvalidConfig, match="render must be"):
        movie.save_movie("x.gif", [{}], 3)  # type: ignore[arg-type]

    def broken(state: Any, ax: Any) -> None:
        raise KeyError("lamp")

    with pytest.raises(KeyError) as err:
        movie.save_png(Path("never.png"), StateFrame(6, "", {}), Drawing(broken))
    assert "frame 6" in "".join(err.value.__notes__)


# ----------------------------------------------------------------------------- the examples use it
def test_the_dish_rack_replays_a_run_in_which_a_stored_dish_is_borrowed(tmp_path: Path) -> None:
    n = 4
    w = dish_rack.world(n, frames=True, borrow_rate=0.15, seed=2)
    r = hpn(w, dish_rack.goal(n), dish_rack.domain())
    assert r.solved and w.disturbances == [19]  # d1, just stored, is used and left on the counter
    assert r.primitive_steps == 5 * n + 5  # it is rinsed, dried and stored again
    borrowed = w.frames[19].state
    assert borrowed["d1"] == {"at": "counter", "rinsed": False, "wet": False}
    gif = movie.save_movie(tmp_path / "dishes.gif", w.frames, dish_rack.drawing(n))
    with Image.open(gif) as im:
        assert im.n_frames == len(w.frames) == r.primitive_steps + 1
        seen = {tuple(int(v) for v in rgb) for rgb in np.asarray(im.convert("RGB")).reshape(-1, 3)}
    # the legend's colours keep their palette entries, though their swatches are a few pixels
    assert all(tuple(_hex(c)) in seen for c in dish_rack.LOOKS.values()), sorted(seen)[:8]
    fig = draw_frame(w.frames[19], dish_rack.drawing(n))
    (legend,) = [a.get_legend() for a in fig.axes]
    assert [t.get_text() for t in legend.get_texts()] == list(dish_rack.LOOKS)
    assert dish_rack.main(["3", "--gif", str(tmp_path / "three.png")])
    assert (tmp_path / "three.png").stat().st_size > 0


def test_the_boxes_example_writes_its_movie(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    result = boxes.main(["--gif", str(tmp_path / "boxes.gif")])
    assert result.solved
    out = capsys.readouterr().out
    assert "nudged after steps [1]" in out and "(5 frames)" in out
    with Image.open(tmp_path / "boxes.gif") as im:
        assert im.n_frames == 5
    # c nudged off its place twice: the nudges undid the slide, so it is not excluded, and is redone
    again = boxes.main(["--seed", "7"])
    assert again.solved and again.primitive_steps == 5
    assert not any("excluded" in f.learned for f in again.failures)
