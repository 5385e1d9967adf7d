"""Jobs: the main job (reproduce) and the interactive explorer."""
