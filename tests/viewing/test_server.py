"""The viewer's scene, server API, review files and the render command."""

import json
import socket
import urllib.error
import urllib.request

import numpy as np
import pytest
from conftest import serve

from brepmatch.cli.main import main
from brepmatch.kernel.mesh import tessellate
from brepmatch.viewing import review as rv
from brepmatch.viewing.scene import scene
from brepmatch.viewing.server import make_server


def test_tessellation_is_tagged_by_entity(bracket):
    a, _, _ = bracket
    m = tessellate(a.shape, a.size())
    assert set(m.triangle_face.tolist()) == set(range(a.counts()["faces"]))
    assert len(m.edge_offsets) == a.counts()["edges"] + 1 and np.all(np.diff(m.edge_offsets) >= 0)
    from brepmatch.features.layout import FACE, VERTEX

    assert np.allclose(m.vertices, a.features.vertex[:, VERTEX["point"]], atol=1e-4)
    # every triangle lies on its face: its corners are inside the face's box
    box = a.features.face[:, FACE["bbox"]]
    lo, hi = box[m.triangle_face, :3] - 1e-3, box[m.triangle_face, 3:] + 1e-3
    corners = m.positions[m.triangles]
    assert np.all((corners >= lo[:, None]) & (corners <= hi[:, None]))


def _get(url):
    with urllib.request.urlopen(url, timeout=10) as r:
        return r.status, r.headers.get("Content-Type"), r.read()


def _post(url, body, token=None, headers=None, raw=None):
    """POST like the viewer's page does: its session token read from the scene."""
    if token is None:
        token = json.loads(_get(url.rsplit("api/", 1)[0] + "api/scene")[2])["token"]
    head = {"Content-Type": "application/json", "X-Brepmatch-Token": token, **(headers or {})}
    req = urllib.request.Request(
        url, data=raw if raw is not None else json.dumps(body).encode(), method="POST", headers=head
    )
    try:
        with urllib.request.urlopen(req, timeout=10) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read())


def test_server_serves_page_scene_and_saves_review(bracket, tmp_path):
    a, b, m = bracket
    path = tmp_path / "review.json"
    review = rv.new_review(a, b, None, "adjacency")
    srv = serve(make_server(scene(a, b, m), port=0, review=review, review_path=str(path)))
    try:
        assert srv.server_address[0] == "127.0.0.1"
        st, ctype, body = _get(srv.url)
        assert st == 200 and "text/html" in ctype and b"viewer.js" in body
        st, ctype, body = _get(srv.url + "static/vendor/three.bundle.min.js")
        assert st == 200 and "javascript" in ctype and len(body) > 100_000
        sc = json.loads(_get(srv.url + "api/scene")[2])
        assert sc["updated"]["counts"] == b.counts()
        assert [r[:2] for r in sc["matches"]["faces"]] == [[x.original, x.updated] for x in m.faces]
        with pytest.raises(urllib.error.HTTPError):
            _get(srv.url + "static/../server.py")
        st, r = _post(srv.url + "api/review", {"kind": "faces", "updated": 0, "verdict": "wrong", "original": 1})
        assert st == 200 and r["summary"]["faces"]["wrong"] == 1
        saved = json.loads(path.read_text())
        assert saved["judgements"]["faces"]["0"] == {"verdict": "wrong", "original": 1}
        st, r = _post(srv.url + "api/review", {"kind": "faces", "updated": 10_000, "verdict": "wrong"})
        assert st == 400 and "out of range" in r["error"]
        st, r = _post(srv.url + "api/review", {"kind": "edges", "updated": 0, "verdict": "missed"})
        assert st == 400
    finally:
        srv.shutdown()
        srv.server_close()


def test_review_files_continue_and_refuse_other_parts(bracket, tmp_path):
    a, b, _ = bracket
    r = rv.new_review(a, b, None, None)
    counts = {"original": a.counts(), "updated": b.counts()}
    rv.judge(r, "edges", 3, "missed", 2, counts)
    rv.judge(r, "faces", 1, "correct", None, counts)
    rv.judge(r, "faces", 1, None, None, counts)
    rv.save_review(r, tmp_path / "r.json")
    back = rv.load_review(tmp_path / "r.json", a, b)
    assert rv.summary(back)["edges"] == {"judged": 1, "correct": 0, "wrong": 0, "extraneous": 0, "missed": 1}
    assert rv.summary(back)["faces"]["judged"] == 0
    from brepmatch.errors import BadInputError

    with pytest.raises(BadInputError, match="another original"):
        rv.load_review(tmp_path / "r.json", b, b)


