"""Parasolid XT (text) reading: the parser and the topology/geometry/attribute model."""

#: the attribute holding an entity's export id in Onshape's Parasolid files (stable across the
#: versions of one document: what its released pairs' truth is keyed by)
ID_ATTRIBUTE = "BTI/ExportId"
