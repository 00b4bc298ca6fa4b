"""Animations of one grasp: the closing sequence, the forces growing, the events labelled.

Each frame is one instant of a :class:`underact.figures.grasp.SummaryDrawing`,
the drawing of the still figure: :func:`underact.figures.grasp.draw_summary`
for the paper's hand (:class:`~underact.simulate.GraspResult`),
:class:`underact.figures.hand.HandDrawing` for any hand
(:class:`~underact.hands.HandGrasp`), with one arrow scale for the whole
grasp, so the last frame is the still drawing of the final state
(``underact grasp --plot``). GIF files are written
with Pillow (the fixed parts of the figure are drawn once, only each instant's
artists per frame), MP4 files with ffmpeg when it is installed.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib.pyplot as plt
import numpy as np
from matplotlib import animation
from matplotlib.artist import Artist
from matplotlib.figure import Figure
from matplotlib.transforms import Bbox
from numpy.typing import ArrayLike
from PIL import Image

from ..errors import InvalidParameterError
from ..parameters.dollar_howe_2011 import CITATION
from .grasp import SUMMARY_SIZE, SummaryDrawing

if TYPE_CHECKING:
    from ..hands import HandGrasp
    from ..simulate import GraspResult

    Grasp = GraspResult | HandGrasp

#: Animation file formats by suffix.
FORMATS = ("gif", "mp4")
#: Default number of frames and frame rate [1/s].
FRAMES = 30
FPS = 10
#: The smallest text of a frame [px]: smaller text is enlarged to it at the file's dpi.
MIN_TEXT_PX = 10.0


def summary_drawing(fig: Figure, result: Grasp, scale: float | None = None) -> SummaryDrawing:
    """The drawing of ``result`` on ``fig``: the paper hand's summary for a
    :class:`~underact.simulate.GraspResult`, :class:`~underact.figures.hand.HandDrawing` for a
    :class:`~underact.hands.HandGrasp`."""
    from ..hands import HandGrasp

    if isinstance(result, HandGrasp):
        from .hand import HandDrawing

        return HandDrawing(fig, result, scale)
    return SummaryDrawing(fig, result, scale)


def _unrolled(progress: np.ndarray) -> np.ndarray:
    """Progress made increasing: a travel then an actuation, each from 0 (scenario 1a),
    one after the other."""
    if np.any(np.diff(progress) < 0):
        return np.cumsum(np.r_[0.0, np.maximum(np.diff(progress), 0.0)])
    return progress


def even_trace(result: GraspResult, frames: int) -> GraspResult:
    """``result`` with states added to its trace at ``frames`` instants evenly spaced over the
    actuation (first and final states included), each quantity (angles, torques, forces)
    interpolated linearly between the two samples around the instant.

    The engine's accepted states are few (10-16 for a grasp): an animation of only those
    jumps between them and holds each for a different time. The trace's own samples stay
    (the force history drawn up to an instant is the still drawing's curve), so the frames
    are the added instants (:func:`frame_indices` finds them) and an event falls between
    two frames.
    """
    from dataclasses import replace

    from ..simulate import Trace

    t = result.trace
    progress = np.asarray(t.progress, dtype=float)
    if progress.size < 2:
        return result
    along = _unrolled(progress)
    targets = np.linspace(0.0, float(along[-1]), frames)
    added = targets[~np.isin(targets, along)]
    order = np.argsort(np.concatenate([along, added]), kind="stable")

    def at(values: np.ndarray) -> np.ndarray:
        values = np.asarray(values, dtype=float)
        flat = values.reshape(values.shape[0], -1)
        new = np.stack([np.interp(added, along, flat[:, k]) for k in range(flat.shape[1])], axis=1)
        merged = np.concatenate([flat, new])[order]
        return merged.reshape((merged.shape[0], *values.shape[1:]))

    resampled = Trace(progress=at(progress), torques=at(t.torques), angles=at(t.angles),
                      normal=at(t.normal), tangential=at(t.tangential), force=at(t.force))
    return replace(result, trace=resampled)


def frame_indices(result: Grasp | ArrayLike, frames: int) -> np.ndarray:
    """Trace samples drawn by ``frames`` frames: evenly spaced in progress, first and final state included.

    ``result`` is a grasp or the progress [k1] of its samples. The trace has
    the contact events among its samples, so each frame shows the nearest
    sample at or after its instant.
    """
    from ..hands import HandGrasp
    from ..simulate import GraspResult

    if isinstance(result, HandGrasp):
        from .hand import instants

        progress = instants(result)[:, result.columns.index("progress")]
    elif isinstance(result, GraspResult):
        progress = np.asarray(result.trace.progress)
    else:
        progress = np.asarray(result, dtype=float)
    progress = _unrolled(progress)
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


def _readable(fig: Figure, artists: list[Artist] | None = None) -> None:
    """Enlarge the text of ``artists`` (every text of ``fig`` if None) to at least
    :data:`MIN_TEXT_PX` pixels at the figure's dpi."""
    from matplotlib.text import Text

    smallest = MIN_TEXT_PX * 72.0 / fig.dpi  # [pt]
    found = fig.findobj(Text) if artists is None else [a for a in artists if isinstance(a, Text)]
    for text in found:
        # an arrow is an annotation without text, its head sized by the font: left alone
        if text.get_text() and float(text.get_fontsize()) < smallest:
            text.set_fontsize(smallest)


class Readable:
    """A drawing whose text is at least :data:`MIN_TEXT_PX` pixels high at its figure's dpi
    (:func:`_readable` of the fixed parts, then of each instant's artists)."""

    def __init__(self, drawing: SummaryDrawing) -> None:
        self.drawing, self.fig, self.legend = drawing, drawing.fig, drawing.legend
        self.progress = drawing.progress
        _readable(self.fig)

    def comment(self) -> str:
        return self.drawing.comment()

    def show(self, index: int) -> list[Artist]:
        """The drawing's :meth:`show`, its text enlarged where it is too small."""
        artists = self.drawing.show(index)
        _readable(self.fig, artists)
        return artists


#: Pixels around an artist's box that drawing it may touch (anti-aliased edges) [px].
_MARGIN = 3


def _pixel_box(extent: Bbox, size: tuple[int, int], margin: int) -> tuple[slice, slice]:
    """Rows and columns of an RGBA buffer (top row first) covering ``extent`` [display px]
    and ``margin`` pixels around it, clipped to the buffer's ``size`` (width, height)."""
    width, height = size
    rows = slice(max(int(np.floor(height - extent.y1)) - margin, 0),
                 min(int(np.ceil(height - extent.y0)) + margin, height))
    cols = slice(max(int(np.floor(extent.x0)) - margin, 0), min(int(np.ceil(extent.x1)) + margin, width))
    return rows, cols


def _gif_frames(drawing: SummaryDrawing | Readable, index: np.ndarray) -> list[Image.Image]:
    """Each instant's frame: the fixed parts are drawn once, then only each instant's artists
    (and the legend above them) on a copy of that background.

    An artist drawn again (the legend, the marks of the events reached: the same objects,
    unchanged) over the pixels it was drawn onto in an earlier frame (the same curves under
    it, or none) gives the pixels it gave then: those are reused instead of drawing it again.
    """
    fig = drawing.fig
    canvas = fig.canvas
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)  # type: ignore[attr-defined]
    size = canvas.get_width_height()
    drawn_before: set[Artist] = {drawing.legend}
    # artist -> its pixel box and, for each content of that box before it was drawn, after
    reused: dict[Artist, tuple[tuple[slice, slice], dict[bytes, np.ndarray]]] = {}
    frames = []
    for i in index:
        artists = drawing.show(int(i))
        canvas.restore_region(background)  # type: ignore[attr-defined]
        for artist in artists:
            if artist not in drawn_before:
                fig.draw_artist(artist)
                drawn_before.add(artist)
                continue
            if artist not in reused:
                reused[artist] = (_pixel_box(artist.get_window_extent(), size, _MARGIN), {})
            box, after = reused[artist]
            pixels = np.asarray(canvas.buffer_rgba())  # type: ignore[attr-defined]
            under = pixels[box].tobytes()
            drawn = after.get(under)
            if drawn is None:
                fig.draw_artist(artist)
                after[under] = np.array(pixels[box])
            else:
                pixels[box] = drawn
        # RGB: Pillow's palette for an opaque frame is much closer than for RGBA.
        # The canvas's buffer itself: convert() copies it before the next frame is drawn.
        rgba = Image.frombuffer("RGBA", size, canvas.buffer_rgba(), "raw", "RGBA", 0, 1)  # type: ignore[attr-defined]
        frames.append(rgba.convert("RGB"))
    return frames


