"""Writing rendered frames: animated GIF (Pillow, always) and MP4 (where an encoder is installed)."""
from __future__ import annotations

import importlib.util
import os
from pathlib import Path
from typing import Sequence

import numpy as np

from rehabgp.io import atomic_path

__all__ = ["write_gif", "write_mp4", "mp4_available", "write_png"]


def _palette(frames: Sequence[np.ndarray], samples: int = 8):
    """One adaptive 255-colour palette for the whole animation (from a few frames)."""
    from PIL import Image

    idx = np.linspace(0, len(frames) - 1, min(samples, len(frames))).round().astype(int)
    mosaic = np.concatenate([frames[i] for i in idx], axis=0)
    return Image.fromarray(mosaic).quantize(colors=255, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)


def write_gif(frames: Sequence[np.ndarray], path: str | os.PathLike, fps: float, overwrite: bool = False) -> Path:
    """An animated, looping GIF of ``frames`` (``(H, W, 3)`` uint8) at ``fps`` (GIF delays are in 10 ms steps).

    Written atomically: an existing file is replaced only with ``overwrite``.
    """
    from PIL import Image

    if not frames:
        raise ValueError("no frames to write")
    pal = _palette(frames)
    images = [Image.fromarray(np.asarray(f, dtype=np.uint8)).quantize(palette=pal, dither=Image.Dither.NONE)
              for f in frames]
    delay = max(20, int(round(100.0 / float(fps))) * 10)
    with atomic_path(path, overwrite) as tmp:
        images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:], duration=delay, loop=0,
                       optimize=False, disposal=1)
    return Path(path)


def write_png(frame: np.ndarray, path: str | os.PathLike, overwrite: bool = False) -> Path:
    from PIL import Image

    with atomic_path(path, overwrite) as tmp:
        Image.fromarray(np.asarray(frame, dtype=np.uint8)).save(tmp, format="PNG")
    return Path(path)


def mp4_available() -> bool:
    """Whether imageio can encode MP4 here (its ffmpeg plugin, ``imageio-ffmpeg``, is installed)."""
    return importlib.util.find_spec("imageio_ffmpeg") is not None


def write_mp4(frames: Sequence[np.ndarray], path: str | os.PathLike, fps: float, overwrite: bool = False
              ) -> Path | None:
    """An H.264 MP4 of ``frames``, or ``None`` where no encoder is installed."""
    if not mp4_available():
        return None
    import imageio.v2 as imageio

    with atomic_path(path, overwrite) as tmp:
        target = tmp.with_suffix(".mp4")
        try:
            with imageio.get_writer(str(target), fps=float(fps), codec="libx264", macro_block_size=8,
                                    ffmpeg_log_level="error") as writer:
                for f in frames:
                    writer.append_data(np.asarray(f, dtype=np.uint8))
            os.replace(target, tmp)
        finally:
            if target.exists():
                target.unlink()
    return Path(path)
