"""The walk's log as a viewer sees it, for the log and viewer tests: its protobuf messages
decoded with Google's protobuf runtime from the schemas the log itself carries (through
`mcap-protobuf-support`, independently of the Rust `prost` code that wrote them), in the form
Foxglove gives them to its panels (every field present, `google.protobuf.Timestamp` as
`{sec, nsec}`), and Foxglove's message-path rules (`/topic.field[i].sub`) to evaluate a
layout's Plot paths on them."""

import re

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

# Protobuf's time types, which Foxglove shows with `sec` and `nsec` fields.
TIME_TYPES = {"google.protobuf.Timestamp", "google.protobuf.Duration"}


def as_foxglove(message):
    """A decoded protobuf message as a dict in Foxglove's form: every field of its schema,
    defaults included; times as {sec, nsec}; enums as their numbers."""
    descriptor = message.DESCRIPTOR
    if descriptor.full_name in TIME_TYPES:
        return {"sec": message.seconds, "nsec": message.nanos}
    value = {}
    for field in descriptor.fields:
        item = getattr(message, field.name)
        is_message = field.message_type is not None
        if field.is_repeated:
            value[field.name] = [as_foxglove(i) if is_message else i for i in item]
        else:
            value[field.name] = as_foxglove(item) if is_message else item
    return value


def read_decoded(path):
    """The log at `path` read with the `mcap` package and decoded from its own schemas:
    (summary, {topic: [(log time, publish time, message in Foxglove's form)]} in file order,
    {topic: schema}, [(metadata name, record)], [(attachment name, media type, bytes)])."""
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        messages, schemas = {}, {}
        for schema, channel, message, decoded in reader.iter_decoded_messages(
            log_time_order=False
        ):
            messages.setdefault(channel.topic, []).append(
                (message.log_time, message.publish_time, as_foxglove(decoded))
            )
            schemas[channel.topic] = schema
        metadata = [(m.name, dict(m.metadata)) for m in reader.iter_metadata()]
        attachments = [(a.name, a.media_type, bytes(a.data)) for a in reader.iter_attachments()]
    return summary, messages, schemas, metadata, attachments


# A message path as Foxglove's Plot panel takes it: a topic, then `.field` and `[i]` parts
# (the subset of its grammar the layout uses; anything else is refused, not guessed).
PATH = re.compile(r"^(/[A-Za-z0-9_/]+)((?:\.[A-Za-z_][A-Za-z0-9_]*|\[-?\d+\])+)$")
PART = re.compile(r"\.([A-Za-z_][A-Za-z0-9_]*)|\[(-?\d+)\]")


def split_path(path):
    """A message path's topic and its parts (field names and indices)."""
    match = PATH.match(path)
    if match is None:
        raise ValueError(f"{path!r} is not a path of the form /topic.field[i].sub")
    topic, rest = match.groups()
    parts = [name if name else int(index) for name, index in PART.findall(rest)]
    return topic, parts


def evaluate(message, parts, path):
    """The value `parts` of `message` names, as Foxglove resolves it: a field by name, an
    array item by index (negative from the end). A missing field or index is an error."""
    value = message
    for part in parts:
        if isinstance(part, int):
            if not isinstance(value, list) or not -len(value) <= part < len(value):
                raise KeyError(f"{path}: no item [{part}] in {value!r}")
        elif not isinstance(value, dict) or part not in value:
            raise KeyError(f"{path}: no field {part!r}")
        value = value[part]
    return value
