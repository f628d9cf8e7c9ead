"""Reading the messages of a finished bag in log-time order, chunk by chunk."""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator

from mcap.exceptions import McapError

from .errors import BagUnfinishedError
from .metadata import _resolve
from .scan import _read_summary

__all__ = ["read_messages"]


def read_messages(
    path: str | os.PathLike[str], topics: Iterable[str] | None = None
) -> Iterator[tuple[str, str, int, bytes]]:
    """Yield ``(topic, type_name, log_time_ns, cdr_bytes)`` in log-time order.

    Equal log times keep file order (chunk order, then record order within the chunk).

    Needs a finished file (raises :class:`BagUnfinishedError` otherwise; see :func:`recover_bag`).
    Chunks are read lazily (:meth:`mcap.reader.SeekingReader.iter_messages`): a chunk is
    decompressed and CRC-checked only when its first message is due.
    """
    _, mcap_path = _resolve(path)
    wanted = None if topics is None else set(topics)
    with open(mcap_path, "rb") as f:
        s = _read_summary(f, mcap_path.stat().st_size)
        if s is None:
            raise BagUnfinishedError(f"{mcap_path} is unfinished (no footer); run recover_bag() first")
        try:
            for schema, channel, m in s.reader.iter_messages(topics=wanted, log_time_order=True):
                yield channel.topic, schema.name if schema is not None else "", m.log_time, m.data
        except (MemoryError, OverflowError) as exc:  # the library trusts a damaged length field
            raise McapError(f"{mcap_path}: a record asks for an impossible read ({exc!r})") from exc