def test_port_in_use_is_a_clear_error(bracket, capsys, matches_file):
    a, b, _ = bracket
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    s.listen(1)
    port = s.getsockname()[1]
    try:
        code = main(
            [
                "view",
                str(a.path),
                str(b.path),
                "--matches",
                str(matches_file),
                "--port",
                str(port),
                "--no-browser",
                "--quiet",
            ]
        )
    finally:
        s.close()
    assert code == 2 and f"port {port}" in capsys.readouterr().err


def test_matches_for_other_parts_is_refused(bracket, tmp_path, capsys):
    a, b, m = bracket
    from brepmatch.matching.result import to_json, write_json_atomic

    data = to_json(m, a, b)
    data["updated"]["sha256"] = "0" * 64
    write_json_atomic(data, tmp_path / "other.json")
    for cmd in (["view", "--no-browser", "--port", "0"], ["render", "-o", str(tmp_path / "x.png")]):
        code = main([cmd[0], str(a.path), str(b.path), "--matches", str(tmp_path / "other.json"), *cmd[1:]])
        assert code == 2 and "sha256" in capsys.readouterr().err
    assert not (tmp_path / "x.png").exists()


def test_render_writes_a_png_of_the_pair(bracket, matches_file, tmp_path):
    a, b, m = bracket
    out = tmp_path / "pair.png"
    assert (
        main(
            [
                "render",
                str(a.path),
                str(b.path),
                "--matches",
                str(matches_file),
                "-o",
                str(out),
                "--view",
                "iso",
                "--size",
                "600x300",
                "--quiet",
            ]
        )
        == 0
    )
    import matplotlib.image as mpimg

    img = mpimg.imread(out)
    assert img.shape[1] == 600 and img.shape[0] >= 300  # insets add rows under the 600 x 300 picture
    img = img[:300]
    from brepmatch.viewing.colours import UNMATCHED_UPDATED, hex_to_rgb

    red = np.array(hex_to_rgb(UNMATCHED_UPDATED))
    # the right half shows the updated part; added faces (shaded red) appear there only
    reddish = (img[..., 0] > 0.45) & (img[..., 1] < 0.3 * img[..., 0] + 0.05) & (img[..., 2] < 0.3 * img[..., 0] + 0.05)
    n_unmatched = b.counts()["faces"] - len(m.faces)
    assert red[0] > 0.8
    if n_unmatched:
        assert reddish[:, 300:].sum() > 50 and reddish[:, :300].sum() < 0.2 * reddish[:, 300:].sum()


def test_viewer_refuses_other_hosts_foreign_posts_and_big_bodies(bracket, tmp_path):
    """DNS rebinding (another Host), a POST from another page (no token, or another Origin)
    and an oversized body are refused; the review file is untouched by them."""
    a, b, m = bracket
    path = tmp_path / "review.json"
    srv = serve(
        make_server(scene(a, b, m), port=0, review=rv.new_review(a, b, None, "adjacency"), review_path=str(path))
    )
    url = srv.url + "api/review"
    good = {"kind": "faces", "updated": 0, "verdict": "correct"}
    try:
        req = urllib.request.Request(srv.url + "api/scene", headers={"Host": "evil.example:80"})
        with pytest.raises(urllib.error.HTTPError) as e:
            urllib.request.urlopen(req, timeout=10)
        assert e.value.code == 403
        st, r = _post(url, good, token="")
        assert st == 403 and "token" in r["error"]
        st, r = _post(url, good, headers={"Origin": "http://evil.example"})
        assert st == 403 and "cross-origin" in r["error"]
        st, r = _post(url, good, headers={"Host": "evil.example"})
        assert st == 403
        st, r = _post(url, None, raw=b"{" + b" " * 70_000 + b"}")
        assert st == 413
        assert not path.exists()  # nothing was written by the refused requests
        port = srv.server_address[1]
        st, r = _post(url, good, headers={"Origin": f"http://127.0.0.1:{port}"})
        assert st == 200 and json.loads(path.read_text())["judgements"]["faces"]["0"]["verdict"] == "correct"
    finally:
        srv.shutdown()
        srv.server_close()


def test_review_writes_are_serialised(bracket, tmp_path):
    """Judgements posted at once from many threads all land in the file."""
    from concurrent.futures import ThreadPoolExecutor

    a, b, m = bracket
    path = tmp_path / "review.json"
    srv = serve(
        make_server(scene(a, b, m), port=0, review=rv.new_review(a, b, None, "adjacency"), review_path=str(path))
    )
    token = json.loads(_get(srv.url + "api/scene")[2])["token"]
    try:
        n = b.counts()["edges"]
        with ThreadPoolExecutor(8) as ex:
            codes = list(
                ex.map(
                    lambda u: _post(
                        srv.url + "api/review", {"kind": "edges", "updated": u, "verdict": "correct"}, token
                    )[0],
                    range(n),
                )
            )
        assert codes == [200] * n
        assert len(json.loads(path.read_text())["judgements"]["edges"]) == n
    finally:
        srv.shutdown()
        srv.server_close()
