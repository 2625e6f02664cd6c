# test_cantilever_ccx (ctest freecad_cantilever_ccx): CalculiX through FreeCAD's FEM
# (femtools.ccxtools), under freecadcmd through tests/freecad/run.sh. A cantilever box
# 100 x 10 x 10 mm, steel (E = 210 GPa, nu = 0.3), fixed at its x = 0 face, 100 N in -z spread
# over its x = 100 face, 10-node tetrahedra of at most 2.5 mm: meshed once by
# CollarMeshFem.make_mesh (which puts the mesh in the analysis), once by FEM's own Gmsh object,
# with gmsh on one thread (the several threads FreeCAD asks for make gmsh 4.8's mesh change from
# run to run). Checks that the tip displacement (the mean over the x = 100 face's nodes, along
# the force) is within 1 % of Euler-Bernoulli, F L^3 / (3 E I) = 0.1905 mm, and within 0.5 % of
# Gmsh's. Prints both, with the element counts and the differences. Skips without ccx; compares
# with Gmsh only if gmsh is installed. CalculiX and gmsh work in $TEST_WORKDIR/<mesher>.
import os
import re
import shutil
import time

import FreeCAD
import ObjectsFem
from femmesh.gmshtools import GmshTools
from femtools import ccxtools

import CollarMeshFem
import fctest

LENGTH, WIDTH, HEIGHT = 100.0, 10.0, 10.0  # mm
YOUNGS_MODULUS, POISSON_RATIO = 210000.0, 0.3  # MPa
FORCE = 100.0  # N
MAX_SIZE = 2.5  # mm
EULER_BERNOULLI = FORCE * LENGTH ** 3 / (3 * YOUNGS_MODULUS * WIDTH * HEIGHT ** 3 / 12)


def collarmesh_mesh(doc, box, analysis, workdir):
    return CollarMeshFem.make_mesh(doc, box, max_size=MAX_SIZE, order=2, analysis=analysis)


def gmsh_mesh(doc, box, analysis, workdir):
    mesh = ObjectsFem.makeMeshGmsh(doc, "GmshMesh")
    mesh.Part = box
    mesh.CharacteristicLengthMax = MAX_SIZE
    mesh.ElementOrder = "2nd"
    analysis.addObject(mesh)
    doc.recompute()
    # GmshTools.create_mesh() step by step, to run gmsh on one thread.
    tools = GmshTools(mesh)
    tools.update_mesh_data()
    tools.get_tmp_file_paths(workdir, False)
    tools.get_gmsh_command()
    tools.write_gmsh_input_files()
    with open(tools.temp_file_geo) as geo:
        text = geo.read()
    with open(tools.temp_file_geo, "w") as geo:
        geo.write(re.sub(r"General\.NumThreads = \d+;", "General.NumThreads = 1;", text))
    error = tools.run_gmsh_with_geo()
    if error:
        raise RuntimeError("gmsh: %s" % error)
    tools.read_and_set_new_mesh()
    return mesh


