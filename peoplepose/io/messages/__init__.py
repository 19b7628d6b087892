"""ROS messages: definitions and typestores, CDR / ROS 1 primitives, and one codec per message
type the package reads or writes every frame (people, images, annotations, sensor); and the
Foxglove SDK's images and annotations in protobuf or JSON (foxglove, foxglove_annotations)."""
