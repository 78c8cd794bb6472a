"""The CLI's output folders and interrupts (README, "Reliability"): a bad -o, an -o holding an
earlier result or another sweep, and an unreadable scene are refused before any work in one
line with exit code 2, leaving every file as it was; --overwrite replaces an earlier result
without leaving its stale files, and a late failure never replaces a good result; SIGTERM
acts as Ctrl-C, and one interrupt of a sweep starts no queued point.

Every scene here is a small ring (N = 50) or boxes run; the signal tests send their signal
once the run or sweep is seen going (its progress bar, or a point written).
"""
from __future__ import annotations

import errno
import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from granukin import scenes
from granukin.scenes import cli, output
from granukin.scenes import scene as S
from granukin.scenes import sweep as SW

RING = """
model = "ring"
seed = 1
[params]
N = 50
tau = 2.0
dt = 0.02
r = 0.8
[time]
duration = 20.0
[observe]
T_g = true
velocity_pdf = true
"""

SWEEP = """
seed = 3
[scene]
model = "ring"
params = { N = 50, tau = 2.0, dt = 0.02 }
time = { duration = 20.0 }
observe = { T_g = true }
[axes]
r = [0.8, 1.0]
"""


def tree(root: Path) -> dict[str, str]:
    """Every folder and file under ``root``: relative path -> sha256 of its bytes ("dir")."""
    return {str(p.relative_to(root)): "dir" if p.is_dir() else hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*"))}


@pytest.fixture(scope="module")
def earlier(tmp_path_factory):
    """A run's folder and a sweep's folder (plotted), made once and copied by each test."""
    root = tmp_path_factory.mktemp("earlier")
    (root / "ring.toml").write_text(RING)
    (root / "sweep.toml").write_text(SWEEP)
    assert cli.main(["run", str(root / "ring.toml"), "-o", str(root / "run"), "-q"]) == 0
    assert cli.main(["sweep", str(root / "sweep.toml"), "-o", str(root / "sweep"),
                     "--workers", "1", "-q"]) == 0
    assert cli.main(["plot", str(root / "sweep")]) == 0
    return root


@pytest.fixture
def work(earlier, tmp_path, monkeypatch):
    """A folder holding copies of the earlier outputs, the scene and sweep files, a file
    named ``file`` and a folder ``empty``; the tests run in it."""
    for name in ("run", "sweep"):
        shutil.copytree(earlier / name, tmp_path / name)
    for name in ("ring.toml", "sweep.toml"):
        shutil.copy(earlier / name, tmp_path / name)
    (tmp_path / "file").write_text("not a folder\n")
    (tmp_path / "empty").mkdir()
    monkeypatch.chdir(tmp_path)
    return tmp_path


def _probe_fails(monkeypatch, code):
    """Make the probe file of :func:`granukin.scenes.output.check_folder` fail with ``code``."""
    real = os.open

    def fake(path, *args, **kwargs):
        if ".granular-probe" in str(path):
            raise OSError(code, os.strerror(code), str(path))
        return real(path, *args, **kwargs)
    monkeypatch.setattr(output.os, "open", fake)


def refused(work, capsys, argv, *named):
    """Run ``granular argv``: exit code 2, one line naming ``named``, no traceback, and every
    file and folder under ``work`` as it was, byte for byte."""
    before = tree(work)
    assert cli.main(argv) == 2
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("granular: "), captured.err
    for text in named:
        assert text in lines[0], lines[0]
    assert captured.out == ""
    assert tree(work) == before
    return lines[0]


# -- refusals: exit 2, one line, nothing written -------------------------------------------

@pytest.mark.parametrize("command", ["run", "sweep"])
@pytest.mark.parametrize("out,why", [
    ("file", "'file': is a file, not a folder"),
    ("file/sub", "'file/sub': 'file' is a file, not a folder"),
])
def test_an_out_that_is_a_file_is_refused(work, capsys, command, out, why):
    source = "ring.toml" if command == "run" else "sweep.toml"
    refused(work, capsys, [command, source, "-o", out, "-q"], f"-o {why}")


@pytest.mark.parametrize("argv,value,where", [
    (["run", "ring.toml", "-o", "new/deeper", "-q"], "-o 'new/deeper'", "'.'"),   # nearest parent
    (["sweep", "sweep.toml", "-o", "empty", "-q"], "-o 'empty'", "'empty'"),
    (["plot", "sweep"], "DIR 'sweep/plots'", "'sweep/plots'"),
])
@pytest.mark.parametrize("code,why", [(errno.EACCES, "permission denied"),
                                      (errno.EROFS, "read-only file system"),
                                      (errno.ENOSPC, "the disk is full")])
def test_an_out_that_cannot_be_written_is_refused(work, capsys, monkeypatch, argv, value, where,
                                                  code, why):
    _probe_fails(monkeypatch, code)
    refused(work, capsys, argv, value, f"cannot write in {where}: {why}")


def test_a_real_unwritable_folder_is_refused(work, capsys):
    try:                                    # sysfs takes no new file, even from root
        os.close(os.open("/sys/granular-probe", os.O_WRONLY | os.O_CREAT | os.O_EXCL))
    except OSError:
        pass
    else:
        os.unlink("/sys/granular-probe")
        pytest.skip("/sys is writable here")
    refused(work, capsys, ["run", "ring.toml", "-o", "/sys/granular", "-q"],
            "-o '/sys/granular'", "cannot write in '/sys'")


@pytest.mark.parametrize("argv,named", [
    (["run", "ring.toml", "-o", "run", "-q"], ["-o 'run'", "holds the result of an earlier run",
                                               "--overwrite"]),
    (["run", "ring.toml", "-o", "sweep", "-q"], ["-o 'sweep'", "holds a sweep"]),
    (["run", "ring.toml", "-o", "sweep", "-q", "--overwrite"], ["-o 'sweep'", "holds a sweep"]),
    (["sweep", "sweep.toml", "-o", "run", "-q"], ["-o 'run'", "holds the result of a run"]),
    (["plot", "run"], ["DIR 'run'", "not a sweep folder"]),
    (["plot", "nowhere"], ["DIR 'nowhere'", "not a sweep folder"]),
])
def test_an_out_holding_other_output_is_refused(work, capsys, argv, named):
    refused(work, capsys, argv, *named)


def test_a_different_sweep_is_refused_without_overwrite(work, capsys):
    (work / "other.toml").write_text(SWEEP.replace("seed = 3", "seed = 4"))
    refused(work, capsys, ["sweep", "other.toml", "-o", "sweep", "-q"],
            "-o 'sweep'", "holds a different sweep (seed differs)", "--overwrite")


def test_plot_refuses_a_plots_entry_that_is_a_file(work, capsys):
    shutil.rmtree(work / "sweep" / "plots")
    (work / "sweep" / "plots").write_text("a file\n")
    refused(work, capsys, ["plot", "sweep"], "DIR 'sweep/plots'", "is a file, not a folder")


@pytest.mark.parametrize("command,make,named", [
    ("run", lambda p: p.mkdir(), "scene file 'bad' is a folder"),
    ("run", lambda p: p.write_bytes(b"\xff\xfe model"), "scene file 'bad' is not UTF-8 text"),
    ("run", lambda p: None, "scene file 'bad' does not exist"),
    ("sweep", lambda p: p.mkdir(), "sweep file 'bad' is a folder"),
    ("sweep", lambda p: p.write_bytes(b"\xff\xfe"), "sweep file 'bad' is not UTF-8 text"),
    ("sweep", lambda p: (p.parent / "bad.json").write_text("{seed"), "sweep file 'bad.json' is not valid JSON"),
    ("sweep", lambda p: (p.write_text('scene = "base"\n[axes]\nr = [0.8]\n'), (p.parent / "base").mkdir()),
     "scene = 'base': file 'base' is a folder"),
])
def test_an_unreadable_scene_or_sweep_file_is_refused(work, capsys, command, make, named):
    make(work / "bad")
    source = "bad.json" if "bad.json" in named else "bad"
    line = refused(work, capsys, [command, source, "-o", "new", "-q"], named)
    assert line.startswith(f"granular: bad {'scene' if command == 'run' else 'sweep'}: ")


# -- the output-folder convention ----------------------------------------------------------

def test_overwrite_replaces_the_earlier_result_and_removes_its_stale_files(work, capsys):
    assert {"velocity_pdf.png", "arrays.npz"} <= {p.name for p in (work / "run").iterdir()}
    (work / "series.toml").write_text(RING.replace("velocity_pdf = true", "energy_series = true")
                                      .replace("T_g = true", "W = true"))
    assert cli.main(["run", "series.toml", "-o", "run", "-q", "--overwrite"]) == 0
    assert sorted(p.name for p in (work / "run").iterdir()) == [
        "arrays.npz", "energy_series.png", "result.json"]
    result = json.loads((work / "run" / "result.json").read_text())
    assert set(result["observables"]) == {"W", "energy_series"}
    capsys.readouterr()


def test_a_late_failure_keeps_the_good_result_and_a_later_success_clears_it(work, capsys):
    before = tree(work / "run")
    (work / "collapse.toml").write_text(RING.replace("r = 0.8", "r = 0.8\nmax_collisions = 1"))
    assert cli.main(["run", "collapse.toml", "-o", "run", "-q", "--overwrite"]) == 1
    err = capsys.readouterr().err
    assert "InelasticCollapse" in err and "result.failed.json" in err and "is kept" in err
    assert "Traceback" not in err
    failed = json.loads((work / "run" / "result.failed.json").read_text())
    assert failed["status"] == "failed"
    after = tree(work / "run")
    assert after.pop("result.failed.json") and after == before     # the good result untouched
    # into a folder with no result, the partial result is the folder's result.json
    assert cli.main(["run", "collapse.toml", "-o", "fresh", "-q"]) == 1
    assert json.loads((work / "fresh" / "result.json").read_text())["status"] == "failed"
    # a later success replaces the result and removes the stale result.failed.json
    assert cli.main(["run", "ring.toml", "-o", "run", "-q", "--overwrite"]) == 0
    assert not (work / "run" / "result.failed.json").exists()
    capsys.readouterr()


def test_a_disk_that_fills_during_the_run_loses_no_number(work, capsys, monkeypatch):
    def full(result, path):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))
    monkeypatch.setattr(S, "_write_json", full)
    assert cli.main(["run", "ring.toml", "-o", "new", "-q"]) == 1
    captured = capsys.readouterr()
    assert "T_g = " in captured.out                        # printed before the write
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and "-o 'new': cannot write the result" in lines[0]
    assert "No space left on device" in lines[0] and "Traceback" not in captured.err


