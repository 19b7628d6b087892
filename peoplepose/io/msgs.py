"""Old path of ``peoplepose.io.messages``, kept while synth/ still imports it from here."""

from peoplepose.io.messages.definitions import PEOPLE_POSE_LIST, Encoding
from peoplepose.io.messages.people import serialize_pose_list

__all__ = ["PEOPLE_POSE_LIST", "Encoding", "serialize_pose_list"]
