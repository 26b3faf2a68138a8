"""Make the power-grasp examples, ``power_grasp_task.toml``: a palm, a proximal phalanx
and two fingertips closing on a cylinder, and ``power_grasp_palm_task.toml``: the same
grasp with two contacts on the palm.

    python examples/make_power_grasp.py

writes ``examples/power_grasp_task.toml`` and ``examples/power_grasp_palm_task.toml`` (a
test makes them again and compares the bytes).

How the task is made
--------------------
A hand of topology ``2R-(4R,2R)`` (metres): a 2R wrist (flexion about x, then roll about
the forearm's axis y, 8 cm behind the palm's centre), a palm, a finger of four revolute
joints (abduction about the palm's normal at its base, then knuckle, middle and distal
flexion, phalanges of 4.5, 3 and 2.5 cm, the flexion axes tilted 4 and 8 degrees from the
first as a real finger's are) and a thumb of two flexion joints (5 and 4 cm, the second
axis tilted 10 degrees). The finger's base is 3 cm in front of the palm's centre, the
thumb's 3 cm behind it, on opposite sides of a cylinder of radius 2 cm whose axis runs
along x, 3 cm below the palm's joint plane: its top touches the palm's underside.

Four contacts, the power grasp: the palm's underside at its centre (the link after the
wrist's second joint, ``link = "edge1_link2"``), the finger's proximal phalanx (the link
after its second joint, ``link = "edge2_link2"``), the finger's tip and the thumb's tip.
Pose 1 is the open hand (every joint at 0: the reference); pose 3 the grasp: the finger's
and thumb's flexion joints wrap them around the cylinder (their joints on a circle about
the cylinder's axis; finger flexion 79, 48 and 35 degrees, thumb 81 and 64), the
abduction at 0.12 rad, the wrist turned (-0.3, 0.25) rad; pose 2 is every joint half way
(the abduction out to 0.25 rad). At the grasp each contact is the point of the cylinder
radially below a point of its link (the palm's underside at its centre, on the
cylinder's top; the middle of the proximal phalanx; three quarters along each distal
phalanx: the pads), its frame's z axis the inward normal of the cylinder there, its x
axis along the cylinder's axis.
Every contact is fixed to its link, so its poses at 1 and 2 are the hand's forward
kinematics from the grasp back: the hand itself performs the task, which has a real
solution. 4 contacts, 8 joints, 3 poses: the design equations are square (m = 3).

The second example puts two contacts on the palm instead of one, 1.5 cm either side of
its centre along the cylinder's axis (``palm_front`` and ``palm_back``, both
``link = "edge1_link2"``): 5 contacts on 4 links. Two contacts on one rigid link fix its
displacement once, so the equations are square for the same 8 joints and 3 poses; the
tree it is solved on is ``2R*2-(2R*-(2R),2R)``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from handsynth.kinematics import (
    HandKinematics,
    dq_conjugate,
    dq_from_rotation_translation,
    dq_multiply,
    dq_transform_point,
    plucker_line,
    quaternion_from_matrix,
)
from handsynth.synthesis import DesignVariables, Task, save_task
from handsynth.topology import contact_links, parse_topology

ROOT = Path(__file__).resolve().parents[1]
TARGET = ROOT / "examples" / "power_grasp_task.toml"
PALM_TARGET = ROOT / "examples" / "power_grasp_palm_task.toml"
NOTATION = "2R-(4R,2R)"
#: Contacts: name, link (edge, joint) of the notation above.
CONTACTS = (("palm", (1, 2)), ("proximal", (2, 2)), ("fingertip", (2, 4)), ("thumb", (3, 2)))
#: The second example: two contacts on the palm.
PALM_CONTACTS = (("palm_front", (1, 2)), ("palm_back", (1, 2)), *CONTACTS[1:])
#: Where each palm contact touches, along the cylinder's axis (x) on the palm's underside.
PALM_POINTS = {"palm": 0.0, "palm_front": 0.015, "palm_back": -0.015}
RADIUS = 0.02
CENTRE = np.array([0.0, 0.0, -0.03])  # a point of the cylinder's axis (along x)
FINGER = (0.045, 0.03, 0.025)
THUMB = (0.05, 0.04)
HEADER = """A power grasp: the palm, the proximal phalanx of a finger, the finger's tip and the
thumb's tip close on a cylinder of radius 2 cm. 4 contacts, 3 poses: m = 3. Metres.

