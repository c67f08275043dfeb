"""Replay: frames rendered for a known trace are checked pixel by pixel, not only written; movies of both
kitchens; one trace reader and writer, with its checks, for both kitchens."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import json
import math
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

import imageio_ffmpeg
import matplotlib.pyplot as plt
import numpy as np
import pytest
from PIL import Image

from hpn import hpn
from hpn.errors import InvalidConfig, InvalidInput, InvalidTrace, ReplayError
from hpn.geometry.line import Interval
from hpn.problems import kitchen_1d as problems
from hpn.problems import kitchen_2d as problems_2d
from hpn.replay import kitchen_1d as replay_1d
from hpn.replay import kitchen_2d as replay_2d
from hpn.replay import movie
from hpn.replay.kitchen_1d import DPI, FIGSIZE, STATE_COLOURS, Scene, caption, draw_frame, render, save_movie
from hpn.world import trace
from hpn.world.kitchen_1d.physics import PhysicsWorld
from hpn.world.kitchen_1d.state import ObjectState, State
from hpn.world.kitchen_2d import state as state_2d
from hpn.world.kitchen_2d.physics import PhysicsWorld as PhysicsWorld2D
from hpn.world.trace import BodyPose, Frame

LAYOUT = State(Interval(0.0, 6.0), (Interval(0.0, 2.0, "warehouse"), Interval(3.0, 4.0, "sink"),
                                    Interval(4.5, 5.5, "stove")),
               (ObjectState("a", 0.5, 0.5), ObjectState("b", 4.6, 0.6)))
FRAME = Frame(12.5, 3, "PickPlace(l_start=0.5, loc=3.2, obj=a)@1\nsubgoal: ObjLoc(a, 3.2)",
              (BodyPose("a", 3.45, 0.155, 0.0, 0.5, 0.25, True, False),
               BodyPose("b", 4.9, 0.125, 0.0, 0.6, 0.25, True, True)), (3.45, 0.155), "a")


def _hex(col: str) -> np.ndarray:
    return np.array([int(col[k:k + 2], 16) for k in (1, 3, 5)])


def _pixel_of(fig: plt.Figure, ax: plt.Axes, x: float, y: float) -> tuple[int, int]:
    px, py = ax.transData.transform((x, y))
    height = fig.get_size_inches()[1] * fig.dpi
    return int(round(height - py)), int(round(px))


def test_a_rendered_frame_draws_each_object_where_the_trace_puts_it() -> None:
    img = render(FRAME, LAYOUT)
    assert img.shape == (round(FIGSIZE[1] * DPI), round(FIGSIZE[0] * DPI), 3)
    scene = Scene(LAYOUT, [FRAME])
    scene.show(FRAME)
    for body, state in ((FRAME.bodies[0], "clean"), (FRAME.bodies[1], "cooked")):
        # a point inside the box but off its name label: the fill colour of its state
        r, c = _pixel_of(scene.fig, scene.ax, body.x - body.width * 0.35, body.y - body.height * 0.3)
        assert np.abs(img[r, c].astype(int) - _hex(STATE_COLOURS[state])).max() <= 3, (body.name, img[r, c])
    # where no object is (free counter above the floor) the picture is background
    r, c = _pixel_of(scene.fig, scene.ax, 2.5, 0.12)
    assert (img[r, c] > 240).all()
    scene.close()


def test_the_caption_names_the_step_its_level_and_subgoal() -> None:
    text = caption(FRAME)
    assert "t =   12.5 s" in text and "primitive 3" in text
    assert "PickPlace" in text and "@1" in text and "subgoal: ObjLoc(a, 3.2)" in text
    fig = draw_frame(FRAME, LAYOUT)
    assert any(t.get_text() == text for t in fig.texts)
    plt.close(fig)


def test_a_gif_of_a_real_episode_plays_it_whole(tmp_path) -> None:  # type: ignore[no-untyped-def]
    p = problems.make("wash", seed=0)
    w = PhysicsWorld(p.state)
    assert hpn(w, p.goal, p.domain()).solved
    path = save_movie(tmp_path / "wash.gif", w.frames, w.initial, max_frames=40)
    with Image.open(path) as im:
        assert im.n_frames == 40
        assert im.size == (round(FIGSIZE[0] * DPI), round(FIGSIZE[1] * DPI))
        im.seek(im.n_frames - 1)
        last = np.asarray(im.convert("RGB"))
    assert not (last == last[0, 0]).all()  # the last frame is a picture, not blank


def test_movie_names_are_checked() -> None:
    with pytest.raises(InvalidConfig, match="gif or .mp4"):
        save_movie("x.avi", [FRAME], LAYOUT)
    with pytest.raises(InvalidConfig, match="gif or .mp4"):
        replay_2d.save_movie("x.avi", [], problems_2d.make("swap").state)


# ----------------------------------------------------------------------------- movies of both kitchens
@pytest.fixture(scope="module")
def runs() -> dict[str, tuple[Any, list[Any], Any]]:
    """A real run in each kitchen: its replay module, its frames and the state it started in."""
    p1 = problems.make("wash", seed=0)
    w1 = PhysicsWorld(p1.state)
    assert hpn(w1, p1.goal, p1.domain()).solved
    p2 = problems_2d.make("swap")
    w2 = PhysicsWorld2D(p2.state)
    assert hpn(w2, p2.goal, p2.domain()).solved
    return {"kitchen_1d": (replay_1d, w1.frames, p1.state), "kitchen_2d": (replay_2d, w2.frames, p2.state)}


KITCHENS = ["kitchen_1d", "kitchen_2d"]


@pytest.mark.parametrize("kitchen", KITCHENS)
def test_a_gif_of_each_kitchen_has_the_frames_asked_for(kitchen: str, runs: dict, tmp_path: Path) -> None:
    module, frames, start = runs[kitchen]
    size = module.render(frames[0], start).shape
    path = module.save_movie(tmp_path / "run.gif", frames, start, max_frames=12)
    with Image.open(path) as im:
        assert im.n_frames == 12 and im.size == (size[1], size[0])
        # GIF counts time in hundredths of a second
        assert abs(im.info["duration"] - 1000 / (15 if kitchen == "kitchen_1d" else 10)) < 10


@pytest.mark.parametrize("kitchen", KITCHENS)
def test_an_mp4_of_each_kitchen_has_the_frames_asked_for(kitchen: str, runs: dict, tmp_path: Path) -> None:
    module, frames, start = runs[kitchen]
    path = module.save_movie(tmp_path / "run.mp4", frames, start, max_frames=9, fps=6)
    assert path.read_bytes()[4:8] == b"ftyp"
    count, seconds = imageio_ffmpeg.count_frames_and_secs(str(path))
    assert count == 9 and seconds == pytest.approx(1.5, abs=0.01)


@pytest.mark.parametrize("kitchen", KITCHENS)
def test_the_inline_player_of_each_kitchen_shows_the_frames_asked_for(kitchen: str, runs: dict) -> None:
    module, frames, start = runs[kitchen]
    html = module.html_animation(frames, start, max_frames=5)
    assert "<script" in html and html.count("data:image/png;base64") == 5


def test_the_same_role_has_the_same_name_and_arguments_in_each_kitchen() -> None:
    import inspect

    for name in ("draw_frame", "render", "save_png", "save_movie", "html_animation"):
        one, two = (list(inspect.signature(getattr(m, name)).parameters) for m in (replay_1d, replay_2d))
        assert one == two and "state" in one, (name, one, two)


def _pictures(n: int) -> list[np.ndarray]:
    """Distinct pictures: frame i has its number's bits as bright columns (no two frames alike)."""
    out = []
    for i in range(n):
        px = np.zeros((30, 48, 3), np.uint8)
        for bit in range(8):
            if i >> bit & 1:
                px[:, bit * 6:bit * 6 + 6] = 255
        out.append(px)
    return out


