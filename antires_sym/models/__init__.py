"""Built-in structures."""

from .helicopter import helicopter

__all__ = ["helicopter"]
