"""Reads a navrec recording with the official MCAP Python reader, checking CRCs, the
header profile, schema encodings, that every schema and message is JSON, and prints the
message count and schema name of every topic."""
import json
import sys

from mcap.reader import make_reader
from mcap.stream_reader import StreamReader

path = sys.argv[1]
with open(path, "rb") as f:
    records = list(StreamReader(f, validate_crcs=True).records)
with open(path, "rb") as f:
    reader = make_reader(f, validate_crcs=True)
    header = reader.get_header()
    assert header.profile == "navrec", header.profile
    summary = reader.get_summary()
    assert summary is not None and summary.statistics is not None
    counts = {}
    schemas = {}
    for schema, channel, message in reader.iter_messages():
        assert schema.encoding == "jsonschema", schema.encoding
        assert channel.message_encoding == "json"
        json.loads(schema.data)
        json.loads(message.data)
        counts[channel.topic] = counts.get(channel.topic, 0) + 1
        schemas[channel.topic] = schema.name
    assert summary.statistics.message_count == sum(counts.values())
print(json.dumps({"records": len(records), "topics": counts, "schemas": schemas}))
