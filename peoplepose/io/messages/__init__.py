"""ROS messages: definitions and typestores, CDR / ROS 1 primitives, and one codec per message
type the package reads or writes every frame (people, images, annotations, sensor)."""
