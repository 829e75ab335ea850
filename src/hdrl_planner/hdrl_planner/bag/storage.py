"""Opening a bag that may be damaged: :func:`open_bag`.

A bag closed cleanly (metadata.yaml, MCAP files with their summary and footer) is read with
rosbags' :class:`~rosbags.rosbag2.Reader`.  Otherwise:

* a missing, empty, garbage or wrongly shaped ``metadata.yaml``, a listed storage file that does
  not exist, an empty file or one that is not MCAP at all: :class:`BagError` with one line naming
  the file and the problem (``hdrl`` prints it and exits 2);
* an MCAP file that ends early (the recorder was killed, the disk filled up): what can be read is
  read, as rosbag2's MCAP reader does -- every complete record up to the cut (for chunked files:
  every complete chunk; our recorder closes a chunk at least every ``--flush-period`` seconds),
  and :attr:`OpenBag.problems` says what was wrong and how much was read;
* a bag directory with ``*.mcap`` files but no ``metadata.yaml`` (a recorder that did not stop
  cleanly never writes it): the MCAP files are read directly, and :attr:`OpenBag.problems` says so.

The MCAP scan is our own (the record layout of the MCAP spec, https://mcap.dev/spec); it reuses
rosbags' helpers for QoS and message definitions (``rosbags==0.11.9``, requirements.txt).
"""

from __future__ import annotations

import struct
from collections.abc import Collection, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

MCAP_MAGIC = b"\x89MCAP0\r\n"
_OP_HEADER, _OP_FOOTER, _OP_SCHEMA, _OP_CHANNEL, _OP_MESSAGE, _OP_CHUNK = 0x01, 0x02, 0x03, 0x04, 0x05, 0x06
_OP_METADATA, _OP_DATA_END = 0x0C, 0x0F
STORAGE_SUFFIX = {"mcap": ".mcap", "sqlite3": ".db3"}


class BagError(FileNotFoundError):
    """Not a readable bag (a FileNotFoundError, so the CLI reports it with exit 2): one line that
    names the file and the problem."""


# ---- metadata.yaml ------------------------------------------------------------------------------
def load_metadata(meta_path: Path) -> dict[str, Any]:
    """The ``rosbag2_bagfile_information`` mapping of a metadata.yaml, checked for the keys and
    types a reader needs (BagError naming the file and the first problem otherwise)."""
    import yaml

    try:
        text = meta_path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise BagError(f"{meta_path}: not a text file (rosbag2 metadata is YAML)") from None
    except OSError as exc:
        raise BagError(f"{meta_path}: cannot read it: {exc.strerror or exc}") from None
    if not text.strip():
        raise BagError(f"{meta_path}: empty file (the recorder did not finish writing it)")
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        where = getattr(exc, "problem_mark", None)
        at = f" at line {where.line + 1}, column {where.column + 1}" if where is not None else ""
        raise BagError(f"{meta_path}: not valid YAML{at}: {getattr(exc, 'problem', None) or exc}") from None
    info = data.get("rosbag2_bagfile_information") if isinstance(data, dict) else None
    if not isinstance(info, dict):
        raise BagError(f"{meta_path}: not rosbag2 metadata (no 'rosbag2_bagfile_information' mapping)")

    def bad(what: str) -> BagError:
        return BagError(f"{meta_path}: rosbag2_bagfile_information.{what}")

    version = info.get("version")
    if not isinstance(version, int) or isinstance(version, bool):
        raise bad(f"version: expected an integer, got {version!r}")
    if version > 9:
        raise bad(f"version: {version} is newer than this reader (rosbag2 metadata version <= 9)")
    storage = info.get("storage_identifier")
    if storage not in STORAGE_SUFFIX:
        raise bad(f"storage_identifier: expected mcap or sqlite3, got {storage!r}")
    files = info.get("relative_file_paths")
    if not isinstance(files, list) or not files or not all(isinstance(f, str) and f for f in files):
        raise bad(f"relative_file_paths: expected a list of file names, got {files!r}")
    topics = info.get("topics_with_message_count", [])
    if not isinstance(topics, list):
        raise bad(f"topics_with_message_count: expected a list, got {type(topics).__name__}")
    for i, t in enumerate(topics):
        tm = t.get("topic_metadata") if isinstance(t, dict) else None
        if not isinstance(tm, dict) or not all(isinstance(tm.get(k), str) for k in ("name", "type")) \
                or not isinstance(t.get("message_count"), int):
            raise bad(f"topics_with_message_count[{i}]: expected topic_metadata {{name, type, ...}} "
                      "and an integer message_count")
    for key, sub in (("duration", "nanoseconds"), ("starting_time", "nanoseconds_since_epoch")):
        if not isinstance(info.get(key), dict) or not isinstance(info[key].get(sub), int):
            raise bad(f"{key}.{sub}: expected an integer")
    if not isinstance(info.get("message_count"), int):
        raise bad(f"message_count: expected an integer, got {info.get('message_count')!r}")
    custom = info.get("custom_data")
    if custom is not None and not isinstance(custom, dict):
        raise bad(f"custom_data: expected a mapping, got {type(custom).__name__}")
    return info


