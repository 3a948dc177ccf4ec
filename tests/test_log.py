"""The log writer's own chunk pipeline (shuffle, deflate, Fletcher-32 on a background thread, stored with
HDF5's direct chunk write): HDF5 reads back every row, checks every checksum, and the checksum is HDF5's."""

import h5py
import numpy as np
import pytest

from cpgctl.store.log import LogError, LogWriter, fletcher32, read_dataset


@pytest.mark.parametrize("dtype, shape, chunk", [(np.float64, (3,), 40), (np.uint8, (3,), 7), (np.float16, (5,), 9)])
def test_fletcher32_is_hdf5s(tmp_path, dtype, shape, chunk):
    """The checksum HDF5's own filter appends to a chunk (odd and even lengths, all-zero and random data)."""
    rng = np.random.default_rng(0)
    data = (rng.random((3 * chunk, *shape)) * 200).astype(dtype)
    data[:chunk] = 0
    with h5py.File(tmp_path / "f.h5", "w") as f:
        ds = f.create_dataset("a", data=data, chunks=(chunk, *shape), fletcher32=True)
        for c in range(3):
            mask, raw = ds.id.read_direct_chunk((c * chunk, 0))
            assert mask == 0 and int.from_bytes(raw[-4:], "little") == fletcher32(raw[:-4])
    assert fletcher32(b"\x00" * 10) == 0 and fletcher32(b"\xff\xff") == (0xffff << 16) | 0xffff


def make_writer(path):
    series = {"time": ((), np.float64), "v": ((3,), np.float32), "h": ((2, 2), np.float16), "w": ((), np.int64)}
    return LogWriter(path, "test", {}, series, chunk=50, every={"w": 7})


def test_rows_in_irregular_blocks_read_back(tmp_path):
    """Blocks that start and end inside chunks, rows appended one by one (every 7th step) between them,
    and a last partial chunk: HDF5 reads every row back (checksums verified) and any client can."""
    rng = np.random.default_rng(1)
    writer, rows, weights, t = make_writer(tmp_path / "log.h5"), [], [], 0
    for size in (13, 50, 37, 1, 99, 50, 4):
        block = {"time": np.arange(t, t + size) * 0.01, "v": rng.random((size, 3)).astype(np.float32),
                 "h": rng.random((size, 2, 2)).astype(np.float16)}
        for step in range(t, t + size, 7):
            writer.append({"w": step})
            weights.append(step)
        writer.extend(block)
        rows.append(block)
        t += size
    writer.close("complete")
    with h5py.File(tmp_path / "log.h5") as f:
        for name in ("time", "v", "h"):
            assert f[name].dtype == rows[0][name].dtype
            np.testing.assert_array_equal(f[name][()], np.concatenate([b[name] for b in rows]))
            assert f[name].chunks[0] == 50 and f[name].fletcher32 and f[name].compression == "gzip"
        np.testing.assert_array_equal(f["w"][()], weights)
        assert f.attrs["status"] == "complete" and f.attrs["steps"] == t


