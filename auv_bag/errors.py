"""Errors of the bag core.

Every message names the file (or the interface type) and says what was expected, so the CLI can
print ``error: <message>`` without a traceback.
"""

from __future__ import annotations

from auv_contract.errors import AuvError

__all__ = ["BagError", "TruncatedBagWarning"]


class BagError(AuvError, ValueError):
    """The bag package's root: a bag (or a message type it needs) cannot be written or read.

    Raised for: a missing file, a file that is not MCAP, a bag without messages, an unknown topic
    or message type, a channel without schema, a write after ``close()``, and invalid options.
    """


class TruncatedBagWarning(UserWarning):
    """A bag has no summary/footer (its writer was killed before ``close()``).

    The reader recovers what the writer had flushed (a forward scan of complete records); messages
    after the last flush are lost. Emitted once per truncated file by
    :class:`~auv_bag.reader.BagReader`.
    """
