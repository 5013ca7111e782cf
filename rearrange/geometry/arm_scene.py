"""A URDF arm, a shelf of boxes and upright cylinders in one PyBullet world (DIRECT mode, no
window): forward kinematics, collision queries with a distance margin, inverse kinematics for
side grasps (Krontiris et al. 2014, Sec. VI-VII: a 7-DOF arm over a 3-D shelf).

PyBullet reads the URDF (meshes, joint limits) and does the narrow-phase collision tests
(``getClosestPoints`` with a distance threshold gives the planner's margin).  Three extra
bodies make the queries cheap: the static geometry as *one* multibody of box links, every
stable pose's cylinder as *one* multibody whose link index is the pose index (one query says
which poses an arm configuration hits), and a single cylinder that follows the gripper when
an object is held.

The fingers stay open: a grasp is the open gripper around a cylinder with clearance, as in the
planar world, and the held object moves rigidly with the tool frame.
"""
from __future__ import annotations

import contextlib
import math
import os
import weakref

import numpy as np

#: the held cylinder's frame in the tool frame: its axis along the tool's x axis (a side grasp
#: holds the hand with x vertical), its centre at the tool point
HELD_IN_TOOL = (0.0, math.sqrt(0.5), 0.0, math.sqrt(0.5))    # 90 degrees about y
#: how far the held cylinder's lowest point may be below the board's top (resting contact)
REST_TOL = 1e-4


@contextlib.contextmanager
def _quiet():
    """The process's C-level standard output and error go nowhere inside: PyBullet
    prints its build time on standard error when it loads, a second line where a bad
    input's one error line is promised (and noise in every command's output)."""
    import ctypes
    import sys

    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 1)
            os.dup2(null.fileno(), 2)
            try:
                yield
            finally:
                ctypes.CDLL(None).fflush(None)  # what is still in C's buffers goes too
    finally:
        for fd, old in zip((1, 2), saved):
            os.dup2(old, fd)
            os.close(old)


def pybullet():
    """The ``pybullet`` module, loaded quietly (:func:`_quiet`)."""
    import sys

    if "pybullet" not in sys.modules:
        with _quiet():
            import pybullet  # noqa: F401
    return sys.modules["pybullet"]


def connect(pb) -> int:
    """A DIRECT physics client, started quietly (:func:`_quiet`)."""
    with _quiet():
        return pb.connect(pb.DIRECT)


def quat_matrix(quat) -> np.ndarray:
    pb = pybullet()
    return np.asarray(pb.getMatrixFromQuaternion(quat), dtype=float).reshape(3, 3)


def matrix_quat(R) -> tuple:
    """Rotation matrix -> (x, y, z, w) quaternion (Shepperd's method)."""
    R = np.asarray(R, dtype=float)
    t = np.trace(R)
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        return ((R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, s / 4)
    i = int(np.argmax(np.diag(R)))
    j, k = (i + 1) % 3, (i + 2) % 3
    s = math.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k]) * 2
    q = [0.0, 0.0, 0.0, 0.0]
    q[i] = s / 4
    q[j] = (R[j, i] + R[i, j]) / s
    q[k] = (R[k, i] + R[i, k]) / s
    q[3] = (R[k, j] - R[j, k]) / s
    return tuple(q)


def _boxes_body(pb, cid, boxes, rgba=None):
    """One static multibody with a box link per ``(lo, hi)``; returns its id."""
    n = len(boxes)
    cols, vis, pos = [], [], []
    for lo, hi in boxes:
        half = [(b - a) / 2 for a, b in zip(lo, hi)]
        cols.append(pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=cid))
        vis.append(pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=rgba,
                                        physicsClientId=cid) if rgba else -1)
        pos.append([(a + b) / 2 for a, b in zip(lo, hi)])
    return _multibody(pb, cid, cols, vis, pos)


def _multibody(pb, cid, cols, vis, pos):
    n = len(cols)
    return pb.createMultiBody(0, -1, -1, [0, 0, 0], linkMasses=[0] * n,
                              linkCollisionShapeIndices=cols, linkVisualShapeIndices=vis,
                              linkPositions=pos, linkOrientations=[[0, 0, 0, 1]] * n,
                              linkInertialFramePositions=[[0, 0, 0]] * n,
                              linkInertialFrameOrientations=[[0, 0, 0, 1]] * n,
                              linkParentIndices=[0] * n, linkJointTypes=[pb.JOINT_FIXED] * n,
                              linkJointAxis=[[0, 0, 1]] * n, physicsClientId=cid)


