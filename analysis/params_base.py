"""What every section's parameter schema shares: the frozen, strict base model and common field types.

Each stage's schema lives beside its code (``analysis/<package>/params.py``) and
imports only this module, never :mod:`analysis.params` (the loader), so editing
one stage's schema changes the dependencies of that stage alone.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field

__all__ = ["Channel", "Section"]

#: A ``[joint, plane]`` pair; YAML has lists, not tuples, so this one field type is not strict.
Channel = Annotated[tuple[str, str], Field(strict=False)]


class Section(BaseModel):
    """Base of every section's schema: unknown keys are refused, types are strict, the object is frozen."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)
