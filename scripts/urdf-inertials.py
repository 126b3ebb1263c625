#!/usr/bin/env python3
"""Writes a preset's [[inertial]] bodies into its embedded URDF (crates/kinematics/data/robots/).

The embedded URDFs (ur5e.urdf, panda.urdf) are written from the presets' DH tables, with one
link per joint whose frame is the joint's moving frame (the chain's link frame i). A preset
gives each body in DH frame i = link frame i * post_i, post_i = Tz(d) Tx(a) Rx(alpha) for
standard DH and Tz(d) for modified DH; so the URDF's <inertial> origin is post_i applied to the
centre of mass, with rpy = (alpha_i, 0, 0) (standard) or 0 (modified), and the tensor as the
preset gives it (in the DH frame's axes). Run from the project root:
  scripts/urdf-inertials.py crates/kinematics/data/robots/ur5e.toml crates/kinematics/data/robots/ur5e.urdf
It replaces the moving links' elements (<link name="X"/> or <link name="X">...</link>) in place.
"""
import math, re, sys, tomllib

def main():
    preset_path, urdf_path = sys.argv[1:3]
    preset = tomllib.load(open(preset_path, "rb"))
    joints, bodies = preset["joint"], {b["link"]: b for b in preset["inertial"]}
    standard = preset["convention"] == "standard"
    text = open(urdf_path).read()
    # The child link of each revolute joint, in order.
    children = re.findall(r'<joint name="[^"]+" type="revolute">\s*<parent link="[^"]+"/>\s*<child link="([^"]+)"/>', text)
    assert len(children) == len(joints), (children, len(joints))
    for i, (link, j) in enumerate(zip(children, joints), start=1):
        b = bodies[i]
        alpha = math.radians(j["alpha_deg"]) if standard else 0.0
        a = j["a"] if standard else 0.0
        cx, cy, cz = b["com"]
        # post_i * com: Tz(d) Tx(a) Rx(alpha) (cx, cy, cz)
        x = a + cx
        y = math.cos(alpha) * cy - math.sin(alpha) * cz
        z = j["d"] + math.sin(alpha) * cy + math.cos(alpha) * cz
        xx, yy, zz, xy, xz, yz = b["inertia"]
        g = lambda v: repr(0.0 if abs(v) < 1e-15 else round(v, 15))
        body = (
            f'<link name="{link}">\n'
            f'    <inertial>\n'
            f'      <origin xyz="{g(x)} {g(y)} {g(z)}" rpy="{g(alpha)} 0 0"/>\n'
            f'      <mass value="{b["mass"]!r}"/>\n'
            f'      <inertia ixx="{xx!r}" iyy="{yy!r}" izz="{zz!r}" ixy="{xy!r}" ixz="{xz!r}" iyz="{yz!r}"/>\n'
            f'    </inertial>\n'
            f'  </link>'
        )
        pattern = re.compile(rf'<link name="{re.escape(link)}"\s*/>|<link name="{re.escape(link)}">.*?</link>', re.S)
        text, count = pattern.subn(body, text, count=1)
        assert count == 1, link
    open(urdf_path, "w").write(text)

main()
