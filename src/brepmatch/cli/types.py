"""The types the command modules share: argparse's sub-parser collection."""

from __future__ import annotations

import argparse

#: what ``ArgumentParser.add_subparsers()`` returns; each command adds its parser to it
Subparsers = argparse._SubParsersAction[argparse.ArgumentParser]
