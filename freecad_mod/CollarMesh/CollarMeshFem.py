# CollarMeshFem: the App side of the CollarMesh workbench, importable under freecadcmd (no GUI
# module is imported unless FreeCAD.GuiUp). It defines the FEM mesh object meshed by collarmesh
# (a Fem::FemMeshObjectPython, as FEM's own Gmsh object is), make_mesh(), the conversion of
# collarmesh's arrays into a Fem.FemMesh, and the radius-edge display object.
# It touches only the document objects it creates, and the analysis it is given (to add the mesh).
#
# Meshing is explicit: the mesh object has no execute(), so a document recompute never re-meshes
# (as with FEM's Gmsh object). compute(obj), make_mesh(), the command and the task panel do.

import os
import sys

import FreeCAD
import Fem
import numpy as np
import Part

RESOURCE_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "Resources")
ICON = os.path.join(RESOURCE_DIR, "icons", "CollarMesh.svg")
RADIUS_EDGE_ICON = os.path.join(RESOURCE_DIR, "icons", "CollarMeshRadiusEdge.svg")

ORDER_NAMES = {1: "1st", 2: "2nd"}

# collarmesh answers VTK/Abaqus node order. FreeCAD (SMESH) stores tetrahedra with the opposite
# orientation: corners 0 and 1 swapped, and the edge nodes that depend on them (as FEM's
# feminout/importInpMesh.py reads CalculiX files). Triangles have the same order in both.
SMESH_FROM_VTK = {4: [1, 0, 2, 3], 10: [1, 0, 2, 3, 4, 6, 5, 8, 7, 9]}

# The radius-edge ratio of the regular tetrahedron, the smallest any tetrahedron has.
REGULAR_RADIUS_EDGE = np.sqrt(6.0) / 4.0

# The meshing parameters: (property type, name, group, tooltip, default, collarmesh keyword).
# The defaults are `collarmesh mesh`'s, written here so that an object can be made (and a saved
# document read) without the module; tests/freecad/test_make_mesh.py checks them against
# collarmesh.defaults().
PARAMETERS = (
    ("App::PropertyFloat", "Mu", "Meshing",
     "Radius-edge bound of the tetrahedra outside the collar region "
     "(termination is guaranteed above 2)", 2.0, "mu"),
    ("App::PropertyLength", "MaxSize", "Meshing",
     "Longest edge of a tetrahedron (0: no bound)", 0.0, "max_size"),
    ("App::PropertyInteger", "MaxPoints", "Meshing",
     "Vertex guard: a run that would pass this many vertices stops with a report", 5000000,
     "max_points"),
    ("App::PropertyLength", "Deflection", "Tessellation",
     "Chord deflection of the tessellation of curved faces (0: 0.2 % of the bounding box "
     "diagonal)", 0.0, "deflection"),
    ("App::PropertyFloat", "AngularDeflection", "Tessellation",
     "Angular deflection of the tessellation of curved faces, radians", 0.35,
     "angular_deflection"),
    ("App::PropertyFloat", "Beta", "Grooming",
     "Balance of adjacent non-end subsegments (Theorem 4.2 iii; > 2)", 3.0, "beta"),
    ("App::PropertyFloat", "GammaP", "Grooming",
     "Isolation of input points (Theorem 4.2 v)", 2.4, "gamma_p"),
    ("App::PropertyFloat", "GammaE", "Grooming",
     "Isolation of points between an end and a non-end subsegment (Theorem 4.2 iv)", 2.2,
     "gamma_e"),
    ("App::PropertyFloat", "GammaN", "Grooming",
     "Isolation of points between non-end subsegments (Theorem 4.2 iv)", 3.0, "gamma_n"),
    ("App::PropertyAngle", "Phi", "Grooming", "Lens angle (Lemma 4.3)", 30.0, "phi"),
    ("App::PropertyAngle", "Alpha", "Grooming",
     "Cap angle (Definition 4.4, Claim 4.6)", 75.0, "alpha"),
)


class MesherUnavailable(ImportError):
    """The Python module collarmesh cannot be imported."""


