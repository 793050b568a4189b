"""The PyBullet video: goal markers that change no physics, a clock on every frame, MP4 where an
encoder is installed and a GIF otherwise; the storyboard of keyframes."""

import numpy as np
import pytest

pytest.importorskip("pybullet")

from PIL import Image  # noqa: E402

from cdar.executors.pybullet_exec import PybulletExecutor  # noqa: E402
from cdar.executors.pybullet_sim import video  # noqa: E402
from cdar.model import Instance, strip_reach  # noqa: E402
from cdar.plan import Action, Plan  # noqa: E402

INST = Instance(0.6, 0.6, 0.04, strip_reach(0.6, 1.0), [[0.2, 0.2]], [[0.4, 0.4]])
PLAN = Plan("steps", (Action(0, (1,), (0.2, 0.2), (0.4, 0.4), 0, 1),))


def orange_pixels(frame):
    r, g, b = (frame[..., k].astype(int) for k in range(3))
    return int(((r > 180) & (g > 80) & (g < 170) & (b < 70)).sum())


def test_goal_markers_show_and_change_nothing_of_the_execution(tmp_path):
    plain = PybulletExecutor().execute(INST, PLAN)
    filmed = PybulletExecutor(video=str(tmp_path / "run.gif"), video_fps=4, video_width=320, video_height=240)
    res = filmed.execute(INST, PLAN)
    assert res.success and res.execution_time == plain.execution_time and res.pose_errors == plain.pose_errors
    with Image.open(tmp_path / "run.gif") as gif:
        first = np.asarray(gif.convert("RGB"))
    assert orange_pixels(first) > 20  # the goal disc lies on the table before the object gets there


def test_every_frame_carries_its_clock_and_the_last_says_end():
    frames = [np.full((48, 64, 3), 200, np.uint8) for _ in range(3)]
    images = video._with_clock(frames, fps=2)
    corners = [np.asarray(im)[:12, :40] for im in images]
    assert all((c != 200).any() for c in corners)  # text drawn in the corner
    assert not (corners[0] == corners[1]).all() and not (corners[1] == corners[2]).all()  # t = 0, 0.5, end


def test_an_mp4_without_an_encoder_is_a_gif_beside_it(tmp_path, monkeypatch):
    monkeypatch.setattr(video, "_mp4_encoder", lambda: None)
    frames = [np.zeros((48, 64, 3), np.uint8) for _ in range(2)]
    written = video.write_video(str(tmp_path / "run.mp4"), frames, fps=2)
    assert written == str(tmp_path / "run.gif") and [p.name for p in tmp_path.iterdir()] == ["run.gif"]
    with Image.open(written) as gif:
        assert gif.format == "GIF" and gif.n_frames == 2


def test_an_mp4_goes_through_the_encoder_into_place(tmp_path, monkeypatch):
    # a stand-in encoder: writes its input bytes to the output path given last
    fake = tmp_path / "ffmpeg"
    fake.write_text('#!/bin/sh\nfor a; do out="$a"; done\ncat > "$out"\n')
    fake.chmod(0o755)
    monkeypatch.setattr(video, "_mp4_encoder", lambda: str(fake))
    out = tmp_path / "v" / "run.mp4"
    frames = [np.zeros((48, 64, 3), np.uint8) for _ in range(3)]
    assert video.write_video(str(out), frames, fps=2) == str(out)
    assert out.stat().st_size == 3 * 48 * 64 * 3 and [p.name for p in out.parent.iterdir()] == ["run.mp4"]


def test_a_storyboard_is_one_png_of_evenly_spaced_keyframes_with_their_clocks(tmp_path):
    plain = PybulletExecutor().execute(INST, PLAN)
    board = tmp_path / "board" / "run.png"
    ex = PybulletExecutor(storyboard=str(board), storyboard_frames=6, video_fps=4, video_width=64, video_height=48)
    res = ex.execute(INST, PLAN)
    assert res.success and res.execution_time == plain.execution_time  # frames change nothing
    with Image.open(board) as im:
        assert im.format == "PNG"
        w, h = im.size
        pixels = np.asarray(im.convert("RGB"))
    cols, gap = video.STORYBOARD_COLUMNS, 2
    assert (w, h) == (cols * 64 + (cols - 1) * gap, 2 * 48 + gap)  # 6 frames: a row of 4, then 2
    tiles = [
        pixels[r * (48 + gap) : r * (48 + gap) + 48, c * (64 + gap) : c * (64 + gap) + 64] for r, c in ((0, 0), (1, 1))
    ]
    assert orange_pixels(tiles[0]) > 0  # the first keyframe shows the goal marker
    assert not (tiles[0][:10] == tiles[1][:10]).all()  # different clocks at the top
    assert (pixels[48 + gap :, 2 * (64 + gap) :] == 255).all()  # the second row's empty places stay white


def test_storyboard_frames_must_be_at_least_one():
    with pytest.raises(Exception, match="storyboard_frames"):
        PybulletExecutor(storyboard="x.png", storyboard_frames=0)
