# Bundled track for railslosh, written by hand from design elements (an invented,
# representative alignment, not a survey of a real line).
# A mountain freight line: tight reverse curves (R 250-350 m) with cant 0.09-0.12 m,
# cant ramped linearly along the clothoid transitions (ramp gradients 1:667 to 1:778),
# short straights (30-60 m) between the reverse curves.  Cant and radius are matched
# for a balance speed of about 50-55 km/h: v^2 = g u R / e with e = 1.5 m.
# Speed limits: 60 km/h from the start of each reverse pair (50 km/h at the 250 m pair),
# 70 km/h on the long straights between pairs, 80 km/h at the start and end; at 60 km/h
# the cant deficiency in the 270-350 m curves is at most 37 mm (EN 13803: 130 mm for freight).
# Signs: radius and cant > 0 = left-hand curve (right rail raised); < 0 = right-hand.
name: mountain-freight
description: >-
  Invented mountain freight line, written by hand from design elements: five pairs
  of tight reverse curves (R 250-350 m) with cant 0.09-0.12 m ramped along 70-80 m
  clothoid transitions, balance speed about 50-55 km/h.
source: written for railslosh (representative design, not a real line)
elements:
  - {kind: straight, length: 300, speed_limit_kmh: 80}
  # reverse pair 1: 300 m left / 280 m right
  - {kind: transition, length: 80, radius_start: inf, radius_end: 300, cant_start: 0, cant_end: 0.11, speed_limit_kmh: 60}
  - {kind: arc, length: 250, radius: 300, cant: 0.11}
  - {kind: transition, length: 80, radius_start: 300, radius_end: inf, cant_start: 0.11, cant_end: 0}
  - {kind: straight, length: 50}
  - {kind: transition, length: 80, radius_start: inf, radius_end: -280, cant_start: 0, cant_end: -0.12}
  - {kind: arc, length: 300, radius: -280, cant: -0.12}
  - {kind: transition, length: 80, radius_start: -280, radius_end: inf, cant_start: -0.12, cant_end: 0}
  - {kind: straight, length: 400, speed_limit_kmh: 70}
  # reverse pair 2: 350 m left / 320 m right
  - {kind: transition, length: 70, radius_start: inf, radius_end: 350, cant_start: 0, cant_end: 0.09, speed_limit_kmh: 60}
  - {kind: arc, length: 400, radius: 350, cant: 0.09}
  - {kind: transition, length: 70, radius_start: 350, radius_end: inf, cant_start: 0.09, cant_end: 0}
  - {kind: straight, length: 40}
  - {kind: transition, length: 70, radius_start: inf, radius_end: -320, cant_start: 0, cant_end: -0.10}
  - {kind: arc, length: 350, radius: -320, cant: -0.10}
  - {kind: transition, length: 70, radius_start: -320, radius_end: inf, cant_start: -0.10, cant_end: 0}
  - {kind: straight, length: 600, speed_limit_kmh: 70}
  # reverse pair 3: 250 m left / 250 m right (the tightest)
  - {kind: transition, length: 80, radius_start: inf, radius_end: 250, cant_start: 0, cant_end: 0.12, speed_limit_kmh: 50}
  - {kind: arc, length: 200, radius: 250, cant: 0.12}
  - {kind: transition, length: 80, radius_start: 250, radius_end: inf, cant_start: 0.12, cant_end: 0}
  - {kind: straight, length: 60}
  - {kind: transition, length: 80, radius_start: inf, radius_end: -250, cant_start: 0, cant_end: -0.12}
  - {kind: arc, length: 220, radius: -250, cant: -0.12}
  - {kind: transition, length: 80, radius_start: -250, radius_end: inf, cant_start: -0.12, cant_end: 0}
  - {kind: straight, length: 500, speed_limit_kmh: 70}
  # reverse pair 4: 330 m right / 300 m left
  - {kind: transition, length: 70, radius_start: inf, radius_end: -330, cant_start: 0, cant_end: -0.10, speed_limit_kmh: 60}
  - {kind: arc, length: 300, radius: -330, cant: -0.10}
  - {kind: transition, length: 70, radius_start: -330, radius_end: inf, cant_start: -0.10, cant_end: 0}
  - {kind: straight, length: 30}
  - {kind: transition, length: 80, radius_start: inf, radius_end: 300, cant_start: 0, cant_end: 0.11}
  - {kind: arc, length: 280, radius: 300, cant: 0.11}
  - {kind: transition, length: 80, radius_start: 300, radius_end: inf, cant_start: 0.11, cant_end: 0}
  - {kind: straight, length: 450, speed_limit_kmh: 70}
  # reverse pair 5: 270 m left / 340 m right
  - {kind: transition, length: 80, radius_start: inf, radius_end: 270, cant_start: 0, cant_end: 0.12, speed_limit_kmh: 60}
  - {kind: arc, length: 260, radius: 270, cant: 0.12}
  - {kind: transition, length: 80, radius_start: 270, radius_end: inf, cant_start: 0.12, cant_end: 0}
  - {kind: straight, length: 50}
  - {kind: transition, length: 70, radius_start: inf, radius_end: -340, cant_start: 0, cant_end: -0.09}
  - {kind: arc, length: 320, radius: -340, cant: -0.09}
  - {kind: transition, length: 70, radius_start: -340, radius_end: inf, cant_start: -0.09, cant_end: 0}
  - {kind: straight, length: 300, speed_limit_kmh: 80}
