"""What a viewer draws beyond the monitor's panels, carried by the service's change stream:
the plan's dependency graph and the embedded world.

Why in the stream: ``plansys view --attach EP`` shows a served mission as ``plansys run
--web`` shows its own (:mod:`plansys.web.feed`), so the service's batches carry, next to
the records and the knowledge (:class:`~plansys.service.feed.ServiceFeed`):

* ``"graph": [revision, first id, edges, size]`` once per plan revision (revisions and ids
  numbered on across executions as the records are; edges as the columns
  :func:`~plansys.web.record.graph_edges` takes, the literal's text made by the reader);
* ``"world": frame`` at most :data:`~plansys.web.feed.WORLD_HZ` times a second, for a world
  with ``view_scene`` / ``view_frame`` (the social-navigation world), with the social layer's
  window and the trial's metrics a few times a second as the web feed does. A frame is
  built only on the mission's clock thread (between two steps: never half-updated).

The snapshot adds ``"graphs"`` (every revision's), ``"scene"`` (the static world, taken when
the service starts, before anything steps it) and ``"world"`` (the latest frame). All of it
is sampled only while someone is attached, as the rest of the stream, and graphs and frames
only while a *viewer* is (:attr:`ViewSampler.wanted`: a reader that asked for them, as
``plansys view --attach`` does): a shell draws neither, and a 1,000-action plan's graph is
half of the plan's first batch. A plan installed while no viewer is attached is remembered
(its graph object, not its edges) and its edges are made when one attaches.
"""

from __future__ import annotations

import time
from typing import Any

from plansys.web.feed import METRICS_PERIOD, SOCIAL_PERIOD, WORLD_HZ
from plansys.web.record import graph_edges

__all__ = ["ViewSampler"]


class ViewSampler:
    """The graph and world parts of a mission's batches (module docstring); ``world``: the
    mission's embedded world, or None; ``wanted``: make graphs and frames (a viewer is
    attached; settable at any time)."""

    def __init__(self, world: Any = None, wanted: bool = True) -> None:
        self.wanted = wanted
        ok = callable(getattr(world, "view_frame", None)) and callable(getattr(world, "view_scene", None))
        self.world = world if ok else None
        self.scene = self.world.view_scene() if self.world is not None else None
        self.graphs: dict[int, list] = {}
        self.frame: dict | None = None
        self._graph_of: tuple | None = None  # (the executor, its revision) whose graph was taken
        self._unbuilt: list[tuple] = []  # graphs taken while not wanted: (revision, first id, graph, size)
        self._world_next = 0.0
        self._social_next = 0.0
        self._metrics_next = 0.0

    def sample(self, executor: Any, id_offset: int, rev_offset: int, on_clock: bool) -> dict:
        """The parts of the next batch (empty: nothing new); ``on_clock``: called on the
        mission's clock thread (only then is a world frame taken)."""
        out: dict = {}
        if executor is not None:
            graph = self._graph(executor, id_offset, rev_offset)
            if graph is not None:
                out["graph"] = graph
        if on_clock and self.world is not None and self.wanted:
            now = time.monotonic()
            if now >= self._world_next:
                self._world_next = now + 1.0 / WORLD_HZ
                social = now >= self._social_next
                metrics = now >= self._metrics_next
                if social:
                    self._social_next = now + SOCIAL_PERIOD
                if metrics:
                    self._metrics_next = now + METRICS_PERIOD
                out["world"] = self.frame = self.world.view_frame(social=social, metrics=metrics)
        return out

    def _graph(self, ex: Any, id_offset: int, rev_offset: int) -> list | None:
        rev, graph = ex.revision, ex.graph
        sent = self._graph_of
        if graph is None or (sent is not None and sent[0] is ex and sent[1] == rev):
            return self._build() if self.wanted and self._unbuilt else None
        recs = ex.records
        n = len(graph.specs)
        if len(recs) < n or recs[len(recs) - n].plan_revision != rev:
            return None  # a replan is being installed: next sample
        self._graph_of = (ex, rev)
        self._unbuilt.append((rev + rev_offset, recs[len(recs) - n].id + id_offset, graph, n))
        return self._build() if self.wanted else None

    def _build(self) -> list:
        """The edges of every graph taken and not built yet (oldest first); the newest's
        ``[revision, first id, edges, size]`` (the batch's)."""
        out: list = []
        for key, first, graph, n in self._unbuilt:
            out = self.graphs[key] = [key, first, graph_edges(graph), n]
        self._unbuilt.clear()
        return out

    def snapshot(self) -> dict:
        """The snapshot's parts: every plan's graph, the scene, the latest frame."""
        return {"graphs": list(self.graphs.values()), "scene": self.scene, "world": self.frame}
