"""Constants of the engine at variable speed shared by the numpy reference
(:mod:`railslosh.engine.profile`) and the compiled kernel (:mod:`railslosh.engine.kernels_profile`,
which inlines them: a leaf, it imports nothing)."""

#: a station crossing is corrected where a signal's slope changes by more than this share of
#: its largest slope, or the acceleration by more than this share of its size (smaller
#: changes are rounding: their corrections would be rounding too)
KINK_TOL = 1e-9

#: a station is a genuine kink of a linear signal where its slope jumps by more than
#: KINK_REL of the larger slope either side (design element ends: 1 or more) and by more than
#: KINK_FLOOR of the signal's largest slope (not a wiggle near a zero of the slope); the
#: smooth slope changes of OSM curvature (ds / L ~ 1e-2) are left to the time sampling
#: (docs/engine.md, "The kink criterion", measured)
KINK_REL = 0.25
KINK_FLOOR = 1e-3
