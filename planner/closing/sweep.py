"""Conservative advancement and refinement of one motion (``Sweep``, a part of the
``Simulator`` in ``planner.closing.simulate``): how far the moving hand elements are
proven free along the motion parameter, the bracket of the first contact and its
refinement until the exact clearance is within the tolerance (module docstring of
``simulate`` for the method and the FCL conventions it relies on).

The advancement is written as generators: where it needs lower bounds it yields a
``BoundRequest`` and is sent the bounds back.  ``run`` answers one sweep's requests
as they come; ``run_together`` runs independent sweeps (the digits of one hand) in
lockstep and answers each round's requests with one bound computation, which costs
about what one request costs: numpy's per-call overhead, not the arithmetic, is most
of a bound's price on these small arrays.  Each row of a bound is computed by the
same operations whatever else is in the call, so the results are those of one call
per request, to the last bit (the one exception: a matrix product of a single row
takes another BLAS path and may differ in its last bit; the examples' plans are
identical).

Units: metres; the motion parameter t is dimensionless in [0, 1].
"""
from __future__ import annotations

import itertools
import time
from dataclasses import dataclass
from typing import Callable, Generator, Mapping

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
LAYOUTS = 4096             # cached row layouts of cover bounds, at most (then started afresh)


@dataclass(frozen=True, eq=False)
class BoundRequest:
    """What a sweep asks for: lower bounds (``Sweep.lower_bounds``) of ``parts`` (part
    indices) at their link ``poses`` ((4, 4) each, object frame, one per part) to the
    ``obstacles``, infinite where ``exclude`` (n_parts, n_obstacles) is True."""

    parts: list[int]
    poses: list[np.ndarray]
    obstacles: Obstacles
    exclude: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class Bounds:
    """The answer to a ``BoundRequest``: ``bound`` (n_parts, n_obstacles) m; per part
    its ``gap`` (n,), the least positive bound (inf when none), and its safe unproven
    ``step`` (n,) m (``Sweep._steps``)."""

    bound: np.ndarray
    gap: np.ndarray
    step: np.ndarray


