"""Grasp animations: as many frames as asked, the last one the still drawing of the final state."""

from __future__ import annotations

import shutil
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from underact.design import GraspObject, HandDesign
from underact.figures.animation import animate_grasp, frame_indices
from underact.simulate import simulate

# the paper chain: its trace samples the closing densely (the engine keeps its own steps)
ARGS = ["--radius", "0.5", "--xc", "0.2", "--torque-ratio", "1.0", "--mechanics", "paper"]


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "underact", "grasp", *args], capture_output=True, text=True)


def rgb(image: Image.Image) -> np.ndarray:
    return np.asarray(image.convert("RGB"), dtype=float)


def difference(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """Mean absolute difference [0-255] and fraction of pixels off by more than 32 in a channel."""
    d = np.abs(a - b)
    return float(d.mean()), float(np.mean(d.max(axis=-1) > 32))


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("anim")
    out = run(*ARGS, "--plot", str(tmp / "still.png"), "--animate", str(tmp / "grasp.gif"), "--frames", "7")
    assert out.returncode == 0, out.stderr
    assert "animation written" in out.stdout
    return tmp


def test_gif_has_the_frames_asked_for(rendered):
    with Image.open(rendered / "grasp.gif") as gif:
        assert gif.n_frames == 7
        assert b"underact" in gif.info.get("comment", b"")


def test_last_frame_is_the_still_plot(rendered):
    """The GIF's palette rounds colours a little (one octree palette for every frame: each
    channel about one level in 255, none by more than 32): the last frame matches the PNG to
    within that, the first does not."""
    still = rgb(Image.open(rendered / "still.png"))
    with Image.open(rendered / "grasp.gif") as gif:
        gif.seek(0)
        first = rgb(gif)
        gif.seek(gif.n_frames - 1)
        last = rgb(gif)
    assert last.shape == still.shape
    mean, off = difference(last, still)
    assert mean < 2.0 and off < 0.001  # measured: 1.1 and 0 (a median-cut palette per frame: 0.04, 0.0001)
    mean0, off0 = difference(first, still)
    assert off0 > 0.01  # the open hand at the start is another picture (measured: 0.019)


def test_frames_sample_the_whole_closing():
    res = simulate(HandDesign(), GraspObject(0.5, 0.2), mechanics="paper")
    index = frame_indices(res, 10)
    assert index[0] == 0 and index[-1] == res.trace.progress.size - 1
    assert np.all(np.diff(index) > 0)
    # Evenly spaced in progress, to within one trace sample.
    step = float(res.trace.progress[-1]) / 9
    gaps = np.diff(res.trace.progress[index])
    assert np.allclose(gaps, step, atol=2 * np.max(np.diff(res.trace.progress)))


@pytest.mark.skipif(shutil.which("ffmpeg") is None, reason="ffmpeg not installed")
def test_mp4_with_ffmpeg(tmp_path):
    res = simulate(HandDesign(), GraspObject(0.5, 0.2), mechanics="paper")
    path = animate_grasp(res, tmp_path / "grasp.mp4", frames=5, dpi=40)
    assert path.stat().st_size > 1000
    if shutil.which("ffprobe"):
        count = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0",
                                "-show_entries", "stream=nb_read_frames", "-of", "csv=p=0", str(path)],
                               capture_output=True, text=True, check=True).stdout
        assert int(count) == 5


