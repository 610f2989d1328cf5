"""The usable workspace of the 6-DoF example robot in a room: wrench-feasible and free of
interference (cable–cable, cables through the platform body, cables and body against a floor,
a column and a table read from an STL file that this script writes).

Run from the repository root:  python examples/interference_6dof.py
Writes examples/table.stl, examples/room.toml and docs/interference_workspace.png, and
docs/interference_robot.png (the robot at a pose where cables touch the table).
"""

from pathlib import Path

import numpy as np

import cdpr
from cdpr.interference import write_stl

HERE = Path(__file__).resolve().parent
DOCS = HERE.parent / "docs"


def box_mesh(lo, hi):
    """The 12 triangles of an axis-aligned box (outward normals)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    v = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    tris = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
    return v, np.array(tris)


def table(centre, size=(2.0, 1.2), height=0.8, top=0.05, leg=0.08):
    """A table: a top and four legs, as one triangle mesh."""
    cx, cy = centre
    sx, sy = size[0] / 2, size[1] / 2
    parts = [box_mesh([cx - sx, cy - sy, height - top], [cx + sx, cy + sy, height])]
    for dx in (-1, 1):
        for dy in (-1, 1):
            x, y = cx + dx * (sx - leg), cy + dy * (sy - leg)
            parts.append(box_mesh([x - leg / 2, y - leg / 2, 0.0], [x + leg / 2, y + leg / 2, height - top]))
    vertices, triangles, offset = [], [], 0
    for v, t in parts:
        vertices.append(v)
        triangles.append(t + offset)
        offset += len(v)
    return np.vstack(vertices), np.vstack(triangles)


def main():
    base = cdpr.presets.example_6dof()
    # example_6dof's lower cables cross in x to the opposite lower corner: at every pose with
    # y-symmetry two of them meet, so its interference-free set at zero orientation is empty.
    crossed = cdpr.Robot(base.motion, base.frame_anchors, base.platform_anchors,
                         cables=cdpr.Cables(diameter=0.01))
    print("crossed lower cables at home:", crossed.interference(base.home).cable_pairs.tolist())
    # Here the lower cables go to the lower corner on their own side. The platform body is the
    # 0.6 × 0.5 × 0.4 m box; 10 mm cables.
    anchors = np.array(base.platform_anchors)
    anchors[1::2, 0] *= -1
    robot = cdpr.Robot(
        base.motion, base.frame_anchors, anchors, mass=base.mass, inertia=base.inertia,
        tension_limits=base.tension_limits, home=base.home, name="example_6dof, uncrossed, with body",
        winch_radius=base.winch_radius, cables=cdpr.Cables(diameter=0.01),
        platform_body=cdpr.Box([0.6, 0.5, 0.4]),
    )
    vertices, triangles = table((2.5, 1.5))
    write_stl(HERE / "table.stl", vertices, triangles)
    (HERE / "room.toml").write_text(
        "# The room of examples/interference_6dof.py: a floor, a column and a table (table.stl).\n"
        "[[obstacles]]\nkind = \"box\"\nsize = [14.0, 11.0, 0.2]\ncentre = [0.0, 0.0, -0.15]\n\n"
        "[[obstacles]]\nkind = \"cylinder\"\nradius = 0.3\nheight = 3.5\ncentre = [-3.0, -1.5, 1.75]\n"
        "axis = [0.0, 0.0, 1.0]\n\n"
        "[[obstacles]]\nkind = \"mesh\"\nfile = \"table.stl\"\n"
    )
    room = cdpr.read_obstacles(HERE / "room.toml")
    result = cdpr.workspace.grid(robot, bounds=((-6, 6), (-4.5, 4.5), (0.0, 3.5)), resolution=0.1,
                                 orientation=[0.0, 0.0, 0.0],
                                 criteria=("wrench", "interference"), obstacles=room, margin=0.02)
    volumes = result.volumes()
    for name, volume in volumes.items():
        print(f"{name:>13}: {volume:8.2f} m³")
    from cdpr import plot

    plot.save(plot.usable(robot, result, obstacles=room,
                          title="6-DoF robot (level platform) in a room with a floor, a column and a table: "
                                "usable = wrench-feasible ∩ interference-free (margin 20 mm)"),
              str(DOCS / "interference_workspace.png"))

    pose = np.array([2.3, 1.2, 1.2, 0.0, 0.0, 0.0])
    res = robot.interference(pose, obstacles=room, margin=0.02)
    print(res)
    fig = plot.robot(robot, pose, model="point", obstacles=room, margin=0.02,
                     title="example_6dof over the table: interfering cables in red")
    plot.save(fig, str(DOCS / "interference_robot.png"))


if __name__ == "__main__":
    main()
