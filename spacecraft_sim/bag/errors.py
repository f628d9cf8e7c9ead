"""The exceptions of the bag tools: one of its own for each way a path is not a readable bag, and
what the mcap library raises on a damaged or torn file."""

from __future__ import annotations

import struct

from mcap.exceptions import McapError

__all__ = ["BagNotFoundError", "BagUnfinishedError", "BagWriteError", "NotMcapError"]

#: what the mcap library raises on a damaged or torn file (CRCValidationError and
#: UnicodeDecodeError are ValueErrors; a short read of a fixed-size field is a struct.error; a
#: damaged length field inside a record can make it ask for an impossibly large read)
_READ_ERRORS = (McapError, struct.error, ValueError, OSError, MemoryError, OverflowError)


class BagUnfinishedError(RuntimeError):
    """The MCAP file has no summary/footer (writer killed); run :func:`recover_bag`."""


class BagNotFoundError(FileNotFoundError):
    """No bag at the path: nothing there, a folder without its ``.mcap``, not a file or folder."""


class NotMcapError(McapError):
    """The bag's file is not an MCAP at all (empty, another format, no Header record)."""


class BagWriteError(OSError):
    """:func:`recover_bag` cannot write where the recovered bag goes (read-only, no room, ``out``
    holds a bag already); nothing of the original was changed."""


def _describe(exc: BaseException) -> str:
    return str(exc) or type(exc).__name__
