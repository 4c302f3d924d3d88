"""Analytic surfaces and curves in numpy: evaluation, normals, and canonical parameters.

Parametrisations follow OpenCASCADE's (``ElSLib``/``ElCLib``) so that a (u, v) from the kernel
gives the same point here. A frame is (location, x, y, z) as rows; ``h`` below is the frame's
handedness, +1 when z = x × y. The natural normal is D1U × D1V; multiply by -1 for a REVERSED
face to get the outward normal of the material.
"""

from __future__ import annotations

import numpy as np

PLANE, CYLINDER, CONE, SPHERE, TORUS = 0, 1, 2, 3, 4
LINE, CIRCLE, ELLIPSE = 0, 1, 2


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v), where=n > 1e-300)


#: components of a unit direction this small do not decide its sign (about 0.006°): a motion
#: estimated to 1e-5 rad, or an axis written a hair off, must not flip a direction along an
#: axis (it did at 1e-7, and the model then saw those faces and edges turned around)
SIGN_TOL = 1e-4


def handedness(frame: np.ndarray) -> np.ndarray:
    """+1 where the frame's z equals x × y, -1 where it is the opposite (indirect frame)."""
    z = np.cross(frame[..., 1, :], frame[..., 2, :])
    return np.where(np.einsum("...i,...i->...", z, frame[..., 3, :]) >= 0, 1.0, -1.0)


def sign_normalise(d: np.ndarray, tol: float = SIGN_TOL) -> np.ndarray:
    """Flip directions (…, 3) so that their first component larger than ``tol`` in magnitude is
    positive: a line's direction then has one canonical sign. Zero vectors stay zero."""
    big = np.abs(d) > tol
    first = np.argmax(big, axis=-1)
    lead = np.take_along_axis(d, first[..., None], axis=-1)[..., 0]
    sign = np.where(lead < 0, -1.0, 1.0)
    return d * sign[..., None]


