"""Re-export of :class:`hybridverify.source_map.SourceMap` (moved to a leaf so that the schema
module can locate errors in every kind of data file)."""

from hybridverify.source_map import SourceMap

__all__ = ["SourceMap"]
