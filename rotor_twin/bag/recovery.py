"""Repair damaged bags so that every rosbag2 tool opens them: metadata and an indexed MCAP.

What the reader already does by itself (:mod:`rotor_twin.bag.reader`), and what repair adds:

=====================================  =====================================================
damage                                 reading / :func:`repair_bag`
=====================================  =====================================================
``metadata.yaml`` missing/unreadable   topics, types, QoS, counts and time range rebuilt from
                                       the MCAP channels, schemas and (scanned) messages;
                                       repair writes a fresh ``metadata.yaml``
MCAP without summary (killed writer)   scanned record by record, every whole chunk kept;
                                       repair rewrites the file indexed
truncated MCAP                         scan stops at the cut, the report gives its byte
                                       offset; repair rewrites what precedes it, indexed
corrupt chunk (CRC, decompression)     skipped (or, ``on_corrupt_chunk="stop"``, the end of
                                       the read); its message count, from the message
                                       indexes, is reported; repair drops it
empty bag / not a bag                  one-line :class:`~rotor_twin.bag.errors.BagError`
=====================================  =====================================================

A repaired file keeps every surviving message byte for byte with its log and publish times,
its channel's topic, type, embedded definition and offered QoS. The damaged original is kept
next to it as ``<file>.damaged`` (and an old ``metadata.yaml`` as ``metadata.yaml.orig``), and
the new ``metadata.yaml`` records in ``custom_data`` that the bag was repaired, why, and
whether any message was lost, so a later read of the repaired bag still says so.
"""
from __future__ import annotations

import dataclasses
import os
import shutil
from pathlib import Path
from typing import Any

from rotor_twin.bag.errors import BagError, UnsupportedBagError
from rotor_twin.bag.interfaces import ReadReport
from rotor_twin.bag.metadata import (
    METADATA_FILE,
    REPAIR_KEY,
    REPAIR_LOSSLESS_KEY,
    STATE_KEY,
    STATE_REPAIRED,
    FileEntry,
    TopicEntry,
    bag_metadata,
    write_metadata,
)
from rotor_twin.bag.reader import BagReader, open_bag
from rotor_twin.bag.storage_mcap import McapSource
from rotor_twin.bag.storage_sqlite3 import SqliteSalvage
from rotor_twin.bag.typestore import jazzy_typestore
from rotor_twin.bag.writer import BagWriter


def _metadata_of(bag: BagReader, custom: dict[str, str]) -> dict[str, Any]:
    """rosbag2 metadata for an open bag, from what its storage files actually hold."""
    topics = [TopicEntry(t.name, t.msgtype, t.qos_profiles, t.type_hash, t.message_count)
              for t in bag.topics.values()]
    src = bag._source
    if isinstance(src, McapSource):
        files = [FileEntry(f.name, f.start_ns or 0, f.end_ns or 0, sum(f.counts.values()))
                 for f in src.files]
    else:  # sqlite3: rosbags gives no per-file split of the counts
        assert src is not None
        names = src.files if bag.meta is None else [Path(x).name for x in bag.meta.files]
        files = [FileEntry(n, bag.start_ns or 0, bag.end_ns or 0,
                           bag.message_count if k == 0 else 0) for k, n in enumerate(names)]
    return bag_metadata(bag.storage, files, topics, custom or None)


def rebuild_metadata(path: str | os.PathLike[str]) -> dict[str, Any]:
    """The ``metadata.yaml`` content (rosbag2 v9) rebuilt from a bag's storage file(s)."""
    with open_bag(path) as bag:
        custom = dict(bag.meta.custom) if bag.meta is not None else {}
        return _metadata_of(bag, custom)


def _drain(bag: BagReader) -> ReadReport:
    for _ in bag.messages():
        pass
    rep = bag.report
    return dataclasses.replace(rep, topics=dict(rep.topics), issues=list(rep.issues))


def copy_bag(src: BagReader, dst: str | os.PathLike[str],
             custom_data: dict[str, str] | None = None) -> ReadReport:
    """Write every message ``src`` can read into a new, indexed bag at ``dst``.

    Raw bytes, log and publish times, topics, types, definitions and offered QoS are kept.
    Returns the report of the read of ``src``.
    """
    with BagWriter(dst, flush_period_s=60.0, background_flush=False,
                   custom_data=custom_data) as w:
        for t in src.topics.values():
            # keep the bag's own definition; without one, the Jazzy one if the type is
            # standard, else an empty schema (the type name survives, decoding needs the type)
            msgdef = t.msgdef or (None if t.msgtype in jazzy_typestore().types else "")
            w.add_topic(t.name, t.msgtype, t.qos, msgdef=msgdef,
                        type_hash=t.type_hash or None,
                        msgdef_encoding=("ros2idl" if t.msgdef_encoding in ("ros2idl", "omgidl")
                                         else "ros2msg"),
                        offered_qos_profiles=t.qos_profiles or None)
        for m in src.messages():
            w.write(m.topic, m.timestamp_ns, m.raw, publish_time_ns=m.publish_time_ns)
    rep = src.report
    return dataclasses.replace(rep, topics=dict(rep.topics), issues=list(rep.issues))