#: Frames the GIF's palette is taken from, at most (evenly spaced, the last included).
PALETTE_FRAMES = 32


def _gif_palette(frames: list[Image.Image]) -> Image.Image:
    """One 256-colour palette for every frame of a GIF: Pillow's fast octree of the frames
    (at most :data:`PALETTE_FRAMES` of them) stacked into one image.

    One palette for the whole file costs a quarter of a palette per frame (each frame's
    median cut) and makes the file half as large. A pixel's channel is then on average
    about one level in 255 from its drawn colour (0.05 with a palette per frame), and
    none is more than 32 off.
    """
    sample = frames[::-(-len(frames) // PALETTE_FRAMES)]
    if sample[-1] is not frames[-1]:
        sample.append(frames[-1])
    width, height = frames[0].size
    strip = Image.new("RGB", (width, height * len(sample)))
    for i, frame in enumerate(sample):
        strip.paste(frame, (0, i * height))
    return strip.quantize(colors=256, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE)


def animate_grasp(result: Grasp, path: Path | str, *, frames: int = FRAMES, fps: int = FPS,
                  dpi: float | None = None) -> Path:
    """Write an animation of ``result``'s closing sequence to ``path`` (.gif, or .mp4 with ffmpeg).

    Parameters
    ----------
    result : the simulated grasp: the paper hand's
        (:func:`underact.simulate.simulate`) or any hand's (:func:`underact.hands.grasp`).
    path : output file; its suffix picks the format.
    frames : number of frames (>= 1), evenly spaced over the actuation: for the paper
        hand's grasp each a state interpolated between the trace's samples
        (:func:`even_trace`), so every frame differs and the pace is even; for any hand's,
        the nearest sample at or after each instant.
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
    from ..simulate import GraspResult

    path = check_animation_file(path, frames, fps)
    if isinstance(result, GraspResult):
        result = even_trace(result, int(frames))
    fig = plt.figure(figsize=SUMMARY_SIZE, dpi=dpi)
    drawing = Readable(summary_drawing(fig, result))
    comment = drawing.comment()
    index = frame_indices(drawing.progress, int(frames))
    if _format(path) == "gif":
        frames_rgb = _gif_frames(drawing, index)
        palette = _gif_palette(frames_rgb)
        images = [f.quantize(palette=palette, dither=Image.Dither.NONE) for f in frames_rgb]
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
