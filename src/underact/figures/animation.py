"""Animations of one grasp: the closing sequence, the forces growing, the events labelled.

Each frame is :func:`underact.figures.grasp.draw_summary` at one instant of
the grasp's trace, with one arrow scale for the whole grasp, so the last
frame is the still drawing of the final state (``underact grasp --plot``).
GIF files are written with Pillow, MP4 files with ffmpeg when it is installed.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib.pyplot as plt
import numpy as np
from matplotlib import animation

from .. import __version__
from ..errors import InvalidParameterError
from ..parameters.dollar_howe_2011 import CITATION
from .grasp import SUMMARY_SIZE, draw_summary, force_scale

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


class _GifWriter(animation.PillowWriter):
    """Pillow's GIF writer, with the underact version and the paper in the file's comment."""

    comment = ""

    def finish(self) -> None:
        frames = self._frames  # type: ignore[attr-defined]  # set by PillowWriter.setup
        frames[0].save(self.outfile, save_all=True, append_images=frames[1:],
                             duration=int(1000 / self.fps), loop=0, comment=self.comment)


def _writer(path: Path, fps: int, comment: str) -> animation.AbstractMovieWriter:
    fmt = path.suffix.lstrip(".").lower()
    if fmt not in FORMATS:
        raise InvalidParameterError("animation file", str(path), "a .gif or .mp4 file name")
    if fmt == "mp4":
        if not animation.writers.is_available("ffmpeg"):
            raise InvalidParameterError("animation file", str(path),
                                        "a .gif file name (.mp4 needs ffmpeg, which is not installed)")
        return animation.FFMpegWriter(fps=fps, metadata={"title": comment, "comment": CITATION},
                                      extra_args=["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"])
    writer = _GifWriter(fps=fps)
    writer.comment = comment
    return writer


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
    _writer(path, int(fps), "")
    return path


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
        that ends before actuation has one).

    Raises
    ------
    InvalidParameterError
        For ``frames`` or ``fps`` below 1, or a file suffix that is not .gif
        or .mp4 (or .mp4 without ffmpeg).
    """
    path = check_animation_file(path, frames, fps)
    parameters = result.to_dict(trace=False)["parameters"]
    writer = _writer(path, int(fps), f"underact {__version__} grasp animation, scenario "
                     f"{result.scenario}: {parameters}")
    index = frame_indices(result, int(frames))
    scale = force_scale(result)
    fig = plt.figure(figsize=SUMMARY_SIZE, dpi=dpi)
    # One draw per frame: the writer grabs each frame as soon as it is drawn.
    with writer.saving(fig, str(path), dpi or fig.dpi):
        for i in index:
            fig.clear()
            draw_summary(fig, result, int(i), scale)
            writer.grab_frame()
    plt.close(fig)
    return path