def test_a_corrupted_chunk_reads_as_an_error(tmp_path):
    writer = make_writer(tmp_path / "log.h5")
    writer.extend({"time": np.arange(120) * 0.01, "v": np.ones((120, 3), np.float32),
                   "h": np.zeros((120, 2, 2), np.float16)})
    writer.close("complete")
    with h5py.File(tmp_path / "log.h5") as f:
        info = f["v"].id.get_chunk_info(1)
    with open(tmp_path / "log.h5", "r+b") as f:  # flip one byte inside the stored chunk
        f.seek(info.byte_offset + info.size // 2)
        byte = f.read(1)
        f.seek(-1, 1)
        f.write(bytes([byte[0] ^ 0xFF]))
    with h5py.File(tmp_path / "log.h5") as f:
        np.testing.assert_array_equal(read_dataset(f, "v", slice(0, 50)), 1.0)  # the other chunks are fine
        with pytest.raises(LogError, match="corrupted"):
            read_dataset(f, "v")


def test_a_forked_child_writes_its_own_log(tmp_path):
    """After the parent's writer thread started, a forked child (multiprocessing's fork) still writes."""
    import multiprocessing

    parent = make_writer(tmp_path / "parent.h5")
    parent.extend({"time": np.zeros(60), "v": np.zeros((60, 3), np.float32), "h": np.zeros((60, 2, 2), np.float16)})
    parent.close("complete")
    child = multiprocessing.get_context("fork").Process(target=_child_log, args=(tmp_path / "child.h5",))
    child.start()
    child.join(60)
    assert child.exitcode == 0
    with h5py.File(tmp_path / "child.h5") as f:
        np.testing.assert_array_equal(f["time"][()], np.arange(60.0))


def _child_log(path):
    writer = make_writer(path)
    writer.extend({"time": np.arange(60.0), "v": np.zeros((60, 3), np.float32), "h": np.zeros((60, 2, 2), np.float16)})
    writer.close("complete")


def test_the_room_check_counts_the_reopened_chunk(tmp_path, monkeypatch):
    """Rows joining a partly filled chunk write that whole chunk again: the room check asks for both."""
    import cpgctl.store.log as log

    writer = make_writer(tmp_path / "log.h5")
    block = {"time": np.zeros(30), "v": np.zeros((30, 3), np.float32), "h": np.zeros((30, 2, 2), np.float16)}
    writer.extend(block)  # a chunk of 30 of its 50 rows
    row_bytes = 8 + 12 + 8
    more = {name: b[:10] for name, b in block.items()}
    monkeypatch.setattr(log, "room", lambda path: log._CLOSE_RESERVE + 10 * row_bytes + 29 * row_bytes)
    with pytest.raises(log.DiskFull):
        writer.extend(more)
    monkeypatch.setattr(log, "room", lambda path: log._CLOSE_RESERVE + 40 * row_bytes)
    writer.extend(more)
    writer.close("complete")
    with h5py.File(tmp_path / "log.h5") as f:
        assert f["time"].shape == (40,)


def test_an_interrupt_while_waiting_for_a_write_leaves_a_closable_log(tmp_path):
    """A Ctrl-C (or SIGTERM) that lands while the loop waits for the background write keeps that write pending:
    closing the log waits for it instead of closing the file under it (which made HDF5 fail and the run
    exit 1 instead of 130, seen once in CI-like runs of test_cli_sigterm_marks_log_interrupted)."""
    import subprocess
    import sys

    script = f"""
import os, signal, threading, time
import numpy as np
import cpgctl.store.log as log
from cpgctl.store.log import LogWriter, read_status
slow = log.filtered_chunk
log.filtered_chunk = lambda rows: (time.sleep(0.05), slow(rows))[1]
w = LogWriter({str(tmp_path / 'x.h5')!r}, "test", {{}}, {{"v": ((3,), np.float32)}}, chunk=10)
w.extend({{"v": np.ones((100, 3), np.float32)}})  # 10 chunks: about 0.5 s on the writer thread
threading.Timer(0.1, os.kill, (os.getpid(), signal.SIGINT)).start()  # a real signal: it wakes the wait
try:
    w.flush()
except KeyboardInterrupt:
    print("interrupted", flush=True)
print(w.close("interrupted"), read_status({str(tmp_path / 'x.h5')!r}))
"""
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["interrupted", "interrupted", "interrupted"]
    with h5py.File(tmp_path / "x.h5") as f:
        assert f["v"].shape == (100, 3) and (f["v"][()] == 1).all()


def test_a_writer_killed_while_creating_its_log_leaves_no_truncated_log(tmp_path):
    """SIGKILL while the header is written (seen in CI: a worker killed just as its log appeared left an HDF5
    file of 96 bytes that no reader could open, kept as `.interrupted.h5`): no `.running.h5` exists until its
    header is flushed, and the next writer of the run overwrites the leftover."""
    import subprocess
    import sys

    from cpgctl.store.runfolder import new_log

    script = f"""
import os
import numpy as np
import cpgctl.store.log as log
log.os.replace = lambda *a: os._exit(9)  # killed at the last moment of the creation, the header flushed
log.LogWriter({str(tmp_path / 'train.running.h5')!r}, "test", {{}}, {{"v": ((3,), np.float32)}}, chunk=10)
"""
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert out.returncode == 9, out.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["train.running.h5.new"]  # no log for any reader
    w = new_log(tmp_path, "train", "test", {}, {"v": ((3,), np.float32)}, chunk=10)
    w.extend({"v": np.ones((20, 3), np.float32)})
    w.close("complete")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["train.running.h5"]  # the leftover overwritten
    with h5py.File(tmp_path / "train.running.h5") as f:
        assert f.attrs["status"] == "complete" and f["v"].shape == (20, 3)


def test_every_log_says_its_layout_and_a_newer_one_is_refused_in_one_line(tmp_path):
    """schema_version (cpgctl.config.upgrade) in every log; a log of a layout this cpgctl does not know is
    refused by every reader with one line naming its version."""
    from cpgctl.config import SCHEMA_VERSION
    from cpgctl.store.log import load_arrays, open_log

    make_writer(tmp_path / "log.h5").close("complete")
    with h5py.File(tmp_path / "log.h5", "r+") as f:
        assert f.attrs["schema_version"] == SCHEMA_VERSION == "0.2"
        f.attrs["schema_version"] = "0.9"
    for read in (open_log, load_arrays):
        with pytest.raises(LogError) as err:
            read(tmp_path / "log.h5")
        msg = str(err.value)
        assert msg.startswith(f"{tmp_path / 'log.h5'}: log: schema version 0.9") and "\n" not in msg, msg
