"""dipc.animation and ``dipc animate``: frames from the run's samples, a valid GIF, MP4 through ffmpeg."""

from __future__ import annotations

import math
import os
import stat

import numpy as np
import pytest
from PIL import Image

import dipc
from dipc import animation
from dipc.cli import main
from dipc.tables import paper_x0


def run_cli(argv: list[str]) -> int:
    try:
        return int(main(argv) or 0)
    except SystemExit as exc:
        return int(exc.code if exc.code is not None else 0)


def one_line_error(capsys) -> str:
    err = capsys.readouterr().err
    assert "Traceback" not in err
    lines = [ln for ln in err.strip().splitlines() if "error" in ln]
    assert len(lines) == 1, err
    return lines[0]


@pytest.fixture(scope="module")
def runs():
    return [dipc.simulate(dipc.make_controller(n), paper_x0(), t_final=1.0) for n in ("dbsmc", "lqr")]


def test_frame_times_and_sample_indices():
    times = animation.frame_times(1.0, fps=20, speed=1.0)
    assert times.size == 21 and times[-1] == pytest.approx(1.0)
    assert animation.frame_times(1.0, fps=20, speed=2.0).size == 11
    assert animation.frame_times(1.0, fps=25, speed=0.5).size == 51
    t = np.arange(1001) * 1e-3
    idx = animation.sample_indices(t, times)
    assert idx.tolist() == [50 * j for j in range(21)]
    # past the end of a short run: its last sample
    assert animation.sample_indices(t[:300], times)[-1] == 299


def test_link_points_to_scale():
    p = dipc.DIPCParams(L1=0.3, L2=0.2)
    xs, ys = animation.link_points([0.5, 0, 0, 0, 0, 0], p)
    assert xs.tolist() == [0.5, 0.5, 0.5] and ys == pytest.approx([0.0, 0.3, 0.5])
    xs, ys = animation.link_points([0.0, 0, math.pi / 2, 0, -math.pi / 2, 0], p)
    assert xs == pytest.approx([0.0, 0.3, 0.1]) and ys == pytest.approx([0.0, 0.0, 0.0], abs=1e-15)


def test_gif_has_the_expected_frames(runs, tmp_path):
    out = tmp_path / "two.gif"
    n = animation.animate(runs, out, fps=20, speed=1.0, panel_width=200)
    assert n == 21
    with Image.open(out) as im:
        assert im.format == "GIF"
        assert im.n_frames == 21
        assert im.info["duration"] == 50
        assert im.info["loop"] == 0
        w, h = im.size
    one = animation.animate(runs[:1], tmp_path / "one.gif", fps=10, speed=2.0, panel_width=200)
    assert one == 6
    with Image.open(tmp_path / "one.gif") as im:
        assert im.n_frames == 6
        assert im.size[0] == pytest.approx(w / 2, abs=2) and im.size[1] == h


def test_frames_come_from_the_samples(runs):
    """Frame j is the drawing of the sample nearest to j * speed / fps: no new simulation."""
    tr = animation.track_of(runs[0])
    # a made-up track: the drawing shows whatever the samples say, not a re-simulation
    fake = animation.Track("fake", tr.t, tr.x[::-1].copy(), tr.u[::-1].copy(), tr.params)
    frames = list(animation.render_frames([fake], fps=10, speed=1.0, panel_width=160))
    assert len(frames) == 11
    scene = animation.scene_for([fake], 160)  # the same layout
    k = animation.sample_indices(fake.t, animation.frame_times(1.0, 10))[4]
    expect = scene.frame([fake.x[k]], [float(fake.u[k])], 0.4, ["fake"])
    assert np.array_equal(frames[4], expect)
    other = scene.frame([fake.x[k + 100]], [float(fake.u[k + 100])], 0.4, ["fake"])
    assert not np.array_equal(frames[4], other)


def test_failed_run_holds_its_last_sample(tmp_path):
    fell = dipc.simulate(None, paper_x0(), t_final=2.0)
    ok = dipc.simulate(dipc.make_controller("lqr"), paper_x0(), t_final=2.0)
    assert fell.status == "fell" and fell.t[-1] < 1.0
    n = animation.animate([ok, fell], tmp_path / "f.gif", fps=10)
    assert n == 21  # the longest run sets the length


