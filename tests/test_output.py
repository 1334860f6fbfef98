"""Frame sequences: manifest, resume, kill safety, interrupts, failures, workers, shards, Dask."""

import contextlib
import errno
import json
import os
import re
import signal
import subprocess
import sys
import time

import pytest

import vecfx
from vecfx.cli import main
from vecfx.output.frames import clean_stale_parts, render_frames, shard_frames, write_file
from vecfx.output.manifest import ManifestMismatch, scene_hash

SMALL = ["--effect", "river", "--size", "160x128", "--quiet"]


def river(**overrides):
    settings = dict(width=160, height=128, fps=24, frames=24, seed=3, background="#6f9a48", name="river")
    settings.update(overrides)
    scene = vecfx.Scene(**settings)
    scene.add("river")
    return scene


def contents(folder):
    """name -> bytes of every file in `folder`."""
    return {name: open(os.path.join(folder, name), "rb").read() for name in sorted(os.listdir(folder))}


def frame_files(folder):
    return {name: data for name, data in contents(folder).items() if name.startswith("frame_")}


@pytest.fixture(scope="module")
def clean(tmp_path_factory):
    """A clean serial render of 24 frames, png and svg."""
    out = tmp_path_factory.mktemp("clean")
    assert main(["render", *SMALL, "--frames", "0:24", "--out", str(out)]) == 0
    return contents(out)


LONG = 120  # frames: long enough that a kill after 12 files always lands mid-render


@pytest.fixture(scope="module")
def long_clean(tmp_path_factory):
    out = tmp_path_factory.mktemp("long-clean")
    assert main(["render", *SMALL, "--frames", f"0:{LONG}", "--out", str(out)]) == 0
    return contents(out)


def test_manifest_records_version_scene_hash_and_file_hashes(clean):
    import hashlib

    manifest = json.loads(clean["manifest.json"])
    assert manifest["vecfx_manifest"] == 1 and manifest["vecfx"] == vecfx.__version__
    assert manifest["scene"]["hash"].startswith("sha256:") and manifest["scene"]["frames"] == 48
    assert sorted(manifest["frames"], key=int) == [str(i) for i in range(24)]
    for index, entries in manifest["frames"].items():
        assert sorted(entries) == ["png", "svg"]
        for fmt, entry in entries.items():
            data = clean[entry["file"]]
            assert entry["file"] == f"frame_{int(index):04d}.{fmt}"
            assert entry["sha256"] == hashlib.sha256(data).hexdigest() and entry["bytes"] == len(data)


@pytest.mark.slow
def test_workers_give_the_same_bytes_as_serial(tmp_path, clean):
    assert main(["render", *SMALL, "--frames", "0:24", "--workers", "2", "--out", str(tmp_path)]) == 0
    assert contents(tmp_path) == clean          # frame files and the manifest itself


def test_shards_together_are_the_full_render(tmp_path, clean):
    for number in (1, 2, 3):
        assert main(["render", *SMALL, "--frames", "0:24", "--shard", f"{number}/3", "--out", str(tmp_path)]) == 0
    assert contents(tmp_path) == clean
    parts = [set(shard_frames(range(24), (i, 3))) for i in (1, 2, 3)]
    assert set().union(*parts) == set(range(24)) and sum(map(len, parts)) == 24


def test_shard_alone_renders_only_its_share(tmp_path):
    assert main(["render", *SMALL, "--frames", "0:10", "--shard", "2/3", "--out", str(tmp_path)]) == 0
    assert sorted(frame_files(tmp_path)) == [f"frame_{i:04d}.{e}" for i in (1, 4, 7) for e in ("png", "svg")]


@pytest.mark.parametrize("shard", ["0/3", "4/3", "a/b", "3"])
def test_bad_shard_is_a_usage_error(tmp_path, shard, capsys):
    assert main(["render", *SMALL, "--shard", shard, "--out", str(tmp_path)]) == 2
    assert "--shard" in capsys.readouterr().err


