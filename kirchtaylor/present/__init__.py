"""Presentation: figures, the 3D viewer, report pieces. Draws what it is handed."""
