"""Reading recordings, writing outputs, importing frame folders.

``recording`` opens any format (``formats``) and streams synchronised Frames (``sync``,
``decoding``, ``images``, ``discovery``); ``output`` writes MCAP atomically (``mcap``); the
message codecs are in ``messages``; ``importers`` turn folders of frames into MCAP.
"""

from peoplepose.io.discovery import StreamInfo
from peoplepose.io.stored import RawMessage

__all__ = ["RawMessage", "StreamInfo"]
