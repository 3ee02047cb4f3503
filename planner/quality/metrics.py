"""Wrench-space grasp quality: force closure, epsilon, volume, task scale.

The grasp wrench space (GWS) is the convex hull of the primitive contact
wrenches from ``planner.quality.wrench`` -- the L1 GWS of Ferrari & Canny (1992),
i.e. the wrenches a grasp can apply with unit total normal force.  Qhull
(``scipy.spatial.ConvexHull``) describes it by facets ``a . x <= b`` with
unit outward normals ``a``; the origin is strictly inside iff every ``b > 0``.

* force closure: origin strictly inside the GWS (Mishra et al. 1987;
  Ferrari & Canny 1992).
* epsilon: radius of the largest origin-centred ball inside the GWS,
  ``min b`` (Ferrari & Canny 1992), in wrench units (see planner.quality.wrench).
* volume: 6-D volume of the GWS (Miller & Allen 1999).
* task wrench scale: largest ``s`` with ``s * w`` in the GWS for every task
  wrench ``w`` (task wrench space criterion, cf. Borst et al. 2004).

Building the hull is the planner's bottleneck (1-50 ms), so ``wrench_hull``
builds it once and every criterion is read from the result.  Degenerate
input (too few wrenches, rank < 6) is detected with an SVD before Qhull is
called, so that joggling cannot hide it.  Duplicate wrenches (contact region
vertices that coincide) are merged first.  The hull is built with Qhull's joggle
('QJ': the input moved by about 1e-11 of its size, so epsilon moves by as much):
the vertices of a face contact give many nearly coplanar wrenches, on which
Qhull's default exact merging ('Qx') is twice as slow and sometimes stops with a
precision ("wide merge") error.  Such a failure is not a verdict: the hull is
built again with the default options, and then of the input moved by a seeded
relative perturbation of 1e-9; only a failure of all three is reported (with
Qhull's message).  So a superset of wrenches never loses force closure to a
precision error of its own.

*Epsilon from subsets* (``epsilon_hull``, what the planner uses when no criterion
needs the volume or the facets).  A full hull of 50-130 wrenches has thousands of
facets (about 27 ms), but epsilon depends only on the facet nearest the origin.  So the
hull is built of a subset S (first the farthest wrench along each of the 12 axis
directions), and S grows by the farthest wrench beyond each of its 20 nearest facets,
until its nearest facet (normal a, offset b) has no wrench beyond it.  Then b is the
GWS's epsilon: hull(S) lies in the GWS, so the ball of radius b inside hull(S) is
inside it (epsilon >= b), and the plane a . x = b supports every wrench (epsilon <= b).
This is the certificate of the expanding-polytope idea (van den Bergen 2001) and of
incremental support-point schemes for the Q distance (Zhu & Wang 2003), with Qhull
building each subset's hull; S ends at about 20 wrenches and a few hundred facets, in
about 4 rounds.  A wrench counts as beyond when it is more than 1e-9 of the largest
wrench norm beyond the plane, so the epsilon is exact to that (Qhull's joggle moves
it by about 1e-11 either way).  When the origin is not strictly inside (no force
closure) or a subset's hull fails, the full hull is built instead, so that verdicts
and reasons are ``wrench_hull``'s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import ConvexHull, QhullError

DIMENSIONS = 6
# Singular values below this fraction of the largest count as zero: the set is
# then treated as flat, well before Qhull's own precision limit (~1e-13).
_RANK_TOLERANCE = 1e-9
# Facet offsets below this fraction of the largest wrench norm count as zero:
# the origin then lies on the hull boundary, which is not force closure.
_INSIDE_TOLERANCE = 1e-10
# epsilon_hull: a facet supports the whole GWS when no wrench lies further beyond it
# than this fraction of the largest wrench norm (so epsilon is exact to as much).
_CERTIFICATE_TOLERANCE = 1e-9
_SEED_DIRECTIONS = np.vstack([np.eye(DIMENSIONS), -np.eye(DIMENSIONS)])
_FACETS_PER_ROUND = 20     # the nearest facets whose farthest wrenches join each round
_MAX_ROUNDS = 40


@dataclass(frozen=True, eq=False)
class HullResult:
    """Everything read from one build of the grasp wrench space hull.

    ``epsilon`` and ``volume`` are 0.0 when they do not apply, and then
    ``reason`` says why (``reason`` is None exactly when force closure holds).
    ``facet_normals`` (k, 6) are unit outward normals and ``facet_offsets``
    (k,) the offsets ``b`` of the facets ``a . x <= b``; both are empty when
    no hull could be built.
    """

    force_closure: bool
    epsilon: float
    volume: float
    reason: str | None
    facet_normals: np.ndarray = field(repr=False)
    facet_offsets: np.ndarray = field(repr=False)
    complete: bool = True    # False from epsilon_hull: volume NaN, no facets (not needed)


def wrench_hull(wrenches: np.ndarray) -> HullResult:
    """Build the grasp wrench space hull of (n, 6) wrenches once.

    Never raises on geometric degeneracy; that is a non-force-closure result
    with a reason.  Raises ValueError only for malformed input.
    """
    w = _as_wrenches(wrenches, "wrenches")
    reason = degeneracy_reason(w)
    if reason is not None:
        return _no_hull(reason)
    w = np.unique(np.round(w, 12), axis=0)
    hull = _robust_hull(w)
    if isinstance(hull, str):
        return _no_hull(f"Qhull could not build the wrench hull: {hull}")

    normals = hull.equations[:, :DIMENSIONS]
    offsets = -hull.equations[:, DIMENSIONS]  # Qhull: a . x + c <= 0 inside
    b_min = float(offsets.min())
    tolerance = _INSIDE_TOLERANCE * float(np.linalg.norm(w, axis=1).max())
    if b_min > tolerance:
        return HullResult(True, b_min, float(hull.volume), None, normals, offsets)
    if b_min < -tolerance:
        reason = (f"origin is outside the grasp wrench space (by {-b_min:.3g}): "
                  "some wrench direction cannot be resisted")
    else:
        reason = "origin lies on the boundary of the grasp wrench space (epsilon is 0)"
    return HullResult(False, 0.0, float(hull.volume), reason, normals, offsets)


def epsilon_hull(wrenches: np.ndarray) -> HullResult:
    """Force closure and epsilon of (n, 6) wrenches as ``wrench_hull`` gives them, from
    the hulls of growing subsets (module docstring, *Epsilon from subsets*); the
    result is not ``complete``: its volume is NaN and it has no facets.  When the origin
    is not strictly inside, or a subset's hull fails, it is ``wrench_hull``'s result."""
    w = _as_wrenches(wrenches, "wrenches")
    reason = degeneracy_reason(w)
    if reason is not None:
        return _no_hull(reason)
    w = np.unique(np.round(w, 12), axis=0)
    norm = float(np.linalg.norm(w, axis=1).max())
    inside, slack = _INSIDE_TOLERANCE * norm, _CERTIFICATE_TOLERANCE * norm
    chosen = np.zeros(len(w), dtype=bool)
    chosen[np.argmax(w @ _SEED_DIRECTIONS.T, axis=0)] = True
    for _ in range(_MAX_ROUNDS):
        if chosen.sum() <= DIMENSIONS or chosen.all():
            break
        try:
            hull = ConvexHull(w[chosen], qhull_options="QJ")
        except QhullError:
            break
        normals, offsets = hull.equations[:, :DIMENSIONS], -hull.equations[:, DIMENSIONS]
        low = offsets <= inside
        if low.any():       # the origin is not inside this subset: grow it past those facets
            support = np.argmax(w @ normals[low].T, axis=0)
        else:
            order = np.argsort(offsets)[:_FACETS_PER_ROUND]
            reach = w @ normals[order].T                           # (n, k)
            beyond = reach.max(axis=0) - offsets[order] > slack
            if not beyond[0]:      # the nearest facet supports every wrench: it is the GWS's
                return HullResult(True, float(offsets[order[0]]), math.nan, None,
                                  np.zeros((0, DIMENSIONS)), np.zeros(0), complete=False)
            support = np.argmax(reach[:, beyond], axis=0)
        if chosen[support].all():
            break
        chosen[support] = True
    return wrench_hull(w)


def _robust_hull(w: np.ndarray) -> ConvexHull | str:
    """Qhull's hull of (n, 6) full-rank wrenches, retried with joggle and then with
    a tiny seeded perturbation on precision errors; Qhull's first message line when
    every attempt fails."""
    message = "no message"
    scale = float(np.abs(w).max()) or 1.0
    attempts = ((w, "QJ"), (w, None),
                (w + 1e-9 * scale * np.random.default_rng(0).standard_normal(w.shape), None))
    for points, options in attempts:
        try:
            return ConvexHull(points) if options is None else ConvexHull(points, qhull_options=options)
        except QhullError as error:
            text = str(error).strip()
            message = text.splitlines()[0] if text else message
    return message


def degeneracy_reason(wrenches: np.ndarray) -> str | None:
    """Why (n, 6) wrenches cannot form a full-dimensional hull, or None.

    Checks the count (a 6-D simplex needs 7 points), the linear rank (the
    wrenches must span R^6 for the origin to be interior) and the affine rank
    (a hull flat in some direction has no interior).
    """
    w = _as_wrenches(wrenches, "wrenches")
    n = w.shape[0]
    if n < DIMENSIONS + 1:
        return f"only {n} wrenches: a 6-D hull needs at least {DIMENSIONS + 1}"
    linear = _rank(w)
    if linear < DIMENSIONS:
        return (f"wrenches span only {linear} of {DIMENSIONS} dimensions: "
                "the grasp cannot resist some wrench direction")
    affine = _rank(w - w.mean(axis=0))
    if affine < DIMENSIONS:
        return (f"wrenches lie in a {affine}-dimensional affine subspace that "
                "misses the origin: the wrench hull is flat")
    return None


def force_closure(wrenches: np.ndarray) -> bool:
    """True iff the origin is strictly inside the hull of (n, 6) wrenches."""
    return wrench_hull(wrenches).force_closure


def epsilon_quality(wrenches: np.ndarray) -> float:
    """Ferrari-Canny epsilon of (n, 6) wrenches, in wrench units; 0.0 if not
    force closure (use ``wrench_hull`` for the reason)."""
    return wrench_hull(wrenches).epsilon


def volume_quality(wrenches: np.ndarray) -> float:
    """6-D volume of the hull of (n, 6) wrenches, wrench units^6; 0.0 for a
    degenerate (flat) hull."""
    return wrench_hull(wrenches).volume


def task_wrench_scale(wrenches: np.ndarray, task_wrenches: np.ndarray) -> float:
    """Largest s >= 0 such that s * w is in the GWS of (n, 6) ``wrenches`` for
    every (m, 6) task wrench w (same units and torque scale as ``wrenches``).

    0.0 when the grasp is not force closure; inf when no task wrench points
    towards any facet (all-zero or no task wrenches).
    """
    return hull_task_scale(wrench_hull(wrenches), task_wrenches)


def hull_task_scale(hull: HullResult, task_wrenches: np.ndarray) -> float:
    """``task_wrench_scale`` on an already built hull (no second Qhull call)."""
    t = _as_wrenches(task_wrenches, "task_wrenches")
    if not hull.force_closure:
        return 0.0
    along = t @ hull.facet_normals.T  # (m, k): a . w for every pair
    with np.errstate(divide="ignore"):
        ratios = np.where(along > 0.0, hull.facet_offsets[None, :] / along, np.inf)
    return float(ratios.min()) if ratios.size else float("inf")


def _no_hull(reason: str) -> HullResult:
    return HullResult(False, 0.0, 0.0, reason,
                      np.zeros((0, DIMENSIONS)), np.zeros(0))


def _rank(a: np.ndarray) -> int:
    singular = np.linalg.svd(a, compute_uv=False)
    if singular.size == 0 or singular[0] == 0.0:
        return 0
    return int(np.sum(singular > _RANK_TOLERANCE * singular[0]))


def _as_wrenches(a: np.ndarray, name: str) -> np.ndarray:
    arr = np.asarray(a, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != DIMENSIONS:
        raise ValueError(f"{name} must have shape (n, 6), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains non-finite values")
    return arr
