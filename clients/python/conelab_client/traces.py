"""Recorded traces as numpy arrays, from a rig server's answer or straight from its SQLite file.

A rig server (conelab-rigd) stores each finished run's traces in the table `trace_chunks` of its
database (storage/schema.cc): one row per chunk of at most 4096 samples, keyed by (campaign_id,
point_index, replicate, stream, chunk_index), with `columns` (the comma-separated column names
with units, e.g. "t_s,cmd_roll_deg,...") and `samples`. The chunk's `data` BLOB is
(storage/trace_codec.h):

    "CLT1" | uint32 columns | uint32 samples | zlib(byte-shuffled column-major float64)

little endian, where the doubles are stored column by column and then split into byte planes:
all the cells' first (least significant) bytes, then all their second bytes, and so on.

    from conelab_client import read_trace
    trace = read_trace("conelab.db", "cmp-...", point_index=0)    # no server needed
    trace["t_s"], trace["act_roll_deg"]                             # numpy float64 columns

Streams: "platform" (the commanded and actual pose and the legs, every --trace-decimation servo
cycles) and "tilt" (every reading of the inclinometer). Only numpy and the standard library are
needed; numpy is imported when a function is called, so the rest of conelab_client works
without it. The functions keep no state and are safe to call from any thread.
"""

import contextlib
import os
import pathlib
import sqlite3
import struct
import zlib

STREAMS = ("platform", "tilt")

_MAGIC = b"CLT1"
_HEADER = struct.Struct("<4sII")     # magic, columns, samples
_MAX_CELLS = 1 << 26                 # the server's own bound on one chunk (64 M doubles)
_MAX_DEFLATE_RATIO = 1032            # deflate expands at most ~1032:1 (zlib's own bound)


def decode_trace_chunk(blob):
    """Decodes one `trace_chunks.data` BLOB into a float64 array of shape (samples, columns),
    row-major, every value bit for bit as the server stored it.

    blob: bytes (or bytearray / memoryview). Raises ValueError naming what is wrong for anything
    that is not a whole chunk: shorter than its header, another magic (not a conelab trace
    chunk), zero or implausible sizes, compressed data that is corrupt, ends early, holds a
    different number of values than the header says, or is followed by extra bytes. (The
    header's columns and samples are checked against the data's size; read_trace also checks
    them against the chunk's row.) TypeError for something that is not bytes."""
    import numpy as np
    if not isinstance(blob, (bytes, bytearray, memoryview)):
        raise TypeError(f"trace chunk: expected bytes, got {type(blob).__name__}")
    blob = bytes(blob)
    if len(blob) < _HEADER.size:
        raise ValueError(f"trace chunk: {len(blob)} bytes, shorter than its {_HEADER.size}-byte "
                         "header (truncated)")
    magic, columns, samples = _HEADER.unpack_from(blob)
    if magic != _MAGIC:
        raise ValueError(f"trace chunk: magic {magic!r}, expected {_MAGIC!r} (not a conelab "
                         "trace chunk)")
    if columns == 0 or samples == 0 or columns * samples > _MAX_CELLS:
        raise ValueError(f"trace chunk: implausible size, {columns} columns x {samples} samples")
    cells = columns * samples
    if cells * 8 > (len(blob) - _HEADER.size) * _MAX_DEFLATE_RATIO + 64:
        raise ValueError(f"trace chunk: {columns} x {samples} values cannot come out of "
                         f"{len(blob) - _HEADER.size} bytes of compressed data (truncated?)")
    inflater = zlib.decompressobj()
    try:
        # At most one byte more than expected: enough to tell "too much", never a huge buffer.
        plain = inflater.decompress(blob[_HEADER.size:], cells * 8 + 1)
    except zlib.error as e:
        raise ValueError(f"trace chunk: corrupt compressed data ({e})") from None
    if len(plain) > cells * 8:
        raise ValueError(f"trace chunk: holds more than the {columns} x {samples} values its "
                         "header says")
    if not inflater.eof:
        raise ValueError("trace chunk: compressed data ends before its end and checksum "
                         f"(truncated; {len(plain)} of {cells * 8} bytes decoded)")
    if len(plain) != cells * 8:
        raise ValueError(f"trace chunk: holds {len(plain)} bytes, its header says "
                         f"{columns} x {samples} doubles ({cells * 8} bytes)")
    if inflater.unused_data:
        raise ValueError(f"trace chunk: {len(inflater.unused_data)} bytes after its compressed "
                         "data")
    # Byte plane b holds byte b of every cell; cell = column * samples + row.
    planes = np.frombuffer(plain, dtype=np.uint8).reshape(8, cells)
    values = np.ascontiguousarray(planes.T).view("<f8").reshape(columns, samples)
    return np.ascontiguousarray(values.T, dtype=np.float64)


