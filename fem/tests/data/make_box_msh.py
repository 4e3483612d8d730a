"""Writes box-ascii.msh and box-binary.msh: the same Gmsh 4.1 hexahedral mesh
of a 3 nm x 2 nm x 1 nm box (3 x 2 x 1 hexahedra, coordinates in metres), in
ASCII and in binary. Physical groups: the top surface "top", the volume
"liquid", an unnamed bottom edge and a named corner point.

Run with the `gmsh` Python package (pip install gmsh) from this directory.
"""

import gmsh

gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
gmsh.model.add("box")
# Built in nanometres (OpenCASCADE tolerances), written in metres.
box = gmsh.model.occ.addBox(0, 0, 0, 3, 2, 1)
gmsh.model.occ.synchronize()

# Structured hexahedra: transfinite curves (n nodes along each edge), recombined.
for dim, tag in gmsh.model.getEntities(1):
    xmin, ymin, zmin, xmax, ymax, zmax = gmsh.model.getBoundingBox(dim, tag)
    length = max(xmax - xmin, ymax - ymin, zmax - zmin)
    gmsh.model.mesh.setTransfiniteCurve(tag, int(round(length)) + 1)
for dim, tag in gmsh.model.getEntities(2):
    gmsh.model.mesh.setTransfiniteSurface(tag)
    gmsh.model.mesh.setRecombine(dim, tag)
gmsh.model.mesh.setTransfiniteVolume(box)

top = [t for d, t in gmsh.model.getEntities(2) if abs(gmsh.model.getBoundingBox(d, t)[2] - 1) < 1e-6]
bottom_edge = [
    t
    for d, t in gmsh.model.getEntities(1)
    if max(abs(v) for v in gmsh.model.getBoundingBox(d, t)[1:3] + gmsh.model.getBoundingBox(d, t)[4:6]) < 1e-6
]
corner = [t for d, t in gmsh.model.getEntities(0) if max(abs(v) for v in gmsh.model.getValue(d, t, [])) < 1e-6]
gmsh.model.addPhysicalGroup(2, top, 11, name="top")
gmsh.model.addPhysicalGroup(3, [box], 12, name="liquid")
gmsh.model.addPhysicalGroup(1, bottom_edge, 13)
gmsh.model.addPhysicalGroup(0, corner, 14, name="corner")

gmsh.model.mesh.generate(3)
gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
gmsh.option.setNumber("Mesh.ScalingFactor", 1e-9)
gmsh.option.setNumber("Mesh.Binary", 0)
gmsh.write("box-ascii.msh")
gmsh.option.setNumber("Mesh.Binary", 1)
gmsh.write("box-binary.msh")
gmsh.finalize()