# ---- the MCAP scan (damaged or unindexed files) -------------------------------------------------
@dataclass
class McapScan:
    """What a record-by-record read of one MCAP file found."""

    path: Path
    size: int
    connections: dict[int, Any] = field(default_factory=dict)  # channel id -> rosbags Connection
    messages: list[tuple[int, int, int, bytes]] = field(default_factory=list)  # (log_time, pos, channel, data)
    chunks: int = 0
    complete: bool = False       # the footer was reached
    problem: str | None = None   # why the scan stopped early (None: complete)
    good_bytes: int = 0          # bytes up to the end of the last complete record read
    custom_data: dict[str, str] = field(default_factory=dict)  # from a 'rosbag2' metadata record


class _Truncated(Exception):
    pass


def _u16(b: bytes, o: int) -> int:
    return struct.unpack_from("<H", b, o)[0]


def _u32(b: bytes, o: int) -> int:
    return struct.unpack_from("<I", b, o)[0]


def _u64(b: bytes, o: int) -> int:
    return struct.unpack_from("<Q", b, o)[0]


def _string(b: bytes, o: int) -> tuple[str, int]:
    n = _u32(b, o)
    if o + 4 + n > len(b):
        raise _Truncated
    return b[o + 4: o + 4 + n].decode("utf-8"), o + 4 + n


def _bytes(b: bytes, o: int) -> tuple[bytes, int]:
    n = _u32(b, o)
    if o + 4 + n > len(b):
        raise _Truncated
    return b[o + 4: o + 4 + n], o + 4 + n


