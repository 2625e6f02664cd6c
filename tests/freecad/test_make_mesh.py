# test_make_mesh (ctest freecad_make_mesh): CollarMeshFem.make_mesh under freecadcmd, through
# tests/freecad/run.sh. On Part boxes of several sizes (one moved and turned), a block with a
# cylindrical hole, and the corpus part step/tr8_bv1_ct.stp, at order 1 and 2, it checks the FEM
# mesh: 4 or 10 nodes per element; every tetrahedron oriented as FreeCAD stores them and none flat
# (volume below 1e-6 of the regular tetrahedron on its longest edge; on the corpus sweep such
# slivers, left in the collar region of small angles, are counted instead); on planar parts midside nodes at the edges' midpoints; nodes
# inside the shape's bounding box; and the tetrahedra's volumes (computed here) summing to the
# shape's volume: within 1e-9 relative on planar parts, within the tessellation's error on curved
# ones (see volume_tolerance).
# Then, on the 100 x 10 x 10 box: the mesh sits in the analysis it is given, a recompute does not
# re-mesh and compute() does, the radius-edge view agrees with collarmesh's report and follows
# its mesh, both survive save and reload; a shape without a solid and a missing collarmesh
# module give clear errors and leave no object behind.
# Environment: COLLARMESH_CORPUS, the corpus folder (without it the STEP part is skipped);
# COLLARMESH_ALL_STEP=1 meshes every single-solid part of $COLLARMESH_CORPUS/step instead of
# tr8_bv1_ct.stp alone (hours: some take 15 minutes and more); COLLARMESH_STEP_FILES="a.stp b.step"
# only those; COLLARMESH_STEP_ORDERS="2" only that order of them. Prints a table: part, order,
# tetrahedra, volumes, relative error, seconds.
import os
import sys
import time

import FreeCAD
import ObjectsFem
import Part
import numpy as np
from femtools import membertools

import CollarMeshFem
import fctest

# collarmesh's chord deflection when none is given, as a fraction of the bounding box diagonal
# (relative_deflection); FreeCAD's BoundBox is at least OpenCASCADE's, so the bound is safe.
RELATIVE_DEFLECTION = 0.002

# Parts with no angle below 90 degrees: no sliver is left anywhere in their meshes.
STRICT_STEP = {"tr8_bv1_ct.stp"}

# OpenCASCADE's STEP reader crashes the process on this one (FreeCAD 0.20 too).
UNREADABLE_STEP = {"bug33665.step"}

BOXES = (  # name, (length, width, height), placement, max_size
    ("box 100x10x10", (100.0, 10.0, 10.0), None, 2.5),
    ("cube 1 mm, moved and turned", (1.0, 1.0, 1.0),
     FreeCAD.Placement(FreeCAD.Vector(10, -5, 3), FreeCAD.Rotation(FreeCAD.Vector(1, 1, 1), 40)),
     0.1),
    ("plate 200x150x2, no size bound", (200.0, 150.0, 2.0), None, 0.0),
)


def volume_tolerance(shape, deflection):
    """How far the mesh's volume may be from the shape's. Planar faces are meshed exactly: 1e-9
    relative covers rounding. A curved face is meshed as its tessellation, whose points lie within
    the chord deflection of the face; the region between them is at most deflection thick over
    the face's area, so each curved face moves the volume by at most deflection x its area. (A
    chord of sagitta s cuts off 2/3 s x its length, so the bound has a margin of about 1.5.)"""
    curved_area = sum(f.Area for f in shape.Faces if not isinstance(f.Surface, Part.Plane))
    return 1e-9 * shape.Volume + deflection * curved_area


