from .fields import Section, field
from .messages import validation_message
from .schema import file_schema, tidy_schema
from .yaml import Where, check_document, read_yaml

__all__ = [
    "Section",
    "Where",
    "check_document",
    "field",
    "file_schema",
    "read_yaml",
    "tidy_schema",
    "validation_message",
]