class ArmScene:
    """The PyBullet world of one :class:`~rearrange.geometry.shelf3d.ArmWorld`.

    ``robot``: the resolved URDF path, base position and yaw, the arm joints' names (``None``:
    every revolute joint), the tool link and the finger joints with their open positions.
    """

    def __init__(self, urdf, base, base_yaw, joints, tool_link, fingers, boxes, pose_xyz,
                 radius, height, visual=False):
        pb = pybullet()
        self.pb = pb
        self.cid = cid = connect(pb)
        weakref.finalize(self, _disconnect, pb, cid)
        self.radius, self.height = float(radius), float(height)
        orn = pb.getQuaternionFromEuler([0, 0, base_yaw])
        self.robot = pb.loadURDF(str(urdf), list(base), orn, useFixedBase=True,
                                 physicsClientId=cid)
        names, kinds, movable, self.limits = {}, {}, [], {}
        for j in range(pb.getNumJoints(self.robot, physicsClientId=cid)):
            info = pb.getJointInfo(self.robot, j, physicsClientId=cid)
            name, link = info[1].decode(), info[12].decode()
            names[name] = j
            names.setdefault(link, j)                      # a link's index is its joint's
            kinds[j] = info[2]
            if info[2] != pb.JOINT_FIXED:
                movable.append(j)
            self.limits[j] = (info[8], info[9])
        self.names = names
        if joints is None:
            joints = [j for j in movable if kinds[j] == pb.JOINT_REVOLUTE
                      and not any(j == names.get(f) for f in fingers)]
        else:
            joints = [names[n] for n in joints]
        self.joints = list(joints)
        self.movable = movable
        self.tool = names[tool_link]
        self.lo = np.array([self.limits[j][0] for j in self.joints])
        self.hi = np.array([self.limits[j][1] for j in self.joints])
        for f, value in fingers.items():
            pb.resetJointState(self.robot, names[f], value, physicsClientId=cid)
        self.finger_state = {names[f]: v for f, v in fingers.items()}
        rgba_shelf = [0.55, 0.43, 0.39, 1] if visual else None
        self.static = _boxes_body(pb, cid, boxes, rgba_shelf)
        cyl = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=radius, height=height,
                                      physicsClientId=cid)
        P = len(pose_xyz)
        self.n_poses = P
        self.poses_body = _multibody(pb, cid, [cyl] * P, [-1] * P,
                                     [list(map(float, p)) for p in pose_xyz]) if P else None
        self.held = pb.createMultiBody(0, cyl, -1, [0, 0, -10], physicsClientId=cid)
        # the hand's links (rigid with the last arm joint); self-collision is checked between
        # the largest of them (the palm) and the base's two links, the one self-collision a
        # side-grasping arm in front of a shelf risks (adjacent links' meshes touch by design)
        last = self.joints[-1]
        self.hand_links = [j for j in range(pb.getNumJoints(self.robot, physicsClientId=cid))
                           if j >= last]
        shaped = [j for j in self.hand_links
                  if pb.getCollisionShapeData(self.robot, j, physicsClientId=cid)]
        self.palm = max(shaped, key=lambda j: _aabb_volume(pb, cid, self.robot, j)) \
            if shaped else last
        self.base_links = [-1, self.joints[0]]
        self._q = None
        self.board_link = 0                    # the first static box is board-and-cabinet
        self.board_z = float(boxes[0][1][2])
        self.board_xy = (boxes[0][0][0], boxes[0][0][1], boxes[0][1][0], boxes[0][1][1])
        self.self_margin = 0.0

    # ------------------------------------------------------------------ state
    def set_q(self, q) -> None:
        q = [float(v) for v in q]
        if self._q == q:
            return
        self.pb.resetJointStatesMultiDof(self.robot, self.joints, [[v] for v in q],
                                         physicsClientId=self.cid)
        self._q = q

    def tool_pose(self, q):
        """Tool frame at ``q``: ``(position (3,), rotation (3, 3))``."""
        self.set_q(q)
        s = self.pb.getLinkState(self.robot, self.tool, computeForwardKinematics=True,
                                 physicsClientId=self.cid)
        return np.asarray(s[4], dtype=float), quat_matrix(s[5])

    def link_frame(self, link):
        s = self.pb.getLinkState(self.robot, link, computeForwardKinematics=True,
                                 physicsClientId=self.cid)
        return np.asarray(s[4], dtype=float)

    def within_limits(self, q) -> bool:
        q = np.asarray(q, dtype=float)
        return bool(np.all(q >= self.lo - 1e-9) and np.all(q <= self.hi + 1e-9))

    # ------------------------------------------------------------------ collisions
    def _near(self, a, b, margin, link_a=None):
        kw = {} if link_a is None else {"linkIndexA": link_a}
        return self.pb.getClosestPoints(a, b, margin, physicsClientId=self.cid, **kw)

    def place_held(self, q, rel=HELD_IN_TOOL, rel_pos=(0.0, 0.0, 0.0)):
        """Move the held cylinder to the tool frame at ``q`` times ``(rel_pos, rel)``."""
        self.set_q(q)
        s = self.pb.getLinkState(self.robot, self.tool, computeForwardKinematics=True,
                                 physicsClientId=self.cid)
        pos, orn = self.pb.multiplyTransforms(s[4], s[5], list(rel_pos), rel)
        self.pb.resetBasePositionAndOrientation(self.held, pos, orn, physicsClientId=self.cid)
        return pos, orn

    def clearance_static(self, q, held: bool, probe: float) -> float:
        """Distance from the arm (and the held cylinder) to the static geometry, capped at
        ``probe``; ``-1`` when the hand is within ``probe`` of the links at the base or the
        held cylinder dips below the board.  The board is not a collision body for the held
        cylinder: it stands on it at a grasp, so it is tested analytically (its lowest point
        not below the board's top, within :data:`REST_TOL`)."""
        self.set_q(q)
        d = min([probe] + [c[8] for c in self._near(self.robot, self.static, probe)])
        for b in self.base_links:
            if self.pb.getClosestPoints(self.robot, self.robot, self.self_margin,
                                        linkIndexA=self.palm, linkIndexB=b,
                                        physicsClientId=self.cid):
                return -1.0
        if held:
            pos, orn = self.place_held(q)
            d = min([d] + [c[8] for c in self._near(self.held, self.static, probe)
                           if c[4] != self.board_link])
            if self.below_board(pos, orn):
                return -1.0
        return float(d)

    def below_board(self, pos, orn) -> bool:
        """The held cylinder, over the board (its centre within a radius of the board's
        outline), reaches below the board's top."""
        x0, y0, x1, y1 = self.board_xy
        r = math.hypot(self.radius, self.height / 2)
        over = x0 - r <= pos[0] <= x1 + r and y0 - r <= pos[1] <= y1 + r
        return over and self.held_lowest(pos, orn) < self.board_z - REST_TOL

    def add_cylinders(self, n: int) -> list:
        """``n`` free cylinder bodies (parked below the floor), for the checker's objects."""
        cyl = self.pb.createCollisionShape(self.pb.GEOM_CYLINDER, radius=self.radius,
                                           height=self.height, physicsClientId=self.cid)
        return [self.pb.createMultiBody(0, cyl, -1, [0, 0, -10 - i], physicsClientId=self.cid)
                for i in range(n)]

    def touching(self, a, b, margin: float = 0.0, **kw) -> bool:
        return bool(self.pb.getClosestPoints(a, b, margin, physicsClientId=self.cid, **kw))

    def held_lowest(self, pos, orn) -> float:
        """Lowest point of the held cylinder with centre ``pos`` and orientation ``orn``."""
        a = quat_matrix(orn)[:, 2]
        az = min(1.0, abs(float(a[2])))
        return float(pos[2]) - self.height / 2 * az - self.radius * math.sqrt(1 - az * az)

    def hits_static(self, q, held: bool, margin: float) -> bool:
        return self.clearance_static(q, held, margin + 1e-6) <= margin

    def pose_distances(self, q, held: bool, probe: float) -> dict:
        """``{pose: distance}`` of the stable poses' cylinders within ``probe`` of the arm
        (and of the held cylinder)."""
        out: dict[int, float] = {}
        if self.poses_body is None:
            return out
        self.set_q(q)
        found = self._near(self.robot, self.poses_body, probe)
        if held:
            self.place_held(q)
            found = list(found) + list(self._near(self.held, self.poses_body, probe))
        for c in found:
            if c[8] < out.get(c[4], math.inf):
                out[c[4]] = c[8]
        return out

    def pose_hits(self, q, held: bool, margin: float) -> set:
        """Indices of the stable poses whose cylinders are within ``margin`` of the arm (and of
        the held cylinder); touching counts when ``margin`` is 0."""
        return {p for p, d in self.pose_distances(q, held, margin + 1e-6).items()
                if d <= margin}

    # ------------------------------------------------------------------ kinematics
    def sweep_bound(self, q_ref, held: bool) -> np.ndarray:
        """Per arm joint ``i``, a bound on the distance from joint ``i``'s axis to any point of
        the links it moves (and of a held cylinder): a joint step ``dq`` moves no point farther
        than ``sum |dq_i| bound_i``.  Joint-to-joint distances are rigid, and every link's
        geometry lies within its AABB's farthest corner from its own frame, so the sum along
        the chain plus that extent bounds it in every configuration."""
        pb, cid = self.pb, self.cid
        self.set_q(q_ref)
        origins = [self.link_frame(j) for j in self.joints]
        last = self.joints[-1]
        ext = []
        for j in self.joints:
            group = [j] if j != last else self.hand_links
            e = 0.0
            for link in group:
                lo, hi = pb.getAABB(self.robot, link, physicsClientId=cid)
                corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                                    for z in (lo[2], hi[2])])
                e = max(e, float(np.linalg.norm(corners - self.link_frame(j), axis=1).max()))
            if j == last and held:
                tool, _ = self.tool_pose(q_ref)
                e = max(e, float(np.linalg.norm(tool - origins[-1]))
                        + math.hypot(self.radius, self.height / 2))
            ext.append(e)
        n = len(self.joints)
        out = np.zeros(n)
        for i in range(n):
            run, best = 0.0, 0.0
            for j in range(i, n):
                if j > i:
                    run += float(np.linalg.norm(origins[j] - origins[j - 1]))
                best = max(best, run + ext[j])
            out[i] = best
        return out

    def ik(self, pos, R, seeds, tol: float = 1e-5, iters: int = 100, rest=None) -> list:
        """Configurations within the joint limits putting the tool at ``pos`` with rotation
        ``R``: PyBullet's IK from each seed (null-space rest pose = the seed), refined by
        damped least squares on the full 6-D error.  Distinct solutions, in seed order; with
        ``rest``, each solution is first moved along the arm's self-motion towards ``rest``
        (:meth:`_posture`) and the solutions come nearest to ``rest`` first."""
        pb, cid = self.pb, self.cid
        pos = np.asarray(pos, dtype=float)
        R = np.asarray(R, dtype=float)
        quat = matrix_quat(R)
        lo, hi = list(self.lo), list(self.hi)
        idx = [self.movable.index(j) for j in self.joints]
        out: list[np.ndarray] = []
        for seed in seeds:
            seed = np.clip(np.asarray(seed, dtype=float), self.lo, self.hi)
            self.set_q(seed)
            sol = pb.calculateInverseKinematics(
                self.robot, self.tool, pos.tolist(), quat, lowerLimits=lo, upperLimits=hi,
                jointRanges=[b - a for a, b in zip(lo, hi)], restPoses=seed.tolist(),
                maxNumIterations=100, residualThreshold=1e-6, physicsClientId=cid)
            # PyBullet's answer may leave the limits (they are soft there); the seed itself
            # is the second start of the refinement
            q = None
            for start in (np.asarray(sol, dtype=float)[idx], seed):
                q = self._dls(np.clip(start, self.lo, self.hi), pos, R, tol, iters)
                if q is not None:
                    break
            if q is not None and rest is not None:
                q = self._posture(q, pos, R, np.asarray(rest, dtype=float), tol)
            # after the posture step, solutions from different seeds that agree to a few
            # hundredths of a radian are the same grasp
            same = 1e-3 if rest is None else 0.05
            if q is not None and not any(np.abs(q - o).max() < same for o in out):
                out.append(q)
        if rest is not None:
            out.sort(key=lambda q: float(np.linalg.norm(q - rest)))
        return out

    def _posture(self, q, pos, R, rest, tol, steps: int = 25):
        """Slide an IK solution along the self-motion manifold of the redundant arm towards
        ``rest`` (the null-space projection ``(I - J^+ J)(rest - q)``, then damped least
        squares back onto the grasp), while that brings it nearer.  A 7-DOF arm has a
        one-parameter family of solutions per grasp; without this, seeds land anywhere on it
        (a shoulder turned by 180 degrees with the elbow compensating), and the straight
        joint-space edges of the roadmap cannot join grasps of neighbouring poses."""
        n = len(q)
        for _ in range(steps):
            J = self._jacobian(q)
            step = (np.eye(n) - np.linalg.pinv(J) @ J) @ (rest - q)
            if float(np.linalg.norm(step)) < 1e-4:
                break
            nxt = self._dls(np.clip(q + 0.5 * step, self.lo, self.hi), pos, R, tol, 30)
            if nxt is None or np.linalg.norm(nxt - rest) >= np.linalg.norm(q - rest) - 1e-5:
                break
            q = nxt
        return q

    def _jacobian(self, x) -> np.ndarray:
        """The tool's geometric Jacobian ``(6, n)`` over the arm joints at ``x``."""
        pb, cid = self.pb, self.cid
        idx = [self.movable.index(j) for j in self.joints]
        zero = [0.0] * len(self.movable)
        self.set_q(x)
        full = [s[0] for s in pb.getJointStates(self.robot, self.movable, physicsClientId=cid)]
        lin, ang = pb.calculateJacobian(self.robot, self.tool, [0, 0, 0], full, zero, zero,
                                        physicsClientId=cid)
        return np.vstack([np.asarray(lin)[:, idx], np.asarray(ang)[:, idx]])

    def _dls(self, q, pos, R, tol, iters):
        """Damped least squares within the joint limits (Levenberg-Marquardt): the step
        ``dq = -(J^T J + lambda I)^-1 J^T e`` on the 6-D tool error ``e`` (position, and the
        rotation error ``-1/2 sum_i R_c[:, i] x R[:, i]``) with PyBullet's geometric
        Jacobian; a joint the step pushes past its limit is held there and the step solved
        again for the others; ``lambda`` shrinks after a step that lowers the error and
        grows after one that does not.  PyBullet's own IK treats limits softly, so its
        answer is only a start.  ``None`` when the error does not fall below ``tol``."""
        def error(x):
            p, Rc = self.tool_pose(x)
            return np.concatenate([p - pos, -0.5 * np.cross(Rc.T, R.T).sum(axis=0)])

        q = np.clip(np.asarray(q, dtype=float), self.lo, self.hi)
        e = error(q)
        cost, lam, n = float(e @ e), 1e-3, len(q)
        for _ in range(iters):
            if np.abs(e).max() < tol:
                return q
            J = self._jacobian(q)
            free = np.ones(n, dtype=bool)
            for _pass in range(2):
                Jf = J * free
                dq = -np.linalg.solve(Jf.T @ Jf + lam * np.eye(n), Jf.T @ e) * free
                out = ((q + dq < self.lo) & (dq < 0)) | ((q + dq > self.hi) & (dq > 0))
                if not out.any():
                    break
                free &= ~out
            q_new = np.clip(q + dq, self.lo, self.hi)
            e_new = error(q_new)
            c_new = float(e_new @ e_new)
            if c_new < cost:
                q, e, cost, lam = q_new, e_new, c_new, max(lam / 3, 1e-7)
            else:
                lam *= 4
                if lam > 1e4:
                    break
        return q if np.abs(e).max() < tol else None


def _aabb_volume(pb, cid, body, link) -> float:
    lo, hi = pb.getAABB(body, link, physicsClientId=cid)
    return float(np.prod(np.subtract(hi, lo)))


def _disconnect(pb, cid):
    try:
        pb.disconnect(physicsClientId=cid)
    except Exception:  # the interpreter may be shutting down; nothing to release then
        pass
