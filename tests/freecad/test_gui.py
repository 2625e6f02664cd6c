# test_gui (ctest freecad_gui): the CollarMesh workbench in FreeCAD's GUI under Xvfb, through
# `tests/freecad/run.sh --gui`. It activates the workbench (checks its toolbar, menu and
# commands), makes an active analysis, selects a block with a cylindrical hole and runs the
# command CollarMesh_Mesh as a user would: the mesh object goes in the analysis and the task panel
# opens; the test sets a small max element size in it, clicks its Mesh button, and once the
# progress bar reaches the refinement clicks Stop (the run stops, no mesh); then a larger size,
# Mesh again, waits for the worker thread while the panel's timer shows progress, checks the
# report, and clicks Close. It saves in $TEST_WORKDIR screenshots of the 3D view, shape.png (the
# bare shape), mesh.png (the mesh, shape hidden) and radius_edge.png (after
# CollarMesh_RadiusEdge) and radius_edge_reloaded.png (after saving and reopening the document),
# and checks them: none is blank, the mesh differs from the shape in many pixels and draws many
# more dark pixels (its edges), the radius-edge view has the colours of its ramp, and has them
# again after reopening. radius_edge_halves.png, with made-up ratios blue on the left half and
# magenta on the right one, checks that colours go to the right tetrahedra. task_panel.png, the
# main window after the run, is for people to see.
import os
import time

import FreeCAD
import FreeCADGui as Gui
import FemGui
import ObjectsFem
import numpy as np
from PySide import QtGui

import CollarMeshFem
import fctest
from CollarMeshGui import STAGES

MAX_SIZE = 4.0  # mm, set in the task panel
SIZE = (800, 600)  # screenshots, pixels


def screenshot(name, top=False):
    """Saves the 3D view (isometric, or from the top), fitted, to $TEST_WORKDIR/name; answers it
    as an (h, w, 3) array of RGB."""
    view = Gui.activeDocument().activeView()
    view.viewTop() if top else view.viewIsometric()
    view.fitAll()
    Gui.updateGui()
    path = fctest.work_path(name)
    view.saveImage(path, SIZE[0], SIZE[1], "White")
    image = QtGui.QImage(path).convertToFormat(QtGui.QImage.Format_RGB32)
    rows = np.frombuffer(image.constBits(), np.uint8).reshape(image.height(),
                                                              image.bytesPerLine())
    bgrx = rows[:, :4 * image.width()].reshape(image.height(), image.width(), 4)
    print("     %s: %s" % (name, path))
    return bgrx[..., 2::-1].astype(np.int32)  # RGB32 is B, G, R, 0xff in memory


def fraction(mask):
    return float(mask.mean())


def drawn(image):
    return (image < 250).any(axis=-1)


def dark(image):
    return (image < 80).all(axis=-1)


def green(image):  # of the radius-edge ramp; FEM draws meshes ochre, shapes grey
    return image[..., 1] - np.maximum(image[..., 0], image[..., 2]) > 60


def widget(kind, name):
    found = Gui.getMainWindow().findChild(kind, name)
    if found is None:
        raise RuntimeError("no %s %r in the main window" % (kind.__name__, name))
    return found


def wait_for(condition, seconds):
    end = time.time() + seconds
    while not condition() and time.time() < end:
        Gui.updateGui()
        time.sleep(0.05)
    return condition()


