"""Carrying references over: the original's names, colours and layers onto the updated part
(:mod:`.attributes`), and answers for a list of references (:mod:`.refs`).

Above :mod:`brepmatch.matching` (it reads matches, never makes them) and below the CLI.
"""