def test_a_disk_that_fills_during_a_sweep_keeps_the_points_written(work, capsys, monkeypatch):
    real, calls = S._write_json, []

    def full_after_one(result, path):
        calls.append(path)
        if len(calls) > 1:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))
        return real(result, path)
    monkeypatch.setattr(S, "_write_json", full_after_one)
    (work / "more.toml").write_text(SWEEP.replace("r = [0.8, 1.0]", "r = [0.6, 0.7, 0.8]"))
    assert cli.main(["sweep", "more.toml", "-o", "new", "--workers", "1", "-q"]) == 1
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "-o 'new': cannot write a point" in lines[0], err
    assert "No space left on device" in lines[0] and "Traceback" not in err
    monkeypatch.setattr(S, "_write_json", real)
    assert SW.status(work / "new")["done"] == 1     # the point written before is whole


def test_a_rerun_of_the_same_sweep_resumes_even_with_overwrite(work, capsys):
    before = tree(work / "sweep")
    for extra in ([], ["--overwrite"]):
        assert cli.main(["sweep", "sweep.toml", "-o", "sweep", "-q", *extra]) == 0
        assert "2 points: 2 done, 0 failed, 0 left (0 run now)" in capsys.readouterr().out
        after = tree(work / "sweep")
        assert {k: v for k, v in after.items() if "results" not in k} == \
            {k: v for k, v in before.items() if "results" not in k}