def import_mesher():
    """The collarmesh module, or MesherUnavailable saying how to make it importable.
    FreeCAD's GUI empties PYTHONPATH when it starts (freecadcmd keeps it), so the folders in
    COLLARMESH_PYTHONPATH are tried too."""
    for folder in os.environ.get("COLLARMESH_PYTHONPATH", "").split(os.pathsep):
        if folder and folder not in sys.path:
            sys.path.append(folder)
    try:
        import collarmesh
    except ImportError as error:
        raise MesherUnavailable(
            "CollarMesh: the Python module 'collarmesh' cannot be imported (%s). Build it "
            "(CMake target collarmesh_python, written to <build>/python) for FreeCAD's Python, "
            "then install it (cmake --install) or name its folder in COLLARMESH_PYTHONPATH "
            "(PYTHONPATH works for freecadcmd only: FreeCAD's GUI empties it)." % error
        ) from None
    return collarmesh


class CollarMeshObject:
    """App proxy of a Fem::FemMeshObjectPython whose FemMesh collarmesh made from Part."""

    Type = "Fem::CollarMesh"  # what femtools.femutils.is_of_type() compares

    def __init__(self, obj):
        obj.Proxy = self
        # "Part" is the name FEM's analysis code looks for (meshsetsgetter, checksanalysis).
        obj.addProperty("App::PropertyLink", "Part", "Meshing", "The solid to mesh")
        obj.addProperty("App::PropertyEnumeration", "ElementOrder", "Meshing",
                        "1st: 4-node tetrahedra; 2nd: 10-node, midside nodes on curved faces")
        obj.ElementOrder = list(ORDER_NAMES.values())
        obj.ElementOrder = ORDER_NAMES[1]
        add_parameters(obj)
        obj.addProperty("App::PropertyMap", "Report", "Report",
                        "What collarmesh reported on the last run")
        obj.setEditorMode("Report", 1)  # read-only

    # A document saved by an older workbench lacks the parameters added since: they get their
    # defaults.
    def onDocumentRestored(self, obj):
        add_parameters(obj)

    # The proxy keeps no state: the properties are the object's state.
    def __getstate__(self):
        return None

    def __setstate__(self, state):
        return None


def add_parameters(obj):
    """Adds to obj each parameter of PARAMETERS it lacks, with its default."""
    for prop_type, name, group, tooltip, default, _ in PARAMETERS:
        if name not in obj.PropertiesList:
            obj.addProperty(prop_type, name, group, tooltip)
            setattr(obj, name, default)


def create_mesh_object(doc, shape_obj, mu=2.0, max_size=0.0, order=1, analysis=None,
                       **properties):
    """A new, empty CollarMesh object for shape_obj, in analysis when one is given.
    properties sets further parameters by property name, e.g. Deflection=0.05."""
    if order not in ORDER_NAMES:
        raise ValueError("CollarMesh: order must be 1 or 2, not %r" % (order,))
    unknown = set(properties) - {p[1] for p in PARAMETERS}
    if unknown:
        raise ValueError("CollarMesh: no parameter %s" % ", ".join(sorted(unknown)))
    obj = doc.addObject("Fem::FemMeshObjectPython", "CollarMesh")
    CollarMeshObject(obj)
    obj.Part = shape_obj
    obj.Mu = mu
    obj.MaxSize = max_size
    obj.ElementOrder = ORDER_NAMES[order]
    for name, value in properties.items():
        setattr(obj, name, value)
    if analysis is not None:
        analysis.addObject(obj)
    if FreeCAD.GuiUp:
        import CollarMeshGui
        CollarMeshGui.ViewProviderCollarMesh(obj.ViewObject)
    return obj


def make_mesh(doc, shape_obj, mu=2.0, max_size=0.0, order=1, analysis=None, **properties):
    """Creates a CollarMesh object for shape_obj, meshes it and returns it. order 1 or 2 gives
    4- or 10-node tetrahedra; max_size 0 bounds no edge; analysis, if given, gets the mesh.
    properties sets further parameters by property name (see PARAMETERS). On a meshing error
    the object is removed and the error raised (collarmesh.Error, ValueError,
    MesherUnavailable)."""
    obj = create_mesh_object(doc, shape_obj, mu, max_size, order, analysis, **properties)
    try:
        compute(obj)
    except Exception:
        doc.removeObject(obj.Name)
        raise
    doc.recompute()
    return obj


