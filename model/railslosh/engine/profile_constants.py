"""Constants of the engine at variable speed shared by the numpy reference
(:mod:`railslosh.engine.profile`) and the compiled kernel (:mod:`railslosh.engine.kernels_profile`,
which inlines them: a leaf, it imports nothing)."""

#: a station crossing is corrected where a signal's slope changes by more than this share of
#: its largest slope, or the acceleration by more than this share of its size (smaller
#: changes are rounding: their corrections would be rounding too)
KINK_TOL = 1e-9