def measure(checks, doc, part, shape_obj, order, max_size, no_slivers=True, **properties):
    """Meshes shape_obj, checks the mesh; returns (mesh object, table row). no_slivers: no
    tetrahedron may be flat to 1e-6 of its longest edge cubed (parts without small angles, where
    the sliver phase leaves none); else those are counted (the collar region may keep them)."""
    start = time.time()
    obj = CollarMeshFem.make_mesh(doc, shape_obj, max_size=max_size, order=order, **properties)
    seconds = time.time() - start
    shape = shape_obj.Shape
    xyz, elements = fctest.femmesh_tetrahedra(obj.FemMesh)
    volumes = fctest.element_volumes(xyz, elements)
    diagonal = shape.BoundBox.DiagonalLength
    deflection = obj.Deflection.Value or RELATIVE_DEFLECTION * diagonal
    error = abs(volumes.sum() - shape.Volume)
    allowed = volume_tolerance(shape, deflection)
    label = "%s, order %d" % (part, order)
    checks.check(elements.shape[1] == (4 if order == 1 else 10),
                 "%s: %d nodes per element" % (label, elements.shape[1]))
    checks.check(len(elements) == int(obj.Report["tetrahedra"]),
                 "%s: %d tetrahedra, as reported" % (label, len(elements)))
    checks.check(volumes.min() > 0, "%s: every tetrahedron oriented as FreeCAD's: smallest volume "
                 "%.3g" % (label, volumes.min()))
    # Volume over that of the regular tetrahedron on the longest edge: 1 regular, 0 flat.
    shape_quality = volumes * 6 * np.sqrt(2) / fctest.longest_edges(xyz, elements) ** 3
    flat = int((shape_quality < 1e-6).sum())
    if no_slivers:
        checks.check(flat == 0, "%s: no tetrahedron flat (volume below 1e-6 of the regular one on "
                     "its longest edge): %d, least %.3g" % (label, flat, shape_quality.min()))
    else:
        print("     %s: %d tetrahedra flat to 1e-6 of the regular one on their longest edge "
              "(least %.3g), in the collar region of the part's small angles"
              % (label, flat, shape_quality.min()))
    planar = all(isinstance(f.Surface, Part.Plane) for f in shape.Faces)
    if order == 2 and planar:
        offset = fctest.midside_offset(xyz, elements)
        checks.check(offset <= 1e-12 * diagonal,
                     "%s: midside nodes at the edges' midpoints (off by %.2g)" % (label, offset))
    elif order == 2:
        print("     %s: %s midside nodes on curved faces" % (label,
                                                            obj.Report["midside_on_surface"]))
    box = shape.BoundBox
    box.enlarge(1e-9 * diagonal)
    used = np.zeros(len(xyz), dtype=bool)
    used[elements] = True
    used = xyz[used]
    inside = all(box.isInside(FreeCAD.Vector(*p)) for p in (used.min(axis=0), used.max(axis=0)))
    checks.check(inside, "%s: nodes inside the shape's bounding box" % label)
    checks.check(error <= allowed, "%s: mesh volume %.10g, shape volume %.10g, |difference| %.3g "
                 "<= %.3g" % (label, volumes.sum(), shape.Volume, error, allowed))
    row = (part, order, len(elements), obj.FemMesh.NodeCount, volumes.sum(), shape.Volume,
           error / shape.Volume, allowed / shape.Volume, seconds)
    return obj, row


def step_parts(corpus):
    """(file name, its solid) of the STEP parts to mesh, skipping what is not one solid."""
    folder = os.path.join(corpus, "step")
    names = os.environ.get("COLLARMESH_STEP_FILES", "").split()
    if not names:
        all_step = os.environ.get("COLLARMESH_ALL_STEP") == "1"
        names = sorted(os.listdir(folder)) if all_step else ["tr8_bv1_ct.stp"]
    for name in names:
        if name in UNREADABLE_STEP:
            print("skip %s: OpenCASCADE's STEP reader crashes on it" % name)
            continue
        try:
            shape = Part.read(os.path.join(folder, name))
        except Exception as error:  # Part raises its own exception types
            print("skip %s: unreadable (%s)" % (name, error))
            continue
        solids = [] if shape.isNull() else shape.Solids
        if len(solids) != 1:
            print("skip %s: %d solids" % (name, len(solids)))
            continue
        yield name, solids[0]


