# CollarMeshGui: the GUI side of the CollarMesh workbench: the commands "Mesh with collarmesh" and
# "Colour by radius-edge ratio", the task panel that edits and runs a CollarMesh mesh object, and
# the view providers of the mesh object and of the radius-edge view. Imported only with the GUI
# up. It touches the objects the user selects, the ones its commands create, and the task view.

import threading

import FreeCAD
import FreeCADGui
from PySide import QtCore, QtGui

import CollarMeshFem

COMMANDS = ["CollarMesh_Mesh", "CollarMesh_RadiusEdge"]

# Spin box of each parameter: label, minimum, maximum, decimals, step, suffix, text at minimum.
SPIN_BOXES = {
    "Mu": ("Radius-edge bound mu", 0.7, 10.0, 3, 0.1, "", ""),
    "MaxSize": ("Max element size", 0.0, 1e6, 3, 0.5, " mm", "no bound"),
    "MaxPoints": ("Vertex guard", 1000.0, 2e9, 0, 1e6, " vertices", ""),
    "Deflection": ("Deflection", 0.0, 1e4, 4, 0.01, " mm", "relative"),
    "AngularDeflection": ("Angular deflection", 0.01, 1.5, 3, 0.05, " rad", ""),
    "Beta": ("beta", 2.0, 100.0, 3, 0.1, "", ""),
    "GammaP": ("gamma_p", 0.0, 100.0, 3, 0.1, "", ""),
    "GammaE": ("gamma_e", 0.0, 100.0, 3, 0.1, "", ""),
    "GammaN": ("gamma_n", 0.0, 100.0, 3, 0.1, "", ""),
    "Phi": ("phi", 0.0, 90.0, 2, 1.0, " deg", ""),
    "Alpha": ("alpha", 0.0, 90.0, 2, 1.0, " deg", ""),
}

# The stages collarmesh's progress goes through, in order; the bar counts those begun.
STAGES = ("read", "groom", "collar", "refine", "quality")

# Radius-edge colours: blue at the regular tetrahedron, through green and yellow, red at mu.
RAMP = ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0), (1.0, 1.0, 0.0), (1.0, 0.0, 0.0))
ABOVE_MU = (1.0, 0.0, 1.0)


def ratio_colour(ratio, mu):
    """(r, g, b) of a radius-edge ratio on RAMP, ABOVE_MU beyond mu."""
    if ratio > mu:
        return ABOVE_MU
    span = max(mu - CollarMeshFem.REGULAR_RADIUS_EDGE, 1e-9)
    t = min(max((ratio - CollarMeshFem.REGULAR_RADIUS_EDGE) / span, 0.0), 1.0) * (len(RAMP) - 1)
    i = min(int(t), len(RAMP) - 2)
    f = t - i
    return tuple(a + (b - a) * f for a, b in zip(RAMP[i], RAMP[i + 1]))