def test_overwrite_replaces_a_different_sweep_and_its_plots(work, capsys):
    (work / "sweep" / "plots" / "gone.png").write_bytes(b"stale")
    (work / "other.toml").write_text(SWEEP.replace("r = [0.8, 1.0]", "tau = [1.0, 2.0, 3.0]")
                                     .replace("dt = 0.02", "dt = 0.02, r = 0.8")
                                     .replace("observe = { T_g = true }", "observe = { W = true }"))
    assert cli.main(["sweep", "other.toml", "-o", "sweep", "--workers", "1", "--overwrite",
                     "--progress"]) == 0
    captured = capsys.readouterr()
    assert "3 points: 3 done" in captured.out and "sweep: 3 done" in captured.err   # the bar
    assert not (work / "sweep" / "plots").exists()
    assert json.loads((work / "sweep" / "sweep.json").read_text())["axes"] == {"tau": {"values": [1.0, 2.0, 3.0]}}
    assert sorted(p.name for p in (work / "sweep" / "points").iterdir()) == ["000000", "000001", "000002"]


def test_plot_leaves_only_the_plots_of_this_sweep(work, capsys):
    (work / "sweep" / "plots" / "old_observable.png").write_bytes(b"stale")
    assert cli.main(["plot", "sweep"]) == 0
    assert "sweep/plots/T_g.png" in capsys.readouterr().out
    assert sorted(p.name for p in (work / "sweep" / "plots").iterdir()) == ["T_g.png"]


