from .fields import Section, field
from .keys import Key, Named, format_key, parse_key, resolve_key, set_key
from .messages import validation_message
from .schema import file_schema, tidy_schema
from .yaml import Where, check_document, read_yaml

__all__ = [
    "Key",
    "Named",
    "Section",
    "Where",
    "check_document",
    "field",
    "file_schema",
    "format_key",
    "parse_key",
    "read_yaml",
    "resolve_key",
    "set_key",
    "tidy_schema",
    "validation_message",
]