def scan_mcap(path: Path) -> McapScan:
    """Read every complete record of an MCAP file, up to the end or the first incomplete or damaged
    one.  BagError when nothing at all can be read (missing, empty, not MCAP, no header)."""
    from rosbags.interfaces import Connection, ConnectionExtRosbag2
    from rosbags.rosbag2.storage_mcap import Schema, decompress, get_msgdef, get_qos

    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise BagError(f"{path}: no such file") from None
    except OSError as exc:
        raise BagError(f"{path}: cannot read it: {exc.strerror or exc}") from None
    scan = McapScan(path, len(data))
    if not data:
        raise BagError(f"{path}: empty file (0 bytes): nothing was recorded into it")
    if not data.startswith(MCAP_MAGIC):
        if MCAP_MAGIC.startswith(data):
            raise BagError(f"{path}: truncated after {len(data)} bytes, inside the MCAP magic")
        raise BagError(f"{path}: not an MCAP file (it starts with {data[:8]!r}, not the MCAP magic)")
    schemas: dict[int, Schema] = {}

    def handle(op: int, rec: bytes, pos: int, top: bool) -> None:
        if op == _OP_SCHEMA:
            sid = _u16(rec, 0)
            name, o = _string(rec, 2)
            enc, o = _string(rec, o)
            text, o = _bytes(rec, o)
            schemas[sid] = Schema(sid, name, enc, text.decode("utf-8"))
        elif op == _OP_CHANNEL:
            cid, sid = _u16(rec, 0), _u16(rec, 2)
            topic, o = _string(rec, 4)
            enc, o = _string(rec, o)
            meta, o = _bytes(rec, o)
            schema = schemas.get(sid)
            scan.connections[cid] = Connection(
                cid, topic, schema.name if schema else "", get_msgdef(schema), "", 0,
                ConnectionExtRosbag2(enc, get_qos(meta)), scan)
        elif op == _OP_MESSAGE:
            if len(rec) < 22:
                raise ValueError(f"message record of {len(rec)} bytes")
            scan.messages.append((_u64(rec, 6), pos, _u16(rec, 0), rec[22:]))
        elif op == _OP_CHUNK and top:
            if len(rec) < 40:
                raise ValueError(f"chunk record of {len(rec)} bytes")
            size, crc = _u64(rec, 16), _u32(rec, 24)
            compression, o = _string(rec, 28)
            n = _u64(rec, o)
            if o + 8 + n > len(rec):
                raise ValueError("chunk data exceeds its record")
            inner = decompress(rec[o + 8: o + 8 + n], compression, size, crc)
            p = 0
            while p < len(inner):
                if p + 9 > len(inner) or p + 9 + _u64(inner, p + 1) > len(inner):
                    raise ValueError("a record exceeds its chunk")
                ln = _u64(inner, p + 1)
                handle(inner[p], inner[p + 9: p + 9 + ln], pos + p, False)
                p += 9 + ln
            scan.chunks += 1
        elif op == _OP_METADATA and top:
            name, o = _string(rec, 0)
            if name == "rosbag2":
                pairs = _u32(rec, o)
                body = rec[o + 4: o + 4 + pairs]
                q = 0
                while q < len(body):
                    key, q = _string(body, q)
                    value, q = _string(body, q)
                    if key == "serialized_metadata":
                        import yaml

                        info = yaml.safe_load(value)
                        if isinstance(info, dict) and isinstance(info.get("custom_data"), dict):
                            scan.custom_data = {str(k): str(v) for k, v in info["custom_data"].items()}

    pos = len(MCAP_MAGIC)
    first = True
    while True:
        if pos == len(data):
            scan.problem = (f"{path}: ends after {len(data)} bytes without the MCAP footer (the recorder "
                            "did not stop cleanly)")
            break
        if pos + 9 > len(data) or pos + 9 + _u64(data, pos + 1) > len(data):
            scan.problem = (f"{path}: truncated at byte {len(data)}, inside a record that starts at byte "
                            f"{pos} (the recorder did not stop cleanly, or the disk filled up)")
            break
        op, length = data[pos], _u64(data, pos + 1)
        if first and op != _OP_HEADER:
            raise BagError(f"{path}: not an MCAP file (no header record after the magic)")
        first = False
        rec = data[pos + 9: pos + 9 + length]
        if op == _OP_FOOTER:
            scan.complete = True
            scan.good_bytes = len(data)
            break
        if op == _OP_DATA_END:  # the summary section repeats what the data section held
            scan.good_bytes = pos + 9 + length
            rest = data[scan.good_bytes:]
            if len(rest) >= 29 and rest[-8:] == MCAP_MAGIC:
                scan.complete = True
            else:
                scan.problem = f"{path}: the summary section (the index after the messages) is truncated"
            break
        count, chunks = len(scan.messages), scan.chunks
        try:
            handle(op, rec, pos, True)
        except (ValueError, UnicodeDecodeError, _Truncated, struct.error, LookupError) as exc:
            del scan.messages[count:]
            scan.chunks = chunks
            what = "chunk" if op == _OP_CHUNK else f"record (opcode 0x{op:02x})"
            scan.problem = f"{path}: damaged {what} at byte {pos}: {exc or 'field exceeds its record'}"
            break
        except Exception as exc:  # noqa: BLE001 - rosbags' ReaderError (bad chunk compression, size)
            del scan.messages[count:]
            scan.chunks = chunks
            scan.problem = f"{path}: damaged chunk at byte {pos}: {exc}"
            break
        pos += 9 + length
        scan.good_bytes = pos
    for cid, n in _count(scan.messages).items():
        if cid in scan.connections:
            scan.connections[cid] = scan.connections[cid]._replace(msgcount=n)
    return scan


