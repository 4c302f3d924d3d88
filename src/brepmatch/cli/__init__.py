"""The ``brepmatch`` command line."""