def surface_points(
    code: int, frame: np.ndarray, radii: np.ndarray, angle: np.ndarray, u: np.ndarray, v: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Points and natural unit normals of k analytic surfaces of one type ``code``.

    frame (k, 4, 3), radii (k, 2), angle (k,), u and v (k, m). Returns (k, m, 3) twice.
    """
    loc, x, y, z = (frame[:, i, None, :] for i in range(4))
    h = handedness(frame)[:, None, None]
    uu, vv = u[..., None], v[..., None]
    if code == PLANE:
        p = loc + uu * x + vv * y
        n = np.broadcast_to(np.cross(x, y), p.shape)
        return p, _unit(np.array(n))
    rho = np.cos(uu) * x + np.sin(uu) * y
    r = radii[:, 0, None, None]
    if code == CYLINDER:
        return loc + r * rho + vv * z, h * rho
    if code == CONE:
        a = angle[:, None, None]
        p = loc + (r + vv * np.sin(a)) * rho + vv * np.cos(a) * z
        return p, h * (np.cos(a) * rho - np.sin(a) * z)
    if code == SPHERE:
        q = np.cos(vv) * rho + np.sin(vv) * z
        return loc + r * q, h * q
    if code == TORUS:
        rm = radii[:, 1, None, None]
        q = np.cos(vv) * rho + np.sin(vv) * z
        return loc + r * rho + rm * q, h * q
    raise ValueError(f"surface code {code} is not analytic")


def surface_normals_at(
    code: np.ndarray, frame: np.ndarray, radii: np.ndarray, angle: np.ndarray, points: np.ndarray
) -> np.ndarray:
    """Natural unit normals of analytic surfaces at points lying on them: one point per row.

    code (k,), frame (k, 4, 3), radii (k, 2), angle (k,), points (k, 3). Rows whose surface is
    not analytic come back as zeros.
    """
    loc, x, y, z = (frame[:, i, :] for i in range(4))
    h = handedness(frame)[:, None]
    d = points - loc
    radial = _unit(d - np.einsum("ki,ki->k", d, z)[:, None] * z)
    out = np.zeros_like(points)
    m = code == PLANE
    out[m] = _unit(np.cross(x[m], y[m]))
    m = code == CYLINDER
    out[m] = h[m] * radial[m]
    m = code == CONE
    a = angle[m][:, None]
    out[m] = h[m] * (np.cos(a) * radial[m] - np.sin(a) * z[m])
    m = code == SPHERE
    out[m] = h[m] * _unit(d[m])
    m = code == TORUS
    tube = loc[m] + radii[m, 0, None] * radial[m]
    out[m] = h[m] * _unit(points[m] - tube)
    return out


def surface_distance(code: int, frame: np.ndarray, radii: np.ndarray, angle: float, points: np.ndarray) -> np.ndarray:
    """Unsigned distance (m,) from points (m, 3) to one analytic surface (its untrimmed extent)."""
    loc, z = frame[0], frame[3]
    d = points - loc
    axial = d @ z
    if code == PLANE:
        return np.abs(d @ _unit(np.cross(frame[1], frame[2])))
    radial = np.linalg.norm(d - axial[:, None] * z, axis=1)
    if code == CYLINDER:
        return np.abs(radial - radii[0])
    if code == SPHERE:
        return np.abs(np.linalg.norm(d, axis=1) - radii[0])
    if code == TORUS:
        return np.abs(np.hypot(radial - radii[0], axial) - radii[1])
    if code == CONE:
        # distance in the (radial, axial) half-plane to the generating line through the apex
        apex_axial = -radii[0] / np.tan(angle)
        s = np.array([np.sin(angle), np.cos(angle)])  # along the generator (radial, axial)
        w = np.stack([radial, axial - apex_axial], axis=1)
        along = w @ s
        return np.linalg.norm(w - along[:, None] * s, axis=1)
    raise ValueError(f"surface code {code} is not analytic")


def canonical_surface_params(
    code: np.ndarray, frame: np.ndarray, radii: np.ndarray, angle: np.ndarray, ref: np.ndarray
) -> np.ndarray:
    """(k, 9) canonical parameters: direction (3), point (3), radius, minor radius, angle.

    The direction is the plane normal or the axis, sign-normalised. The point is unique to the
    surface: for planes the foot of ``ref`` (3,) on the plane, for cylinders the axis point
    nearest ``ref``, for cones the apex, for spheres and tori the centre. Cones carry their
    semi-angle and no radius (a radius depends on where the frame sits). Free-form rows are 0.
    """
    k = len(code)
    out = np.zeros((k, 9))
    loc, z = frame[:, 0], frame[:, 3]
    analytic = code <= TORUS
    out[analytic, 0:3] = sign_normalise(z[analytic])
    d = ref[None, :] - loc
    m = code == PLANE
    out[m, 3:6] = ref - np.einsum("ki,ki->k", d[m], z[m])[:, None] * z[m]
    m = code == CYLINDER
    out[m, 3:6] = loc[m] + np.einsum("ki,ki->k", d[m], z[m])[:, None] * z[m]
    out[m, 6] = radii[m, 0]
    m = code == CONE
    out[m, 3:6] = loc[m] - (radii[m, 0] / np.tan(angle[m]))[:, None] * z[m]
    out[m, 8] = np.abs(angle[m])
    m = (code == SPHERE) | (code == TORUS)
    out[m, 3:6] = loc[m]
    out[m, 6:8] = radii[m]
    return out


def curve_points(code: int, frame: np.ndarray, radii: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Points and unit tangents of k analytic curves of one type at parameters t (k, m)."""
    loc, x, y, z = (frame[:, i, None, :] for i in range(4))
    tt = t[..., None]
    if code == LINE:
        return loc + tt * z, np.broadcast_to(_unit(z), (len(t), t.shape[1], 3)).copy()
    c, s = np.cos(tt), np.sin(tt)
    if code == CIRCLE:
        r = radii[:, 0, None, None]
        return loc + r * (c * x + s * y), _unit(-s * x + c * y)
    if code == ELLIPSE:
        a, b = radii[:, 0, None, None], radii[:, 1, None, None]
        return loc + a * c * x + b * s * y, _unit(-a * s * x + b * c * y)
    raise ValueError(f"curve code {code} is not analytic")


def canonical_curve_params(code: np.ndarray, frame: np.ndarray, radii: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """(k, 8) canonical parameters: direction (3), point (3), radius, minor radius.

    Lines: sign-normalised direction and the line point nearest ``ref``; circles and ellipses:
    sign-normalised plane normal and the centre, with radius (major, minor). Others are 0.
    """
    k = len(code)
    out = np.zeros((k, 8))
    loc, z = frame[:, 0], frame[:, 3]
    m = code == LINE
    out[m, 0:3] = sign_normalise(z[m])
    out[m, 3:6] = loc[m] + np.einsum("ki,ki->k", ref[None, :] - loc[m], z[m])[:, None] * z[m]
    m = (code == CIRCLE) | (code == ELLIPSE)
    out[m, 0:3] = sign_normalise(z[m])
    out[m, 3:6] = loc[m]
    out[m, 6:8] = radii[m]
    return out


def points_in_polygon(points: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """Even-odd test of 2-d points (m, 2) against a set of boundary segments (s, 2, 2).

    The segments need not be chained or oriented: any closed boundary cut into pieces works,
    holes included. Returns a bool mask (m,).
    """
    if len(segments) == 0:
        return np.ones(len(points), dtype=bool)
    a, b = segments[None, :, 0, :], segments[None, :, 1, :]
    px, py = points[:, None, 0], points[:, None, 1]
    straddles = (a[..., 1] > py) != (b[..., 1] > py)
    dy = b[..., 1] - a[..., 1]
    safe = np.where(straddles, dy, 1.0)  # only straddling segments matter; they have dy != 0
    with np.errstate(over="ignore", invalid="ignore"):
        x_cross = a[..., 0] + (py - a[..., 1]) * (b[..., 0] - a[..., 0]) / safe
    hits = straddles & (px < x_cross)
    return (np.count_nonzero(hits, axis=1) % 2) == 1


def circle_arc_bbox(frame: np.ndarray, radius: np.ndarray, trange: np.ndarray) -> np.ndarray:
    """(k, 6) exact boxes of circular arcs: frame (k, 4, 3), radius (k,), trange (k, 2).

    Each coordinate is c + r·A·cos(t - φ); its extremes are the arc's ends and the angles
    φ, φ + π where they fall inside the parameter range.
    """
    c, x, y = frame[:, 0], frame[:, 1], frame[:, 2]
    t0, t1 = trange[:, 0:1], trange[:, 1:2]
    amp = np.hypot(x, y)  # (k, 3)
    phi = np.arctan2(y, x)
    r = radius[:, None]

    def at(t: np.ndarray) -> np.ndarray:
        return c + r * (np.cos(t) * x + np.sin(t) * y)

    lo = np.minimum(at(t0), at(t1))
    hi = np.maximum(at(t0), at(t1))
    two_pi = 2.0 * np.pi
    for shift, pick in ((0.0, "max"), (np.pi, "min")):
        ang = phi + shift
        ang = t0 + np.mod(ang - t0, two_pi)  # first occurrence at or after t0
        inside = ang <= t1 + 1e-12
        val = c + r * amp * (1.0 if pick == "max" else -1.0)
        if pick == "max":
            hi = np.where(inside, np.maximum(hi, val), hi)
        else:
            lo = np.where(inside, np.minimum(lo, val), lo)
    return np.concatenate([lo, hi], axis=1)
