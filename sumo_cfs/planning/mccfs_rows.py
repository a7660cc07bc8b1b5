"""MCCFS's rows linearized at a CFS iterate (:mod:`~sumo_cfs.planning.mccfs` has the problem):
every ordered pair of vehicles, each vehicle against its non-communicating obstacles (and, with
``mutual_margin``, the reverse rows), the road corridor."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .geometry import Array, signed_distance
from .mccfs_qp import JointQP, JointRows
from .params import PlannerParams


@dataclass(frozen=True)
class Externals:
    """The non-communicating obstacles of a round: ``obs`` (E, H, 2) rectangle centres (their
    plans resampled at ``t``), ``heading`` (E, H, 2), half sizes ``half_l`` (E, H) and ``half_w``
    (E,); per vehicle ``idx`` (N, M) the obstacles it keeps clear of (-1: none), ``ids`` theirs."""

    obs: Array
    heading: Array
    half_l: Array
    half_w: Array
    idx: Array
    ids: list[tuple[str, ...]]

    @property
    def active(self) -> Array:
        return self.idx >= 0


def linearize(qp: JointQP, p: PlannerParams, x_k: Array, fp: tuple[Array, Array, Array],
              origin: Array, ext: Externals, vehicles: Sequence[Any], capacity: int) -> JointRows:
    """Every row of the QP linearized around ``x_k`` (N, H, 2) [world] with the rectangles
    ``fp`` (headings, centre offsets and half-lengths along the plans); bounds in the frame
    centred on ``origin``. ``vehicles``: the planners in the QP's vehicle order (their ``l``,
    ``w`` and ``route``); ``capacity``: obstacles per vehicle the QP has rows for."""
    I, J = qp.I, qp.J
    N, H, S = len(x_k), p.H, qp.S
    heading, back, half_l = fp
    half_w = np.array([v.w for v in vehicles])  # in the QP's vehicle order
    # the rectangle of j translates with x_j (its heading and offset held): d phi / d x_j = -g
    sd, g = signed_distance(x_k[I], x_k[J] - back[J], heading[J], half_l[J],
                            half_w[J][:, None])
    bound = np.einsum("phd,phd->ph", g, x_k[I] - x_k[J]) - (sd - p.r)  # frame-free
    ext_grad = np.zeros((N, S, H, 2))
    ext_grad[..., 0] = 1.0  # placeholder of unused slots (their rows have infinite bounds)
    ext_bound = np.zeros((N, S, H))
    M = ext.idx.shape[1]
    if M:
        e = np.maximum(ext.idx, 0)
        ego = x_k[:, None]  # (N, 1, H, 2)
        sd_e, g_e = signed_distance(ego, ext.obs[e], ext.heading[e], ext.half_l[e],
                                    ext.half_w[e][..., None])
        ext_grad[:, :M] = g_e
        ext_bound[:, :M] = np.einsum("nmhd,nmhd->nmh", g_e, ego - origin) - (sd_e - p.r)
        if p.mutual_margin:  # the ego's own rectangle kept r away from each obstacle's centre
            own_l = np.array([v.l for v in vehicles])[:, None, None]
            sd_m, g_m = signed_distance(ext.obs[e], ego, heading[:, None], own_l,
                                        half_w[:, None, None])
            c = capacity
            ext_grad[:, c : c + M] = -g_m
            ext_bound[:, c : c + M] = np.einsum("nmhd,nmhd->nmh", -g_m, ego - origin) \
                - (sd_m - p.r)
    road = None
    if len(qp.road):
        normals, cs, los, his = [], [], [], []
        routes = [v.route for v in vehicles]  # in the QP's vehicle order
        for k in qp.road:
            route = routes[k]
            s, _ = route.path.project(x_k[k])
            foot, tangent = route.path.at(s)
            normal = np.stack([-tangent[:, 1], tangent[:, 0]], axis=1)
            normals.append(normal)
            cs.append(np.einsum("hd,hd->h", normal, foot - origin))
            lo, hi = route.bounds_at(s)
            los.append(np.broadcast_to(lo, s.shape))
            his.append(np.broadcast_to(hi, s.shape))
        c = np.stack(cs)
        road = (np.stack(normals), c + np.stack(los), c + np.stack(his))
    return JointRows(g, bound, ext_grad, ext_bound, road)
