# Bundled track for railslosh, written by hand from design elements (an invented,
# representative alignment, not a survey of a real line).
# A mostly straight main line with one long right-hand curve of R = 1800 m and
# cant 0.08 m (balance speed about 110 km/h: v^2 = g u R / e with e = 1.5 m),
# reached through 150 m clothoid transitions along which the cant ramps linearly
# (ramp gradient 1:1875).
# Speed limits: 60 km/h on the first 1.5 km (leaving a yard), then 120 km/h (a freight
# train of 100 km/h accelerates out of the 60 and reaches its top speed around the curve;
# at 120 km/h the curve's cant deficiency is 14 mm).
# Signs: radius and cant > 0 = left-hand curve (right rail raised); < 0 = right-hand.
name: main-line
description: >-
  Invented main line, written by hand from design elements: 3 km straight, one long
  right-hand curve (R 1800 m, 1200 m of arc, cant 0.08 m ramped along 150 m clothoid
  transitions), 3.5 km straight; 8 km in all.
source: written for railslosh (representative design, not a real line)
elements:
  - {kind: straight, length: 1500, speed_limit_kmh: 60, label: leaving the yard}
  - {kind: straight, length: 1500, speed_limit_kmh: 120}
  - {kind: transition, length: 150, radius_start: inf, radius_end: -1800, cant_start: 0, cant_end: -0.08}
  - {kind: arc, length: 1200, radius: -1800, cant: -0.08}
  - {kind: transition, length: 150, radius_start: -1800, radius_end: inf, cant_start: -0.08, cant_end: 0}
  - {kind: straight, length: 3500}