def records(columns, values):
    """A numpy structured array, one float64 field per column name (with its unit, as the server
    names it: "t_s", "act_roll_deg", ...), from values of shape (samples, len(columns))."""
    import numpy as np
    values = np.asarray(values, dtype=np.float64).reshape(-1, len(columns))
    out = np.empty(len(values), dtype=[(name, np.float64) for name in columns])
    for i, name in enumerate(columns):
        out[name] = values[:, i]
    return out


def read_trace(db_path, campaign_id, point_index, replicate=0, stream="platform", decimation=1):
    """One finished run's recorded stream, read straight from a rig server's SQLite file: a numpy
    structured array with one float64 field per column (what RigClient.trace(...,
    as_numpy=True) gives for the same arguments, bit for bit, every `decimation`-th sample).

    The file is opened read-only; a running server may keep writing it. Runs still in progress
    have no chunks here yet. Raises FileNotFoundError for a missing file, ValueError for a file
    that is not a conelab database, a bad stream or decimation, or chunks that are missing,
    disagree on their columns or sizes, or do not decode (decode_trace_chunk), and LookupError
    when the run has no such trace."""
    if stream not in STREAMS:
        raise ValueError(f"stream must be one of {', '.join(STREAMS)}, got {stream!r}")
    if not isinstance(decimation, int) or decimation < 1:
        raise ValueError(f"decimation must be an integer >= 1, got {decimation!r}")
    if not os.path.isfile(db_path):
        raise FileNotFoundError(f"no database file {db_path!r}")
    uri = pathlib.Path(db_path).resolve().as_uri() + "?mode=ro"
    try:
        with contextlib.closing(sqlite3.connect(uri, uri=True)) as db:
            rows = db.execute(
                "SELECT chunk_index, columns, samples, data FROM trace_chunks WHERE "
                "campaign_id = ? AND point_index = ? AND replicate = ? AND stream = ? "
                "ORDER BY chunk_index", (campaign_id, point_index, replicate, stream)).fetchall()
    except sqlite3.DatabaseError as e:   # not a database, or no trace_chunks table
        raise ValueError(f"{db_path}: not a readable conelab database ({e})") from None
    where = f"{stream} trace of campaign {campaign_id!r} point {point_index} replicate {replicate}"
    if not rows:
        raise LookupError(f"no {where} in {db_path}")
    trace = records(rows[0][1].split(","), _join_chunks(rows, where))
    return trace if decimation == 1 else trace[::decimation].copy()


def _join_chunks(rows, where):
    """The values of a run's chunk rows (chunk_index, columns, samples, data) in order, each
    checked against its place, its row's columns and sample count."""
    import numpy as np
    names = rows[0][1].split(",")
    parts = []
    for expected, (chunk_index, columns, samples, data) in enumerate(rows):
        if chunk_index != expected:
            raise ValueError(f"{where}: chunk {expected} is missing (found {chunk_index} next)")
        if columns != rows[0][1]:
            raise ValueError(f"{where}: chunk {chunk_index} has columns {columns!r}, chunk 0 "
                             f"{rows[0][1]!r}")
        try:
            values = decode_trace_chunk(data)
        except (TypeError, ValueError) as e:
            raise ValueError(f"{where}, chunk {chunk_index}: {e}") from None
        if values.shape != (samples, len(names)):
            raise ValueError(f"{where}, chunk {chunk_index}: decodes to {values.shape[0]} x "
                             f"{values.shape[1]} values, its row says {samples} samples of "
                             f"{len(names)} columns")
        parts.append(values)
    return np.concatenate(parts)
