"""Damaged bags (issue 8): one clear error, or what can be read; the recorder's flushing writer;
``hdrl`` on a closed stdout; the bringup domain lock; training on a full disk.  No ROS graph."""

from __future__ import annotations

import errno
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from hdrl_planner.bag.info import bag_info
from hdrl_planner.bag.reader import BagError, iter_messages
from hdrl_planner.bag.recorder import flush_writer
from hdrl_planner.cli import main as hdrl_main

TS = get_typestore(Stores.ROS2_JAZZY)
String = TS.types["std_msgs/msg/String"]
HDRL = [sys.executable, "-c", "import sys; from hdrl_planner.cli import main; sys.exit(main())"]


def chunked_bag(bag_dir: Path, chunks: int = 4, per_chunk: int = 10, close: bool = True):
    """A bag written like the recorder writes it: ``flush_writer`` after every ``per_chunk`` messages
    ("m0", "m1", ... on /chatter).  Returns (writer, [file size after each flush])."""
    w = Writer(bag_dir, version=9, storage_plugin=StoragePlugin.MCAP)
    w.set_custom_data("hdrl.stamp", "receive")
    w.open()
    conn = w.add_connection("/chatter", "std_msgs/msg/String", typestore=TS)
    flush_writer(w)
    ends = []
    mcap = bag_dir / f"{bag_dir.name}.mcap"
    for k in range(chunks):
        for i in range(k * per_chunk, (k + 1) * per_chunk):
            w.write(conn, 1_000_000_000 + i * 1_000_000, bytes(TS.serialize_cdr(String(data=f"m{i}"), String.__msgtype__)))
        flush_writer(w)
        ends.append(mcap.stat().st_size)
    if close:
        w.close()
    return w, ends


def cli_error(capsys, *argv: str) -> str:
    """Run ``hdrl argv``: it must exit 2 with exactly one ``error:`` line on stderr and nothing on stdout."""
    rc = hdrl_main(list(argv))
    out, err = capsys.readouterr()
    assert rc == 2 and out == "", (rc, out, err)
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    return lines[0]


# ---- what a flushed-but-killed bag holds ----------------------------------------------------------
def test_flushed_chunks_survive_a_recorder_that_never_closes(tmp_path):
    bag = tmp_path / "bag"
    w, ends = chunked_bag(bag, chunks=4, per_chunk=10, close=False)
    # written, not flushed: a kill loses these
    conn = w.connections[0]
    w.write(conn, 2_000_000_000, bytes(TS.serialize_cdr(String(data="lost"), String.__msgtype__)))
    snapshot = tmp_path / "killed" / "bag"
    snapshot.mkdir(parents=True)
    shutil.copy(bag / "bag.mcap", snapshot / "bag.mcap")  # what the disk holds at the kill
    assert not (snapshot / "metadata.yaml").exists()
    info = bag_info(snapshot.parent)  # the run directory resolves to its bag/
    assert info["message_count"] == 40 and info["version"] is None
    assert [t["message_count"] for t in info["topics"]] == [40]
    assert info["problems"][0] == f"{snapshot}: no metadata.yaml (the recorder did not stop cleanly); read bag.mcap directly"
    assert "without the MCAP footer" in info["problems"][1] and "read 40 messages in 4 complete chunks" in info["problems"][1]
    assert [m.msg.data for m in iter_messages(snapshot)] == [f"m{i}" for i in range(40)]
    w.close()


def chunk_records(mcap: Path) -> list[tuple[int, int]]:
    """(start, end) byte offsets of the chunk records, from rosbags' reading of the intact file's index."""
    from rosbags.rosbag2.storage_mcap import McapReader

    r = McapReader(mcap)
    r.open()
    try:
        return [(c.chunk_start_offset, c.chunk_start_offset + c.chunk_length) for c in r.chunks]
    finally:
        r.close()


