"""A planar serial arm with a side-grasping gripper: forward kinematics, collision capsules,
inverse kinematics for grasping configurations (Krontiris et al. 2014, Sec. VI, Fig. 6).

This is the top-down version of the paper's Baxter arm on a shelf.  Joint ``i`` rotates link
``i`` relative to link ``i-1``; the base has a fixed heading ``base_angle``.  The last link
ends at the *wrist*; the gripper is a palm across the approach direction ``u`` (the direction
of the last link) and two fingers along ``u``.  A disc is grasped when its centre is at the
*grasp point* ``wrist + grasp_offset * u``, between the fingers, with a clearance ``gap`` on
each side, so the open gripper slides around a disc without touching it.

Links are drawn at one height: we do not model self-collision (on the real arm the links pass
above one another); joint limits keep the arm sensible.

>>> arm = PlanarArm(base=(0, 0), base_angle=1.5707963, lengths=(0.3, 0.3, 0.1),
...                 widths=(0.04, 0.04, 0.03), limits=[(-3, 3)] * 3)
>>> q = arm.ik_grasp((0.1, 0.5), 1.5707963)[0]
>>> [round(float(v), 6) for v in arm.grasp_point(q)]
[0.1, 0.5]
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt


@dataclass(frozen=True)
class Gripper:
    """Palm half-width is ``disc_radius + gap + finger_width / 2``; fingers have length
    ``finger_length`` from the palm; the grasped disc's centre sits ``grasp_offset`` ahead of
    the wrist."""

    finger_length: float = 0.1
    finger_width: float = 0.02
    gap: float = 0.012
    disc_radius: float = 0.04

    @property
    def half_width(self) -> float:
        return self.disc_radius + self.gap + self.finger_width / 2


@dataclass(frozen=True)
class PlanarArm:
    base: tuple[float, float]
    base_angle: float
    lengths: tuple[float, ...]
    widths: tuple[float, ...]
    limits: tuple[tuple[float, float], ...]
    gripper: Gripper = Gripper()

    @property
    def dof(self) -> int:
        return len(self.lengths)

    @property
    def grasp_offset(self) -> float:
        """Wrist to grasped disc centre: the disc clears the palm and the wrist's end cap by
        the gripper's ``gap``."""
        g = self.gripper
        return g.disc_radius + g.gap + max(g.finger_width, self.widths[-1]) / 2

    # ------------------------------------------------------------------ kinematics
    def joint_positions(self, q: npt.ArrayLike) -> np.ndarray:
        """``q (..., n)`` -> joint positions ``(..., n + 1, 2)`` (base first, wrist last)."""
        q = np.asarray(q, dtype=float)
        theta = self.base_angle + np.cumsum(q, axis=-1)
        steps = np.stack([np.cos(theta), np.sin(theta)], axis=-1) * np.asarray(self.lengths)[:, None]
        base = np.broadcast_to(np.asarray(self.base, dtype=float), q.shape[:-1] + (1, 2))
        return np.concatenate([base, base + np.cumsum(steps, axis=-2)], axis=-2)

    def approach(self, q: npt.ArrayLike) -> np.ndarray:
        """Unit approach direction ``u`` of the gripper, ``(..., 2)``."""
        theta = self.base_angle + np.sum(np.asarray(q, dtype=float), axis=-1)
        return np.stack([np.cos(theta), np.sin(theta)], axis=-1)

    def grasp_point(self, q: npt.ArrayLike) -> np.ndarray:
        """Where a grasped disc's centre is, ``(..., 2)``."""
        return self.joint_positions(q)[..., -1, :] + self.grasp_offset * self.approach(q)

    def capsules(self, q: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Collision capsules of links, palm and fingers: ``(a, b, rad)`` with ``a, b`` of
        shape ``(..., n + 3, 2)`` and ``rad (n + 3,)``."""
        pts = self.joint_positions(q)
        u = self.approach(q)
        n = np.stack([-u[..., 1], u[..., 0]], axis=-1)
        g = self.gripper
        wrist = pts[..., -1, :]
        h = g.half_width
        left0, right0 = wrist + h * n, wrist - h * n
        left1, right1 = left0 + g.finger_length * u, right0 + g.finger_length * u
        a = np.concatenate([pts[..., :-1, :], np.stack([left0, left0, right0], axis=-2)], axis=-2)
        b = np.concatenate([pts[..., 1:, :], np.stack([right0, left1, right1], axis=-2)], axis=-2)
        rad = np.concatenate([np.asarray(self.widths, dtype=float) / 2,
                              np.full(3, g.finger_width / 2)])
        return a, b, rad

    def sweep_bound(self, held: bool) -> np.ndarray:
        """Per joint, the farthest any point of the arm (and held disc) can be from that joint:
        a joint step ``dq`` moves no point farther than ``sum |dq_i| * bound_i``."""
        g = self.gripper
        tip = g.finger_length + g.half_width + (g.disc_radius if held else 0.0)
        rest = np.cumsum(np.asarray(self.lengths, dtype=float)[::-1])[::-1]
        return rest + tip

    def within_limits(self, q: npt.ArrayLike) -> np.ndarray | np.bool_:
        q = np.asarray(q, dtype=float)
        lo = np.array([a for a, _ in self.limits])
        hi = np.array([b for _, b in self.limits])
        return np.all((q >= lo - 1e-12) & (q <= hi + 1e-12), axis=-1)

    def sample(self, rng: np.random.Generator, count: int) -> np.ndarray:
        lo = np.array([a for a, _ in self.limits])
        hi = np.array([b for _, b in self.limits])
        return lo + (hi - lo) * rng.random((count, self.dof))

    # ------------------------------------------------------------------ inverse kinematics
    def ik_grasp(self, point: npt.ArrayLike, approach_angle: float) -> list[np.ndarray]:
        """Every configuration within the joint limits whose grasp point is ``point`` with the
        approach direction at ``approach_angle`` (radians, world frame).  Closed form for three
        joints (both elbow branches), numerical for other counts."""
        u = np.array([math.cos(approach_angle), math.sin(approach_angle)])
        wrist = np.asarray(point, dtype=float) - self.grasp_offset * u
        if self.dof == 3:
            sols = self._ik3(wrist - self.lengths[2] * u, approach_angle)
        else:
            sols = self._ik_numeric(wrist, approach_angle)
        out: list[np.ndarray] = []
        for q in sols:
            fit = self._fit_limits(q)
            if fit is not None and not any(np.allclose(fit, o, atol=1e-6) for o in out):
                out.append(fit)
        return out

    def _ik3(self, target: npt.ArrayLike, phi: float) -> list[np.ndarray]:
        l0, l1 = self.lengths[0], self.lengths[1]
        d = np.asarray(target, dtype=float) - np.asarray(self.base, dtype=float)
        r2 = float(d @ d)
        c = (r2 - l0 * l0 - l1 * l1) / (2 * l0 * l1)
        if c > 1 + 1e-12 or c < -1 - 1e-12:
            return []
        c = min(1.0, max(-1.0, c))
        sols = []
        for q1 in {math.acos(c), -math.acos(c)}:
            q0 = math.atan2(d[1], d[0]) - math.atan2(l1 * math.sin(q1), l0 + l1 * math.cos(q1)) \
                - self.base_angle
            q2 = phi - self.base_angle - q0 - q1
            sols.append(np.array([q0, q1, q2]))
        return sols

    def _ik_numeric(self, wrist: np.ndarray, phi: float) -> list[np.ndarray]:
        """Least squares on wrist position and heading from a deterministic set of starts."""
        from scipy.optimize import least_squares

        lo = np.array([a for a, _ in self.limits])
        hi = np.array([b for _, b in self.limits])

        def residual(q: np.ndarray) -> np.ndarray:
            pos = self.joint_positions(q)[-1]
            th = self.base_angle + q.sum() - phi
            return np.array([*(pos - wrist), math.sin(th) * 0.3, (1 - math.cos(th)) * 0.3])

        sols = []
        rng = np.random.default_rng(12345)
        starts = np.vstack([np.clip(np.zeros(self.dof), lo, hi),
                            lo + (hi - lo) * rng.random((16, self.dof))])
        for start in starts:
            res = least_squares(residual, start, bounds=(lo, hi), xtol=1e-15, ftol=1e-15,
                                gtol=1e-15, max_nfev=400)
            if np.linalg.norm(res.fun) < 1e-7:
                sols.append(res.x)
        return sols

    def _fit_limits(self, q: npt.ArrayLike) -> np.ndarray | None:
        """Wrap each joint by multiples of 2 pi into its limits, or ``None``."""
        q = np.array(q, dtype=float)
        for i, (lo, hi) in enumerate(self.limits):
            v = math.remainder(q[i], 2 * math.pi)
            for cand in (v, v + 2 * math.pi, v - 2 * math.pi):
                if lo - 1e-12 <= cand <= hi + 1e-12:
                    q[i] = cand
                    break
            else:
                return None
        return q
