# The bundled example part meshed inside FreeCAD, headless (README command (a) runs it as
# `freecadcmd examples/freecad_bracket.py` once `cmake --install build` has put the workbench
# and the module where FreeCAD finds them): reads out/bracket.step, meshes it with the
# workbench's CollarMeshFem.make_mesh at second order, prints the counts and the volumes, and
# saves the document as out/bracket.FCStd. It exits non-zero when anything fails.
import os
import sys
import traceback

import FreeCAD
import Part


def main():
    out = os.path.join(os.getcwd(), "out")
    shape = Part.read(os.path.join(out, "bracket.step"))
    doc = FreeCAD.newDocument("bracket")
    part = doc.addObject("Part::Feature", "Bracket")
    part.Shape = shape
    doc.recompute()

    import CollarMeshFem

    mesh = CollarMeshFem.make_mesh(doc, part, order=2)
    fem = mesh.FemMesh
    print("bracket: %d nodes, %d tetrahedra of 10 nodes; volume %.6f (FEM mesh), %.6f (shape)"
          % (fem.NodeCount, fem.VolumeCount, float(fem.Volume), shape.Volume))
    doc.saveAs(os.path.join(out, "bracket.FCStd"))
    print("saved out/bracket.FCStd")


try:
    main()
    code = 0
except Exception:
    traceback.print_exc()
    code = 1
sys.stdout.flush()
os._exit(code)