def solve(mesher, make_mesh_object):
    """Sets up the cantilever in a new document, meshes it with make_mesh_object, runs CalculiX:
    (tip displacement along the force, tetrahedra, nodes, meshing seconds, solving seconds)."""
    workdir = fctest.work_path(mesher)
    os.makedirs(workdir, exist_ok=True)
    doc = FreeCAD.newDocument("Cantilever_" + mesher)
    box = doc.addObject("Part::Box", "Box")
    box.Length, box.Width, box.Height = LENGTH, WIDTH, HEIGHT
    doc.recompute()
    fixed_face, loaded_face = (
        "Face%d" % next(i + 1 for i, f in enumerate(box.Shape.Faces)
                        if abs(f.CenterOfMass.x - x) < 1e-9) for x in (0.0, LENGTH))
    z_edge = "Edge%d" % next(i + 1 for i, e in enumerate(box.Shape.Edges)
                             if abs(e.Vertexes[0].Point.z - e.Vertexes[1].Point.z) > 1.0)

    analysis = ObjectsFem.makeAnalysis(doc, "Analysis")
    solver = ObjectsFem.makeSolverCalculixCcxTools(doc, "CalculiX")
    solver.AnalysisType = "static"
    solver.GeometricalNonlinearity = "linear"
    analysis.addObject(solver)
    material = ObjectsFem.makeMaterialSolid(doc, "Steel")
    properties = material.Material
    properties["Name"] = "Steel"
    properties["YoungsModulus"] = "%g MPa" % YOUNGS_MODULUS
    properties["PoissonRatio"] = "%g" % POISSON_RATIO
    material.Material = properties
    analysis.addObject(material)
    fixed = ObjectsFem.makeConstraintFixed(doc, "Fixed")
    fixed.References = [(box, fixed_face)]
    analysis.addObject(fixed)
    force = ObjectsFem.makeConstraintForce(doc, "Force")
    force.References = [(box, loaded_face)]
    force.Force = FORCE
    force.Direction = (box, [z_edge])
    force.Reversed = True  # -z
    analysis.addObject(force)
    doc.recompute()

    start = time.time()
    mesh = make_mesh_object(doc, box, analysis, workdir)
    meshing = time.time() - start

    start = time.time()
    fea = ccxtools.FemToolsCcx(analysis, solver)
    fea.purge_results()
    fea.update_objects()
    fea.setup_working_dir(workdir)
    fea.setup_ccx()
    message = fea.check_prerequisites()
    if message:
        raise RuntimeError("FEM prerequisites: %s" % message)
    fea.write_inp_file()
    status = fea.ccx_run()
    if status != 0:
        raise RuntimeError("ccx exit status %s (see %s)" % (status, workdir))
    fea.load_results()
    solving = time.time() - start

    result = next(o for o in analysis.Group if o.isDerivedFrom("Fem::FemResultObject"))
    nodes = result.Mesh.FemMesh.Nodes
    direction = force.DirectionVector
    tip = [u.dot(direction) for n, u in zip(result.NodeNumbers, result.DisplacementVectors)
           if abs(nodes[n].x - LENGTH) < 1e-6]
    return (sum(tip) / len(tip), mesh.FemMesh.VolumeCount, mesh.FemMesh.NodeCount, meshing,
            solving)


def main(checks):
    if shutil.which("ccx") is None:
        raise fctest.Skip("CalculiX (ccx) is not installed")
    print("Euler-Bernoulli tip displacement F L^3 / (3 E I) = %.5f mm" % EULER_BERNOULLI)
    runs = [("collarmesh", collarmesh_mesh)]
    if shutil.which("gmsh"):
        runs.append(("gmsh", gmsh_mesh))
    else:
        print("gmsh is not installed: no comparison with FEM's Gmsh mesh")
    tips = {}
    for mesher, make_mesh_object in runs:
        tip, tetrahedra, nodes, meshing, solving = solve(mesher, make_mesh_object)
        tips[mesher] = tip
        print("%-10s %6d tet10, %6d nodes: tip %.5f mm (Euler-Bernoulli %+.3f %%); meshing "
              "%.2f s, FEM and ccx %.2f s" % (mesher, tetrahedra, nodes, tip,
                                              100 * (tip / EULER_BERNOULLI - 1), meshing,
                                              solving))
    difference = tips["collarmesh"] / EULER_BERNOULLI - 1
    checks.check(abs(difference) <= 0.01, "collarmesh within 1 %% of Euler-Bernoulli: %+.3f %%"
                 % (100 * difference))
    if "gmsh" in tips:
        difference = tips["collarmesh"] / tips["gmsh"] - 1
        checks.check(abs(difference) <= 0.005, "collarmesh within 0.5 %% of Gmsh: %+.3f %%"
                     % (100 * difference))


fctest.run(main)
