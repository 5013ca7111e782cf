"""Schema checks compiled ahead of time, one module per schema: see
:mod:`rearrange.io.compile_schemas`, which writes them.  They raise the exception below
(the name of fastjsonschema's class), so that importing them imports no library."""
from __future__ import annotations

from typing import Any


class JsonSchemaValueException(ValueError):
    """A document that does not conform to the schema."""

    def __init__(self, message: str, value: Any = None, name: Any = None,
                 definition: Any = None, rule: Any = None) -> None:
        super().__init__(message)
        self.message, self.value, self.name = message, value, name
        self.definition, self.rule = definition, rule


JsonSchemaValuesException = JsonSchemaValueException
