"""The video of a PyBullet execution: frames rendered headless with PyBullet's
TinyRenderer, written as a looping GIF."""

from __future__ import annotations

import io
from typing import Any

import numpy as np

from cdar.model import Instance


def render_frame(p: Any, cid: int, instance: Instance, size: tuple[int, int]) -> np.ndarray:
    """The scene of world ``cid`` of the pybullet module ``p`` as an RGB array of ``size`` (width, height),
    from a fixed camera, with TinyRenderer (no display needed)."""
    w, h = size
    target = [instance.width / 2, instance.height / 2 + 0.05, 0.25]
    view = p.computeViewMatrixFromYawPitchRoll(target, 1.1 + 0.6 * instance.width, 0, -40, 0, 2)
    proj = p.computeProjectionMatrixFOV(55, w / h, 0.05, 10)
    img = p.getCameraImage(w, h, view, proj, renderer=p.ER_TINY_RENDERER, physicsClientId=cid)
    return np.reshape(np.asarray(img[2], dtype=np.uint8), (h, w, 4))[:, :, :3]


def write_gif(path: str, frames: list, fps: float) -> None:
    """Write ``frames`` (RGB arrays) as a looping GIF, atomically."""
    from PIL import Image

    from cdar.formats import atomic_write_bytes

    images = [Image.fromarray(f) for f in frames]
    buf = io.BytesIO()
    images[0].save(buf, format="GIF", save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0)
    atomic_write_bytes(path, buf.getvalue())
