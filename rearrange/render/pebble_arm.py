"""Pictures of the 3-D shelf world, headless: PyBullet's software renderer (TinyRenderer,
``getCameraImage`` in DIRECT mode, no window or GPU) draws the arm's URDF meshes, the shelf
and the cylinders; Pillow writes PNG and GIF.

``.png``: the start arrangement beside the goal (``view="start"`` or ``"goal"`` draws one);
with a plan, ``.gif``: the arm moving along the plan's joint trajectory, the carried cylinder
following the tool frame, the goal poses marked as flat green discs.
"""
from __future__ import annotations

import numpy as np

from rearrange.geometry.arm_scene import HELD_IN_TOOL

SIZE = (480, 360)


class _Stage:
    def __init__(self, world):
        self.world = world
        self.sc = sc = world.scene_for([], visual=True)
        pb, cid = sc.pb, sc.cid
        r, h = world.radius, world.height
        vis = pb.createVisualShape(pb.GEOM_CYLINDER, radius=r, length=h,
                                   rgbaColor=[0.08, 0.40, 0.75, 1], physicsClientId=cid)
        self.bodies = [pb.createMultiBody(0, -1, vis, [0, 0, -10 - i], physicsClientId=cid)
                       for i in range(world.k)]
        mark = pb.createVisualShape(pb.GEOM_CYLINDER, radius=r, length=0.002,
                                    rgbaColor=[0.18, 0.49, 0.20, 1], physicsClientId=cid)
        for g in world.goal:
            x, y, _ = world.pose_xyz(world.poses[g])
            pb.createMultiBody(0, -1, mark, [x, y, world.shelf.z + 0.001], physicsClientId=cid)
        x0, y0, x1, y1 = world.shelf.board
        target = [(x0 + x1) / 2, (y0 + y1) / 2, world.shelf.z + world.shelf.clear / 3]
        base = np.asarray(world.robot.base, dtype=float)
        eye = base + np.array([-0.55, -0.9, 0.95]) * max(1.0, (x1 - base[0]) / 0.8)
        self.view = pb.computeViewMatrix(eye.tolist(), target, [0, 0, 1])
        self.proj = pb.computeProjectionMatrixFOV(50, SIZE[0] / SIZE[1], 0.05, 6.0)

    def frame(self, q, standing, held=None):
        """An RGB array of the arm at ``q`` with cylinders at ``standing`` centres and, when
        ``held`` is a cylinder's tool-frame transform, one in the gripper."""
        pb, cid, sc = self.sc.pb, self.sc.cid, self.sc
        sc.set_q(q)
        spots = [list(c) for c in standing]
        if held is not None:
            s = pb.getLinkState(sc.robot, sc.tool, computeForwardKinematics=True,
                                physicsClientId=cid)
            pos, orn = pb.multiplyTransforms(s[4], s[5], [0, 0, 0], held)
            spots.append((list(pos), orn))
        for i, body in enumerate(self.bodies):
            if i < len(spots):
                c = spots[i]
                pos, orn = (c, [0, 0, 0, 1]) if len(c) == 3 else c
            else:
                pos, orn = [0, 0, -10 - i], [0, 0, 0, 1]
            pb.resetBasePositionAndOrientation(body, pos, orn, physicsClientId=cid)
        img = pb.getCameraImage(SIZE[0], SIZE[1], self.view, self.proj,
                                renderer=pb.ER_TINY_RENDERER, physicsClientId=cid)
        return np.reshape(np.asarray(img[2], dtype=np.uint8), (SIZE[1], SIZE[0], 4))[..., :3]


def _centres(world, indices):
    return [world.pose_xyz(world.poses[i]) for i in indices]


def plan_frames(world, plan, per_segment: int = 6):
    """``(q, standing centres, held?)`` along the plan: ``per_segment`` frames a polyline."""
    standing = _centres(world, world.start)
    out = [(np.asarray(world.safe), list(standing), False)]
    for a in plan.get("actions", []):
        pick = tuple(world.pose_xyz(a["pick"]))
        place = tuple(world.pose_xyz(a["place"]))
        for name in ("reach", "transfer", "retract"):
            seg = np.asarray(a[name], dtype=float)
            if name == "transfer":
                standing = [c for c in standing if np.linalg.norm(np.subtract(c, pick)) > 1e-6]
            if name == "retract":
                standing = standing + [place]
            picks = np.linspace(0, len(seg) - 1, min(len(seg), per_segment)).round().astype(int)
            for j in picks:
                out.append((seg[j], list(standing), name == "transfer"))
    return out


def render_pebble_arm(world, plan, out, view=None):
    from PIL import Image

    from rearrange.io.files import atomic_output

    st = _Stage(world)
    out = str(out)
    if out.endswith(".gif"):
        if not plan or not plan.get("actions"):
            frames = [st.frame(world.safe, _centres(world, world.start))]
        else:
            from rearrange.render.frames import thin

            frames = [st.frame(q, c, HELD_IN_TOOL if h else None)
                      for q, c, h in thin(plan_frames(world, plan))]
        images = [Image.fromarray(f) for f in frames]
        with atomic_output(out) as path:
            images[0].save(path, format="GIF", save_all=True, append_images=images[1:],
                           duration=120, loop=0)
        return out
    start = st.frame(world.safe, _centres(world, world.start))
    goal = st.frame(world.safe, _centres(world, world.goal))
    pic = start if view == "start" else goal if view == "goal" else np.hstack([start, goal])
    with atomic_output(out) as path:
        Image.fromarray(pic).save(path, format="PNG")
    return out