@pytest.mark.parametrize(("args", "name"), [
    (["--animate", "grasp.avi"], "animation file"),
    (["--animate", "grasp.gif", "--frames", "0"], "frames"),
])
def test_bad_animation_options_are_one_line(args, name):
    from typer.testing import CliRunner

    from underact.cli import app

    out = CliRunner().invoke(app, ["grasp", *ARGS, *args])
    assert out.exit_code == 2 and out.exception is None or isinstance(out.exception, SystemExit)
    lines = [ln for ln in out.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and name in lines[0]
    assert out.stdout == ""  # refused before anything is computed or printed


@pytest.mark.parametrize(("radius", "offset", "ratio"), [(0.5, 0.2, 1.0), (0.3, 0.0, 0.4), (0.8, 0.4, 2.5)])
def test_gif_frames_are_those_with_the_legend_drawn_each_frame(radius, offset, ratio):
    """The legend's pixels reused where the pixels under it repeat: the same frames as
    drawing every instant's artists, legend last, on the background."""
    import matplotlib.pyplot as plt

    from underact.figures.animation import _gif_frames, summary_drawing
    from underact.figures.grasp import SUMMARY_SIZE

    result = simulate(HandDesign(torque_ratio=ratio), GraspObject(radius, offset), mechanics="paper")
    frames = []
    for reuse in (True, False):
        fig = plt.figure(figsize=SUMMARY_SIZE, dpi=60)
        drawing = summary_drawing(fig, result)
        index = frame_indices(drawing.progress, 12)
        if reuse:
            frames.append([np.asarray(f) for f in _gif_frames(drawing, index)])
        else:
            fig.canvas.draw()
            background = fig.canvas.copy_from_bbox(fig.bbox)
            plain = []
            for i in index:
                artists = drawing.show(int(i))
                fig.canvas.restore_region(background)
                for artist in artists:
                    fig.draw_artist(artist)
                plain.append(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())
            frames.append(plain)
        plt.close(fig)
    assert len(frames[0]) == len(frames[1]) == 12
    assert all(np.array_equal(a, b) for a, b in zip(*frames, strict=True))


@pytest.mark.parametrize(("radius", "offset", "ratio"), [(0.5, 0.2, 1.0), (0.3, 0.0, 0.4), (0.5, 0.45, 1.5)])
def test_gif_frames_are_those_of_a_drawing_of_each_instant_alone(radius, offset, ratio):
    """Each frame (the event marks kept from one instant to the next, pixels reused where an
    artist drawn before is drawn onto the same pixels) is the frame of its instant drawn by a
    drawing of its own: every artist new, each drawn, on that drawing's background."""
    import matplotlib.pyplot as plt

    from underact.figures.animation import _gif_frames, summary_drawing
    from underact.figures.grasp import SUMMARY_SIZE

    result = simulate(HandDesign(torque_ratio=ratio), GraspObject(radius, offset), mechanics="paper")
    fig = plt.figure(figsize=SUMMARY_SIZE, dpi=60)
    drawing = summary_drawing(fig, result)
    index = frame_indices(drawing.progress, 8)
    frames = [np.asarray(f) for f in _gif_frames(drawing, index)]
    assert len(drawing.marks) == len({e.progress for e in result.events}) > 1  # one mark per event instant
    plt.close(fig)
    for i, frame in zip(index, frames, strict=True):
        alone = plt.figure(figsize=SUMMARY_SIZE, dpi=60)
        own = summary_drawing(alone, result)
        alone.canvas.draw()
        background = alone.canvas.copy_from_bbox(alone.bbox)
        artists = own.show(int(i))
        alone.canvas.restore_region(background)
        for artist in artists:
            alone.draw_artist(artist)
        assert np.array_equal(frame, np.asarray(alone.canvas.buffer_rgba())[..., :3])
        plt.close(alone)


def test_frames_asked_for_are_distinct_and_evenly_paced(tmp_path):
    """Under the engine a grasp has few trace samples; ``--frames 30`` still gives 30
    distinct frames, each shown for the same time, its states interpolated between samples
    evenly in progress (:func:`even_trace`), the first and final states as sampled."""
    from underact.figures.animation import even_trace

    res = simulate(HandDesign(torque_ratio=1.6), GraspObject(0.7, 0.11))
    assert res.trace.progress.size < 30
    even = even_trace(res, 30)
    index = frame_indices(even, 30)
    assert np.unique(index).size == 30
    assert np.allclose(np.diff(even.trace.progress[index]), even.trace.progress[-1] / 29)
    kept = np.isin(even.trace.progress, res.trace.progress)
    assert np.array_equal(even.trace.angles[kept], res.trace.angles)  # every sample stays
    assert np.array_equal(even.trace.angles[-1], res.trace.angles[-1])
    path = animate_grasp(res, tmp_path / "engine.gif", frames=30, dpi=60)
    with Image.open(path) as gif:
        assert gif.n_frames == 30
        durations = set()
        for i in range(gif.n_frames):
            gif.seek(i)
            durations.add(gif.info["duration"])
        assert durations == {100}


def test_text_is_at_least_ten_pixels_at_the_files_dpi():
    """At a small dpi the text of every frame is enlarged to 10 px (the still drawing at
    matplotlib's 100 dpi has none smaller)."""
    import matplotlib.pyplot as plt
    from matplotlib.text import Text

    from underact.figures.animation import MIN_TEXT_PX, Readable, summary_drawing
    from underact.figures.grasp import SUMMARY_SIZE

    res = simulate(HandDesign(), GraspObject(0.5, 0.2), mechanics="paper")
    fig = plt.figure(figsize=SUMMARY_SIZE, dpi=60)
    drawing = Readable(summary_drawing(fig, res))
    drawing.show(res.trace.progress.size - 1)
    sizes = [float(t.get_fontsize()) * fig.dpi / 72 for t in fig.findobj(Text) if t.get_text()]
    assert min(sizes) >= MIN_TEXT_PX - 1e-9
    plt.close(fig)
    still = plt.figure(figsize=SUMMARY_SIZE)
    summary_drawing(still, res).show(-1)
    sizes = [float(t.get_fontsize()) * still.dpi / 72 for t in still.findobj(Text) if t.get_text()]
    assert min(sizes) >= MIN_TEXT_PX - 1e-9
    plt.close(still)