def _aside(path: Path, suffix: str) -> Path:
    """``path`` + ``suffix``, numbered if that name is taken."""
    out = path.with_name(path.name + suffix)
    k = 1
    while out.exists():
        out = path.with_name(f"{path.name}{suffix}.{k}")
        k += 1
    return out


def _repair_custom(custom: dict[str, str], report: ReadReport) -> dict[str, str]:
    return {**custom, STATE_KEY: STATE_REPAIRED,
            REPAIR_KEY: report.problem or "no problem found",
            REPAIR_LOSSLESS_KEY: "true" if report.complete else "false"}


def repair_bag(path: str | os.PathLike[str], *, output: str | os.PathLike[str] | None = None,
               reindex: bool = True) -> ReadReport:
    """Make a damaged bag readable by every rosbag2 tool; return what the read found.

    With ``output``, a new bag is written there (indexed MCAP + ``metadata.yaml``) and the
    original is left untouched. Without it the bag is repaired in place: each MCAP file that
    has no summary or is damaged is rewritten indexed from its surviving messages (if
    ``reindex``; the original is kept as ``<file>.damaged``), and ``metadata.yaml`` is
    rebuilt from the files (an existing one is kept as ``metadata.yaml.orig``).

    The returned :class:`~rotor_twin.bag.interfaces.ReadReport` describes the bag *before* the
    repair: how many messages survived and what was wrong. Raises a one-line ``BagError`` for
    what cannot be repaired (not a bag, no messages at all, compressed bags in place).
    """
    p = Path(path)
    if output is not None:
        with open_bag(p) as bag:
            custom = dict(bag.meta.custom) if bag.meta is not None else {}
            probe = bag._new_report()
            report = copy_bag(bag, output, _repair_custom(custom, probe))
        if report.problem != probe.problem or report.complete != probe.complete:
            # damage found only while reading (a corrupt chunk of an indexed file)
            meta_path = Path(output)
            with open_bag(meta_path) as fixed:
                meta = _metadata_of(fixed, _repair_custom(custom, report))
            write_metadata(meta_path, meta)
        return report

    bag_dir = p if p.is_dir() else p.parent
    if p.is_file() and not (bag_dir / METADATA_FILE).exists():
        target = p  # a lone storage file: its directory becomes the bag
    else:
        target = bag_dir
    with open_bag(target) as bag:
        if bag.meta is not None and bag.meta.compression_mode:
            raise UnsupportedBagError(f"{bag_dir}: in-place repair of a "
                                      f"{bag.meta.compression_mode}-compressed bag is not "
                                      "supported: pass output= to write a repaired copy")
        if isinstance(bag._source, SqliteSalvage):
            raise UnsupportedBagError(f"{bag_dir}: in-place repair of a damaged sqlite3 bag is "
                                      "not supported: pass output= to write the salvaged "
                                      "messages into a new (MCAP) bag")
        report = _drain(bag)
        custom = dict(bag.meta.custom) if bag.meta is not None else {}
        damaged = []
        if reindex and isinstance(bag._source, McapSource):
            damaged = [f.path for f in bag._source.files
                       if not f.indexed or not f.complete or f.read_damaged]
    for fpath in damaged:
        tmp = bag_dir / f".repair-{fpath.stem}"
        if tmp.exists():
            shutil.rmtree(tmp)
        try:
            with open_bag(fpath) as one:
                copy_bag(one, tmp)
        except BagError:
            if tmp.exists():
                shutil.rmtree(tmp)
            raise
        os.replace(fpath, _aside(fpath, ".damaged"))
        os.replace(tmp / f"{tmp.name}_0.mcap", fpath)
        shutil.rmtree(tmp)
    meta_file = bag_dir / METADATA_FILE
    if meta_file.exists():
        orig = bag_dir / (METADATA_FILE + ".orig")
        if orig.exists():
            meta_file.unlink()
        else:
            os.replace(meta_file, orig)
    with open_bag(target) as fixed:
        meta = _metadata_of(fixed, _repair_custom(custom, report))
    write_metadata(bag_dir, meta)
    return report


__all__ = ["copy_bag", "rebuild_metadata", "repair_bag"]
