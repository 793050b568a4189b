"""The video of a PyBullet execution: frames rendered headless with PyBullet's TinyRenderer, each
with the objects' goals marked on the table and the simulated time written in a corner, written as
an MP4 where an encoder is installed and the path asks for one, else as a looping GIF.

The goal markers are flat orange discs of the objects' radius lying on the table, visual shapes
only (no collision shape, no mass), so they change nothing of the physics; they are added to the
world at its first frame. Frames are rendered every ``1 / fps`` simulated seconds from t = 0, and
the last one when the execution ends, which sets the clock of each. A *storyboard* is one PNG of
a few of those frames, evenly spaced from the first to the last, in rows, each with its clock.
"""

from __future__ import annotations

import io
import logging
import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import Any, Optional

import numpy as np

from cdar.model import Instance

log = logging.getLogger(__name__)

#: The goal markers' colour (the figures' goal orange, cdar.viz.figures.GOAL_COLOR) and height (m).
GOAL_RGBA = (0.95, 0.56, 0.11, 1.0)
GOAL_Z = 0.0005
#: Worlds that have their goal markers: client id -> (marker body ids, the goals they mark).
_MARKED: dict[int, tuple[list[int], np.ndarray]] = {}


def _has_markers(p: Any, cid: int, goals: np.ndarray) -> bool:
    """Whether world ``cid`` already holds this instance's markers (a client id is reused by the
    next world after a disconnect, so the bodies themselves are checked)."""
    bodies, marked = _MARKED.get(cid, ([], None))
    if marked is None or marked.shape != goals.shape or not np.allclose(marked, goals):
        return False
    try:
        pos, _ = p.getBasePositionAndOrientation(bodies[0], physicsClientId=cid)
    except Exception:  # noqa: BLE001 - pybullet raises a bare error for an unknown body
        return False
    return bool(np.allclose(pos, [goals[0][0], goals[0][1], GOAL_Z]))


def mark_goals(p: Any, cid: int, instance: Instance) -> None:
    """Add a flat visual-only disc at every goal of ``instance`` to world ``cid``, once."""
    goals = np.asarray(instance.goal, dtype=float).reshape(-1, 2)
    if not len(goals) or _has_markers(p, cid, goals):
        return
    shape = p.createVisualShape(
        p.GEOM_CYLINDER, radius=instance.radius, length=0.001, rgbaColor=list(GOAL_RGBA), physicsClientId=cid
    )
    bodies = [p.createMultiBody(0, -1, shape, [float(x), float(y), GOAL_Z], physicsClientId=cid) for x, y in goals]
    _MARKED[cid] = (bodies, goals)


def render_frame(p: Any, cid: int, instance: Instance, size: tuple[int, int]) -> np.ndarray:
    """The scene of world ``cid`` of the pybullet module ``p`` as an RGB array of ``size`` (width, height),
    from a fixed camera, with TinyRenderer (no display needed), the goals marked (:func:`mark_goals`)."""
    mark_goals(p, cid, instance)
    w, h = size
    target = [instance.width / 2, instance.height / 2 + 0.05, 0.25]
    view = p.computeViewMatrixFromYawPitchRoll(target, 1.1 + 0.6 * instance.width, 0, -40, 0, 2)
    proj = p.computeProjectionMatrixFOV(55, w / h, 0.05, 10)
    img = p.getCameraImage(w, h, view, proj, renderer=p.ER_TINY_RENDERER, physicsClientId=cid)
    return np.reshape(np.asarray(img[2], dtype=np.uint8), (h, w, 4))[:, :, :3]


