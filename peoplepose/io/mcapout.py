"""Old path of ``peoplepose.io.output``, kept while synth/ still imports it from here."""

from peoplepose.io.output import AtomicMcapWriter

__all__ = ["AtomicMcapWriter"]