def compute(obj, progress=None, cancel=None):
    """Meshes obj.Part with obj's parameters in the calling thread, stores the mesh and the
    report in obj and returns the report. progress and cancel go to collarmesh."""
    brep, options = mesher_input(obj)
    result = run_mesher(brep, options, progress, cancel)
    apply_result(obj, result)
    return result["report"]


# compute() in three steps, for the task panel: the first and last touch the document and run in
# the GUI thread, run_mesher() may run in another thread (collarmesh releases the GIL).
def mesher_input(obj):
    """(BREP string of obj.Part's shape, collarmesh keyword options from obj's properties)."""
    if obj.Part is None:
        raise ValueError("%s: no Part to mesh" % obj.Label)
    shape = obj.Part.Shape
    solids = [] if shape.isNull() else shape.Solids
    if not solids:
        raise ValueError("%s: %s has no solid to mesh" % (obj.Label, obj.Part.Label))
    # Faces or shells beside the solids (some STEP files have them) enclose no volume to mesh.
    shape = solids[0] if len(solids) == 1 else Part.makeCompound(solids)
    options = {"order": 2 if obj.ElementOrder == ORDER_NAMES[2] else 1}
    for prop_type, name, _, _, _, keyword in PARAMETERS:
        value = getattr(obj, name)
        if prop_type == "App::PropertyInteger":
            options[keyword] = int(value)
        else:
            options[keyword] = float(getattr(value, "Value", value))  # Quantity or float
    # The BREP carries the shape's placement: the mesh comes out in document coordinates.
    return shape.exportBrepToString(), options


def run_mesher(brep, options, progress=None, cancel=None):
    """collarmesh.mesh_brep on a BREP string; its result dict."""
    collarmesh = import_mesher()
    return collarmesh.mesh_brep(brep, progress=progress, cancel=cancel, **options)


def apply_result(obj, result):
    """Stores run_mesher's result in obj: the FemMesh and the Report. Takes the mesh arrays out of
    result once the FemMesh holds them: setting the property copies the FemMesh, and on a large
    part the arrays beside two FemMeshes decide whether it fits in memory."""
    femmesh = femmesh_from_result(result)
    obj.Report = report_summary(result)
    for key in MESH_ARRAYS:
        result.pop(key, None)
    obj.FemMesh = femmesh


# The arrays of a result that femmesh_from_result reads; apply_result drops them.
MESH_ARRAYS = ("points", "tetrahedra", "triangles", "regions", "triangle_markers")


def femmesh_from_result(result):
    """A Fem.FemMesh of collarmesh's tetrahedra (ids 1..m) and boundary triangles (ids m+1..).
    The triangles are face elements, as in FEM's Gmsh meshes; they are not put in groups:
    FEM reads any mesh group as data for its constraints and materials, by name."""
    femmesh = Fem.FemMesh()
    # Fem.FemMesh has no bulk call in 0.20; this loop takes about 0.3 s for 20 000 tet10. The
    # arrays go to Python lists a block at a time: a list of all rows would hold a 28-byte int
    # object and a pointer per entry, several GB on a part of ten million tetrahedra.
    for first, rows in blocks(result["points"]):
        for node, (x, y, z) in enumerate(rows.tolist(), first + 1):
            femmesh.addNode(x, y, z, node)
    tetrahedra = result["tetrahedra"]
    order = SMESH_FROM_VTK[tetrahedra.shape[1]]
    for first, rows in blocks(tetrahedra):
        for element, nodes in enumerate((rows[:, order] + 1).tolist(), first + 1):
            femmesh.addVolume(nodes, element)  # a list: addVolume rejects tuples
    first_face = len(tetrahedra) + 1
    for first, rows in blocks(result["triangles"]):
        for element, nodes in enumerate((rows + 1).tolist(), first_face + first):
            femmesh.addFace(nodes, element)
    return femmesh


