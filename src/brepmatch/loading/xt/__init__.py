"""Parasolid XT (text) reading: the parser and the topology/geometry/attribute model."""