class MeshTaskPanel:
    """Edits a CollarMesh object's parameters and meshes it in a worker thread, with a progress
    bar, a stop button and the report. The parameters are written to the object when it is
    meshed; Close keeps the object as it is (a run still going is stopped)."""

    def __init__(self, obj):
        self.obj = obj
        self.mesher = None         # the collarmesh module, once a run starts
        self.worker = None         # the meshing thread, while it runs
        self.token = None          # its collarmesh.CancelToken
        self.progress_info = None  # the worker's latest progress dict
        self.outcome = None        # (result, error) the worker leaves
        self.form = self.build_form()
        self.timer = QtCore.QTimer()
        self.timer.setInterval(100)
        self.timer.timeout.connect(self.poll)
        self.load_parameters()
        self.report.setPlainText(CollarMeshFem.format_report(obj.Report))

    def build_form(self):
        form = QtGui.QWidget()
        form.setWindowTitle("CollarMesh")
        layout = QtGui.QVBoxLayout(form)
        meshing = QtGui.QGroupBox("Mesh")
        grooming = QtGui.QGroupBox("Grooming")
        meshing_rows, grooming_rows = QtGui.QFormLayout(meshing), QtGui.QFormLayout(grooming)
        self.order = QtGui.QComboBox()
        self.order.setObjectName("CollarMeshOrder")
        self.order.addItems(["1st (4-node)", "2nd (10-node)"])
        meshing_rows.addRow("Element order", self.order)
        self.spin_boxes = {}
        for _, name, group, tooltip, _, _ in CollarMeshFem.PARAMETERS:
            label, minimum, maximum, decimals, step, suffix, special = SPIN_BOXES[name]
            spin = QtGui.QDoubleSpinBox()
            spin.setObjectName("CollarMesh" + name)
            spin.setRange(minimum, maximum)
            spin.setDecimals(decimals)
            spin.setSingleStep(step)
            spin.setSuffix(suffix)
            spin.setSpecialValueText(special)
            spin.setToolTip(tooltip)
            (grooming_rows if group == "Grooming" else meshing_rows).addRow(label, spin)
            self.spin_boxes[name] = spin
        layout.addWidget(meshing)
        layout.addWidget(grooming)
        buttons = QtGui.QHBoxLayout()
        self.mesh_button = QtGui.QPushButton("Mesh")
        self.mesh_button.setObjectName("CollarMeshRun")
        self.stop_button = QtGui.QPushButton("Stop")
        self.stop_button.setObjectName("CollarMeshStop")
        self.stop_button.setEnabled(False)
        self.mesh_button.clicked.connect(self.run)
        self.stop_button.clicked.connect(self.stop)
        buttons.addWidget(self.mesh_button)
        buttons.addWidget(self.stop_button)
        layout.addLayout(buttons)
        self.bar = QtGui.QProgressBar()
        self.bar.setObjectName("CollarMeshProgress")
        self.bar.setRange(0, len(STAGES))
        self.bar.setValue(0)
        layout.addWidget(self.bar)
        self.status = QtGui.QLabel()  # one short line; messages go to the report box
        self.status.setObjectName("CollarMeshStatus")
        layout.addWidget(self.status)
        # A text box of fixed height: FreeCAD's task boxes do not grow when a label does.
        self.report = QtGui.QPlainTextEdit()
        self.report.setObjectName("CollarMeshReport")
        self.report.setReadOnly(True)
        self.report.setFixedHeight(self.report.fontMetrics().lineSpacing() * 9)
        layout.addWidget(self.report)
        layout.addStretch()
        return form

    def load_parameters(self):
        self.order.setCurrentIndex(1 if self.obj.ElementOrder == CollarMeshFem.ORDER_NAMES[2]
                                   else 0)
        for name, spin in self.spin_boxes.items():
            value = getattr(self.obj, name)
            spin.setValue(float(getattr(value, "Value", value)))

    def store_parameters(self):
        self.obj.ElementOrder = CollarMeshFem.ORDER_NAMES[self.order.currentIndex() + 1]
        for name, spin in self.spin_boxes.items():
            # A spin box without decimals edits an integer property (MaxPoints).
            setattr(self.obj, name, int(spin.value()) if spin.decimals() == 0 else spin.value())

    def set_running(self, running):
        self.mesh_button.setEnabled(not running)
        self.stop_button.setEnabled(running)
        for widget in [self.order, *self.spin_boxes.values()]:
            widget.setEnabled(not running)

    def set_status(self, text):
        self.status.setStyleSheet("")
        self.status.setText(text)

    def show_error(self, message):
        self.status.setStyleSheet("color: red")
        self.status.setText("failed")
        self.report.setPlainText(message)
        FreeCAD.Console.PrintError("CollarMesh: %s\n" % message)

    def run(self):
        self.store_parameters()
        try:
            self.mesher = CollarMeshFem.import_mesher()
            brep, options = CollarMeshFem.mesher_input(self.obj)
        except (CollarMeshFem.MesherUnavailable, ValueError) as error:
            self.show_error(str(error))
            return
        self.token = self.mesher.CancelToken()
        self.progress_info = None
        self.outcome = None

        def work():
            try:
                result = CollarMeshFem.run_mesher(brep, options, self.note_progress, self.token)
                self.outcome = (result, None)
            except Exception as error:  # handed to the GUI thread, which reports it
                self.outcome = (None, error)

        # A daemon: FreeCAD may quit while a run goes on.
        self.worker = threading.Thread(target=work, name="collarmesh", daemon=True)
        self.bar.setValue(0)
        self.bar.setFormat("starting")
        self.set_status("meshing %s" % self.obj.Part.Label)
        self.set_running(True)
        self.worker.start()
        self.timer.start()

    def note_progress(self, info):
        # Called in the worker thread: no Qt here, poll() shows it.
        self.progress_info = info

    def poll(self):
        info = self.progress_info
        if info is not None:
            begun = [i for i, stage in enumerate(STAGES) if info["stage"].startswith(stage)]
            if begun:
                self.bar.setValue(begun[0])
            self.bar.setFormat("%s: %d points, %.0f s" % (info["stage"], info["points"],
                                                         info["seconds"]))
        if self.worker.is_alive():
            return
        self.finish()

    def finish(self):
        self.timer.stop()
        self.worker.join()
        self.worker = None
        self.set_running(False)
        result, error = self.outcome
        if error is None:
            CollarMeshFem.apply_result(self.obj, result)
            self.obj.Document.recompute()  # refreshes radius-edge views of this mesh
            self.bar.setValue(len(STAGES))
            self.bar.setFormat("done")
            self.set_status("meshed")
            self.report.setPlainText(CollarMeshFem.format_report(self.obj.Report))
        elif isinstance(error, self.mesher.Cancelled):
            self.bar.setFormat("stopped")
            self.set_status("stopped; the mesh is as it was")
        else:
            self.bar.setFormat("failed")
            self.show_error("%s: %s" % (type(error).__name__, error))

    def stop(self):
        self.token.cancel()
        self.set_status("stopping")

    def reject(self):
        if self.worker is not None:
            self.token.cancel()
            self.worker.join()
            self.timer.stop()
        FreeCADGui.getDocument(self.obj.Document.Name).resetEdit()
        return True

    def getStandardButtons(self):
        return int(QtGui.QDialogButtonBox.Close)


