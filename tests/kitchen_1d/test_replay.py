"""Replay: frames rendered for a known trace are checked pixel by pixel, not only written."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from PIL import Image  # noqa: E402

from hpn import hpn
from hpn.geometry.line import Interval  # noqa: E402
from hpn.problems import kitchen_1d as problems  # noqa: E402
from hpn.replay.kitchen_1d import DPI, FIGSIZE, STATE_COLOURS, Scene, caption, draw_frame, render, save_movie  # noqa: E402
from hpn.world.kitchen_1d.physics import PhysicsWorld  # noqa: E402
from hpn.world.kitchen_1d.state import ObjectState, State  # noqa: E402
from hpn.world.trace import BodyPose, Frame  # noqa: E402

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
    with pytest.raises(ValueError, match="gif or .mp4"):
        save_movie("x.avi", [FRAME], LAYOUT)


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