Bounded = Generator[BoundRequest, Bounds, object]    # yields requests, is sent the bounds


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
                 exclude: np.ndarray | None = None) -> Bounded:
        """First contact of the moving ``parts`` on [t0, t1] (free at t0).

        ``bounds`` (n,) m per unit t; ``probe0`` the (gaps, steps) at t0 when known.
        Returns (t, touching links): the last free t within tolerance of the first
        contact, or (t1, empty) when none occurs.  A generator (``Bounded``): run it
        with ``run`` or ``run_together``."""
        n = len(parts)
        if n == 0 or t1 <= t0:
            return t1, frozenset()
        bounds = np.maximum(np.asarray(bounds, dtype=float), _EPS)
        if probe0 is None:
            gaps, steps, hits = yield from self._probe(parts, poses_at(t0), obstacles, exclude)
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
            g, st, hits = yield from self._probe([parts[a] for a in due], poses_at(t_next), obstacles,
                                                 exclude[due] if exclude is not None else None)
            if hits:
                return (yield from self._refine(parts, poses_at, bounds, t_free, t_next, hits, obstacles,
                                                exclude, last, gaps))
            last[due], gaps[due], steps[due] = t_next, g, st
            t_free = t_next
            if t_next >= t1:
                return t1, frozenset()

    def _refine(self, parts: list[int], poses_at, bounds: np.ndarray, lo: float, hi: float,
                hits: frozenset[str], obstacles: Obstacles, exclude, last: np.ndarray,
                gaps: np.ndarray) -> Bounded:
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
                exact = yield from self._clearances([parts[a] for a in np.nonzero(near)[0]], poses_at(lo),
                                                    obstacles, exclude[near] if exclude is not None else None)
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
            g, _, h = yield from self._probe([parts[a] for a in due], poses_at(mid), obstacles,
                                             exclude[due] if exclude is not None else None)
            if h:
                hi, hits = mid, h
                continue
            lo = mid
            last[due], gaps[due] = mid, g
        return lo, hits

    def _clearances(self, parts: list[int], poses: Mapping[str, np.ndarray], obstacles: Obstacles,
                    exclude: np.ndarray | None) -> Bounded:
        """(n,) exact clearance (m, FCL) of each part to the obstacles; 0 where it
        collides.  Obstacles are visited nearest bound first and skipped once their
        lower bound exceeds the best distance found."""
        if not parts:
            return np.zeros(0)
        bound = (yield self._request(parts, poses, obstacles, exclude)).bound
        t0 = time.perf_counter()
        out = np.full(len(parts), np.inf)
        for a, i in enumerate(parts):
            obj = self.make_object(self.parts[i], poses[self.part_links[i]] @ self.parts[i].origin)
            for k in np.argsort(bound[a]):
                if bound[a, k] >= out[a]:
                    break
                d = self._distance(obj, obstacles.obj(int(k), self.make_object))
                out[a] = min(out[a], 0.0 if d is None else d)
        self.timings["collision"] += time.perf_counter() - t0
        return out

    def _distance(self, a: col.CollisionObject, b: col.CollisionObject) -> float | None:
        """FCL clearance of a and b (m), None when they collide.  FCL's distance can
        be 0 for separated, nearly tangent primitives (a box face along a cylinder):
        a zero distance is confirmed by a collision test, and when that says apart
        the clearance counts as 0 (touching, not colliding)."""
        self.counts["queries"] += 1
        d = col.distance(a, b)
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
        return self._bounds(parts, [poses[self.part_links[i]] for i in parts], obstacles)

    def _bounds(self, parts: list[int], poses: list[np.ndarray], obstacles: Obstacles) -> np.ndarray:
        """``lower_bounds`` with one link pose per part.  The fine covers of the parts
        whose row bound was not positive last time are taken in the same call as the
        rows (a guess: a part that turns out near without it is taken in a second
        call), since a call costs more than its rows."""
        guess = [a for a, i in enumerate(parts) if self._near[i]]

        def fine(chosen: list[int]) -> list:
            return [(self.cover_centers[parts[a]], self.cover_radii[parts[a]], poses[a]) for a in chosen]

        rows = [(self.coarse_centers[i], self.coarse_radii[i], pose) for i, pose in zip(parts, poses)]
        both = self._cover_bounds(("both", tuple(parts), tuple(guess)), rows + fine(guess), obstacles)
        coarse, fines = both[:len(parts)], both[len(parts):]     # fine rows: ``at`` maps part -> row
        near = np.nonzero(coarse.min(axis=1) <= FINE_RANGE)[0]      # one call, not one per part
        self._near[parts] = False
        if near.size:
            self._near[[parts[a] for a in near]] = True
            at = {a: r for r, a in enumerate(guess)}
            missing = [a for a in near if a not in at]
            if missing:
                more = self._cover_bounds(("fine", tuple(parts[a] for a in missing)), fine(missing), obstacles)
                fines = np.concatenate([fines, more])
                at.update((a, len(guess) + r) for r, a in enumerate(missing))
            coarse[near] = np.maximum(coarse[near], fines[[at[a] for a in near]])
        return coarse

    def _cover_bounds(self, key: tuple, rows: list[tuple[np.ndarray, np.ndarray, np.ndarray]],
                      obstacles: Obstacles) -> np.ndarray:
        """(len(rows), n_obstacles) lower bounds from sphere covers: each row is the
        (m, 3) centres and (m,) radii of one part's cover (link frame) and its link
        pose; ``key`` names the layout (which covers of which parts)."""
        layout = self._layouts.get(key)
        if layout is None:      # which rows belong to which part: the same for every step
            if len(self._layouts) >= LAYOUTS:
                self._layouts.clear()
            sizes = [len(c) for c, _, _ in rows]
            layout = ([0] + list(itertools.accumulate(sizes))[:-1],
                      np.concatenate([r for _, r, _ in rows])[:, None])
            self._layouts[key] = layout
        starts, radii = layout
        centers = np.concatenate([c @ pose[:3, :3].T + pose[:3, 3] for c, _, pose in rows])
        d = obstacles.distances(centers)
        d -= radii
        return np.minimum.reduceat(d, starts, axis=0)

    # ---- running sweeps ---------------------------------------------------------------

    def _request(self, parts: list[int], poses: Mapping[str, np.ndarray], obstacles: Obstacles,
                 exclude: np.ndarray | None = None) -> BoundRequest:
        return BoundRequest(parts, [poses[self.part_links[i]] for i in parts], obstacles, exclude)

    def run(self, sweep: Bounded):
        """What ``sweep`` returns, its bound requests answered one by one."""
        return self.run_together([sweep])[0]

    def run_together(self, sweeps: list[Bounded]) -> list:
        """What each of the independent ``sweeps`` returns.  They run in lockstep: in
        each round the requests of all sweeps still running are answered together, one
        bound computation for the requests that share their obstacles."""
        results: list = [None] * len(sweeps)
        waiting: dict[int, BoundRequest] = {}
        for k, sweep in enumerate(sweeps):
            try:
                waiting[k] = next(sweep)
            except StopIteration as stop:
                results[k] = stop.value
        while waiting:
            answers = self._answer(list(waiting.values()))
            for k, bound in zip(list(waiting), answers):
                try:
                    waiting[k] = sweeps[k].send(bound)
                except StopIteration as stop:
                    del waiting[k]
                    results[k] = stop.value
        return results

    def _answer(self, requests: list[BoundRequest]) -> list[Bounds]:
        """The bounds of each request: one ``_bounds`` call, and one pass for the
        gaps and steps, per obstacle set (row by row the same as one per request)."""
        t0 = time.perf_counter()
        out: list[Bounds | None] = [None] * len(requests)
        by_obstacles: dict[int, list[int]] = {}
        for r, request in enumerate(requests):
            by_obstacles.setdefault(id(request.obstacles), []).append(r)
        for rows in by_obstacles.values():
            obstacles = requests[rows[0]].obstacles
            parts = [i for r in rows for i in requests[r].parts]
            poses = [pose for r in rows for pose in requests[r].poses]
            bound = self._bounds(parts, poses, obstacles)
            masks = [requests[r].exclude for r in rows]
            if any(m is not None for m in masks):
                masks = [m if m is not None else np.zeros((len(requests[r].parts), len(obstacles)), dtype=bool)
                         for r, m in zip(rows, masks)]
                bound = np.where(np.concatenate(masks), np.inf, bound)
            gap = np.where(bound <= 0.0, np.inf, bound).min(axis=1)
            step = self._steps(parts, bound, obstacles)
            start = 0
            for r in rows:
                end = start + len(requests[r].parts)
                out[r] = Bounds(bound[start:end], gap[start:end], step[start:end])
                start = end
        self.timings["collision"] += time.perf_counter() - t0
        return out

    def _steps(self, parts: list[int], bound: np.ndarray, obstacles: Obstacles) -> np.ndarray:
        """(n,) the longest unproven step (m) of each part: less than the part plus the
        thinnest obstacle within reach, so that nothing tunnels (or the settings' step)."""
        if self.settings.sweep_step is not None:
            return np.full(len(parts), self.step)
        close = np.where(bound < MAX_STEP, obstacles.thickness, np.inf).min(axis=1)
        close += self.thickness[parts]
        close *= TUNNEL_FRACTION    # np.clip's dispatch costs more than these two
        return np.minimum(np.maximum(close, 4 * self.settings.tolerance), MAX_STEP)

    def _probe(self, parts: list[int], poses: Mapping[str, np.ndarray], obstacles: Obstacles,
               exclude: np.ndarray | None = None) -> Bounded:
        """For each part: its clearance to the obstacles (m; a lower bound, exact
        where FCL was asked), its safe unproven step (m) and, as a set, the links of
        the parts that touch (distance 0).  FCL is asked only where the lower bound
        is not positive.  A generator (``Bounded``)."""
        answer = yield self._request(parts, poses, obstacles, exclude)
        t0 = time.perf_counter()
        near = answer.bound <= 0.0
        gaps, steps = answer.gap, answer.step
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

