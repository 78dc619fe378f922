"""A chunk's messages cut out where its message indexes say they are.

An MCAP writer follows each chunk with one Message Index record a channel: the offset, in
the chunk's records, of each of that channel's messages. Where those offsets tile the
records exactly (every record a message, each indexed once, as in every chunk diffobs
writes but the first), :func:`by_index` cuts each channel's messages out at them, in file
order, with the record headers checked in bulk by numpy; walking the records instead
unpacks every header in Python. It checks what it relies on (each indexed record is a
message of the channel that indexes it, the records end to end from the chunk's first byte
to its last) and returns None for anything else, which :mod:`.scan` then walks a record at
a time.
"""

from __future__ import annotations

import struct
from typing import cast

import numpy as np
from mcap.opcode import Opcode

_INDEX_HEAD = struct.Struct("<HI")  # a message index's channel id, its entries' byte length
MESSAGE_HEAD = 1 + 8 + 2 + 4 + 8 + 8  # opcode, length, channel id, sequence, log, publish time
_FIELDS = MESSAGE_HEAD - 9  # of a message record's length, what precedes its data


def by_index(records: bytes, indexes: list[bytes]) -> dict[int, list[bytes]] | None:
    """Each channel's message data in file order; None unless the message index records
    ``indexes`` (their bodies) tile ``records``."""
    parsed = [index_entries(body) for body in indexes]
    if not parsed or any(e is None for e in parsed):
        return None
    entries = cast("list[tuple[int, np.ndarray]]", parsed)  # none is None (checked above)
    ids = [channel_id for channel_id, _ in entries]
    if len(set(ids)) != len(ids):
        return None
    offsets = np.concatenate([e[:, 1] for _, e in entries])
    owners = np.concatenate([np.full(len(e), c, np.int64) for c, e in entries])
    order = np.argsort(offsets, kind="stable")
    raw = np.frombuffer(records, np.uint8)
    found = message_records(raw, offsets[order])
    if found is None:
        return None
    offsets, owners, (opcodes, channels, ends) = (
        offsets[order].astype(np.int64),
        owners[order],
        found,
    )
    if offsets[0] != 0 or ends[-1] != len(raw) or not np.array_equal(offsets[1:], ends[:-1]):
        return None
    if (opcodes != Opcode.MESSAGE).any() or not np.array_equal(channels, owners):
        return None
    out = {}
    for channel_id in ids:
        mine = owners == channel_id
        starts, stops = (offsets[mine] + MESSAGE_HEAD).tolist(), ends[mine].tolist()
        out[channel_id] = [records[a:b] for a, b in zip(starts, stops, strict=True)]
    return out


def index_entries(body: bytes) -> tuple[int, np.ndarray] | None:
    """A message index record's channel id and its entries, one ``(log_time, offset)`` row
    each; None if ``body`` is not one."""
    if len(body) < _INDEX_HEAD.size:
        return None
    channel_id, length = _INDEX_HEAD.unpack_from(body)
    if length % 16 or _INDEX_HEAD.size + length > len(body):
        return None
    entries = np.frombuffer(body, "<u8", count=length // 8, offset=_INDEX_HEAD.size)
    return channel_id, entries.reshape(-1, 2)


def message_records(
    raw: np.ndarray, offsets: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """The opcode, channel id and end of the records at ``offsets`` of a chunk's records
    ``raw``, read as Message records; None if one is cut by the chunk's end or is shorter
    than a message's header."""
    size = len(raw)
    if not len(offsets) or int(offsets.max()) > size - MESSAGE_HEAD:
        return None
    at = offsets.astype(np.int64)
    lengths = raw[at[:, None] + np.arange(1, 9)].copy().view("<u8").ravel()
    if int(lengths.max()) > size or int(lengths.min()) < _FIELDS:
        return None
    channels = raw[at + 9].astype(np.int64) | raw[at + 10].astype(np.int64) << 8
    ends = at + 9 + lengths.astype(np.int64)
    if int(ends.max()) > size:
        return None
    return raw[at], channels, ends
