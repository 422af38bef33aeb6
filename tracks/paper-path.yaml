# Bundled track for railslosh, written by hand from design elements.
# RECONSTRUCTION of the freight path of Figures 4 and 5 of "Rail Damage Potentials
# of Sloshing Cargo". The paper gives no coordinates, no element list and no element
# lengths: only a map (Fig. 4, one reference point 20°23'16.31" N 99°59'08.85" W), the
# order of the turns ("a left turn followed by a right turn, and a close left turn")
# and the radius range (Fig. 5, "radius ranging from 2000 to 229 meters"). Everything
# else below is chosen, not measured. The reasoning is in docs/tracks.md:
#  - 2000 m: the largest radius of Fig. 5, as the first part of the first (left) curve;
#    800 m for its second part is a free choice (a visible first left turn).
#  - 229 m: the close left curve of the text and Fig. 5 (the smallest radius).
#  - 450 m right curve: the paper's max/min damage ratios at 70 km/h, 34 (4th power)
#    and 14 (3rd power), both mean F_max/F_min = 2.41 for the right-side wheel force.
#    A first quasi-static estimate, F_R ~ F_static (1 + 0.357 a) with a = v^2 kappa,
#    gave 400 m; with the full model (dynamic overshoot in the close 229 m curve) 400 m
#    gives 17 and 44, 450 m gives 14.0 and 33.7 (medium damping, 10 m segments, layout
#    paper), 500 m gives 12.1 and 27.7. 450 m is the bundled choice.
#  - Transitions (clothoids, curvature linear in s) 60-70 m; no cant (the paper uses
#    a = v^2/r, eq. 10); straights of 250 m at the start (the car starts at rest on a
#    straight) and 200 m at the end.
#  - Speed limit: one constant 70 km/h (the top of the paper's speeds 30-50-70 km/h),
#    for studies that run the line's speed profile; the paper reproduction itself runs
#    at the paper's constant speeds and ignores it (docs/speed.md).
# Signs: radius > 0 = left-hand curve in the running direction, < 0 = right-hand.
name: paper-path
description: >-
  Reconstruction (not survey data) of the freight path of Figs. 4-5 of "Rail Damage
  Potentials of Sloshing Cargo" (urban area of a Mexican city): straight, left curve
  (2000 m, compound to 800 m), right curve 450 m, straight, close left curve 229 m,
  straight; clothoid transitions, no cant. Written by hand from design elements; the
  paper gives no coordinates, radii other than 2000 m and 229 m are chosen.
source: written for railslosh from the paper's text and figures (see docs/tracks.md)
elements:
  - {kind: straight, length: 250, label: start straight, speed_limit_kmh: 70}
  - {kind: transition, length: 60, radius_start: inf, radius_end: 2000}
  - {kind: arc, length: 300, radius: 2000, label: "left curve, 2000 m part"}
  - {kind: transition, length: 60, radius_start: 2000, radius_end: 800}
  - {kind: arc, length: 250, radius: 800, label: "left curve, 800 m part"}
  - {kind: transition, length: 60, radius_start: 800, radius_end: inf}
  - {kind: straight, length: 150}
  - {kind: transition, length: 60, radius_start: inf, radius_end: -450}
  - {kind: arc, length: 300, radius: -450, label: right curve}
  - {kind: transition, length: 60, radius_start: -450, radius_end: inf}
  - {kind: straight, length: 400}
  - {kind: transition, length: 70, radius_start: inf, radius_end: 229}
  - {kind: arc, length: 280, radius: 229, label: close left curve}
  - {kind: transition, length: 70, radius_start: 229, radius_end: inf}
  - {kind: straight, length: 200, label: end straight}
