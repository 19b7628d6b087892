"""Reading recordings, writing outputs, importing frame folders."""

from peoplepose.io.raw import RawMessage, StreamInfo

__all__ = ["RawMessage", "StreamInfo"]