def test_bad_settings():
    with pytest.raises(ValueError, match="gif or .mp4"):
        animation.check_animation_settings("a.png", 25, 1)
    with pytest.raises(ValueError, match="fps"):
        animation.check_animation_settings("a.gif", 60, 1)
    with pytest.raises(ValueError, match="speed"):
        animation.check_animation_settings("a.gif", 25, 0.0)
    with pytest.raises(ValueError, match="frames"):
        animation.check_animation_settings("a.gif", 50, 1e-3, t_end=10.0)


def test_cli_animate_side_by_side(tmp_path, capsys):
    out = tmp_path / "cmp.gif"
    argv = ["animate", "--controller", "dbsmc,lqr,smc", "--phi1", "0.2618", "--phi2", "0.1", "--t-final", "0.5"]
    assert run_cli([*argv, "--fps", "10", "--panel-width", "120", "--track-limit", "1", "--output", str(out)]) == 0
    assert "dbsmc ok, lqr ok, smc ok: 6 frames" in capsys.readouterr().out
    with Image.open(out) as im:
        assert im.n_frames == 6
        assert im.size[0] == pytest.approx(360, abs=2)


def test_cli_simulate_animate(tmp_path):
    out = tmp_path / "run.gif"
    argv = ["simulate", "--controller", "lqr", "--phi1", "0.1", "--t-final", "0.4", "--quiet"]
    assert run_cli([*argv, "--animate", str(out), "--fps", "20", "--speed", "2"]) == 0
    with Image.open(out) as im:
        assert im.n_frames == 5


@pytest.mark.parametrize(
    ("extra", "needle"),
    [
        (["--controller", "dbsmc,nope"], "--controller"),
        (["--controller", "lqr,lqr"], "--controller"),
        (["--controller", "lqr", "--fps", "100"], "--fps"),
        (["--controller", "lqr", "--speed", "-1"], "--speed"),
        (["--controller", "lqr", "--set", "Q=1"], "--set"),
    ],
)
def test_cli_animate_bad_input(tmp_path, capsys, extra, needle):
    out = tmp_path / "x.gif"
    assert run_cli(["animate", "--t-final", "0.2", *extra, "--output", str(out)]) == 2
    assert needle in one_line_error(capsys)
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_mp4_without_ffmpeg(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    out = tmp_path / "x.mp4"
    assert run_cli(["animate", "--controller", "lqr", "--t-final", "0.2", "--output", str(out)]) == 2
    assert "ffmpeg" in one_line_error(capsys)
    assert not out.exists()


def test_mp4_through_ffmpeg(tmp_path, monkeypatch, runs):
    """With a stand-in ffmpeg that records its arguments and counts the raw bytes it is sent."""
    bindir = tmp_path / "bin"
    bindir.mkdir()
    fake = bindir / "ffmpeg"
    fake.write_text('#!/bin/sh\necho "$@" > "$(dirname "$0")/args"\nwc -c\n')
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    monkeypatch.setenv("PATH", f"{bindir}{os.pathsep}{os.environ.get('PATH', '')}")
    out = tmp_path / "v.mp4"
    n = animation.animate(runs, out, fps=10, panel_width=160)
    assert n == 11
    args = (bindir / "args").read_text().split()
    size = args[args.index("-s") + 1]
    w, h = (int(v) for v in size.split("x"))
    assert w % 2 == 0 and h % 2 == 0
    assert int(out.read_text().strip()) == n * w * h * 3
    assert args[args.index("-r") + 1] == "10" and "libx264" in args


def test_t_end_limits_the_frames(runs, tmp_path):
    assert animation.animate(runs, tmp_path / "short.gif", fps=10, panel_width=120, t_end=0.5) == 6
    assert animation.animate(runs, tmp_path / "long.gif", fps=10, panel_width=120, t_end=5.0) == 11  # run ends at 1 s


def test_animate_takes_every_option_of_simulate():
    from dipc.cli import build_parser

    sub = next(a for a in build_parser()._actions if a.dest == "command").choices

    def options(name):
        return {s for a in sub[name]._actions for s in a.option_strings}

    own = {"--output", "--out", "--plot", "--animate", "--quiet", "-h", "--help"}
    missing = (options("simulate") - own) - options("animate")
    assert not missing, missing


def test_cli_animate_passes_realism_options(tmp_path):
    out = tmp_path / "d.gif"
    argv = ["animate", "--controller", "lqr", "--phi1", "0.1", "--t-final", "0.3", "--delay", "0.002", "--fps", "10"]
    assert run_cli([*argv, "--output", str(out), "--quiet"]) == 0
    with Image.open(out) as im:
        assert im.n_frames == 4
