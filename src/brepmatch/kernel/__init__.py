"""The thin OpenCASCADE wrapper: the only package that imports OCP. Everything it returns is
plain Python data or numpy arrays, except the sub-shape handles kept in ``ShapeIndex``."""
