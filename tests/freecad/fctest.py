# fctest: what the FreeCAD tests of the CollarMesh workbench share (tests/freecad/run.sh puts
# this folder on PYTHONPATH): checks that print and collect failures, the exit status handed to
# the runner, and the volumes of a Fem.FemMesh's tetrahedra computed here rather than by FreeCAD
# (FemMesh.Volume counts only 10-node elements), and the block with a hole two tests mesh.
# Touches only $TEST_WORKDIR, the result file and the documents it is given.
import os
import sys
import traceback

import FreeCAD
import numpy as np


class Skip(Exception):
    """Raised by a test that cannot run here (exit status 77)."""


class Checks:
    def __init__(self):
        self.failures = []

    def check(self, ok, what):
        print("%s %s" % ("ok  " if ok else "FAIL", what), flush=True)
        if not ok:
            self.failures.append(what)
        return ok


def run(main):
    """Runs main(checks), writes 0 (pass), 1 (fail) or 77 (skip) to $COLLARMESH_TEST_RESULT and
    ends the process with it: os._exit, as a GUI would otherwise keep running."""
    checks = Checks()
    status = 1
    try:
        main(checks)
        status = 1 if checks.failures else 0
        if checks.failures:
            print("%d check(s) failed:\n  %s" % (len(checks.failures),
                                                  "\n  ".join(checks.failures)))
    except Skip as reason:
        print("SKIP: %s" % reason)
        status = 77
    except BaseException:
        traceback.print_exc(file=sys.stdout)
    finally:
        with open(os.environ["COLLARMESH_TEST_RESULT"], "w") as result:
            result.write("%d\n" % status)
        sys.stdout.flush()
        os._exit(status)


def block_with_hole(doc):
    """A Part::Cut of a block 40 x 20 x 10 and a through hole of radius 5 at its centre."""
    block = doc.addObject("Part::Box", "Block")
    block.Length, block.Width, block.Height = 40.0, 20.0, 10.0
    hole = doc.addObject("Part::Cylinder", "Hole")
    hole.Radius, hole.Height = 5.0, 10.0
    hole.Placement.Base = FreeCAD.Vector(20, 10, 0)
    part = doc.addObject("Part::Cut", "BlockWithHole")
    part.Base, part.Tool = block, hole
    doc.recompute()
    return part


def work_path(name):
    return os.path.join(os.environ["TEST_WORKDIR"], name)


# The edges of a tetrahedron in the order of the midside nodes 4..9 (SMESH's and VTK's).
EDGES = ((0, 1), (1, 2), (2, 0), (0, 3), (1, 3), (2, 3))


def femmesh_tetrahedra(femmesh):
    """(xyz, elements): xyz[node id] is a node's position, elements the volumes' node ids
    (one row each, in FreeCAD's order). Raises ValueError for mixed element sizes. Reads the
    mesh an element and a node at a time into numpy arrays: FemMesh.Nodes, a dict of Vectors,
    and a list of every element's tuple cost GB on parts of millions of tetrahedra."""
    volumes = femmesh.Volumes
    elements = None
    for row, element in enumerate(volumes):
        nodes = femmesh.getElementNodes(element)
        if elements is None:
            elements = np.empty((len(volumes), len(nodes)), dtype=np.int32)
        if len(nodes) != elements.shape[1]:
            raise ValueError("mixed volume elements")
        elements[row] = nodes
    if elements is None:
        return np.zeros((1, 3)), np.zeros((0, 4), dtype=np.int32)
    xyz = np.zeros((elements.max() + 1, 3))
    for node in np.unique(elements).tolist():
        position = femmesh.getNodeById(node)  # with the mesh's Placement applied
        xyz[node] = (position.x, position.y, position.z)
    return xyz, elements


# A quadrature rule exact for cubics on the tetrahedron (the Jacobian determinant of a 10-node
# element is one): barycentric points and weights (summing to 1).
CUBIC_RULE = ([(0.25, 0.25, 0.25, 0.25)] + [tuple(0.5 if i == k else 1 / 6 for i in range(4))
                                            for k in range(4)],
              [-0.8] + [0.45] * 4)


def element_volumes(xyz, elements, block=1 << 18):
    """Volume of each 4- or 10-node tetrahedron, positive when oriented as FreeCAD (SMESH) stores
    it (the reverse of Abaqus/CalculiX, whose order FEM gets by swapping corners 0 and 1).
    10-node elements: the integral of the Jacobian determinant of the quadratic map, exact for
    midside nodes anywhere (collarmesh puts boundary ones on curved faces). Computed a block of
    elements at a time, so the node coordinates of all elements are never held at once."""
    points, weights = CUBIC_RULE
    gradients = [shape_gradients(elements.shape[1], barycentric) for barycentric in points]
    volume = np.zeros(len(elements))
    for first in range(0, len(elements), block):
        corners = xyz[elements[first:first + block]]
        for gradient, weight in zip(gradients, weights):
            jacobian = np.einsum("mki,kj->mij", corners, gradient)
            volume[first:first + block] -= weight * np.linalg.det(jacobian) / 6.0
    return volume


def longest_edges(xyz, elements, block=1 << 18):
    """Length of each tetrahedron's longest corner-to-corner edge, a block at a time."""
    longest = np.empty(len(elements))
    for first in range(0, len(elements), block):
        corners = xyz[elements[first:first + block, :4]]
        longest[first:first + block] = np.max(
            [np.linalg.norm(corners[:, i] - corners[:, j], axis=1) for i, j in EDGES], axis=0)
    return longest


def shape_gradients(nodes, barycentric):
    """(nodes, 3): gradients of the 4- or 10-node shape functions in the reference coordinates
    (L1, L2, L3) at a point, for corners 0-3 and then the midside nodes of EDGES."""
    d = np.array([(-1.0, -1.0, -1.0), (1.0, 0, 0), (0, 1.0, 0), (0, 0, 1.0)])  # dL0..dL3
    if nodes == 4:
        return d
    L = barycentric
    corners = [(4 * L[i] - 1) * d[i] for i in range(4)]
    midsides = [4 * (L[i] * d[j] + L[j] * d[i]) for i, j in EDGES]
    return np.array(corners + midsides)


def midside_offset(xyz, elements, block=1 << 18):
    """Largest distance of a 10-node element's midside node from its edge's midpoint."""
    offset = 0.0
    for first in range(0, len(elements), block):
        rows = elements[first:first + block]
        corners = xyz[rows[:, :4]]
        offset = max([offset] + [
            np.linalg.norm(xyz[rows[:, 4 + k]] - (corners[:, i] + corners[:, j]) / 2,
                           axis=1).max() for k, (i, j) in enumerate(EDGES)])
    return offset
