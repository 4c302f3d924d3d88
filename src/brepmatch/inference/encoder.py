"""The SB-GCN encoder's forward pass (:class:`brepmatch.learning.model.Encoder`): per-type
input MLPs (faces also read their UV grid with a small CNN, edges their samples), then
residual message passing up the hierarchy (vertex→edge→loop→face), over face adjacency, and
back down (face→loop→edge→vertex). Embeddings are (n, hidden) float32 per type."""

from __future__ import annotations

import numpy as np

from brepmatch.inference.arrays import PartArrays
from brepmatch.inference.ops import conv3x3, layer_norm, linear, scatter_mean, silu
from brepmatch.inference.weights import Params


def mlp(p: Params, prefix: str, x: np.ndarray) -> np.ndarray:
    """Linear → SiLU → Linear with the weights under ``prefix`` (``.0`` and ``.2``)."""
    hidden = silu(linear(x, p[f"{prefix}.0.weight"], p[f"{prefix}.0.bias"]))
    return linear(hidden, p[f"{prefix}.2.weight"], p[f"{prefix}.2.bias"])


def grid_cnn(p: Params, grid: np.ndarray) -> np.ndarray:
    """(F, 7, G, G) UV grids → (F, hidden): two 3 × 3 convolutions, mean pool, linear."""
    g = "encoder.grid.net"
    if grid.shape[0] == 0:
        return np.zeros((0, p[f"{g}.6.weight"].shape[0]), dtype=np.float32)
    x = silu(conv3x3(grid, p[f"{g}.0.weight"], p[f"{g}.0.bias"]))
    x = silu(conv3x3(x, p[f"{g}.2.weight"], p[f"{g}.2.bias"], stride=2))
    return linear(x.mean(axis=(2, 3)), p[f"{g}.6.weight"], p[f"{g}.6.bias"])


def step(p: Params, name: str, h_src: np.ndarray, h_dst: np.ndarray, src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """h_dst + MLP([h_dst, mean of h_src over the incidences src → dst]), layer-normed."""
    agg = scatter_mean(h_src[src], dst, h_dst.shape[0])
    s = f"encoder.steps.{name}"
    out = h_dst + mlp(p, f"{s}.f", np.concatenate([h_dst, agg], axis=1))
    return layer_norm(out, p[f"{s}.norm.weight"], p[f"{s}.norm.bias"])


def edge_vertex_incidences(part: PartArrays) -> tuple[np.ndarray, np.ndarray]:
    """(edge, vertex) index pairs of a part's edge ends, missing ends (-1) left out."""
    ev = part.edge_vertices
    e = np.repeat(np.arange(ev.shape[0]), 2)
    v = ev.reshape(-1)
    ok = v >= 0
    return e[ok], v[ok]


def encode_part(p: Params, part: PartArrays, face_layers: int) -> dict[str, np.ndarray]:
    """Per type (faces, loops, edges, vertices), the part's embeddings (n, hidden)."""
    x = part.x
    h = {
        "faces": mlp(p, "encoder.inp.faces", x["faces"]) + grid_cnn(p, part.grid),
        "loops": mlp(p, "encoder.inp.loops", x["loops"]),
        "edges": mlp(p, "encoder.inp.edges", np.concatenate([x["edges"], part.samples], axis=1)),
        "vertices": mlp(p, "encoder.inp.vertices", x["vertices"]),
    }
    e_of, v_of = edge_vertex_incidences(part)
    loops = np.arange(part.loop_face.shape[0])
    h["edges"] = step(p, "v2e", h["vertices"], h["edges"], v_of, e_of)
    h["loops"] = step(p, "e2l", h["edges"], h["loops"], part.coedge_edge, part.coedge_loop)
    h["faces"] = step(p, "l2f", h["loops"], h["faces"], loops, part.loop_face)
    adj = part.face_adjacency
    for k in range(face_layers):
        h["faces"] = step(p, f"ff{k}", h["faces"], h["faces"], adj[:, 1], adj[:, 0])
    h["loops"] = step(p, "f2l", h["faces"], h["loops"], part.loop_face, loops)
    h["edges"] = step(p, "l2e", h["loops"], h["edges"], part.coedge_loop, part.coedge_edge)
    h["vertices"] = step(p, "e2v", h["edges"], h["vertices"], e_of, v_of)
    return h