def check_box_mesh(checks, doc, box, obj):
    """The analysis, recompute, view and persistence checks on the 100 x 10 x 10 box's mesh."""
    analysis = doc.getObject("Analysis")
    checks.check(obj in analysis.Group and membertools.get_mesh_to_solve(analysis)[0] == obj,
                 "the mesh is the analysis' mesh to solve")
    checks.check(obj.TypeId == "Fem::FemMeshObjectPython" and obj.Proxy.Type == "Fem::CollarMesh",
                 "TypeId %s, Proxy.Type %s" % (obj.TypeId, obj.Proxy.Type))
    fem_volume = obj.FemMesh.Volume.Value
    checks.check(abs(fem_volume - box.Shape.Volume) <= 1e-9 * box.Shape.Volume,
                 "FemMesh.Volume (10-node elements only) %.10g" % fem_volume)

    view = CollarMeshFem.make_radius_edge_view(doc, obj)
    ratios = np.array(view.RadiusEdge)
    reported_max = float(obj.Report["max_radius_edge"])
    above_mu = int((ratios > obj.Mu).sum())
    drawn = view.Drawn
    checks.check(len(ratios) == obj.FemMesh.VolumeCount and 0 < len(drawn) < len(ratios)
                 and view.FemMesh.VolumeCount == len(drawn)
                 and len(view.FemMesh.getElementNodes(1)) == 4,
                 "radius-edge view: a ratio for each of %d tetrahedra, %d outer ones drawn as "
                 "4-node elements" % (len(ratios), len(drawn)))
    checks.check(abs(ratios.max() - reported_max) <= 1e-5 * reported_max
                 and above_mu == int(obj.Report["above_mu"]),
                 "radius-edge view: largest ratio %.7g (report: %s), %d above mu (report: %s)"
                 % (ratios.max(), obj.Report["max_radius_edge"], above_mu, obj.Report["above_mu"]))
    view.MinRatioShown = 1.5
    doc.recompute()
    drawn = view.Drawn
    checks.check(0 < len(drawn) <= (ratios >= 1.5).sum() and ratios[drawn].min() >= 1.5,
                 "radius-edge view, MinRatioShown 1.5: draws %d of the %d tetrahedra at 1.5 or "
                 "more" % (len(drawn), (ratios >= 1.5).sum()))
    view.MinRatioShown = 0.0

    tetrahedra = obj.FemMesh.VolumeCount
    runs = []
    run_mesher = CollarMeshFem.run_mesher
    CollarMeshFem.run_mesher = lambda *args: runs.append(args) or run_mesher(*args)
    try:
        obj.MaxSize = 5.0
        doc.recompute()
        checks.check(not runs and obj.FemMesh.VolumeCount == tetrahedra,
                     "a recompute after MaxSize = 5 does not re-mesh (%d tetrahedra)"
                     % obj.FemMesh.VolumeCount)
        CollarMeshFem.compute(obj)
        doc.recompute()
    finally:
        CollarMeshFem.run_mesher = run_mesher
    coarse = obj.FemMesh.VolumeCount
    checks.check(len(runs) == 1 and coarse < tetrahedra and len(view.RadiusEdge) == coarse,
                 "compute() re-meshes: %d tetrahedra at MaxSize 5; the view follows (%d)"
                 % (coarse, len(view.RadiusEdge)))

    path = fctest.work_path("make_mesh.FCStd")
    names, report = (obj.Name, view.Name), dict(obj.Report)
    doc.saveAs(path)
    FreeCAD.closeDocument(doc.Name)
    doc = FreeCAD.openDocument(path)
    obj, view = (doc.getObject(name) for name in names)
    checks.check(isinstance(obj.Proxy, CollarMeshFem.CollarMeshObject)
                 and obj.FemMesh.VolumeCount == coarse and dict(obj.Report) == report
                 and obj.MaxSize.Value == 5.0 and obj in doc.getObject("Analysis").Group,
                 "reloaded from %s: the mesh object, its %d tetrahedra, report and parameters"
                 % (path, obj.FemMesh.VolumeCount))
    checks.check(isinstance(view.Proxy, CollarMeshFem.RadiusEdgeView)
                 and len(view.RadiusEdge) == coarse and view.FemMesh.VolumeCount == len(view.Drawn),
                 "reloaded: the radius-edge view, %d of %d drawn"
                 % (len(view.Drawn), len(view.RadiusEdge)))
    obj.MaxSize = 2.5
    CollarMeshFem.compute(obj)
    checks.check(obj.FemMesh.VolumeCount == tetrahedra,
                 "re-meshed after reload at MaxSize 2.5: %d tetrahedra, as the first time"
                 % obj.FemMesh.VolumeCount)
    return doc


