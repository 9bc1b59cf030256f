demfe: error: st1: not a run directory (no scene.prm)