@pytest.mark.parametrize("name", sorted(S.REGISTRY))
def test_describe_says_what_each_observable_means(capsys, name):
    from granukin.scenes.glossary import OBSERVABLES
    assert cli.main(["describe", name]) == 0
    listed = capsys.readouterr().out.split("[observe]\n")[1].splitlines()
    assert [line.split()[0] for line in listed] == list(S.model(name).observables)
    for line in listed:
        assert OBSERVABLES[line.split()[0]] in line


def test_version(capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.strip() == f"granular {S.version()}"


# -- interrupts ----------------------------------------------------------------------------

BOXES = {"model": "boxes", "seed": 2,
         "params": {"N": 300, "M": 100, "method": "gillespie", "hops": 64000, "burn_in": 64000},
         "observe": {"density_pdf": True, "P0": True, "alpha": True}}


@pytest.mark.parametrize("after,kept", [
    (1000, set()),                                    # in the burn-in: nothing measured yet
    (64000 + 1000, {"density_pdf", "P0"}),            # one chunk: too few to fit alpha
    (1e12, {"density_pdf", "P0", "alpha"}),           # not interrupted
])
def test_a_boxes_run_interrupted_early_ends_interrupted(after, kept, stop_after):
    result = scenes.run(BOXES, stop_after(after))
    assert result["status"] == ("ok" if after > 1e9 else "interrupted")
    assert set(result["observables"]) == kept
    assert bool(result["warnings"]) == (after < 1e9)


def _start(argv, cwd):
    return subprocess.Popen([sys.executable, "-m", "granukin.scenes.cli", *argv], cwd=cwd, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def _wait_for_bar(proc):
    """Read stderr until the progress bar shows: the run loop is going."""
    seen = ""
    while "%" not in seen:
        char = proc.stderr.read(1)
        assert char or proc.poll() is None, seen
        seen += char


@pytest.mark.parametrize("name,scene,measured", [
    ("ring", RING.replace("duration = 20.0", "duration = 1e7\nsample_every = 1.0"), {"T_g", "velocity_pdf"}),
    ("boxes", 'model = "boxes"\n[params]\nmethod = "gillespie"\nhops = 100000000\nburn_in = 1000000000\n'
              "[observe]\nP0 = true\n", set()),          # SIGTERM in the burn-in
])
def test_sigterm_ends_a_run_as_ctrl_c_does(tmp_path, name, scene, measured):
    (tmp_path / "long.toml").write_text(scene)
    proc = _start(["run", "long.toml", "-o", "out", "--progress"], tmp_path)
    _wait_for_bar(proc)
    time.sleep(1.0)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupt (SIGTERM)" in err and "Traceback" not in err
    result = json.loads((tmp_path / "out" / "result.json").read_text())
    assert result["status"] == "interrupted"
    assert set(result["observables"]) == measured
    if name == "ring":
        assert result["observables"]["T_g"]["samples"] > 10


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_one_interrupt_of_a_sweep_starts_no_queued_point(tmp_path, sig):
    # six points of about 2 s each, one worker: the signal comes right after the first is
    # written, while the second runs; the second is finished and written, no third starts
    (tmp_path / "sweep.toml").write_text(SWEEP.replace("duration = 20.0", "duration = 10000.0")
                                         .replace("r = [0.8, 1.0]", "r = [0.5, 0.6, 0.7, 0.8, 0.9, 1.0]"))
    proc = _start(["sweep", "sweep.toml", "-o", "out", "--workers", "1", "-q"], tmp_path)
    points = tmp_path / "out" / "points"
    t0 = time.monotonic()
    while not list(points.glob("0*")):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() - t0 < 120, "the sweep wrote no point"
        time.sleep(0.02)
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "interrupted: rerun the same command" in err
    written = sorted(p.name for p in points.iterdir())
    assert written in (["000000"], ["000000", "000001"]), written
    assert SW.status(tmp_path / "out")["left"] == 6 - len(written)
