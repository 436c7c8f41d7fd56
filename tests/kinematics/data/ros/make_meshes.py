#!/usr/bin/env python3
"""Writes the box meshes of the ROS-package test robots (tests/kinematics/data/ros/README.md).

Each link's mesh is a box in the link's own frame, from its joint towards the next one, written
as COLLADA (Z_UP, or Y_UP with the box turned so that it loads the same) or as an ASCII STL with
all-zero facet normals (as some exporters write them). Run from this folder; the output is in the
tree, so the tests need nothing but the files.
"""
import os
import sys

FACES = [(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1),
         (2, 3, 7), (2, 7, 6), (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)]


def corners(b):
    x0, x1, y0, y1, z0, z1 = b
    return [(x, y, z) for x in (x0, x1) for y in (y0, y1) for z in (z0, z1)]


def dae(path, name, box, up="Z_UP"):
    pts = corners(box)
    if up == "Y_UP":  # authored Y-up: the file's y is the link's z, its z the link's -y
        pts = [(x, z, -y) for (x, y, z) in pts]
    floats = " ".join(f"{v:g}" for p in pts for v in p)
    tris = " ".join(str(i) for f in FACES for i in f)
    with open(path, "w") as out:
        out.write(f"""<?xml version="1.0" encoding="utf-8"?>
<!-- avteleop test asset: a box as a ROS package's COLLADA mesh ({up}); tests/kinematics/data/ros/make_meshes.py -->
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset>
    <unit name="meter" meter="1"/>
    <up_axis>{up}</up_axis>
  </asset>
  <library_geometries>
    <geometry id="{name}-mesh" name="{name}">
      <mesh>
        <source id="{name}-positions">
          <float_array id="{name}-positions-array" count="24">{floats}</float_array>
          <technique_common>
            <accessor source="#{name}-positions-array" count="8" stride="3">
              <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
            </accessor>
          </technique_common>
        </source>
        <vertices id="{name}-vertices"><input semantic="POSITION" source="#{name}-positions"/></vertices>
        <triangles count="12">
          <input semantic="VERTEX" source="#{name}-vertices" offset="0"/>
          <p>{tris}</p>
        </triangles>
      </mesh>
    </geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="Scene" name="Scene">
      <node id="{name}" name="{name}"><instance_geometry url="#{name}-mesh"/></node>
    </visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#Scene"/></scene>
</COLLADA>
""")


def stl_zero_normals(path, name, box):
    pts = corners(box)
    with open(path, "w") as out:
        out.write(f"solid {name}\n")
        for f in FACES:
            out.write("  facet normal 0 0 0\n    outer loop\n")
            for i in f:
                out.write("      vertex {:g} {:g} {:g}\n".format(*pts[i]))
            out.write("    endloop\n  endfacet\n")
        out.write(f"endsolid {name}\n")


# (package, file, box x0 x1 y0 y1 z0 z1 in the link frame, format)
MESHES = [
    ("avt_test_cobot", "base.stl", (-0.07, 0.07, -0.07, 0.07, 0.0, 0.15), "stl"),
    ("avt_test_cobot", "shoulder.dae", (-0.05, 0.05, -0.05, 0.15, -0.05, 0.05), "Z_UP"),
    ("avt_test_cobot", "upper_arm.dae", (-0.045, 0.045, -0.045, 0.045, -0.045, 0.445), "Y_UP"),
    ("avt_test_cobot", "forearm.dae", (-0.04, 0.04, -0.04, 0.04, -0.04, 0.40), "Z_UP"),
    ("avt_test_cobot", "wrist_1.dae", (-0.035, 0.035, -0.035, 0.125, -0.035, 0.035), "Z_UP"),
    ("avt_test_cobot", "wrist_2.dae", (-0.035, 0.035, -0.035, 0.035, -0.035, 0.125), "Z_UP"),
    ("avt_test_cobot", "wrist_3.dae", (-0.035, 0.035, 0.0, 0.08, -0.035, 0.035), "Z_UP"),
    ("avt_test_cobot", "polisher.dae", (-0.02, 0.02, -0.02, 0.02, 0.0, 0.15), "Z_UP"),
    ("avt_test_7r", "base.dae", (-0.08, 0.08, -0.08, 0.08, 0.0, 0.30), "Z_UP"),
    ("avt_test_7r", "link1.dae", (-0.06, 0.06, -0.06, 0.06, -0.06, 0.06), "Z_UP"),
    ("avt_test_7r", "link2.dae", (-0.05, 0.05, -0.05, 0.05, -0.05, 0.32), "Y_UP"),
    ("avt_test_7r", "link3.dae", (-0.05, 0.13, -0.05, 0.05, -0.05, 0.05), "Z_UP"),
    ("avt_test_7r", "link4.dae", (-0.12, 0.04, -0.045, 0.045, -0.04, 0.38), "Z_UP"),
    ("avt_test_7r", "link5.stl", (-0.045, 0.045, -0.045, 0.045, -0.045, 0.045), "stl"),
    ("avt_test_7r", "link6.dae", (-0.04, 0.04, -0.04, 0.04, -0.04, 0.09), "Z_UP"),
    ("avt_test_7r", "link7.dae", (-0.035, 0.035, -0.035, 0.035, 0.0, 0.10), "Z_UP"),
    ("avt_test_7r", "polisher.dae", (-0.02, 0.02, -0.02, 0.02, 0.0, 0.15), "Z_UP"),
]

if __name__ == "__main__":
    here = os.path.dirname(os.path.abspath(sys.argv[0]))
    for package, file, box, kind in MESHES:
        folder = os.path.join(here, package, "meshes")
        os.makedirs(folder, exist_ok=True)
        path = os.path.join(folder, file)
        name = os.path.splitext(file)[0]
        if kind == "stl":
            stl_zero_normals(path, name, box)
        else:
            dae(path, name, box, kind)
        print(path)
