"""Infrastructure below the physics: the numba cache's location (:mod:`.cache`),
atomic file writes (:mod:`.files`), code fingerprints (:mod:`.fingerprint`), a
content-keyed disk memo (:mod:`.memo`) and progress reporting (:mod:`.progress`).

Nothing here knows of walkers; every layer may import it.
"""
