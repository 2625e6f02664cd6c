# Peak memory of meshing a Part box into a FreeCAD FemMesh, step by step, under freecadcmd:
#   COLLARMESH_PYTHONPATH=build/python BOX=30 MAX_SIZE=0.6 ORDER=2 freecadcmd bench/femmesh_memory.py
# runs the steps of CollarMeshFem.make_mesh and of test_make_mesh's read-back (mesh, FemMesh
# built, FemMesh property set, mesh read back, element volumes) and prints the process's
# resident and peak memory (VmRSS, VmHWM of /proc/self/status) after each. Workbench stage: it
# only reads; it is how the memory figures of the workbench's FemMesh build were measured.
import os
import sys
import time

here = os.path.dirname(os.path.abspath(__file__))
repo = os.path.dirname(here)
sys.path[:0] = [os.path.join(repo, "freecad_mod", "CollarMesh"),
                os.path.join(repo, "tests", "freecad")]

import FreeCAD  # noqa: E402

import CollarMeshFem  # noqa: E402
import fctest  # noqa: E402

start = time.time()


def status(step):
    fields = dict(line.split(":", 1) for line in open("/proc/self/status") if line.startswith("Vm"))
    megabytes = {key: int(fields[key].split()[0]) / 1024 for key in ("VmRSS", "VmHWM")}
    print("%-32s RSS %7.0f MB  peak %7.0f MB  %7.1f s" % (step, megabytes["VmRSS"],
                                                          megabytes["VmHWM"], time.time() - start),
          flush=True)


doc = FreeCAD.newDocument("femmesh_memory")
box = doc.addObject("Part::Box", "Box")
box.Length = box.Width = box.Height = float(os.environ.get("BOX", "30"))
doc.recompute()
obj = CollarMeshFem.create_mesh_object(doc, box, max_size=float(os.environ.get("MAX_SIZE", "0.6")),
                                       order=int(os.environ.get("ORDER", "2")))
brep, options = CollarMeshFem.mesher_input(obj)
status("start")
result = CollarMeshFem.run_mesher(brep, options)
status("meshed: %d tetrahedra" % len(result["tetrahedra"]))
femmesh = CollarMeshFem.femmesh_from_result(result)
del result  # as apply_result drops the arrays before the property copies the FemMesh
status("FemMesh built")
obj.FemMesh = femmesh  # PropertyFemMesh copies it
del femmesh
status("FemMesh property set")
xyz, elements = fctest.femmesh_tetrahedra(obj.FemMesh)
status("read back")
volumes = fctest.element_volumes(xyz, elements)
status("element volumes: sum %.10g" % volumes.sum())
os._exit(0)  # FreeCAD's exit takes long on large meshes and says nothing more