def test_resume_skips_complete_frames_and_redoes_damaged_ones(tmp_path, clean, capsys):
    out = str(tmp_path)
    assert main(["render", *SMALL, "--frames", "0:24", "--out", out]) == 0
    with open(os.path.join(out, "frame_0005.png"), "r+b") as stream:
        stream.seek(100)
        stream.write(b"damage")                       # same size, different bytes
    os.unlink(os.path.join(out, "frame_0009.svg"))
    assert main(["render", *SMALL[:-1], "--frames", "0:24", "--resume", "--out", out]) == 0
    assert "wrote 2 frames (22 already complete)" in capsys.readouterr().out
    assert contents(out) == clean
    results = list(render_frames(river(), out + "/library", frames=range(3)))
    results += list(render_frames(river(), out + "/library", frames=range(4), resume=True))
    assert [r.skipped for r in results] == [False] * 3 + [True] * 3 + [False]


def test_resume_refuses_another_scene(tmp_path, capsys):
    out = str(tmp_path)
    assert main(["render", *SMALL, "--frames", "0:2", "--out", out]) == 0
    before = contents(out)
    assert main(["render", *SMALL, "--frames", "0:2", "--seed", "9", "--resume", "--out", out]) == 2
    assert "another scene" in capsys.readouterr().err
    assert contents(out) == before
    with pytest.raises(ManifestMismatch):
        list(render_frames(river(seed=9), out, frames=range(2), resume=True))
    # Without --resume a new scene simply renders over the folder with a new manifest.
    assert main(["render", *SMALL, "--frames", "0:2", "--seed", "9", "--out", out]) == 0
    assert json.loads(contents(out)["manifest.json"])["scene"]["hash"] != \
        json.loads(before["manifest.json"])["scene"]["hash"]


@pytest.mark.slow
def test_scene_hash_is_stable_and_covers_the_definition():
    base = scene_hash(river())
    assert base == scene_hash(river()) == scene_hash(river(name="renamed"))
    for change in (dict(seed=4), dict(width=161), dict(fps=25), dict(frames=25), dict(background="#6f9a49")):
        assert scene_hash(river(**change)) != base, change
    animated = river()
    animated.layers.clear()
    animated.add("river", speed={"keys": [[0, 1.0], [10, 1.5]], "easing": "smooth"})
    assert scene_hash(animated) != base
    # The hash is the same in a fresh interpreter (no hash randomisation, no ids).
    code = ("import vecfx; from vecfx.output.manifest import scene_hash; s = vecfx.Scene(width=160, height=128, "
            "frames=24, seed=3, background='#6f9a48', name='x'); s.add('river'); print(scene_hash(s))")
    fresh = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert fresh.stdout.strip() == base