def test_movie_picks_frames_evenly_keeping_the_first_and_the_last(tmp_path: Path) -> None:
    assert movie.pick(3, 10) == [0, 1, 2] and movie.pick(100, 2) == [0, 99]
    picked = movie.pick(100, 7)
    assert len(picked) == 7 and picked[0] == 0 and picked[-1] == 99
    shown: list[int] = []
    path = movie.save_movie(tmp_path / "m.gif", list(range(100)), lambda i: shown.append(i) or _pictures(100)[i],
                            max_frames=7)
    assert sorted(set(shown)) == picked  # only the chosen frames are rendered
    with Image.open(path) as im:
        assert im.n_frames == 7


def test_movie_refuses_bad_arguments_before_drawing(tmp_path: Path) -> None:
    pictures = _pictures(3)
    with pytest.raises(InvalidConfig, match="fps"):
        movie.save_movie(tmp_path / "m.gif", pictures, fps=0)
    with pytest.raises(InvalidConfig, match="max_frames"):
        movie.save_movie(tmp_path / "m.gif", pictures, max_frames=1)
    with pytest.raises(InvalidInput, match="no frames"):
        movie.save_movie(tmp_path / "m.mp4", [])
    with pytest.raises(InvalidInput, match="frame 1: a picture of 48 × 29"):
        movie.save_movie(tmp_path / "m.gif", [pictures[0], pictures[1][1:]])
    with pytest.raises(InvalidInput, match="RGB picture"):
        movie.html_animation([np.zeros((4, 4), np.uint8)])
    assert not (tmp_path / "m.gif").exists()


