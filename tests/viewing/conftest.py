import threading

import pytest

from brepmatch.loading.part import example_pair, load
from brepmatch.matching.result import to_json, write_json_atomic
from brepmatch.methods import match


@pytest.fixture(scope="session")
def bracket():
    a, b = (load(p) for p in example_pair())
    return a, b, match(a, b, "adjacency")


@pytest.fixture
def matches_file(bracket, tmp_path):
    a, b, m = bracket
    path = tmp_path / "m.json"
    write_json_atomic(to_json(m, a, b), path)
    return path


def serve(server):
    t = threading.Thread(target=server.serve_forever, daemon=True)
    t.start()
    return server
