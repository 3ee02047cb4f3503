"""Contact regions: which points stand for the contact of one hand element with one
object element.

The input is a set of *candidates*: points on the object surface, each within the
contact threshold of the hand element (``gaps`` m, the distance from the hand
surface), with the object's inward normal at each.  The first candidate is the
exact nearest point (FCL's).  The output is what GraspIt! does for face contacts
(Miller & Allen 2004): a contact *region* represented by point contacts at its
vertices, or one point where the surfaces do not conform.

Whether the surfaces conform is read from the candidates themselves, along each of
the two principal axes of the candidate set.  Where two curved surfaces touch (Hertz
contact: a fingertip on a bottle neck) the gap grows on both sides of the nearest
point, so the candidates within a quarter of the threshold sit strictly inside the
set, with a margin on both sides (about a quarter of its extent each); along a
direction in which the surfaces conform (a cylinder lying along a face, a jaw on a
box) the gap is flat, or grows to one side only when the faces are slightly tilted,
and the tight candidates reach at least one end.  An axis conforms when its extent is
resolved (at least ``MIN_EXTENT`` and two sample spacings) and the smaller margin is
under ``CURVED_MARGIN`` of the extent.  No conforming axis: one point (the nearest);
one: a line contact, its two ends; two: a face contact, the vertices of the convex
polygon of the candidates (at most ``MAX_VERTICES``; vertices whose removal loses
less than ``SLIVER`` of the area, sampling noise on a straight side, are dropped).  Every
returned point is one of the candidates, so it lies on the object surface and within
the threshold of the hand element.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError

MAX_VERTICES = 8           # vertices of a face contact's polygon at most
SLIVER = 0.02              # a polygon vertex whose removal loses less than this fraction of the area goes
CURVED_MARGIN = 0.15       # fraction of the extent: tight candidates this far inside on both sides = curved
MIN_EXTENT = 0.002         # m: a region shorter than this along an axis is a point along it

POINT, LINE, FACE = "point", "line", "face"


def region_vertices(points: np.ndarray, gaps: np.ndarray, threshold: float,
                    spacing: float) -> tuple[np.ndarray, str]:
    """Indices of the candidates that stand for the contact, and its kind.

    ``points`` (k, 3) m on the object surface, candidate 0 the nearest point;
    ``gaps`` (k,) m, each <= ``threshold``; ``spacing`` m: the sampling distance of
    the candidates (extents below twice it are not resolved).  Returns (indices, kind)
    with kind ``point``, ``line`` or ``face``."""
    p = np.asarray(points, dtype=float)
    g = np.asarray(gaps, dtype=float)
    if len(p) < 3:
        return np.array([0]), POINT
    centred = p - p.mean(axis=0)
    axes = np.linalg.svd(centred, full_matrices=False)[2][:2]          # (2, 3) in-plane axes
    flat = centred @ axes.T                                           # (k, 2)
    extent = flat.max(axis=0) - flat.min(axis=0)
    g0 = float(g.min())
    tight = flat[g <= g0 + 0.25 * max(threshold - g0, 0.0)]
    if len(tight) == 0:
        tight = flat[[int(np.argmin(g))]]
    margin = np.minimum(tight.min(axis=0) - flat.min(axis=0), flat.max(axis=0) - tight.max(axis=0))
    resolved = extent >= max(MIN_EXTENT, 2.0 * spacing)
    conforms = resolved & (margin < CURVED_MARGIN * extent)
    if not conforms.any():
        return np.array([0]), POINT
    if conforms.all():
        return _polygon(flat, g), FACE
    axis = int(np.argmax(conforms))
    return _line_ends(flat[:, axis], g, spacing), LINE


def _line_ends(along: np.ndarray, gaps: np.ndarray, spacing: float) -> np.ndarray:
    """The two ends of a line contact: at each end (within a sample spacing of the
    extreme), the candidate with the smallest gap."""
    out = []
    for end in (along.min(), along.max()):
        near = np.nonzero(np.abs(along - end) <= spacing)[0]
        out.append(int(near[np.argmin(gaps[near])]))
    return np.array(out)


def _polygon(flat: np.ndarray, gaps: np.ndarray) -> np.ndarray:
    """Convex polygon vertices of the 2-D candidates (at most MAX_VERTICES)."""
    try:
        order = list(ConvexHull(flat).vertices)                        # counter-clockwise
    except QhullError:                                                # numerically flat after all
        along = flat[:, 0]
        return np.array([int(np.argmin(along)), int(np.argmax(along))])
    area = _polygon_area(flat[order])
    while len(order) > 3:   # drop the vertex whose removal loses the least area, while it is small
        v = flat[order]
        a, b, c = np.roll(v, 1, axis=0), v, np.roll(v, -1, axis=0)
        loss = 0.5 * np.abs((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
        worst = int(np.argmin(loss))
        if len(order) <= MAX_VERTICES and loss[worst] > SLIVER * area:
            break
        order.pop(worst)
    return np.array(order)


def _polygon_area(v: np.ndarray) -> float:
    x, y = v[:, 0], v[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