Made by: python examples/make_power_grasp.py (the script says how, in full). A hand of
topology 2R-(4R,2R) (a 2R wrist, a palm, a 4R finger and a 2R thumb) performs it
exactly, so it has a real solution. The palm and the proximal phalanx are contacts on
inner links (link = "edge<E>_link<K>"): solved on 2R*-(2R*-(2R),2R).
Pose 1: the open hand. Pose 2: half way. Pose 3: the grasp."""
PALM_HEADER = """A power grasp with two contacts on the palm: two points of the palm's
underside, 3 cm apart along the cylinder, the proximal phalanx of a finger, the finger's
tip and the thumb's tip close on a cylinder of radius 2 cm. 5 contacts on 4 links,
3 poses: m = 3. Metres.

Made by: python examples/make_power_grasp.py (the script says how, in full). A hand of
topology 2R-(4R,2R) performs it exactly, so it has a real solution. Both palm contacts
name the palm's link (link = "edge1_link2"); two contacts on one link fix it once:
solved on 2R*2-(2R*-(2R),2R).
Pose 1: the open hand. Pose 2: half way. Pose 3: the grasp."""


def _tilt(angle_deg: float) -> np.ndarray:
    """The x axis turned by ``angle_deg`` about z."""
    a = np.radians(angle_deg)
    return np.array([np.cos(a), np.sin(a), 0.0])


def _wrap(base: np.ndarray, lengths: tuple[float, ...], sense: float) -> list[float]:
    """Flexion angles (about +x) that put the joints of a chain from ``base`` (straight
    along ``-sense * y`` at 0) on the circle about the cylinder's axis through ``base``."""
    rel = base[1:] - CENTRE[1:]
    r = np.hypot(*rel)
    phi = np.arctan2(rel[1], rel[0])
    heading = np.pi if sense > 0 else 0.0  # angle of the straight chain in (y, z)
    angles = []
    point = base[1:]
    for length in lengths:
        phi += sense * 2 * np.arcsin(length / (2 * r))
        nxt = CENTRE[1:] + r * np.array([np.cos(phi), np.sin(phi)])
        d = nxt - point
        direction = np.arctan2(d[1], d[0])
        angles.append(float((direction - heading + np.pi) % (2 * np.pi) - np.pi))
        heading, point = direction, nxt
    return angles


def hand() -> tuple[list[np.ndarray], list[np.ndarray], np.ndarray]:
    """Joint axes, each joint's reference point and its far end, and the values (8, 3)."""
    wrist = np.array([0.0, 0.08, 0.0])
    f0 = np.array([0.0, -0.03, 0.0])
    f_knuckle = f0 + np.array([0.0, -0.005, 0.0])
    f1 = f_knuckle + np.array([0.0, -FINGER[0], 0.0])
    f2 = f1 + np.array([0.0, -FINGER[1], 0.0])
    f3 = f2 + np.array([0.0, -FINGER[2], 0.0])
    t0 = np.array([0.0, 0.03, 0.0])
    t1 = t0 + np.array([0.0, THUMB[0], 0.0])
    t2 = t1 + np.array([0.0, THUMB[1], 0.0])
    x, y, z = np.eye(3)
    axes = [
        plucker_line(x, wrist),
        plucker_line(y, wrist),
        plucker_line(z, f0),
        plucker_line(x, f_knuckle),
        plucker_line(_tilt(4.0), f1),
        plucker_line(_tilt(8.0), f2),
        plucker_line(x, t0),
        plucker_line(_tilt(10.0), t1),
    ]
    # each joint's point and the far end of the link after it (for the contact points)
    points = [wrist, wrist, f0, f_knuckle, f1, f2, t0, t1]
    ends = [wrist, wrist, f_knuckle, f1, f2, f3, t1, t2]
    grasp = np.array(
        [-0.3, 0.25, 0.12, *_wrap(f_knuckle, FINGER, 1.0), *_wrap(t0, THUMB, -1.0)]
    )
    values = np.stack([np.zeros(8), grasp / 2, grasp], axis=1)
    values[2, 1] = 0.25  # the abduction goes out and back a little
    return axes, [np.stack([p, e]) for p, e in zip(points, ends, strict=True)], values


