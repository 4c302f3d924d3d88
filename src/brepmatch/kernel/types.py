"""The kernel's shape type under a name the layers above may use in annotations, so that only
the kernel imports OpenCASCADE."""

from __future__ import annotations

from OCP.TopoDS import TopoDS_Shape

#: an OpenCASCADE shape (solid, compound, face, ...) as the kernel's functions take and return it
Shape = TopoDS_Shape
