"""Constants of the engine at variable speed shared by the numpy reference
(:mod:`railslosh.engine.profile`) and the compiled kernel (:mod:`railslosh.engine.kernels_profile`,
which inlines them: a leaf, it imports nothing)."""

#: a station crossing is corrected where a signal's slope changes by more than this share of
#: its largest slope, or the acceleration by more than this share of its size (smaller
#: changes are rounding: their corrections would be rounding too)
KINK_TOL = 1e-9

#: the kink criterion of :func:`railslosh.engine.profile.kinked_stations`: a station is a kink
#: of a linear signal where its slope jumps by more than KINK_REL of the larger slope either
#: side and by more than KINK_FLOOR of the signal's largest slope.  Measured on the OSM Kremser
#: Bahn (docs/engine.md, "The kink criterion"): skipping the smooth O(ds) slope changes costs
#: an error in proportion to the changes skipped (KINK_REL 0.25: 2e-3 of the force range
#: against 2e-6 with every change corrected), so the default corrects every slope change
#: above rounding (KINK_REL 0, KINK_FLOOR = KINK_TOL: exact for the piecewise-linear input)
KINK_REL = 0.0
KINK_FLOOR = KINK_TOL

#: the criterion for SMOOTH signals (a curvature estimated from plan-view points, an OSM line:
#: ``Track.estimated``), whose piecewise-linear interpolation on the stations is itself an
#: O(ds^2) approximation of the smooth function it samples: its slope changes of O(ds / L)
#: are the grid's, not the track's, and correcting them buys nothing against the smooth
#: input (docs/engine.md, "The kink criterion", measured against the track sampled 4 x
#: finer).  The genuine kinks of such a track (the design rule's cant ramps, a slope through
#: zero) jump by more than KINK_REL_SMOOTH of the slope and stay corrected
KINK_REL_SMOOTH = 0.1
KINK_FLOOR_SMOOTH = 1e-3
