"""Animations of one grasp: the closing sequence, the forces growing, the events labelled.

Each frame is one instant of :class:`underact.figures.grasp.SummaryDrawing`,
the drawing of the still figure (:func:`underact.figures.grasp.draw_summary`),
with one arrow scale for the whole grasp, so the last frame is the still
drawing of the final state (``underact grasp --plot``). GIF files are written
with Pillow (the fixed parts of the figure are drawn once, only each instant's
artists per frame), MP4 files with ffmpeg when it is installed.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib.pyplot as plt
import numpy as np
from matplotlib import animation
from PIL import Image

from .. import __version__
from ..errors import InvalidParameterError
from ..parameters.dollar_howe_2011 import CITATION
from .grasp import SUMMARY_SIZE, SummaryDrawing

if TYPE_CHECKING:
    from ..simulate import GraspResult

#: Animation file formats by suffix.
FORMATS = ("gif", "mp4")
#: Default number of frames and frame rate [1/s].
FRAMES = 30
FPS = 10


def frame_indices(result: GraspResult, frames: int) -> np.ndarray:
    """Trace samples drawn by ``frames`` frames: evenly spaced in progress, first and final state included.

    The trace has the contact events among its samples, so each frame shows
    the nearest sample at or after its instant.
    """
    progress = result.trace.progress
    targets = np.linspace(0.0, float(progress[-1]), frames)
    index = np.minimum(np.searchsorted(progress, targets), progress.size - 1)
    index[-1] = progress.size - 1
    return index


def _format(path: Path) -> str:
    """The animation format of ``path`` ("gif" or "mp4"), or raise InvalidParameterError."""
    fmt = path.suffix.lstrip(".").lower()
    if fmt not in FORMATS:
        raise InvalidParameterError("animation file", str(path), "a .gif or .mp4 file name")
    if fmt == "mp4" and not animation.writers.is_available("ffmpeg"):
        raise InvalidParameterError("animation file", str(path),
                                    "a .gif file name (.mp4 needs ffmpeg, which is not installed)")
    return fmt


def check_animation_file(path: Path | str, frames: int = FRAMES, fps: int = FPS) -> Path:
    """Return ``path`` as a Path if an animation can be written there, else raise InvalidParameterError.

    Checks the suffix (.gif, or .mp4 with ffmpeg installed) and that
    ``frames`` and ``fps`` are integers >= 1.
    """
    path = Path(path)
    if int(frames) != frames or frames < 1:
        raise InvalidParameterError("frames", frames, "an integer >= 1")
    if int(fps) != fps or fps < 1:
        raise InvalidParameterError("fps", fps, "an integer >= 1")
    _format(path)
    return path


def _gif_frames(drawing: SummaryDrawing, index: np.ndarray) -> list[Image.Image]:
    """Each instant's frame: the fixed parts are drawn once, then only each instant's artists
    (and the legend above them) on a copy of that background."""
    canvas = drawing.fig.canvas
    canvas.draw()
    background = canvas.copy_from_bbox(drawing.fig.bbox)  # type: ignore[attr-defined]
    size = canvas.get_width_height()
    frames = []
    for i in index:
        artists = drawing.show(int(i))
        canvas.restore_region(background)  # type: ignore[attr-defined]
        for artist in artists:
            drawing.fig.draw_artist(artist)
        # RGB: Pillow's palette for an opaque frame is much closer than for RGBA.
        rgba = Image.frombuffer("RGBA", size, bytes(canvas.buffer_rgba()))  # type: ignore[attr-defined]
        frames.append(rgba.convert("RGB"))
    return frames


def animate_grasp(result: GraspResult, path: Path | str, *, frames: int = FRAMES, fps: int = FPS,
                  dpi: float | None = None) -> Path:
    """Write an animation of ``result``'s closing sequence to ``path`` (.gif, or .mp4 with ffmpeg).

    Parameters
    ----------
    result : the simulated grasp.
    path : output file; its suffix picks the format.
    frames : number of frames (>= 1), evenly spaced over the actuation.
    fps : frames per second (>= 1).
    dpi : resolution [dots per inch]; matplotlib's figure default (that of
        the still ``--plot``) if None.

    Returns
    -------
    Path
        The file written. A GIF merges consecutive identical frames (a grasp
        that ends before actuation has one). Its comment, and the MP4's
        title, name the underact version and the grasp's parameters.

    Raises
    ------
    InvalidParameterError
        For ``frames`` or ``fps`` below 1, or a file suffix that is not .gif
        or .mp4 (or .mp4 without ffmpeg).
    """
    path = check_animation_file(path, frames, fps)
    parameters = result.to_dict(trace=False)["parameters"]
    comment = f"underact {__version__} grasp animation, scenario {result.scenario}: {parameters}"
    index = frame_indices(result, int(frames))
    fig = plt.figure(figsize=SUMMARY_SIZE, dpi=dpi)
    drawing = SummaryDrawing(fig, result)
    if _format(path) == "gif":
        images = _gif_frames(drawing, index)
        images[0].save(path, save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0,
                       comment=comment)
    else:
        writer = animation.FFMpegWriter(fps=int(fps), metadata={"title": comment, "comment": CITATION},
                                        extra_args=["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"])
        with writer.saving(fig, str(path), fig.dpi):
            for i in index:
                drawing.show(int(i))
                writer.grab_frame()
    plt.close(fig)
    return path