def test_mp4_without_an_encoder_names_the_video_extra(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(movie, "ffmpeg_exe", lambda: None)
    with pytest.raises(ReplayError, match=r"pip install 'hpn-kitchen\[video\]'") as info:
        save_movie(tmp_path / "x.mp4", [FRAME], LAYOUT)
    assert isinstance(info.value, RuntimeError)  # what the CLI catches around save_movie


def test_an_encoder_failure_is_a_replay_error_quoting_it(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    fake = tmp_path / "ffmpeg"
    fake.write_text("#!/bin/sh\necho 'Unknown encoder libx264' >&2\nexit 1\n")
    fake.chmod(0o755)
    monkeypatch.setattr(movie, "ffmpeg_exe", lambda: str(fake))
    with pytest.raises(ReplayError, match=r"\(exit status 1\): Unknown encoder libx264"):
        movie.save_movie(tmp_path / "x.mp4", _pictures(40))


def test_mp4_falls_back_to_an_ffmpeg_on_the_path(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Without imageio-ffmpeg, the ffmpeg on the PATH encodes (here: imageio-ffmpeg's binary, put there)."""
    import sys

    (tmp_path / "bin").mkdir()
    (tmp_path / "bin" / "ffmpeg").symlink_to(imageio_ffmpeg.get_ffmpeg_exe())
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)
    monkeypatch.setenv("PATH", str(tmp_path / "bin"))
    assert movie.ffmpeg_exe() == str(tmp_path / "bin" / "ffmpeg")
    path = movie.save_movie(tmp_path / "m.mp4", _pictures(4), fps=4)
    assert path.read_bytes()[4:8] == b"ftyp"


# ----------------------------------------------------------------------------- one trace format for both kitchens
FRAME_2D = state_2d.Frame(0.5, 1, "Carry(a)@1", (state_2d.Body("a", 1.0, 1.0, 0.5, 0.4, 0.0, True, False),
                                                 state_2d.Body("b", 2.0, 1.0, 0.6, 0.6, 0.1, False, False)),
                          (1.0, 1.0), "a", ((1.0, 1.0), (1.5, 1.0)), ((0.75, 0.8), (1.75, 0.8), (1.75, 1.2)))
#: Per kitchen: its frame type, a valid trace of three frames, and the name of a body's width field.
TRACES: dict[str, tuple[type, list[Any], str]] = {
    "kitchen_1d": (Frame, [replace(FRAME, t=FRAME.t + i, step=FRAME.step + i) for i in range(3)], "width"),
    "kitchen_2d": (state_2d.Frame, [replace(FRAME_2D, t=FRAME_2D.t + i, step=i) for i in range(3)], "w"),
}


def _write(path: Path, doc: dict) -> Path:
    path.write_text(json.dumps(doc))
    return path


@pytest.mark.parametrize("kitchen", KITCHENS)
def test_each_kitchens_trace_round_trips_and_records_its_kind(kitchen: str, tmp_path: Path) -> None:
    frame_type, frames, _ = TRACES[kitchen]
    trace.save_frames(tmp_path / "t.json", frames, {"problem": "p"})
    assert json.loads((tmp_path / "t.json").read_text())["kind"] == kitchen
    assert trace.load_frames(tmp_path / "t.json", frame_type) == (frames, {"problem": "p"})
    other = Frame if frame_type is state_2d.Frame else state_2d.Frame
    with pytest.raises(InvalidTrace, match=f"{tmp_path / 't.json'}: kind: expected a {other.TRACE_KIND} trace"):
        trace.load_frames(tmp_path / "t.json", other)


@pytest.mark.parametrize("kitchen", KITCHENS)
def test_files_written_before_traces_had_a_kind_still_load(kitchen: str, tmp_path: Path) -> None:
    frame_type, frames, _ = TRACES[kitchen]
    doc = {"meta": {}, "frames": [asdict(f) for f in frames]}  # what save_frames wrote until now
    assert trace.load_frames(_write(tmp_path / "old.json", doc), frame_type)[0] == frames
    if kitchen == "kitchen_2d":  # the former 2-D loader let a frame leave out an empty route and sweep
        for f in doc["frames"]:
            del f["path"], f["sweep"]
        loaded, _ = trace.load_frames(_write(tmp_path / "old.json", doc), frame_type)
        assert loaded == [replace(f, path=(), sweep=()) for f in frames]


def _break(doc: dict, how: str, size: str) -> str:
    """Spoil ``doc`` in one way; return the field the error must name."""
    frames = doc["frames"]
    if how == "time backwards":
        frames[2]["t"] = frames[0]["t"] - 1.0
        return "frames[2].t: time goes backwards"
    if how == "step backwards":
        frames[2]["step"] = frames[1]["step"] - 1
        return "frames[2].step: step goes backwards"
    if how == "held not a body":
        frames[1]["held"] = "ghost"
        return "frames[1].held: expected null or the name of one of its bodies"
    if how == "body changes size":
        frames[2]["bodies"][1][size] *= 2
        return f"frames[2].bodies[1].{size}: body 'b' changes size"
    if how == "body disappears":
        frames[1]["bodies"] = frames[1]["bodies"][1:]
        frames[1]["held"] = None
        return "frames[1].bodies: the bodies differ from those of frames[0]"
    if how == "NaN":
        frames[1]["bodies"][0]["x"] = math.nan
        return "frames[1].bodies[0].x: expected a finite number, got nan"
    if how == "zero size":
        frames[0]["bodies"][0][size] = 0
        return f"frames[0].bodies[0].{size}: expected a positive number"
    if how == "missing field":
        del frames[1]["held"]
        return "frames[1]: missing key 'held'"
    assert how == "unexpected field"
    frames[1]["bodies"][0]["colour"] = "red"
    return "frames[1].bodies[0]: unexpected key 'colour'"


BREAKS = ["time backwards", "step backwards", "held not a body", "body changes size", "body disappears", "NaN",
          "zero size", "missing field", "unexpected field"]


@pytest.mark.parametrize("kitchen", KITCHENS)
@pytest.mark.parametrize("how", BREAKS)
def test_each_check_refuses_a_bad_trace_of_each_kitchen(kitchen: str, how: str, tmp_path: Path) -> None:
    frame_type, frames, size = TRACES[kitchen]
    doc = {"kind": kitchen, "meta": {}, "frames": [asdict(f) for f in frames]}
    where = _break(doc, how, size)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc))  # json writes NaN as NaN, which loads as a float: the check must see it
    with pytest.raises(InvalidTrace) as info:
        trace.load_frames(path, frame_type)
    assert str(info.value).startswith(f"{path}: {where}"), str(info.value)


@pytest.mark.parametrize("kitchen", KITCHENS)
def test_save_refuses_what_load_would_refuse_for_each_kitchen(kitchen: str, tmp_path: Path) -> None:
    _, frames, size = TRACES[kitchen]
    backwards = [frames[1], frames[0]]
    with pytest.raises(InvalidTrace, match="cannot save these frames: frames\\[1\\].t: time goes backwards"):
        trace.save_frames(tmp_path / "t.json", backwards)
    grown = [frames[0], replace(frames[1], bodies=(replace(frames[1].bodies[0], **{size: 9.0}),
                                                   *frames[1].bodies[1:]))]
    with pytest.raises(InvalidTrace, match="changes size"):
        trace.save_frames(tmp_path / "t.json", grown)
    mixed = [TRACES["kitchen_1d"][1][0], TRACES["kitchen_2d"][1][0]]
    with pytest.raises(InvalidTrace, match="frames\\[1\\] is a Frame, not a kitchen_1d frame"):
        trace.save_frames(tmp_path / "t.json", mixed)
    with pytest.raises(InvalidTrace, match="not a kitchen_2d frame"):
        trace.save_frames(tmp_path / "t.json", frames[:1] if kitchen == "kitchen_1d" else [FRAME],
                          frame_type=state_2d.Frame)
    assert not (tmp_path / "t.json").exists()


def test_a_type_that_is_not_a_frame_type_is_refused() -> None:
    with pytest.raises(InvalidInput, match="not a trace frame type: no TRACE_KIND"):
        trace.load_frames("t.json", BodyPose)


def test_the_library_leaves_the_matplotlib_backend_alone() -> None:
    """Importing and using the replay module and the tree drawing never switches the user's backend."""
    import subprocess
    import sys

    code = (
        "import matplotlib; matplotlib.use('svg'); from hpn import hpn; from hpn.problems import kitchen_1d as problems; "
        "from hpn.world.kitchen_1d.kinematic import KinematicWorld;"
        "import hpn.replay.kitchen_1d as r; p = problems.make('wash', seed=0);"
        "res = hpn(KinematicWorld(p.state), p.goal, p.domain()); res.tree.draw();"
        "print(matplotlib.get_backend())"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={k: v for k, v in __import__("os").environ.items() if k != "MPLBACKEND"})
    assert out.stdout.strip() == "svg"


def _trace_text(**change: Any) -> str:
    """The 1-D test trace as JSON text, with ``change`` applied to its first frame (``x`` to its first body)."""
    _, frames, _ = TRACES["kitchen_1d"]
    doc = {"kind": "kitchen_1d", "meta": {}, "frames": [asdict(f) for f in frames]}
    for key, value in change.items():
        (doc["frames"][0]["bodies"][0] if key == "x" else doc["frames"][0])[key] = value
    return json.dumps(doc)


@pytest.mark.parametrize(("text", "says"), [
    (_trace_text(x=10**400), "frames[0].bodies[0].x: expected a finite number, got an integer of about 401 digits"),
    (_trace_text(t=-(10**400)), "frames[0].t: expected a finite number"),
    (_trace_text().replace('"meta": {}', '"meta": {}, "meta": {"a": 1}'), "duplicate key 'meta'"),
    (_trace_text().replace('"label": ', '"label": "x", "label": ', 1), "duplicate key 'label'"),
    ("\ufeff" + _trace_text(), None),  # a UTF-8 byte-order mark is read past
])
def test_frames_files_with_huge_numbers_or_duplicate_keys_are_refused(tmp_path: Path, text: str,
                                                                    says: str | None) -> None:
    path = tmp_path / "t.json"
    path.write_text(text, encoding="utf-8")
    if says is None:
        assert trace.load_frames(path)[0] == TRACES["kitchen_1d"][1]
        return
    with pytest.raises(InvalidTrace) as info:
        trace.load_frames(path)
    assert str(info.value).startswith(f"{path}: ") and says in str(info.value), str(info.value)


@pytest.mark.skipif(not hasattr(__import__("os"), "mkfifo") or not Path("/dev/zero").exists(),
                    reason="POSIX FIFOs, /dev/zero")
def test_frames_are_read_from_regular_files_only(tmp_path: Path) -> None:
    import os

    fifo, zero = tmp_path / "fifo.json", tmp_path / "zero.json"
    os.mkfifo(fifo)
    zero.symlink_to("/dev/zero")
    for path, kind in ((fifo, "a FIFO"), (zero, "a device"), (tmp_path, "a folder")):
        with pytest.raises(InvalidTrace, match=f"not a regular file \\({kind}\\)"):
            trace.load_frames(path)


def test_a_frames_file_over_the_cap_is_refused(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    assert trace.MAX_FRAMES_BYTES == 256 * 2**20
    monkeypatch.setattr(trace, "MAX_FRAMES_BYTES", 2**10)
    path = tmp_path / "t.json"
    path.write_text(_trace_text() + " " * 2**10)
    with pytest.raises(InvalidTrace, match="larger than 1024 bytes, the most a frames file may hold"):
        trace.load_frames(path)
