"""Escapes from the ROV hull: can the LAUV, from a start pose, keep clear of the ROV body?

The envelope of problem 4 (``docs/envelope.md``, "Starts the LAUV can turn clear of the hull")
covers only the starts from which the LAUV can keep clear of the ROV body with one of these
escapes, flown from the start for the time of a full full-rudder turn while the water drifts
past the ROV (the ROV frame; ``docs/maneuvers.md``, "Start zones"):

* hold course (no rudder);
* a full-rudder turn to port, or to starboard, as
  :func:`~hybridverify.control.start_zones.turning_circle_clearance` flies it (the advance,
  then the circle of radius R(u) of :class:`~hybridverify.control.start_zones.TurnModel`),
  stopped after 10, 20, ... 350 deg of turn to hold the new course, or the full circle.

:func:`hull_turn_heading` flies the rule: problem 4's ``move_away`` makes its first turn inside
D on a side whose escape clears the hull (``hull_turns``), since the rule admits a heading for
some escape, not for the turn away from the ROV.

The obstacle is the ROV body, the box x in [0, L], |y| <= W/2 of the ROV frame, which the
LAUV's centre must keep ``hull`` (half its length plus its radius) away from.  Everything is
horizontal and in the ROV frame (x forward, y to starboard, headings from +x towards +y).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from hybridverify.control.start_zones import PORT, STARBOARD, TURN_MODEL, TurnModel
from hybridverify.vehicles.kinematics import wrap_angle

__all__ = ["STRAIGHT", "TAIL_SAMPLES", "TURN_SAMPLES", "TURN_STOPS", "box_distance",
           "escape_clearances", "escape_clearances_by_side", "escape_horizon",
           "hull_turn_heading"]

#: samples of a full circle (every 2 deg of turn) and of the straight escape over the horizon
TURN_SAMPLES = 180
#: where a turn may stop (every 10 deg, the last a full circle) and the samples of the course
#: held after it to the horizon
TURN_STOPS = 36
TAIL_SAMPLES = 60


def box_distance(x: np.ndarray, y: np.ndarray, length: float, width: float) -> np.ndarray:
    """Distance (m) of the points (x, y) from the box x in [0, length], |y| <= width / 2
    (0 inside)."""
    dx = np.maximum(np.maximum(-x, x - length), 0.0)
    dy = np.maximum(np.abs(y) - width / 2, 0.0)
    return np.hypot(dx, dy)


def escape_horizon(surge: float, model: TurnModel = TURN_MODEL) -> float:
    """The time (s) of a full full-rudder turn at ``surge``: the advance, then 2 pi R(u)."""
    u = max(float(surge), model.min_surge)
    return (model.advance + 2.0 * math.pi * model.radius(u)) / u


def escape_clearances(position: Sequence[float], headings: np.ndarray, surge: float,
                      drift: Sequence[float], length: float, width: float, hull: float,
                      model: TurnModel = TURN_MODEL, samples: int = TURN_SAMPLES
                      ) -> np.ndarray:
    """For each start heading (rad), the best clearance (m) from the ROV body, less ``hull``,
    over the escapes of the module docstring (negative: every escape hits the hull).

    Each escape is sampled at ``samples`` + 1 instants over :func:`escape_horizon` (the
    circle every 2 deg of turn by default, about 0.15 m apart at 1.5 m/s), the advance at
    ``samples // 10`` + 1, the course held after a stopped turn at TAIL_SAMPLES + 1;
    ``drift`` is the water past the ROV in the ROV frame.
    """
    by_side = escape_clearances_by_side(position, headings, surge, drift, length, width, hull,
                                        model, samples)
    return np.maximum(by_side[STRAIGHT], np.maximum(by_side[PORT], by_side[STARBOARD]))


#: the key of the hold-course escape in :func:`escape_clearances_by_side`
STRAIGHT = 0


def escape_clearances_by_side(position: Sequence[float], headings: np.ndarray, surge: float,
                              drift: Sequence[float], length: float, width: float,
                              hull: float, model: TurnModel = TURN_MODEL,
                              samples: int = TURN_SAMPLES) -> dict[int, np.ndarray]:
    """:func:`escape_clearances` escape by escape: {STRAIGHT: hold course, PORT: the best
    stopped turn to port, STARBOARD: to starboard}, each an array over ``headings``."""
    u = max(float(surge), model.min_surge)
    r = model.radius(u)
    omega = u / r
    t0 = model.advance / u
    wx, wy = float(drift[0]), float(drift[1])
    px, py = float(position[0]), float(position[1])
    psi = np.asarray(headings, dtype=float)[:, None]
    c, s = np.cos(psi), np.sin(psi)
    # hold course over the horizon
    t = np.linspace(0.0, escape_horizon(u, model), samples + 1)[None, :]
    straight = box_distance(px + (u * c + wx) * t, py + (u * s + wy) * t, length, width)
    out = {STRAIGHT: straight.min(axis=1) - float(hull)}
    # the advance (common to both turns), then the circle on each side
    ta = np.linspace(0.0, t0, samples // 10 + 1)[None, :]
    advance = box_distance(px + (u * c + wx) * ta, py + (u * s + wy) * ta, length,
                           width).min(axis=1)
    x0, y0 = px + (u * c + wx) * t0, py + (u * s + wy) * t0
    theta = np.linspace(0.0, 2.0 * math.pi, samples + 1)[None, :]
    tau = theta / omega
    horizon = escape_horizon(u, model)
    every = samples // TURN_STOPS          # a stop every 360 / TURN_STOPS deg of turn
    lag = np.linspace(0.0, 1.0, TAIL_SAMPLES + 1)[None, None, :]
    for side in (PORT, STARBOARD):
        cx, cy = x0 - side * r * s, y0 + side * r * c
        phi = psi + side * theta
        x = cx + side * r * np.sin(phi) + wx * tau
        y = cy - side * r * np.cos(phi) + wy * tau
        # the clearance of the turn so far, at each sample of the circle
        so_far = np.minimum(advance[:, None],
                            np.minimum.accumulate(box_distance(x, y, length, width), axis=1))
        # stop the turn at each stop, then hold the new course to the horizon
        k = np.arange(every, samples + 1, every)
        xs, ys, heading = x[:, k][..., None], y[:, k][..., None], phi[:, k][..., None]
        rest = (horizon - t0 - tau[0, k])[None, :, None] * lag
        tail = box_distance(xs + (u * np.cos(heading) + wx) * rest,
                            ys + (u * np.sin(heading) + wy) * rest, length, width).min(axis=2)
        out[side] = np.minimum(so_far[:, k], tail).max(axis=1) - float(hull)
    return out


def hull_turn_heading(psi: float, psi_desired: float, position: Sequence[float], surge: float,
                      drift: Sequence[float], length: float, width: float, hull: float, *,
                      side: int | None = None, small: float = math.radians(20.0),
                      model: TurnModel = TURN_MODEL) -> tuple[float, int | None]:
    """A heading command that makes a large turn near the ROV on a side that escapes its hull.

    The counterpart, against the ROV body, of
    :func:`~hybridverify.control.start_zones.clear_turn_heading` (against D): inside D every
    turn crosses D, and what matters is the hull.  When the turn still to go exceeds ``small``
    and the way the command turns (the shorter way to ``psi_desired``) has a worse escape
    (:func:`escape_clearances_by_side`) than the other side, and its own hits the hull,
    command a heading a quarter turn ahead on the other side.  ``side`` is the side chosen at
    an earlier sample (kept until the turn is small); returns (heading, side to remember).
    """
    e = wrap_angle(float(psi_desired) - float(psi))
    if abs(e) <= small:
        return float(psi_desired), None
    short = STARBOARD if e > 0 else PORT
    if side is None:
        clear = escape_clearances_by_side(position, np.array([float(psi)]), surge, drift,
                                          length, width, hull, model)
        here, there = float(clear[short][0]), float(clear[-short][0])
        side = short if here >= 0.0 or here >= there else -short
    if side == short:
        return float(psi_desired), side
    return wrap_angle(float(psi) + side * math.pi / 2), side
