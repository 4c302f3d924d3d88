"""brepmatch inside the CAD systems people use. ``freecad/`` holds the files that run in
FreeCAD's own Python (a module and a macro; never imported here); :mod:`.freecad_update`
drives them from brepmatch's side."""