def _count(messages) -> dict[int, int]:
    out: dict[int, int] = {}
    for _, _, cid, _ in messages:
        out[cid] = out.get(cid, 0) + 1
    return out


# ---- an open bag ----------------------------------------------------------------------------------
class OpenBag:
    """A bag opened by :func:`open_bag`: rosbags' Reader when intact, the MCAP scan otherwise.

    ``connections`` (rosbags Connections, with ``msgcount``), ``message_count``, ``start_time`` and
    ``end_time`` (first / last message's timestamp, None when empty), ``metadata`` (the
    rosbag2_bagfile_information mapping; {} without metadata.yaml), ``custom_data``, ``storage``,
    ``files``, ``problems`` (one line per thing wrong; [] for an intact bag) and :meth:`messages`.
    """

    def __init__(self, bag_dir: Path, files: list[Path], metadata: dict[str, Any], reader=None,
                 scans: list[McapScan] | None = None, problems: list[str] | None = None):
        self.path = bag_dir
        self.files = files
        self.metadata = metadata
        self.problems = list(problems or [])
        self._reader = reader
        self._scans = scans or []
        self.storage = metadata.get("storage_identifier") or "mcap"
        self.custom_data: dict[str, str] = dict(metadata.get("custom_data") or {})
        if reader is not None:
            self.connections = list(reader.connections)
            count = reader.message_count
            self.message_count = int(count)
            self.start_time = reader.start_time if count else None
            self.end_time = reader.end_time - 1 if count else None  # rosbags: end = last + 1 ns
        else:
            self.connections = []
            self._by_key: dict[tuple[int, int], Any] = {}
            for i, scan in enumerate(self._scans):
                for cid, conn in scan.connections.items():
                    conn = conn._replace(id=len(self.connections) + 1)
                    self._by_key[(i, cid)] = conn
                    self.connections.append(conn)
                if not self.custom_data:
                    self.custom_data = dict(scan.custom_data)
            self._add_listed_topics(metadata)
            stamps = [m[0] for i, s in enumerate(self._scans) for m in s.messages if (i, m[2]) in self._by_key]
            self.message_count = sum(c.msgcount for c in self.connections)
            self.start_time = min(stamps) if stamps else None
            self.end_time = max(stamps) if stamps else None

    def _add_listed_topics(self, metadata: dict[str, Any]) -> None:
        """Topics metadata.yaml lists that the readable part of the files never declares (their
        channel record was in the lost part): there, with 0 messages."""
        from rosbags.interfaces import Connection, ConnectionExtRosbag2, MessageDefinition, MessageDefinitionFormat
        from rosbags.rosbag2.metadata import parse_qos

        seen = {c.topic for c in self.connections}
        for t in metadata.get("topics_with_message_count", []):
            tm = t["topic_metadata"]
            if tm["name"] in seen:
                continue
            try:
                qos = parse_qos(tm.get("offered_qos_profiles", []))
            except Exception:  # noqa: BLE001 - unreadable QoS: none known
                qos = []
            self.connections.append(Connection(
                len(self.connections) + 1, tm["name"], tm["type"], MessageDefinition(MessageDefinitionFormat.NONE, ""),
                "", 0, ConnectionExtRosbag2(tm.get("serialization_format", "cdr"), qos), self))
            seen.add(tm["name"])

    @property
    def complete(self) -> bool:
        return not self.problems

    @property
    def topics(self) -> dict[str, list[Any]]:
        """topic -> its connections."""
        out: dict[str, list[Any]] = {}
        for c in self.connections:
            out.setdefault(c.topic, []).append(c)
        return out

    def messages(self, connections: Collection[Any] | None = None, start: int | None = None,
                 stop: int | None = None) -> Iterator[tuple[Any, int, bytes]]:
        """(connection, timestamp, raw CDR) in timestamp order (ties: file order)."""
        if self._reader is not None:
            conns = list(self.connections if connections is None else connections)
            if conns:
                yield from self._reader.messages(connections=conns, start=start, stop=stop)
            return
        wanted = None if connections is None else {c.id for c in connections}
        picked = []
        for i, scan in enumerate(self._scans):
            for ts, pos, cid, raw in scan.messages:
                conn = self._by_key.get((i, cid))
                if conn is None or (wanted is not None and conn.id not in wanted):
                    continue
                if (start is not None and ts < start) or (stop is not None and ts >= stop):
                    continue
                picked.append((ts, i, pos, conn, raw))
        picked.sort(key=lambda m: m[:3])
        for ts, _, _, conn, raw in picked:
            yield conn, ts, raw

    def close(self) -> None:
        reader, self._reader = self._reader, None
        if reader is not None:
            reader.close()

    def __enter__(self) -> OpenBag:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _scan_problem(scan: McapScan) -> str | None:
    if scan.problem is None:
        return None
    return (f"{scan.problem}; read {len(scan.messages)} messages"
            + (f" in {scan.chunks} complete chunks" if scan.chunks else "")
            + f" (the first {scan.good_bytes} of {scan.size} bytes)")