def main(checks):
    # Here rather than in the command, whose message box would wait for a click.
    print("collarmesh module: %s" % CollarMeshFem.import_mesher().__file__)
    checks.check("CollarMeshWorkbench" in Gui.listWorkbenches(), "the workbench is registered")
    Gui.activateWorkbench("CollarMeshWorkbench")
    workbench = Gui.activeWorkbench()
    checks.check("CollarMesh" in workbench.listToolbars()
                 and "&CollarMesh" in workbench.listMenus(),
                 "toolbar CollarMesh and menu &CollarMesh")
    checks.check({"CollarMesh_Mesh", "CollarMesh_RadiusEdge"} <= set(Gui.listCommands()),
                 "commands CollarMesh_Mesh and CollarMesh_RadiusEdge")
    checks.check(os.path.isfile(workbench.Icon), "icon %s" % workbench.Icon)

    doc = FreeCAD.newDocument("Gui")
    part = fctest.block_with_hole(doc)
    shape_image = screenshot("shape.png")

    analysis = ObjectsFem.makeAnalysis(doc, "Analysis")
    FemGui.setActiveAnalysis(analysis)
    Gui.Selection.clearSelection()
    Gui.Selection.addSelection(doc.Name, part.Name)
    Gui.runCommand("CollarMesh_Mesh")
    Gui.updateGui()
    checks.check(bool(Gui.Control.activeDialog()), "CollarMesh_Mesh opens the task panel")
    mesh = next(o for o in doc.Objects if o.TypeId == "Fem::FemMeshObjectPython")
    checks.check(mesh in analysis.Group, "the mesh object is in the active analysis")
    max_size = widget(QtGui.QDoubleSpinBox, "CollarMeshMaxSize")
    run = widget(QtGui.QPushButton, "CollarMeshRun")
    stop = widget(QtGui.QPushButton, "CollarMeshStop")
    bar = widget(QtGui.QProgressBar, "CollarMeshProgress")
    status = widget(QtGui.QLabel, "CollarMeshStatus")

    max_size.setValue(MAX_SIZE / 10)  # a run of minutes, to stop
    run.click()
    checks.check(stop.isEnabled(), "meshing runs in the background: Stop is enabled")
    wait_for(lambda: bar.value() >= STAGES.index("refine"), 60)
    stage = bar.format()
    stop.click()
    start = time.time()
    stopped = wait_for(lambda: not stop.isEnabled(), 30)
    checks.check(stopped and "stopped" in status.text() and mesh.FemMesh.VolumeCount == 0,
                 "Stop during %r: stopped in %.1f s, %r, no mesh" % (stage, time.time() - start,
                                                                    status.text()))

    max_size.setValue(MAX_SIZE)
    # A coarser tessellation of the hole than the default: fewer tetrahedra, a quicker test.
    widget(QtGui.QDoubleSpinBox, "CollarMeshAngularDeflection").setValue(1.0)
    run.click()
    start = time.time()
    done = wait_for(lambda: not stop.isEnabled(), 120)
    report = widget(QtGui.QPlainTextEdit, "CollarMeshReport").toPlainText()
    checks.check(done and mesh.FemMesh.VolumeCount > 0 and bar.value() == bar.maximum(),
                 "meshed in %.1f s, progress bar full: %d tetrahedra, MaxSize %s"
                 % (time.time() - start, mesh.FemMesh.VolumeCount, mesh.MaxSize))
    checks.check("theta*" in report and "above mu" in report, "the panel shows the report:\n%s"
                 % report)
    panel_path = fctest.work_path("task_panel.png")  # for people: the panel after the run
    Gui.getMainWindow().grab().save(panel_path)
    print("     task_panel.png: %s" % panel_path)
    close = next(box.button(QtGui.QDialogButtonBox.Close)
                 for box in Gui.getMainWindow().findChildren(QtGui.QDialogButtonBox)
                 if box.isVisible() and box.button(QtGui.QDialogButtonBox.Close))
    close.click()
    checks.check(wait_for(lambda: not Gui.Control.activeDialog(), 10), "Close closes the panel")

    part.ViewObject.hide()
    mesh.ViewObject.show()
    mesh_image = screenshot("mesh.png")

    Gui.Selection.clearSelection()
    Gui.Selection.addSelection(doc.Name, mesh.Name)
    Gui.runCommand("CollarMesh_RadiusEdge")
    Gui.updateGui()  # runs the view provider's deferred colouring
    view = next(o for o in doc.Objects if o.Name.startswith("RadiusEdge"))
    checks.check(len(view.RadiusEdge) == mesh.FemMesh.VolumeCount
                 and not mesh.ViewObject.Visibility,
                 "radius-edge view of %d tetrahedra; the mesh is hidden: %s"
                 % (len(view.RadiusEdge), view.Label2))
    colour_image = screenshot("radius_edge.png")

    # The colours go to the right tetrahedra: with made-up ratios, regular (blue) left of the
    # block's middle and above mu (magenta) right of it, seen from the top (x to the right).
    femmesh = mesh.FemMesh
    nodes = femmesh.Nodes
    centres = [sum(nodes[n].x for n in femmesh.getElementNodes(e)[:4]) / 4
               for e in femmesh.Volumes]
    middle = part.Shape.BoundBox.Center.x
    view.RadiusEdge = [CollarMeshFem.REGULAR_RADIUS_EDGE if x < middle else view.Mu + 1
                       for x in centres]
    view.ViewObject.Proxy.colour()
    halves = screenshot("radius_edge_halves.png", top=True)
    blue = halves[..., 2] - np.maximum(halves[..., 0], halves[..., 1]) > 60
    magenta = (halves[..., 0] > 150) & (halves[..., 2] > 150) & (halves[..., 1] < 100)
    columns = np.flatnonzero(drawn(halves).any(axis=0))
    left, right = columns[0], columns[-1]
    third = (right - left) // 3
    left_blue = blue[:, left:left + third].sum() / drawn(halves[:, left:left + third]).sum()
    right_magenta = (magenta[:, right - third:right].sum()
                     / drawn(halves[:, right - third:right]).sum())
    checks.check(left_blue > 0.8 and right_magenta > 0.8,
                 "radius_edge_halves.png: colours by element: left third %.0f %% blue, right "
                 "third %.0f %% magenta" % (100 * left_blue, 100 * right_magenta))
    view.touch()
    doc.recompute()  # the true ratios again

    path = fctest.work_path("gui.FCStd")
    names = mesh.Name, view.Name
    doc.saveAs(path)
    FreeCAD.closeDocument(doc.Name)
    doc = FreeCAD.openDocument(path)
    Gui.updateGui()
    mesh, view = (doc.getObject(name) for name in names)
    checks.check(type(mesh.ViewObject.Proxy).__name__ == "ViewProviderCollarMesh"
                 and type(view.ViewObject.Proxy).__name__ == "ViewProviderRadiusEdge",
                 "reloaded %s: both view providers" % path)
    reloaded_image = screenshot("radius_edge_reloaded.png")

    for name, image in (("shape", shape_image), ("mesh", mesh_image),
                        ("radius_edge", colour_image), ("radius_edge_reloaded", reloaded_image)):
        checks.check(fraction(drawn(image)) > 0.05, "%s.png is not blank: %.1f %% drawn"
                     % (name, 100 * fraction(drawn(image))))
    differing = fraction((np.abs(mesh_image - shape_image) > 30).any(axis=-1))
    checks.check(differing > 0.05, "mesh.png differs from shape.png in %.1f %% of the pixels"
                 % (100 * differing))
    checks.check(fraction(dark(mesh_image)) > 3 * fraction(dark(shape_image)) + 0.01,
                 "mesh.png: %.1f %% dark pixels (edges), shape.png %.1f %%"
                 % (100 * fraction(dark(mesh_image)), 100 * fraction(dark(shape_image))))
    checks.check(fraction(green(colour_image)) > 0.05 and fraction(green(mesh_image)) < 0.01,
                 "radius_edge.png is coloured: %.1f %% green pixels, mesh.png %.1f %%"
                 % (100 * fraction(green(colour_image)), 100 * fraction(green(mesh_image))))
    differing = fraction((np.abs(reloaded_image - colour_image) > 30).any(axis=-1))
    checks.check(differing < 0.01, "radius_edge_reloaded.png: coloured as before saving "
                 "(%.2f %% of the pixels differ)" % (100 * differing))


fctest.run(main)
