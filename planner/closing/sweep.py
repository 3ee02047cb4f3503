"""Conservative advancement and refinement of one motion (``Sweep``, a part of the
``Simulator`` in ``planner.closing.simulate``): how far the moving hand elements are
proven free along the motion parameter, the bracket of the first contact and its
refinement until the exact clearance is within the tolerance (module docstring of
``simulate`` for the method and the FCL conventions it relies on).

Units: metres; the motion parameter t is dimensionless in [0, 1].
"""
from __future__ import annotations

import itertools
import time
from typing import Callable, Mapping

import numpy as np

from planner import collision as col
from planner.problem.obstacles import Obstacles

_EPS = 1e-12
MAX_STEP = 0.05           # m, the longest unproven step of any point
FINE_RANGE = 0.0           # m, row-cover bounds up to this are refined with the fine cover
MAX_REFINE = 200           # probes at most in one refinement (each at least halves or CA-steps)
# An unproven step moves every point of a part less than this fraction of the part's
# and the nearby obstacle's thinnest extents together, so it cannot pass through.
TUNNEL_FRACTION = 0.75


class Sweep:
    """The advancement half of ``Simulator``: its methods read the simulator's parts,
    obstacles, covers, settings and counters (set in ``Simulator.__init__``)."""

    def _excluded(self, parts: list[int], obstacles: Obstacles) -> np.ndarray:
        """(n_parts, n_obstacles) True where a moving part and a palm part are
        neighbours (joined by a joint) and may touch."""
        out = np.zeros((len(parts), len(obstacles.placed)), dtype=bool)
        for a, i in enumerate(parts):
            for k, link in enumerate(obstacles.links):
                if not obstacles.is_object[k] and ((self.part_links[i], link) in self.neighbours
                                                    or self.part_links[i] == link):
                    out[a, k] = True
        return out

    # ---- conservative advancement ---------------------------------------------------

    def _advance(self, parts: list[int], poses_at: Callable[[float], Mapping[str, np.ndarray]],
                 bounds: np.ndarray, t0: float, t1: float, obstacles: Obstacles,
                 probe0: tuple[np.ndarray, np.ndarray] | None,
                 exclude: np.ndarray | None = None) -> tuple[float, frozenset[str]]:
        """First contact of the moving ``parts`` on [t0, t1] (free at t0).

        ``bounds`` (n,) m per unit t; ``probe0`` the (gaps, steps) at t0 when known.
        Returns (t, touching links): the last free t within tolerance of the first
        contact, or (t1, empty) when none occurs."""
        n = len(parts)
        if n == 0 or t1 <= t0:
            return t1, frozenset()
        bounds = np.maximum(np.asarray(bounds, dtype=float), _EPS)
        if probe0 is None:
            gaps, steps, hits = self._probe(parts, poses_at(t0), obstacles, exclude)
            if hits:   # touching already at the start: nothing can move
                return t0, hits
        else:
            gaps, steps = probe0
        last = np.full(n, t0)
        gaps, steps = np.array(gaps, dtype=float), np.array(steps, dtype=float)
        t_free = t0
        while True:
            proven = last + gaps / bounds
            check = last + np.maximum(gaps, steps) / bounds
            t_next = min(t1, float(check.min()))
            # Parts not proven free at t_next are checked there, and so is the part
            # whose step runs out first (to renew its clearance).
            due = np.nonzero((proven < t_next) | (check <= t_next))[0]
            if due.size == 0:
                return t1, frozenset()
            g, st, hits = self._probe([parts[a] for a in due], poses_at(t_next), obstacles,
                                      exclude[due] if exclude is not None else None)
            if hits:
                return self._refine(parts, poses_at, bounds, t_free, t_next, hits, obstacles,
                                    exclude, last, gaps)
            last[due], gaps[due], steps[due] = t_next, g, st
            t_free = t_next
            if t_next >= t1:
                return t1, frozenset()

    def _refine(self, parts: list[int], poses_at, bounds: np.ndarray, lo: float, hi: float,
                hits: frozenset[str], obstacles: Obstacles, exclude, last: np.ndarray,
                gaps: np.ndarray) -> tuple[float, frozenset[str]]:
        """Shrink [lo (free), hi (touching)] until the touching parts move less than
        the tolerance across it (then their clearance at lo is at most the tolerance:
        some point of theirs is inside the obstacle at hi), or until their exact FCL
        clearance at lo is within the tolerance.  Steps are the larger of halving and
        conservative advancement on the exact clearances."""
        tol = self.settings.tolerance
        links = np.array([self.part_links[i] for i in parts], dtype=object)
        for _ in range(MAX_REFINE):
            hit = np.array([link in hits for link in links])     # np.isin costs 10x on these few
            speed = float(bounds[hit].max()) if hit.any() else float(bounds.max())
            if (hi - lo) * speed <= tol or hi - lo <= 1e-15:
                return lo, hits
            near = hit & (last == lo) & (gaps <= tol)     # a bound allows touching: FCL decides
            if near.any():
                exact = self._clearances([parts[a] for a in np.nonzero(near)[0]], poses_at(lo), obstacles,
                                         exclude[near] if exclude is not None else None)
                if float(exact.min()) <= tol:
                    return lo, frozenset(links[near][exact <= tol])
                gaps[near] = exact
            # conservative advancement to half the tolerance short of touching (a mesh at
            # distance 0 collides in FCL), from the last clearances
            guess = (float((last[hit] + (gaps[hit] - 0.5 * tol) / bounds[hit]).min()) if hit.any() else lo)
            mid = max(0.5 * (lo + hi), min(guess, lo + 0.9 * (hi - lo)))
            due = np.nonzero(last + gaps / bounds < mid)[0]
            if due.size == 0:
                lo = mid
                continue
            g, _, h = self._probe([parts[a] for a in due], poses_at(mid), obstacles,
                                  exclude[due] if exclude is not None else None)
            if h:
                hi, hits = mid, h
                continue
            lo = mid
            last[due], gaps[due] = mid, g
        return lo, hits

    def _clearances(self, parts: list[int], poses: Mapping[str, np.ndarray], obstacles: Obstacles,
                    exclude: np.ndarray | None) -> np.ndarray:
        """(n,) exact clearance (m, FCL) of each part to the obstacles; 0 where it
        collides.  Obstacles are visited nearest bound first and skipped once their
        lower bound exceeds the best distance found."""
        if not parts:
            return np.zeros(0)
        bound = self.lower_bounds(parts, poses, obstacles)
        if exclude is not None:
            bound = np.where(exclude, np.inf, bound)
        out = np.full(len(parts), np.inf)
        for a, i in enumerate(parts):
            obj = self.make_object(self.parts[i], poses[self.part_links[i]] @ self.parts[i].origin)
            for k in np.argsort(bound[a]):
                if bound[a, k] >= out[a]:
                    break
                d = self._distance(obj, obstacles.obj(int(k), self.make_object))
                out[a] = min(out[a], 0.0 if d is None else d)
        return out

    def _distance(self, a: col.CollisionObject, b: col.CollisionObject) -> float | None:
        """FCL clearance of a and b (m), None when they collide.  FCL's distance can
        be 0 for separated, nearly tangent primitives (a box face along a cylinder):
        a zero distance is confirmed by a collision test, and when that says apart
        the clearance counts as 0 (touching, not colliding)."""
        self.counts["queries"] += 1
        d = col.nearest_points(a, b).distance
        if d > 0.0:
            return d
        self.counts["queries"] += 1
        return None if col.collide(a, b) else 0.0

    def lower_bounds(self, parts: list[int], poses: Mapping[str, np.ndarray],
                      obstacles: Obstacles) -> np.ndarray:
        """(n_parts, n_obstacles) lower bounds on the distances (m): from a row of
        spheres over each part, refined with its fine surface cover (within about a
        cell of the truth) where the row's bound is below ``FINE_RANGE``; the
        obstacles' point distances are exact."""
        coarse = self._cover_bounds(parts, poses, obstacles, self.coarse_centers, self.coarse_radii)
        near = np.nonzero(coarse.min(axis=1) <= FINE_RANGE)[0]      # one call, not one per part
        if near.size:
            fine = self._cover_bounds([parts[a] for a in near], poses, obstacles,
                                      self.cover_centers, self.cover_radii)
            coarse[near] = np.maximum(coarse[near], fine)
        return coarse

    def _cover_bounds(self, parts: list[int], poses: Mapping[str, np.ndarray], obstacles: Obstacles,
                      cover_centers: list[np.ndarray], cover_radii: list[np.ndarray]) -> np.ndarray:
        key = (id(cover_radii), tuple(parts))
        layout = self._layouts.get(key)
        if layout is None:      # which rows belong to which part: the same for every step
            sizes = [len(cover_centers[i]) for i in parts]
            layout = ([0] + list(itertools.accumulate(sizes))[:-1],
                      np.concatenate([cover_radii[i] for i in parts])[:, None])
            self._layouts[key] = layout
        starts, radii = layout
        links = self.part_links
        centers = np.concatenate([cover_centers[i] @ poses[links[i]][:3, :3].T + poses[links[i]][:3, 3]
                                  for i in parts])
        d = obstacles.distances(centers)
        d -= radii
        return np.minimum.reduceat(d, starts, axis=0)

    def _probe(self, parts: list[int], poses: Mapping[str, np.ndarray], obstacles: Obstacles,
               exclude: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, frozenset[str]]:
        """For each part: its clearance to the obstacles (m; a lower bound, exact
        where FCL was asked), its safe unproven step (m) and, as a set, the links of
        the parts that touch (distance 0).  FCL is asked only where the lower bound
        is not positive."""
        t0 = time.perf_counter()
        bound = self.lower_bounds(parts, poses, obstacles)
        if exclude is not None:
            bound = np.where(exclude, np.inf, bound)
        if self.settings.sweep_step is not None:
            steps = np.full(len(parts), self.step)
        else:   # less than the part plus the thinnest obstacle within reach: nothing tunnels
            close = np.where(bound < MAX_STEP, obstacles.thickness, np.inf).min(axis=1)
            close += self.thickness[parts]
            close *= TUNNEL_FRACTION    # np.clip's dispatch costs more than these two
            steps = np.minimum(np.maximum(close, 4 * self.settings.tolerance), MAX_STEP)
        near = bound <= 0.0
        gaps = np.where(near, np.inf, bound).min(axis=1)
        hits = set()
        for a in np.nonzero(near.max(axis=1))[0]:
            i = parts[a]
            obj = self.make_object(self.parts[i], poses[self.part_links[i]] @ self.parts[i].origin)
            for k in np.nonzero(near[a])[0]:
                d = self._distance(obj, obstacles.obj(int(k), self.make_object))
                if d is None:
                    hits.add(self.part_links[i])
                    gaps[a] = 0.0
                    break
                gaps[a] = min(gaps[a], d)
        self.timings["collision"] += time.perf_counter() - t0
        return gaps, steps, frozenset(hits)

    # ---- contacts -------------------------------------------------------------------

