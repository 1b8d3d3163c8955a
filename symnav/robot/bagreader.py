"""Reading the raw messages of a ROS 2 bag, MCAP or sqlite3, finished or cut short (docs/robot.md, "ROS 2 bags").

A bag is a rosbag2 folder (``metadata.yaml`` beside its ``.mcap`` or ``.db3`` files, as ``ros2 bag record``
writes it), a bare ``.mcap`` file, or the folder of a recording whose process died (``.mcap`` files, no
``metadata.yaml``). MCAP is read as a stream, record after record, by the ``mcap`` library's
:class:`~mcap.stream_reader.StreamReader`, which needs neither the footer nor the summary: a file that ends
early yields every message up to its last complete chunk, and :attr:`Bag.finished` says whether the footer
came. sqlite3 is read with ``rosbags``. Messages come out in the order of the file, undecoded
(:mod:`symnav.robot.rosmsg` decodes them).
"""

from __future__ import annotations

import struct
from collections.abc import Iterator
from pathlib import Path
from typing import NamedTuple

import yaml
from mcap.exceptions import EndOfFile, McapError
from mcap.records import Channel, Footer, Message, Schema
from mcap.stream_reader import StreamReader

from symnav.errors import SymnavError


class RawMessage(NamedTuple):
    topic: str
    msgtype: str  # e.g. sensor_msgs/msg/Image
    log_ns: int  # the time the recorder received it
    data: bytes  # CDR


class Bag:
    """One ROS 2 bag at ``path`` (module docstring); :meth:`messages` reads it from the start each time."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.metadata: dict | None = None
        if self.path.is_file():
            if self.path.suffix != ".mcap":
                raise SymnavError(f"bag '{self.path}' is a file but not .mcap; pass an .mcap file or a rosbag2 "
                                  "folder (metadata.yaml beside .mcap or .db3 files).")
            self.files, self.storage = [self.path], "mcap"
        elif self.path.is_dir():
            self.files, self.storage = self._folder_files()
        else:
            raise SymnavError(f"bag '{self.path}' does not exist; pass a rosbag2 folder or an .mcap file.")
        self.finished = True  # False once a read of an MCAP file has ended before its footer

    def _folder_files(self) -> tuple[list[Path], str]:
        meta_path = self.path / "metadata.yaml"
        if meta_path.is_file():
            try:
                info = yaml.safe_load(meta_path.read_text())["rosbag2_bagfile_information"]
                names = info["relative_file_paths"]
                storage = str(info["storage_identifier"])
            except (yaml.YAMLError, KeyError, TypeError) as exc:
                raise SymnavError(f"bag '{self.path}' has a metadata.yaml that is not rosbag2's ({exc}); restore it, "
                                  "or delete it and run `ros2 bag reindex` on the folder.") from None
            self.metadata = info
            files = [self.path / name for name in names]
            missing = [str(f) for f in files if not f.is_file()]
            if missing:
                raise SymnavError(f"bag '{self.path}' lacks {', '.join(missing)}, which its metadata.yaml lists; "
                                  "copy the whole bag folder.")
            if storage not in ("mcap", "sqlite3"):
                raise SymnavError(f"bag '{self.path}' is stored as '{storage}'; symnav reads mcap and sqlite3 bags "
                                  "(`ros2 bag convert` makes one).")
            return files, storage
        mcaps = sorted(self.path.glob("*.mcap"))
        if mcaps:
            return mcaps, "mcap"
        if list(self.path.glob("*.db3")):
            raise SymnavError(f"bag '{self.path}' is sqlite3 without metadata.yaml; run `ros2 bag reindex "
                              f"{self.path}` to write it, then replay.")
        raise SymnavError(f"folder '{self.path}' holds no bag (no metadata.yaml, no .mcap file) and no "
                          "recording.npz; pass a ROS 2 bag or a symnav recording.")

    @property
    def custom_data(self) -> dict:
        """``metadata.yaml``'s ``custom_data`` (empty without one)."""
        return dict((self.metadata or {}).get("custom_data") or {})

    def messages(self, topics: set[str] | None = None) -> Iterator[RawMessage]:
        """Every message (of ``topics``, if given) in file order."""
        self.finished = True
        if self.storage == "sqlite3":
            yield from self._sqlite_messages(topics)
            return
        for file in self.files:
            yield from self._mcap_messages(file, topics)

    def _mcap_messages(self, file: Path, topics: set[str] | None) -> Iterator[RawMessage]:
        schemas: dict[int, str] = {}
        channels: dict[int, tuple[str, str]] = {}
        footer = False
        with file.open("rb") as f:
            try:
                for record in StreamReader(f, validate_crcs=True, record_size_limit=1 << 31).records:
                    if isinstance(record, Message):
                        topic, msgtype = channels.get(record.channel_id, ("", ""))
                        if not topic:
                            raise SymnavError(f"bag file '{file}' has a message on channel {record.channel_id}, "
                                              "which it never declared: the file is corrupt; record it again.")
                        if topics is None or topic in topics:
                            yield RawMessage(topic, msgtype, record.log_time, record.data)
                    elif isinstance(record, Channel):
                        channels[record.id] = (record.topic, schemas.get(record.schema_id, ""))
                    elif isinstance(record, Schema):
                        schemas[record.id] = record.name
                    elif isinstance(record, Footer):
                        footer = True
            except EndOfFile:
                footer = False
            except (McapError, ValueError, struct.error, UnicodeDecodeError, MemoryError) as exc:
                raise SymnavError(f"bag file '{file}' is corrupt ({type(exc).__name__}: {exc}); it is not an MCAP "
                                  "file symnav can read: record it again.") from None
        if not footer:
            self.finished = False
            if self.metadata is not None:
                raise SymnavError(
                    f"bag file '{file}' is truncated: it ends before its footer, though metadata.yaml says the "
                    "recording was closed; copy it again, or delete metadata.yaml to recover the frames before the "
                    "cut."
                )

    def _sqlite_messages(self, topics: set[str] | None) -> Iterator[RawMessage]:
        import sqlite3

        import apsw
        from rosbags.rosbag2 import Reader
        from rosbags.rosbag2.errors import ReaderError

        try:
            with Reader(self.path) as reader:
                wanted = [c for c in reader.connections if topics is None or c.topic in topics]
                for connection, ns, data in reader.messages(connections=wanted):
                    yield RawMessage(connection.topic, connection.msgtype, ns, bytes(data))
        except (ReaderError, sqlite3.Error, apsw.Error) as exc:
            raise SymnavError(f"bag '{self.path}' cannot be read as sqlite3 ({exc}); it is corrupt: record it "
                              "again.") from None
