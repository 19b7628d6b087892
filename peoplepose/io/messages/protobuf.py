"""Protobuf messages from an MCAP schema: a FileDescriptorSet (``protoc --descriptor_set_out``)
and a full message name give the message class, made once per schema."""

from __future__ import annotations

import functools
from typing import Any

from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from google.protobuf.message import DecodeError as ProtobufDecodeError
from google.protobuf.message import Message

SCHEMA_ENCODING = "protobuf"
MESSAGE_ENCODING = "protobuf"
PROTOBUF_ERRORS = (ProtobufDecodeError, TypeError, ValueError, KeyError, RuntimeError)
"""What protobuf raises on a descriptor set that does not parse or does not hold a type."""


def _added_in_order(
    pool: descriptor_pool.DescriptorPool, files: list[descriptor_pb2.FileDescriptorProto]
) -> None:
    """Add ``files`` to ``pool``, each after the files it imports (sets need not be sorted)."""
    pending = {f.name: f for f in files}
    added: set[str] = set()

    def add(name: str, seen: tuple[str, ...]) -> None:
        if name in added or name not in pending:
            return
        if name in seen:
            raise ValueError(f"descriptor files import each other ({' -> '.join(seen)})")
        for dependency in pending[name].dependency:
            add(dependency, (*seen, name))
        pool.Add(pending[name])
        added.add(name)

    for name in pending:
        add(name, ())


@functools.lru_cache(maxsize=64)
def message_class(name: str, descriptor_set: bytes) -> type[Message]:
    """The class of message ``name`` in the serialised FileDescriptorSet ``descriptor_set``;
    raises one of PROTOBUF_ERRORS when the set does not parse or lacks ``name``."""
    files = descriptor_pb2.FileDescriptorSet.FromString(descriptor_set)
    pool = descriptor_pool.DescriptorPool()
    _added_in_order(pool, list(files.file))
    cls: type[Message] = message_factory.GetMessageClass(pool.FindMessageTypeByName(name))
    return cls


def field(message: Any, name: str, default: Any) -> Any:
    """Field ``name`` of a protobuf message, or ``default`` when its schema has no such field
    (older versions of a schema lack some) or, for a singular message field, it is not set."""
    described = message.DESCRIPTOR.fields_by_name.get(name)
    if described is None:
        return default
    if described.message_type is not None and not message.HasField(name):
        return default  # HasField raises ValueError for a repeated message field
    return getattr(message, name)