def blocks(array, size=65536):
    """(index of the first row, rows) for consecutive blocks of a numpy array's rows."""
    for first in range(0, len(array), size):
        yield first, array[first:first + size]


def report_summary(result):
    """The part of collarmesh's report the mesh object keeps, as strings (App::PropertyMap)."""
    report = result["report"]
    counts, angles, quality = report["counts"], report["angles"], report["quality"]
    summary = {
        "mu": report["mu"],
        "vertices": counts["vertices"],
        "tetrahedra": counts["tetrahedra"],
        "boundary_triangles": counts["boundary_triangles"],
        "theta_star_deg": angles["theta_star_deg"],
        "theta11_deg": angles["theta11_deg"],
        "theta12_deg": angles["theta12_deg"],
        "theta22_deg": angles["theta22_deg"],
        "above_mu": quality["above_mu"],
        "fraction_above_mu": quality["fraction_above_mu"],
        "above_mu_in_collar": quality["above_mu_in_collar"],
        "max_radius_edge": quality["max_radius_edge"],
        "min_dihedral_deg": quality["min_dihedral_deg"],
        "seconds": report["seconds"]["mesh"],
        "warnings": "; ".join(report.get("warnings", [])),
    }
    if result["order"] == 2:  # midside nodes moved off their edges onto curved faces
        summary["midside_on_surface"] = result.get("midside_on_surface", 0)
    return {key: format(value, ".6g") if isinstance(value, float) else str(value)
            for key, value in summary.items()}


def format_report(summary):
    """Readable lines of a report summary (the Report property), for people."""
    if not summary:
        return "Not meshed yet."
    s = summary
    lines = [
        "%s tetrahedra, %s vertices, %s boundary triangles"
        % (s["tetrahedra"], s["vertices"], s["boundary_triangles"]),
        "theta* = %s deg (theta11 = %s, theta12 = %s, theta22 = %s deg)"
        % (s["theta_star_deg"], s["theta11_deg"], s["theta12_deg"], s["theta22_deg"]),
        "above mu = %s: %s tetrahedra, fraction %s, %s of them in the collar"
        % (s["mu"], s["above_mu"], s["fraction_above_mu"], s["above_mu_in_collar"]),
        "largest radius-edge ratio %s, smallest dihedral angle %s deg"
        % (s["max_radius_edge"], s["min_dihedral_deg"]),
        "meshed in %s s" % s["seconds"],
    ]
    if "midside_on_surface" in s:
        lines.insert(1, "%s midside nodes on curved faces" % s["midside_on_surface"])
    if s.get("warnings"):
        lines.append("warnings: " + s["warnings"])
    return "\n".join(lines)


def radius_edge_ratios(corners):
    """Circumradius over shortest edge of each tetrahedron; corners is (m, 4, 3)."""
    a = corners[:, 0]
    u, v, w = (corners[:, i] - a for i in (1, 2, 3))
    vw, wu, uv = np.cross(v, w), np.cross(w, u), np.cross(u, v)
    det = np.einsum("ij,ij->i", u, vw)
    with np.errstate(divide="ignore", invalid="ignore"):  # flat tetrahedra: infinite ratio
        centre = (np.einsum("ij,ij->i", u, u)[:, None] * vw
                  + np.einsum("ij,ij->i", v, v)[:, None] * wu
                  + np.einsum("ij,ij->i", w, w)[:, None] * uv) / (2.0 * det)[:, None]
        radius = np.linalg.norm(centre, axis=1)
    edges = ((0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3))
    shortest = np.min([np.linalg.norm(corners[:, i] - corners[:, j], axis=1)
                       for i, j in edges], axis=0)
    return radius / shortest


def outer_tetrahedra(tetrahedra):
    """Which rows of tetrahedra (m, 4 corner ids) have a face that no other row has."""
    faces = np.sort(tetrahedra[:, [[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]]], axis=2)
    _, face, count = np.unique(faces.reshape(-1, 3), axis=0, return_inverse=True,
                               return_counts=True)
    return (count[face] == 1).reshape(-1, 4).any(axis=1)