class ViewProviderCollarMesh:
    """Proxy of the mesh object's FemGui::ViewProviderFemMeshPython: icon and task panel."""

    def __init__(self, vobj):
        vobj.Proxy = self

    def getIcon(self):
        return CollarMeshFem.ICON

    def setEdit(self, vobj, mode=0):
        if mode != 0:
            return False
        FreeCADGui.Control.showDialog(MeshTaskPanel(vobj.Object))
        return True

    def unsetEdit(self, vobj, mode=0):
        FreeCADGui.Control.closeDialog()
        return True

    def doubleClicked(self, vobj):
        if FreeCADGui.Control.activeDialog():
            FreeCAD.Console.PrintWarning("CollarMesh: close the open task dialog first\n")
        else:
            FreeCADGui.getDocument(vobj.Object.Document.Name).setEdit(vobj.Object.Name)
        return True

    def __getstate__(self):
        return None

    def __setstate__(self, state):
        return None


class ViewProviderRadiusEdge:
    """Proxy of the radius-edge view's FemGui::ViewProviderFemMeshPython: colours each element
    by its ratio (RAMP from the regular tetrahedron to Mu, ABOVE_MU beyond); element k is
    RadiusEdge[Drawn[k - 1]]."""

    def __init__(self, vobj):
        vobj.Proxy = self

    def attach(self, vobj):
        self.ViewObject = vobj

    def getIcon(self):
        return CollarMeshFem.RADIUS_EDGE_ICON

    def updateData(self, obj, prop):
        if prop in ("Drawn", "Mu"):
            # Deferred: the display is rebuilt from FemMesh (which resets colours) after this
            # call, and when a document is restored even after the last property.
            QtCore.QTimer.singleShot(0, self.colour)

    def colour(self):
        obj = self.ViewObject.Object
        ratios = obj.RadiusEdge
        self.ViewObject.ElementColor = {element: ratio_colour(ratios[position], obj.Mu)
                                        for element, position in enumerate(obj.Drawn, 1)}

    def __getstate__(self):
        return None

    def __setstate__(self, state):
        return None