def open_bag(bag_dir: Path, files: list[Path] | None = None) -> OpenBag:
    """Open the bag directory ``bag_dir`` (see the module docstring); ``files``: MCAP files to read
    when there is no metadata.yaml (default: every ``*.mcap`` in it)."""
    from rosbags.rosbag2 import Reader

    meta_path = bag_dir / "metadata.yaml"
    if not meta_path.is_file():
        files = sorted(bag_dir.glob("*.mcap")) if files is None else files
        if not files:
            raise BagError(f"{bag_dir}: no metadata.yaml and no .mcap file: not a bag")
        scans = [scan_mcap(f) for f in files]
        problems = [f"{bag_dir}: no metadata.yaml (the recorder did not stop cleanly); read "
                    f"{', '.join(f.name for f in files)} directly"]
        problems += [p for s in scans if (p := _scan_problem(s))]
        return OpenBag(bag_dir, files, {}, scans=scans, problems=problems)

    info = load_metadata(meta_path)
    files = [bag_dir / Path(f).name for f in info["relative_file_paths"]]
    for f in files:
        if not f.is_file():
            raise BagError(f"{f}: no such file (listed in {meta_path})")
        if f.stat().st_size == 0:
            raise BagError(f"{f}: empty file (0 bytes): nothing was recorded into it")
    reader = Reader(bag_dir)
    try:
        reader.open()
    except Exception as exc:  # noqa: BLE001 - rosbags raises ReaderError, KeyError, struct.error...
        if info["storage_identifier"] != "mcap":
            raise BagError(f"{files[0]}: cannot read it: {exc}") from None
        scans = [scan_mcap(f) for f in files]
        problems = [p for s in scans if (p := _scan_problem(s))]
        if not problems:  # the files look whole, yet rosbags could not read the bag
            raise BagError(f"{bag_dir}: cannot read the bag: {exc}") from None
        return OpenBag(bag_dir, files, info, scans=scans, problems=problems)
    return OpenBag(bag_dir, files, info, reader=reader)