class RadiusEdgeView:
    """App proxy of a display-only Fem::FemMeshObjectPython showing the tetrahedra of Source (any
    FEM mesh object) whose radius-edge ratio is at least MinRatioShown, which its view provider
    colours by ratio. Its FemMesh holds the outer ones of those only (FreeCAD draws nothing else,
    and the time it takes to set element colours grows with the square of their number), as
    4-node elements (FreeCAD 0.20 colours 10-node ones wrongly) numbered 1, 2, ... (a saved
    FemMesh comes back renumbered so); element k is Source's tetrahedron Drawn[k - 1]. It follows
    Source on recompute; it does not belong in an analysis."""

    Type = "Fem::CollarMeshRadiusEdgeView"

    def __init__(self, obj):
        obj.Proxy = self
        obj.addProperty("App::PropertyLink", "Source", "RadiusEdge",
                        "The FEM mesh whose tetrahedra are shown")
        obj.addProperty("App::PropertyFloat", "Mu", "RadiusEdge",
                        "The ratio drawn red; tetrahedra above it are magenta")
        obj.addProperty("App::PropertyFloat", "MinRatioShown", "RadiusEdge",
                        "Show only the tetrahedra whose ratio is at least this, to see inside "
                        "(0: all)")
        obj.addProperty("App::PropertyFloatList", "RadiusEdge", "RadiusEdge",
                        "Radius-edge ratio of each tetrahedron of Source, in its order")
        obj.addProperty("App::PropertyIntegerList", "Drawn", "RadiusEdge",
                        "Position in RadiusEdge of each element of this view")
        for name in ("RadiusEdge", "Drawn"):
            obj.setEditorMode(name, 1)

    def execute(self, obj):
        if obj.Source is None:
            raise ValueError("%s: no Source mesh" % obj.Label)
        source = obj.Source.FemMesh
        nodes = source.Nodes
        elements = (source.getElementNodes(e) for e in source.Volumes)
        tetrahedra = [element[:4] for element in elements if len(element) in (4, 10)]
        corner_ids = np.array(tetrahedra, dtype=np.int64).reshape(-1, 4)
        used = np.unique(corner_ids)
        xyz = np.array([tuple(nodes[n]) for n in used.tolist()]).reshape(-1, 3)
        ratios = radius_edge_ratios(xyz[np.searchsorted(used, corner_ids)])
        shown = np.flatnonzero(ratios >= obj.MinRatioShown)
        drawn = shown[outer_tetrahedra(corner_ids[shown])]
        copy = Fem.FemMesh()
        for node in np.unique(corner_ids[drawn]).tolist():
            copy.addNode(*nodes[node], node)
        for element, corners in enumerate(corner_ids[drawn].tolist(), 1):
            copy.addVolume(corners, element)
        obj.FemMesh = copy
        obj.RadiusEdge = ratios.tolist()
        obj.Drawn = drawn.tolist()
        if len(ratios):
            obj.Label2 = ("radius-edge %.3g to %.3g, %d above mu; blue %.2f (regular) to red "
                          "%.3g (mu), magenta above" % (ratios.min(), ratios.max(),
                                                        (ratios > obj.Mu).sum(),
                                                        REGULAR_RADIUS_EDGE, obj.Mu))

    def __getstate__(self):
        return None

    def __setstate__(self, state):
        return None


def make_radius_edge_view(doc, mesh_obj):
    """A RadiusEdgeView of mesh_obj, computed."""
    obj = doc.addObject("Fem::FemMeshObjectPython", "RadiusEdge")
    RadiusEdgeView(obj)
    obj.Source = mesh_obj
    obj.Mu = getattr(mesh_obj, "Mu", 2.0)
    if FreeCAD.GuiUp:
        import CollarMeshGui
        CollarMeshGui.ViewProviderRadiusEdge(obj.ViewObject)
    doc.recompute()
    return obj