def _with_clock(frames: list, fps: float, picks: Optional[list[int]] = None) -> list:
    """PIL images of ``frames`` (those of ``picks`` only, if given), each with its simulated time
    ``t = k / fps`` in the top-left corner (the last frame, rendered when the execution ended, is
    labelled as the end)."""
    from PIL import Image, ImageDraw, ImageFont

    images = []
    for k in range(len(frames)) if picks is None else picks:
        im = Image.fromarray(frames[k])
        size = max(8, im.height // 18)
        font = ImageFont.load_default(size=size)
        text = f"t = {k / fps:.1f} s" if k < len(frames) - 1 else "end"
        ImageDraw.Draw(im).text((3, 2), text, fill=(0, 0, 0), font=font, stroke_width=1, stroke_fill=(255, 255, 255))
        images.append(im)
    return images


def _mp4_encoder() -> Optional[str]:
    """An ffmpeg executable: on the PATH, or the one of the imageio-ffmpeg package; None without."""
    found = shutil.which("ffmpeg")
    if found:
        return found
    try:
        import imageio_ffmpeg  # type: ignore[import-not-found]
    except ImportError:
        return None
    return str(imageio_ffmpeg.get_ffmpeg_exe())


def _write_mp4(path: Path, images: list, fps: float, ffmpeg: str) -> None:
    """H.264 (yuv420p, even frame size) through ffmpeg into a temporary file, renamed into place."""
    w, h = (images[0].width // 2) * 2, (images[0].height // 2) * 2
    with tempfile.NamedTemporaryFile(dir=path.parent, suffix=".mp4", delete=False) as tmp:
        tmp_path = Path(tmp.name)
    cmd = [ffmpeg, "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{w}x{h}"]
    cmd += ["-r", f"{fps:g}", "-i", "-", "-c:v", "libx264", "-pix_fmt", "yuv420p", str(tmp_path)]
    raw = b"".join(np.asarray(im)[:h, :w].tobytes() for im in images)
    try:
        subprocess.run(cmd, input=raw, check=True, capture_output=True)
        tmp_path.replace(path)
    finally:
        tmp_path.unlink(missing_ok=True)


def write_video(path: str, frames: list, fps: float) -> str:
    """Write ``frames`` (RGB arrays), each with its clock, as a video at ``path``, atomically: an MP4
    when ``path`` ends in ``.mp4`` and an encoder (ffmpeg) is installed, else a looping GIF (at
    ``path``, or beside it with the suffix ``.gif`` when an MP4 was asked for). Returns the path written.
    """
    from cdar.formats import atomic_write_bytes

    images = _with_clock(frames, fps)
    target = Path(path)
    if target.suffix.lower() == ".mp4":
        ffmpeg = _mp4_encoder()
        if ffmpeg:
            target.parent.mkdir(parents=True, exist_ok=True)
            _write_mp4(target, images, fps, ffmpeg)
            return str(target)
        target = target.with_suffix(".gif")
        log.warning("no MP4 encoder (ffmpeg, or the imageio-ffmpeg package): the video is %s", target)
    buf = io.BytesIO()
    images[0].save(buf, format="GIF", save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0)
    atomic_write_bytes(target, buf.getvalue())
    return str(target)


#: Frames per row of a storyboard.
STORYBOARD_COLUMNS = 4


def storyboard_picks(count: int, frames: int) -> list[int]:
    """Indices of ``count`` frames of ``frames``, evenly spaced, the first and the last included.

    >>> storyboard_picks(4, 10), storyboard_picks(8, 3)
    ([0, 3, 6, 9], [0, 1, 2])
    """
    if frames <= count:
        return list(range(frames))
    return sorted({round(k * (frames - 1) / (count - 1)) for k in range(count)})


def write_storyboard(path: str, frames: list, fps: float, count: int = 8) -> str:
    """Write ``count`` of ``frames`` (:func:`storyboard_picks`), each with its clock, as one PNG at
    ``path`` (atomically), :data:`STORYBOARD_COLUMNS` to a row; returns the path."""
    from PIL import Image

    from cdar.formats import atomic_write_bytes

    picked = _with_clock(frames, fps, storyboard_picks(max(1, int(count)), len(frames)))
    w, h = picked[0].size
    cols = min(STORYBOARD_COLUMNS, len(picked))
    rows = -(-len(picked) // cols)
    gap = max(2, w // 100)
    board = Image.new("RGB", (cols * w + (cols - 1) * gap, rows * h + (rows - 1) * gap), (255, 255, 255))
    for k, im in enumerate(picked):
        board.paste(im, ((k % cols) * (w + gap), (k // cols) * (h + gap)))
    buf = io.BytesIO()
    board.save(buf, format="PNG")
    atomic_write_bytes(Path(path), buf.getvalue())
    return str(path)
