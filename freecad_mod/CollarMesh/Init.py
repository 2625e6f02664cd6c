# Init.py of the CollarMesh workbench, run by FreeCAD (freecadcmd and GUI) at start-up with this
# folder put on sys.path. It does nothing else: CollarMeshFem is imported when used, so that
# FreeCAD starts even when the collarmesh module is missing.