@pytest.mark.parametrize("where", ["flush", "chunk_end", "before_chunk_end", "mid_chunk", "after_flush"])
def test_a_truncated_bag_reads_exactly_its_complete_chunks(tmp_path, where, capsys):
    bag = tmp_path / "bag"
    _, flushes = chunked_bag(bag, chunks=5, per_chunk=7)
    data = (bag / "bag.mcap").read_bytes()
    chunks = chunk_records(bag / "bag.mcap")
    assert len(chunks) == 5
    for k, ((start, end), flushed) in enumerate(zip(chunks, flushes)):
        cut, complete = {"flush": (flushed, k + 1), "chunk_end": (end, k + 1), "before_chunk_end": (end - 1, k),
                         "mid_chunk": ((start + end) // 2, k), "after_flush": (flushed + 5, k + 1)}[where]
        run = tmp_path / f"cut{k}"
        shutil.copytree(bag, run / "bag")
        (run / "bag" / "bag.mcap").write_bytes(data[:cut])
        info = bag_info(run)  # metadata.yaml is there, the MCAP file is cut
        assert info["message_count"] == 7 * complete, (k, cut)
        assert info["custom_data"] == {"hdrl.stamp": "receive"}  # from metadata.yaml
        assert len(info["problems"]) == 1 and f"{run / 'bag' / 'bag.mcap'}: " in info["problems"][0]
        assert f"read {7 * complete} messages" in info["problems"][0]
        got = [m.msg.data for m in iter_messages(run, ["/chatter"])]
        assert got == [f"m{i}" for i in range(7 * complete)]
        assert hdrl_main(["bag", "info", str(run)]) == 0
        assert "damaged:   " in capsys.readouterr().out


def test_a_bag_whose_index_is_cut_reads_every_message(tmp_path):
    bag = tmp_path / "bag"
    chunked_bag(bag, chunks=3, per_chunk=4)
    data = (bag / "bag.mcap").read_bytes()
    (bag / "bag.mcap").write_bytes(data[:-30])  # inside the footer: every chunk is there
    info = bag_info(bag)
    assert info["message_count"] == 12 and "summary section" in info["problems"][0]


# ---- bags that cannot be read: one line, exit 2 ------------------------------------------------------
def test_unreadable_bags_say_what_is_wrong(tmp_path, capsys):
    good = tmp_path / "good"
    chunked_bag(good, chunks=1, per_chunk=3)
    mcap_bytes = (good / "good.mcap").read_bytes()
    meta_text = (good / "metadata.yaml").read_text()

    def case(name: str, mcap: bytes | None, meta: str | None) -> Path:
        d = tmp_path / name
        d.mkdir()
        if meta is not None:
            (d / "metadata.yaml").write_text(meta.replace("good.mcap", f"{name}.mcap"))
        if mcap is not None:
            (d / f"{name}.mcap").write_bytes(mcap)
        return d

    d = case("empty", b"", meta_text)
    for cmd in ("info", "replay"):
        assert cli_error(capsys, "bag", cmd, str(d)) == f"error: {d / 'empty.mcap'}: empty file (0 bytes): nothing was recorded into it"
    d = case("garbage", b"GARBAGE!" * 50, meta_text)
    assert cli_error(capsys, "bag", "info", str(d)) == (f"error: {d / 'garbage.mcap'}: not an MCAP file (it starts with "
                                                      "b'GARBAGE!', not the MCAP magic)")
    d = case("missing", None, meta_text)
    assert cli_error(capsys, "bag", "replay", str(d), "--json") == (
        f"error: {d / 'missing.mcap'}: no such file (listed in {d / 'metadata.yaml'})")
    d = case("magic", mcap_bytes[:5], None)
    assert cli_error(capsys, "bag", "info", str(d)) == f"error: {d / 'magic.mcap'}: truncated after 5 bytes, inside the MCAP magic"
    d = case("noyaml", mcap_bytes, "rosbag2_bagfile_information: {version: 9\n  storage: [")
    assert cli_error(capsys, "bag", "info", str(d)).startswith(f"error: {d / 'metadata.yaml'}: not valid YAML at line ")
    d = case("blank", mcap_bytes, "\n")
    assert cli_error(capsys, "bag", "info", str(d)) == (f"error: {d / 'metadata.yaml'}: empty file (the recorder did not "
                                                      "finish writing it)")
    d = case("list", mcap_bytes, "- 1\n- 2\n")
    assert cli_error(capsys, "bag", "info", str(d)) == (f"error: {d / 'metadata.yaml'}: not rosbag2 metadata (no "
                                                      "'rosbag2_bagfile_information' mapping)")
    shapes = {
        "relative_file_paths": ("relative_file_paths", "oops"),
        "version": ("version", "nine"),
        "storage_identifier": ("storage_identifier", "tape"),
        "topics_with_message_count[0]": ("topics_with_message_count", [{"topic_metadata": 3}]),
        "duration.nanoseconds": ("duration", {"nanoseconds": "long"}),
    }
    for what, (key, value) in shapes.items():
        meta = yaml.safe_load(meta_text)
        meta["rosbag2_bagfile_information"][key] = value
        d = case("shape_" + key, mcap_bytes, yaml.safe_dump(meta))
        line = cli_error(capsys, "bag", "info", str(d))
        assert line.startswith(f"error: {d / 'metadata.yaml'}: rosbag2_bagfile_information.{what}: "), line
    with pytest.raises(BagError):
        bag_info(tmp_path / "nothing-here")


# ---- hdrl | head -----------------------------------------------------------------------------------
def test_a_closed_stdout_ends_hdrl_quietly(tmp_path):
    bag = tmp_path / "bag"
    chunked_bag(bag, chunks=1, per_chunk=2)
    proc = subprocess.Popen([*HDRL, "bag", "info", str(bag)], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()  # the reader is gone before hdrl writes (as `| head` after its lines)
    try:
        err = proc.stderr.read().decode()
        rc = proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert err == "" and rc == 141


# ---- the bringup domain lock -----------------------------------------------------------------------
def test_a_second_bringup_gets_another_free_domain(tmp_path):
    from hdrl_planner.ros.domains import claim_domain, holder

    probed = []

    def in_use(domain: int) -> bool:  # pretend domain 52 has someone else's nodes
        probed.append(domain)
        return domain == 52

    first, note = claim_domain(50, directory=tmp_path, in_use=in_use)
    assert first.domain == 50 and note is None and probed == []
    assert holder(50, tmp_path) == str(os.getpid())
    blocker, _ = claim_domain(51, directory=tmp_path, in_use=in_use)  # 51 is taken by a third graph
    # a lock held in another process (as a second bringup sees it)
    child = subprocess.run([sys.executable, "-c",
                            "import sys; from pathlib import Path; from hdrl_planner.ros.domains import claim_domain;"
                            f"lock, note = claim_domain(50, directory=Path({str(tmp_path)!r}), in_use=lambda d: d == 52);"
                            "print(lock.domain); print(note)"], capture_output=True, text=True, timeout=60)
    assert child.returncode == 0, child.stderr
    domain, note = child.stdout.splitlines()
    assert domain == "53"
    assert note == (f"ROS_DOMAIN_ID 50 is in use by another hdrl bringup (pid {os.getpid()}) on this machine; "
                    "this graph runs on ROS_DOMAIN_ID 53")
    first.release()
    again, note = claim_domain(50, directory=tmp_path, in_use=in_use)  # released: free again
    assert again.domain == 50 and note is None
    again.release()
    blocker.release()


# ---- training on a full disk -----------------------------------------------------------------------
def test_training_on_a_full_disk_stops_clearly_and_keeps_the_checkpoint(tmp_path, monkeypatch, capsys):
    import torch

    from hdrl_planner.learning import train as train_mod

    out = tmp_path / "run"
    sets = [x for s in ("agent.hidden_size=16", "agent.batch_size=16", "agent.upper.learning_starts=32",
                        "agent.lower.learning_starts=32") for x in ("--set", s)]
    argv = ["train", "--algo", "tbh-ddpg", "--episodes", "3", "--backend", "direct", "--checkpoint-every", "1",
            "--no-tensorboard", "--out", str(out), *sets]
    real_save = torch.save
    saves = []

    def disk_full_after_first(obj, f, *a, **k):
        saves.append(getattr(f, "name", f))
        if len(saves) == 1:
            return real_save(obj, f, *a, **k)
        f.write(b"\0" * 4096)  # part of it reached the disk
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(train_mod.torch, "save", disk_full_after_first)
    rc = hdrl_main(argv)
    captured = capsys.readouterr()
    assert rc == 1
    assert "Traceback" not in captured.err
    err = [line for line in captured.err.splitlines() if not line.startswith("episode ")]  # the progress bar
    assert err == [f"error: training stopped in episode 2: cannot write {out / 'checkpoint.pt'}: No space left on "
                   f"device; the previous {out / 'checkpoint.pt'} is intact (--resume {out} continues from it)"]
    assert sorted(p.name for p in out.iterdir()) == ["checkpoint.pt", "config.yaml", "metrics.csv"]  # no .tmp
    state = torch.load(out / "checkpoint.pt", map_location="cpu", weights_only=False)
    assert state["episode"] == 1
    assert [str(s) for s in saves] == [str(out / "checkpoint.pt.tmp")] * 2