def selected_solid():
    selection = FreeCADGui.Selection.getSelection()
    if len(selection) == 1 and hasattr(selection[0], "Shape") and selection[0].Shape.Solids:
        return selection[0]
    return None


def selected_mesh():
    selection = FreeCADGui.Selection.getSelection()
    if (len(selection) == 1 and selection[0].isDerivedFrom("Fem::FemMeshObject")
            and not isinstance(getattr(selection[0], "Proxy", None),
                               CollarMeshFem.RadiusEdgeView)):
        return selection[0]
    return None


def active_analysis(doc):
    import FemGui
    analysis = FemGui.getActiveAnalysis()
    return analysis if analysis is not None and analysis.Document == doc else None


class MeshCommand:
    def GetResources(self):
        return {"Pixmap": CollarMeshFem.ICON,
                "MenuText": "Mesh with collarmesh",
                "ToolTip": "Tetrahedral FEM mesh of the selected Part solid by collarmesh, "
                           "in the active analysis if there is one"}

    def IsActive(self):
        return selected_solid() is not None

    def Activated(self):
        shape_obj = selected_solid()
        try:
            CollarMeshFem.import_mesher()
        except CollarMeshFem.MesherUnavailable as error:
            QtGui.QMessageBox.critical(FreeCADGui.getMainWindow(), "CollarMesh", str(error))
            return
        doc = shape_obj.Document
        analysis = active_analysis(doc)
        if analysis is not None:
            meshes = [o.Label for o in analysis.Group if o.isDerivedFrom("Fem::FemMeshObject")]
            if meshes:
                FreeCAD.Console.PrintWarning(
                    "CollarMesh: %s already holds a mesh (%s); FEM solves with one mesh only\n"
                    % (analysis.Label, ", ".join(meshes)))
        doc.openTransaction("Mesh with collarmesh")
        obj = CollarMeshFem.create_mesh_object(doc, shape_obj, analysis=analysis)
        doc.commitTransaction()
        FreeCADGui.getDocument(doc.Name).setEdit(obj.Name)  # the task panel meshes it


class RadiusEdgeCommand:
    def GetResources(self):
        return {"Pixmap": CollarMeshFem.RADIUS_EDGE_ICON,
                "MenuText": "Colour by radius-edge ratio",
                "ToolTip": "A view of the selected FEM mesh whose tetrahedra are coloured by "
                           "circumradius over shortest edge: blue (regular) to red (mu), "
                           "magenta above mu"}

    def IsActive(self):
        return selected_mesh() is not None

    def Activated(self):
        mesh_obj = selected_mesh()
        doc = mesh_obj.Document
        doc.openTransaction("Colour by radius-edge ratio")
        view = CollarMeshFem.make_radius_edge_view(doc, mesh_obj)
        doc.commitTransaction()
        mesh_obj.ViewObject.hide()
        FreeCAD.Console.PrintMessage("CollarMesh: %s: %s\n" % (view.Label, view.Label2))


FreeCADGui.addCommand("CollarMesh_Mesh", MeshCommand())
FreeCADGui.addCommand("CollarMesh_RadiusEdge", RadiusEdgeCommand())
