# InitGui.py of the CollarMesh workbench: registers the workbench (icon, toolbar "CollarMesh",
# menu "&CollarMesh"). FreeCAD exec()s this file at GUI start-up, without __file__; the commands
# (CollarMeshGui) are loaded when the workbench is first activated. Touches nothing else.
import FreeCADGui


class CollarMeshWorkbench(FreeCADGui.Workbench):
    MenuText = "CollarMesh"
    ToolTip = "Tetrahedral FEM meshes by collarmesh (Delaunay refinement with a collar)"

    def __init__(self):
        import importlib.util
        import os
        # The folder of CollarMeshFem.py, found without importing it (it imports Fem).
        folder = os.path.dirname(importlib.util.find_spec("CollarMeshFem").origin)
        self.__class__.Icon = os.path.join(folder, "Resources", "icons", "CollarMesh.svg")

    def Initialize(self):
        import CollarMeshGui
        self.appendToolbar("CollarMesh", CollarMeshGui.COMMANDS)
        self.appendMenu("&CollarMesh", CollarMeshGui.COMMANDS)


FreeCADGui.addWorkbench(CollarMeshWorkbench())