def _start_render(out, frames, *extra):
    return subprocess.Popen([sys.executable, "-m", "vecfx.cli", "render", *SMALL[:-1], "--frames", f"0:{frames}",
                             "--out", str(out), *extra], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for_no_process_writing(out, timeout=5.0):
    """Until no process (forked workers share their parent's command line) renders into `out`."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        busy = []
        for pid in filter(str.isdigit, os.listdir("/proc")):
            try:
                with open(f"/proc/{pid}/cmdline", "rb") as stream:
                    command = stream.read()
                with open(f"/proc/{pid}/stat") as stream:
                    zombie = stream.read().rsplit(")", 1)[1].split()[0] == "Z"
            except OSError:
                continue
            if str(out).encode() in command and not zombie:
                busy.append(pid)
        if not busy:
            return
        time.sleep(0.02)
    raise AssertionError(f"processes still rendering into {out}: {busy}")


def _wait_for_frames(out, count, process, timeout=30.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and process.poll() is None:
        if os.path.isdir(out) and sum(n.startswith("frame_") for n in os.listdir(out)) >= count:
            return
        time.sleep(0.01)
    raise AssertionError(f"render did not reach {count} files: {process.poll()}")


@pytest.mark.parametrize("workers", [1, 2])
@pytest.mark.slow
def test_sigkill_leaves_no_partial_frames_and_resume_completes(tmp_path, long_clean, workers):
    out = tmp_path / "killed"
    process = _start_render(out, LONG, "--workers", str(workers))
    _wait_for_frames(out, 12, process)
    process.kill()
    process.wait()
    _wait_for_no_process_writing(out)              # pool workers die with their parent
    # Every frame file present is complete; temporary files may remain.
    left = frame_files(out)
    assert left and len(left) < 2 * LONG
    assert all(long_clean[name] == data for name, data in left.items())
    # A stale temporary file of a dead writer, as SIGKILL in mid-write leaves one.
    stale = out / ".vecfx-abc.part"
    stale.write_bytes(b"partial")
    assert main(["render", *SMALL, "--frames", f"0:{LONG}", "--resume", "--out", str(out)]) == 0
    assert contents(out) == long_clean
    assert not stale.exists()


@pytest.mark.slow
def test_sigint_stops_cleanly(tmp_path, clean):
    out = tmp_path / "interrupted"
    process = _start_render(out, 24, "--workers", "2")
    _wait_for_frames(out, 6, process)
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=30)
    assert process.returncode == 130, stderr
    assert "interrupted" in stderr and "Traceback" not in stderr
    left = contents(out)
    assert not [name for name in left if name.endswith(".part")]
    manifest = json.loads(left.pop("manifest.json"))
    assert all(clean[name] == data for name, data in left.items())
    # The manifest lists exactly the finished frames, so --resume picks up from there.
    listed = {entry["file"] for entries in manifest["frames"].values() for entry in entries.values()}
    assert listed <= set(left)
    assert main(["render", *SMALL, "--frames", "0:24", "--resume", "--out", str(out)]) == 0
    assert contents(out) == clean


@pytest.mark.parametrize("error, message", [(errno.ENOSPC, "No space left on device"),
                                            (errno.EACCES, "Permission denied")])
def test_write_failure_is_a_clear_error_and_leaves_nothing_half_written(tmp_path, monkeypatch, capsys, clean,
                                                                        error, message):
    calls = {"n": 0}
    real_fsync = os.fsync

    def failing_fsync(fd):
        calls["n"] += 1
        if calls["n"] > 7:
            raise OSError(error, os.strerror(error))
        real_fsync(fd)

    monkeypatch.setattr(os, "fsync", failing_fsync)
    assert main(["render", *SMALL, "--frames", "0:24", "--out", str(tmp_path)]) == 1
    stderr = capsys.readouterr().err
    # Seven fsyncs: frame 0's two files, the folder and the manifest (saved after the
    # first frame), then frame 1's files and frame 2's PNG; its SVG fails.
    assert message in stderr and "frame_0002.svg" in stderr and "Traceback" not in stderr
    left = contents(tmp_path)
    assert not [name for name in left if name.endswith(".part")]
    assert all(clean[name] == data for name, data in left.items() if name.startswith("frame_"))


def test_unwritable_output_folder(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    assert main(["render", *SMALL, "--frames", "0:1", "--out", str(blocker / "out")]) == 1
    assert str(blocker / "out") in capsys.readouterr().err


@pytest.mark.slow
def test_clean_stale_parts_keeps_live_writers(tmp_path):
    import fcntl

    dead, empty, old = tmp_path / ".vecfx-dead.part", tmp_path / ".vecfx-new.part", tmp_path / ".vecfx-old.part"
    dead.write_bytes(b"x")
    empty.write_bytes(b"")                  # a writer between creating and locking its file
    # An empty file whose writer process is gone: killed between creating and locking.
    from vecfx.files import _HOST

    gone = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    orphan = tmp_path / f".vecfx-{gone.stdout.strip()}@{_HOST}~x1y2.part"
    orphan.write_bytes(b"")
    mine = tmp_path / f".vecfx-{os.getpid()}@{_HOST}~x3y4.part"       # this live process's, not yet locked
    mine.write_bytes(b"")
    # Another machine's writer (a shard on a shared folder): its PID means nothing here.
    foreign = tmp_path / f".vecfx-{gone.stdout.strip()}@elsewhere~x5y6.part"
    foreign.write_bytes(b"")
    old.write_bytes(b"")
    os.utime(old, (time.time() - 7200, time.time() - 7200))
    live = tmp_path / ".vecfx-live.part"
    with open(live, "wb") as writer:
        writer.write(b"being written")
        writer.flush()
        fcntl.flock(writer.fileno(), fcntl.LOCK_EX)
        child = subprocess.run([sys.executable, "-c", "import sys; from vecfx.output.frames import clean_stale_parts; "
                                f"print(clean_stale_parts({str(tmp_path)!r}))"], capture_output=True, text=True)
        assert child.stdout.strip() == "3", child.stderr
        assert live.exists() and empty.exists() and mine.exists() and foreign.exists()
        assert not dead.exists() and not old.exists() and not orphan.exists()
    assert clean_stale_parts(str(tmp_path)) == 1 and not live.exists()
    write_file(str(tmp_path / "frame.txt"), b"data")
    assert sorted(os.listdir(tmp_path)) == sorted([".vecfx-new.part", mine.name, foreign.name, "frame.txt"])


@pytest.mark.slow
def test_dask_local_cluster_gives_the_same_bytes(tmp_path, clean):
    distributed = pytest.importorskip("distributed", reason="Dask distributed not installed (extra vecfx[dask])")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None, worker_dashboard_address=None) as cluster:
        assert main(["render", *SMALL, "--frames", "0:24", "--scheduler", cluster.scheduler_address,
                     "--out", str(tmp_path)]) == 0
    assert contents(tmp_path) == clean


def test_scheduler_without_dask_or_cluster_is_a_clear_error(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)
    assert main(["render", *SMALL, "--frames", "0:2", "--scheduler", "tcp://127.0.0.1:1", "--out",
                 str(tmp_path)]) == 2
    assert "pip install 'vecfx[dask]'" in capsys.readouterr().err


@contextlib.contextmanager
def tmpfs(folder, size: str):
    """A tmpfs of `size` mounted on the new folder `folder` for the block (needs the right
    to mount; the test is skipped without it)."""
    folder.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(folder)], capture_output=True)
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {mounted.stderr.decode().strip()}")
    try:
        yield folder
    finally:
        subprocess.run(["umount", str(folder)], check=True)


@pytest.mark.slow
def test_a_full_disk_for_real(tmp_path, capsys, clean):
    """On a 300 KiB tmpfs."""
    with tmpfs(tmp_path / "disk", "300k") as disk:
        out = disk / "out"
        assert main(["render", *SMALL, "--frames", "0:24", "--out", str(out)]) == 1
        assert "No space left on device" in capsys.readouterr().err
        left = contents(out)
        # The manifest may not fit any more; if it was written it is whole and true.
        manifest = json.loads(left.pop("manifest.json", '{"frames": {}}'))
        assert left and not [name for name in left if not name.startswith("frame_")]
        assert all(clean[name] == data for name, data in left.items())
        listed = {entry["file"] for entries in manifest["frames"].values() for entry in entries.values()}
        assert listed <= set(left)


@pytest.mark.skipif(not os.path.isdir("/proc/self/fd"), reason="needs /proc to name fsynced files")
def test_frames_are_flushed_in_a_batch_before_the_manifest_lists_them(tmp_path, monkeypatch):
    synced = []
    real_fsync = os.fsync

    def recording_fsync(fd):
        synced.append(os.path.basename(os.readlink(f"/proc/self/fd/{fd}")))
        real_fsync(fd)

    monkeypatch.setattr(os, "fsync", recording_fsync)
    assert main(["render", *SMALL, "--frames", "0:3", "--out", str(tmp_path)]) == 0
    frames = sorted(name for name in os.listdir(tmp_path) if name.startswith("frame_"))
    # No frame is synced under its temporary name; each is synced once, by its own name,
    # in a batch before the folder and then the manifest's temporary file: the first frame
    # alone (saved at once), then the other two (within a second).
    assert synced == [*frames[:2], tmp_path.name, synced[3], *frames[2:], tmp_path.name, synced[-1]]
    assert synced[3].endswith(".part") and synced[-1].endswith(".part")
    listed = json.loads((tmp_path / "manifest.json").read_text())["frames"]
    assert sorted(entry["file"] for entries in listed.values() for entry in entries.values()) == frames


@pytest.mark.skipif(not os.path.isdir("/proc/self/fd"), reason="needs /proc to name fsynced files")
def test_a_frame_that_failed_to_sync_is_never_listed(tmp_path, monkeypatch, capsys):
    """An fsync error stops the render naming the file; the manifest written on the way
    out must not list that frame even though a second fsync would report success."""
    from vecfx.output import manifest as manifest_module

    monkeypatch.setattr(manifest_module, "_SAVE_EVERY_SECONDS", 0.0)
    failed = []
    real_fsync = os.fsync

    def flaky_fsync(fd):
        name = os.path.basename(os.readlink(f"/proc/self/fd/{fd}"))
        if name == "frame_0001.png" and not failed:
            failed.append(name)
            raise OSError(errno.EIO, os.strerror(errno.EIO))
        real_fsync(fd)

    monkeypatch.setattr(os, "fsync", flaky_fsync)
    assert main(["render", *SMALL, "--frames", "0:4", "--out", str(tmp_path)]) == 1
    assert "frame_0001.png" in capsys.readouterr().err and failed
    listed = json.loads((tmp_path / "manifest.json").read_text())["frames"]
    assert "png" not in listed.get("1", {}) and set(listed["0"]) == {"png", "svg"}


def test_single_frame_writes_are_safe_from_a_render_cleaning_the_folder(tmp_path, monkeypatch):
    """vecfx.render.png and friends use the same locked writer as frame sequences: a render
    starting in the same folder mid-write must not take the file for a dead writer's."""
    from vecfx import files, render

    from test_display import sample_frame

    real_replace = os.replace

    def replace_after_a_cleaning(source, target):
        assert clean_stale_parts(str(tmp_path)) == 0      # the live, locked temporary stays
        real_replace(source, target)

    monkeypatch.setattr(files.os, "replace", replace_after_a_cleaning)
    render.png(sample_frame(), tmp_path / "still.png")
    assert sorted(os.listdir(tmp_path)) == ["still.png"]


# --- the manifest: locks, when it is saved, what it trusts ------------------------------

def test_shards_leave_no_lock_file_and_lock_the_manifest_itself(tmp_path):
    """Shards lock manifest.json itself; a waiter that wakes holding the lock of a file
    that has since been replaced must not share the critical section with a newcomer
    that locked the new file."""
    import threading

    from vecfx.output.manifest import _locked

    assert main(["render", *SMALL, "--frames", "0:4", "--shard", "1/2", "--out", str(tmp_path)]) == 0
    assert sorted(os.listdir(tmp_path)) == ["frame_0000.png", "frame_0000.svg", "frame_0002.png",
                                            "frame_0002.svg", "manifest.json"]
    path = str(tmp_path / "manifest.json")
    inside, spans, ready = threading.Event(), {}, threading.Event()

    def hold(name, replace):
        with _locked(path):
            spans[name] = [time.monotonic()]
            inside.set()
            if replace:
                ready.wait(5)
                time.sleep(0.2)                         # the waiter is blocked on this file now
                write_file(path, b"{}")                 # as a save does: a new file, renamed over it
            else:
                time.sleep(0.3)
            spans[name].append(time.monotonic())

    first = threading.Thread(target=hold, args=("first", True))
    first.start()
    inside.wait(5)
    waiter = threading.Thread(target=hold, args=("waiter", False))
    waiter.start()                                      # blocks on the file that is about to be replaced
    ready.set()
    first.join()
    newcomer = threading.Thread(target=hold, args=("newcomer", False))
    newcomer.start()                                    # opens the new file
    waiter.join()
    newcomer.join()
    (a, b), (c, d) = spans["waiter"], spans["newcomer"]
    assert b <= c or d <= a, spans                      # one after the other, never both inside
    assert sorted(os.listdir(tmp_path))[-1] == "manifest.json" and len(os.listdir(tmp_path)) == 5


def test_a_planted_link_is_never_followed(tmp_path, capsys):
    """manifest.json replaced by a link between the start and a save of a shard."""
    from vecfx.output.manifest import Manifest

    precious = tmp_path / "precious"
    precious.write_text("keep")
    out = tmp_path / "out"
    out.mkdir()
    manifest = Manifest.open(str(out), river(), resume=False, shared=True)
    (out / "manifest.json").symlink_to(precious)
    results = list(render_frames(river(), str(tmp_path / "other"), frames=range(1)))
    with pytest.raises(OSError, match="not a regular file"):
        manifest.record(results[0])                    # the first frame is saved at once
    assert precious.read_text() == "keep"


def test_the_manifest_is_saved_after_the_first_frame(tmp_path, monkeypatch):
    """A render stopped in its first second keeps its first frame."""
    from vecfx.output import manifest as manifest_module

    monkeypatch.setattr(manifest_module, "_SAVE_EVERY_SECONDS", 3600.0)
    results = render_frames(river(), str(tmp_path), frames=range(3))
    first = next(results)
    listed = json.loads((tmp_path / "manifest.json").read_text())["frames"]
    assert first.index == 0 and list(listed) == ["0"]
    next(results)
    assert list(json.loads((tmp_path / "manifest.json").read_text())["frames"]) == ["0"]   # once a second
    results.close()                                    # stopped: the second frame is saved on the way out
    assert list(json.loads((tmp_path / "manifest.json").read_text())["frames"]) == ["0", "1"]


def test_resume_of_a_complete_render_writes_nothing(tmp_path, monkeypatch, capsys):
    from vecfx.output import manifest as manifest_module

    assert main(["render", *SMALL, "--frames", "0:4", "--shard", "1/1", "--out", str(tmp_path)]) == 0
    before = contents(tmp_path)

    def no_write(path, data, durable=True):
        raise AssertionError(f"wrote {path}")

    monkeypatch.setattr(manifest_module, "write_file", no_write)
    for shard in ([], ["--shard", "1/1"]):
        assert main(["render", *SMALL[:-1], "--frames", "0:4", "--resume", *shard, "--out", str(tmp_path)]) == 0
        assert "wrote 0 frames (4 already complete)" in capsys.readouterr().out
    assert contents(tmp_path) == before


@pytest.mark.slow
def test_resume_checks_a_read_only_folder(tmp_path, capsys, clean):
    """For real, on a tmpfs remounted read-only."""
    with tmpfs(tmp_path / "disk", "4m") as disk:
        assert main(["render", *SMALL, "--frames", "0:24", "--out", str(disk)]) == 0
        subprocess.run(["mount", "-o", "remount,ro", str(disk)], check=True)
        capsys.readouterr()
        assert main(["render", *SMALL[:-1], "--frames", "0:24", "--resume", "--out", str(disk)]) == 0
        assert "wrote 0 frames (24 already complete)" in capsys.readouterr().out
        assert contents(disk) == clean


def test_resume_renders_again_only_the_entries_it_cannot_trust(tmp_path, capsys, clean):
    out = str(tmp_path)
    assert main(["render", *SMALL, "--frames", "0:24", "--out", out]) == 0
    path = tmp_path / "manifest.json"
    document = json.loads(path.read_text())
    document["frames"]["3"] = []
    document["frames"]["5"]["png"]["bytes"] = "51234"
    document["frames"]["05"] = document["frames"].pop("7")
    path.write_text(json.dumps(document))
    assert main(["render", *SMALL[:-1], "--frames", "0:24", "--resume", "--out", out]) == 0
    assert "wrote 3 frames (21 already complete)" in capsys.readouterr().out
    assert contents(out) == clean


def test_a_killed_worker_is_reported_and_resume_continues(tmp_path, monkeypatch, capsys, clean):
    from vecfx.output import frames as frames_module

    real_render_one = frames_module._render_one

    def dying_render_one(scene, out, pattern, formats, index, *rest):
        if index == 9:
            os.kill(os.getpid(), signal.SIGKILL)        # as the kernel's OOM killer would
        return real_render_one(scene, out, pattern, formats, index, *rest)

    monkeypatch.setattr(frames_module, "_render_one", dying_render_one)
    assert main(["render", *SMALL, "--frames", "0:24", "--workers", "2", "--out", str(tmp_path)]) == 1
    stderr = capsys.readouterr().err
    # Every frame in flight fails with the pool: the first of them is named.
    died = re.search(r"a worker process died \(it was killed, or ran out of memory\) before frame (\d+)", stderr)
    assert died and int(died.group(1)) <= 9 and "--resume continues" in stderr
    assert "internal error" not in stderr and "BrokenProcessPool" not in stderr
    monkeypatch.setattr(frames_module, "_render_one", real_render_one)
    assert main(["render", *SMALL, "--frames", "0:24", "--resume", "--out", str(tmp_path)]) == 0
    assert contents(tmp_path) == clean


def test_pattern_is_checked_for_every_frame_of_the_range():
    from vecfx.output.frames import STEM_BYTES, PatternError, check_pattern

    long = "x" * (STEM_BYTES - 3) + "{frame}"
    assert check_pattern(long, range(0, 1000)) == long             # frame 999: exactly STEM_BYTES
    with pytest.raises(PatternError, match="file number 1000"):
        check_pattern(long, range(0, 1001))
    assert check_pattern("a{{b}}_{frame:+_}-{frame:*^7d}", range(3)) == "a{{b}}_{frame:+_}-{frame:*^7d}"
    with pytest.raises(PatternError, match="'/'"):
        list(render_frames(river(), "/nonexistent/never", frames=range(47, 48), pattern="x{frame:/>3}"))


def test_a_pool_that_breaks_between_two_results_is_a_dead_worker(tmp_path, monkeypatch, capsys):
    """A worker may die after one result and before the next job is handed out: the pool
    then refuses the job, and that is reported as the same death, not an internal error."""
    import concurrent.futures
    from concurrent.futures.process import BrokenProcessPool

    real_submit = concurrent.futures.ProcessPoolExecutor.submit
    handed = []

    def submit_until_broken(self, *arguments, **keywords):
        handed.append(1)
        if len(handed) > 10:
            raise BrokenProcessPool("A child process terminated abruptly")
        return real_submit(self, *arguments, **keywords)

    monkeypatch.setattr(concurrent.futures.ProcessPoolExecutor, "submit", submit_until_broken)
    assert main(["render", *SMALL, "--frames", "0:24", "--workers", "2", "--out", str(tmp_path)]) == 1
    stderr = capsys.readouterr().err
    died = re.search(r"a worker process died \(it was killed, or ran out of memory\) before frame (\d+)", stderr)
    assert died and 0 < int(died.group(1)) <= 10 and "internal error" not in stderr