def check_errors(checks, doc):
    """A shape without a solid, and a missing collarmesh module: clear errors, no object left."""
    plane = doc.addObject("Part::Plane", "Plane")
    doc.recompute()
    objects = len(doc.Objects)
    try:
        CollarMeshFem.make_mesh(doc, plane)
        message = "no error"
    except ValueError as error:
        message = str(error)
    checks.check("no solid" in message and len(doc.Objects) == objects,
                 "a plane: ValueError %r, no object left" % message)

    mesher = sys.modules["collarmesh"]
    sys.modules["collarmesh"] = None  # makes `import collarmesh` fail
    try:
        CollarMeshFem.make_mesh(doc, doc.getObject("Box"))
        message = "no error"
    except CollarMeshFem.MesherUnavailable as error:
        message = str(error)
    finally:
        sys.modules["collarmesh"] = mesher
    checks.check("PYTHONPATH" in message and len(doc.Objects) == objects,
                 "collarmesh missing: MesherUnavailable, no object left: %s" % message)

    # The vertex guard is a property: a run past it raises LimitReached and leaves no object.
    limit_reached = CollarMeshFem.import_mesher().LimitReached
    try:
        CollarMeshFem.make_mesh(doc, doc.getObject("Box"), max_size=1.0, MaxPoints=2000)
        message = "no error"
    except limit_reached as error:
        message = str(error)
    checks.check("vertex guard" in message and len(doc.Objects) == objects,
                 "MaxPoints 2000 on the box at max size 1: LimitReached, no object left: %s"
                 % message)


def check_defaults(checks):
    """The workbench's parameter defaults are the module's."""
    defaults = CollarMeshFem.import_mesher().defaults()
    defaults["max_size"] = defaults["max_edge"]
    differ = ["%s %r, module %r" % (name, default, defaults[keyword])
              for _, name, _, _, default, keyword in CollarMeshFem.PARAMETERS
              if default != defaults[keyword]]
    checks.check(not differ, "parameter defaults as collarmesh.defaults(): %s"
                 % ("; ".join(differ) or "all %d" % len(CollarMeshFem.PARAMETERS)))


def main(checks):
    check_defaults(checks)
    doc = FreeCAD.newDocument("MakeMesh")
    rows = []
    for part, (length, width, height), placement, max_size in BOXES:
        box = doc.addObject("Part::Box", "Box")
        box.Length, box.Width, box.Height = length, width, height
        if placement is not None:
            box.Placement = placement
        doc.recompute()
        for order in (1, 2):
            obj, row = measure(checks, doc, part, box, order, max_size)
            rows.append(row)
            doc.removeObject(obj.Name)

    holed = fctest.block_with_hole(doc)
    for order in (1, 2):
        obj, row = measure(checks, doc, "block 40x20x10, hole r 5", holed, order, 2.5,
                           Deflection=0.05)
        rows.append(row)
        doc.removeObject(obj.Name)

    corpus = os.environ.get("COLLARMESH_CORPUS")
    if corpus:
        # COLLARMESH_STEP_ORDERS="2" runs one order only (trj10's two take over an hour).
        step_orders = [int(o) for o in os.environ.get("COLLARMESH_STEP_ORDERS", "1 2").split()]
        for name, solid in step_parts(corpus):
            part = doc.addObject("Part::Feature", "Step")
            part.Shape = solid
            for order in step_orders:
                try:
                    obj, row = measure(checks, doc, name, part, order, 0.0,
                                       no_slivers=name in STRICT_STEP)
                    rows.append(row)
                    doc.removeObject(obj.Name)
                except Exception as error:  # one part's failure must not end the loop
                    checks.check(False, "%s, order %d: %s: %s"
                                 % (name, order, type(error).__name__, error))
            doc.removeObject(part.Name)
    else:
        print("skip the STEP parts: COLLARMESH_CORPUS is not set")

    print("\n%-34s %5s %10s %9s %17s %17s %10s %10s %8s" % (
        "part", "order", "tets", "nodes", "mesh volume", "shape volume", "rel. err", "allowed",
        "seconds"))
    for row in rows:
        print("%-34s %5d %10d %9d %17.10g %17.10g %10.2e %10.2e %8.2f" % row)
    print()

    analysis = ObjectsFem.makeAnalysis(doc, "Analysis")
    box_mesh = CollarMeshFem.make_mesh(doc, doc.getObject("Box"), max_size=2.5, order=2,
                                       analysis=analysis)
    doc = check_box_mesh(checks, doc, doc.getObject("Box"), box_mesh)
    check_errors(checks, doc)


fctest.run(main)
