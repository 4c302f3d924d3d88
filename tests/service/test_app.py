"""The HTTP service: every endpoint, its errors, and a real worker pool."""

from __future__ import annotations

import json

import pytest
from fastapi.testclient import TestClient

from brepmatch.loading.part import example_pair
from brepmatch.service.app import Settings, make_app


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    root = tmp_path_factory.mktemp("root")
    old, new = example_pair()
    (root / "old.step").write_bytes(old.read_bytes())
    (root / "new.step").write_bytes(new.read_bytes())
    with TestClient(make_app(Settings(root=root, max_upload_mb=0.5, timeout_s=120))) as c:
        yield c


def _uploads():
    old, new = example_pair()
    return {"original": ("old.step", old.read_bytes()), "updated": ("new.step", new.read_bytes())}


def test_match_by_upload_and_by_path_agree(client):
    up = client.post("/match", files=_uploads())
    by_path = client.post("/match", data={"original_path": "old.step", "updated_path": "new.step"})
    assert up.status_code == by_path.status_code == 200
    a, b = up.json(), by_path.json()
    assert a["version"] == 4 and a["method"] == "model"
    assert a["faces"] == b["faces"] and a["summary"] == b["summary"]
    exact = client.post("/match", files=_uploads(), data={"method": "exact"}).json()
    assert len(exact["faces"]) < len(a["faces"])


def test_inspect_and_transfer(client):
    got = client.post("/inspect", data={"file_path": "old.step"})
    assert got.status_code == 200 and got.json()["counts"]["faces"] == 11
    refs = json.dumps([{"element": "Face1"}, {"kind": "edges", "index": 0}])
    answers = client.post("/transfer", files=_uploads(), data={"refs": refs}).json()["answers"]
    assert [a["answer"] for a in answers] == ["matched", "matched"]
    step = client.post("/transfer", files=_uploads(), data={"step": "true"})
    assert step.status_code == 200 and step.content.startswith(b"ISO-10303-21")


@pytest.mark.parametrize(
    "path, kwargs, status, words",
    [
        ("/match", {"data": {"original_path": "../etc/passwd", "updated_path": "new.step"}}, 403, "outside"),
        ("/match", {"data": {"original_path": "none.step", "updated_path": "new.step"}}, 404, "no such file"),
        ("/match", {"files": {"original": ("a.step", b"x" * 600_000), "updated": ("b.step", b"y")}}, 413, "larger"),
        ("/match", {"files": {"original": ("a.step", b"not a cad file"), "updated": ("b.step", b"y")}}, 400, "a.step"),
        ("/match", {"data": {"updated_path": "new.step"}}, 422, "either"),
        ("/match", {"data": {"original_path": "old.step", "updated_path": "new.step", "method": "x"}}, 422, "method"),
        ("/transfer", {"data": {"original_path": "old.step", "updated_path": "new.step"}}, 422, "nothing to do"),
        ("/transfer", {"data": {"original_path": "old.step", "updated_path": "new.step", "refs": "[{"}}, 422, "JSON"),
        (
            "/transfer",
            {"data": {"original_path": "old.step", "updated_path": "new.step", "refs": '[{"name": "no"}]'}},
            400,
            "names no entity",
        ),
    ],
)
def test_bad_requests_get_a_4xx_with_one_line(client, path, kwargs, status, words):
    got = client.post(path, **kwargs)
    assert got.status_code == status, got.text
    detail = got.json()["detail"]
    assert isinstance(detail, str) and words in detail and "\n" not in detail


def test_paths_are_refused_without_a_root():
    with TestClient(make_app(Settings())) as c:
        got = c.post("/match", data={"original_path": "/etc/hostname", "updated_path": "/etc/hostname"})
        assert got.status_code == 403 and "without --root" in got.json()["detail"]


def test_openapi_describes_the_endpoints(client):
    paths = client.get("/openapi.json").json()["paths"]
    assert {"/match", "/inspect", "/transfer", "/health"} <= set(paths)


def test_a_worker_pool_serves_concurrent_requests(tmp_path):
    from concurrent.futures import ThreadPoolExecutor

    with TestClient(make_app(Settings(workers=2, timeout_s=120))) as c:
        assert c.get("/health").json()["workers"] == 2
        with ThreadPoolExecutor(4) as ex:
            got = list(ex.map(lambda _: c.post("/match", files=_uploads()), range(6)))
    assert all(r.status_code == 200 for r in got)
    assert len({json.dumps(r.json()["faces"]) for r in got}) == 1