def _frame_on_cylinder(point: np.ndarray) -> np.ndarray:
    """The contact frame (8,) at the point of the cylinder nearest ``point``."""
    radial = point - CENTRE
    radial[0] = 0.0
    inward = -radial / np.linalg.norm(radial)
    on = CENTRE + np.array([point[0], 0.0, 0.0]) - inward * RADIUS
    x = np.array([1.0, 0.0, 0.0])
    rotation = np.column_stack([x, np.cross(inward, x), inward])
    return dq_from_rotation_translation(quaternion_from_matrix(rotation), on)


def power_grasp_task(contacts=CONTACTS) -> tuple[Task, DesignVariables]:
    """The task (``contacts`` given as links of ``NOTATION``) and the generating design
    (joints in the order of ``NOTATION``)."""
    user = parse_topology(NOTATION)
    kin = HandKinematics(user)
    axes, segments, values = hand()
    axes = np.array(axes)
    first = np.cumsum([0, *user.joint_counts])
    # the contact points at the grasp, with the wrist at 0 (the palm frame at pose 1)
    grasp_hand = values[:, 2].copy()
    grasp_hand[:2] = 0.0
    links = kin.joint_displacements(axes, grasp_hand)
    along = {"proximal": 0.5, "fingertip": 0.75, "thumb": 0.75}
    palm_at_grasp = kin.joint_displacements(axes, values[:, 2])[1]  # the wrist's motion
    every = kin.joint_displacements(axes, values.T)  # (poses, joints, 8)
    poses = []
    for name, (edge, k) in contacts:
        joint = first[edge - 1] + k - 1
        if name in PALM_POINTS:  # the palm's underside, at its centre or along x
            point = np.array([PALM_POINTS[name], 0.0, -0.01])
        else:
            start, end = segments[joint]
            point = dq_transform_point(links[joint], (1 - along[name]) * start + along[name] * end)
        grasp = dq_multiply(palm_at_grasp, _frame_on_cylinder(point))
        reference = dq_multiply(dq_conjugate(every[2, joint]), grasp)
        poses.append(dq_multiply(every[:, joint], reference))
    leaf = {e: e for e in user.fingertips}
    task = Task(
        names=tuple(name for name, _ in contacts),
        edges=tuple(
            leaf.get(e) if k == user.joint_counts[e - 1] else None for _, (e, k) in contacts
        ),
        links=tuple(
            None if k == user.joint_counts[e - 1] and e in leaf else (e, k)
            for _, (e, k) in contacts
        ),
        poses=np.array(poses),
    )
    design = DesignVariables(axes, values, np.zeros((8, 0)), np.zeros((8, 0)))
    return task, design


def marked_design(design: DesignVariables, contacts=CONTACTS) -> DesignVariables:
    """The generating design with its joints in the order of the topology the task is
    solved on (``contact_links``: the pieces of a cut edge become new edges)."""
    user = parse_topology(NOTATION)
    marked, _, far_end = contact_links(user, [link for _, link in contacts])
    first = np.cumsum([0, *user.joint_counts])
    owner = {}  # marked edge -> (user edge, its first joint there)
    for edge in range(1, user.n_edges + 1):
        pieces = [e for e in marked.path_to_root(far_end[edge]) if e == edge or e > user.n_edges]
        offset = 0
        for piece in pieces[pieces.index(edge) :]:
            owner[piece] = (edge, offset)
            offset += marked.joint_counts[piece - 1]
    order = [
        first[owner[e][0] - 1] + owner[e][1] + j
        for e in range(1, marked.n_edges + 1)
        for j in range(marked.joint_counts[e - 1])
    ]
    return DesignVariables(
        design.axes[order], design.values[order], design.rates[order], design.accelerations[order]
    )


def main() -> None:
    task, _ = power_grasp_task()
    save_task(task, TARGET, header=HEADER)
    print(f"wrote {TARGET.relative_to(ROOT)}")
    palm, _ = power_grasp_task(PALM_CONTACTS)
    save_task(palm, PALM_TARGET, header=PALM_HEADER)
    print(f"wrote {PALM_TARGET.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
