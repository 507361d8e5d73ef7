# The buildings of the synthetic cohort (read by analysis.synth.buildings).
#
# Per building: the ranges [lo, hi] its stair and corridor geometry is drawn from (metres; n_steps:
# risers per flight), and its look (colours as linear RGB in [0, 1], materials and lighting, read by
# the head-camera renderer, analysis.synth.shading).
# Stair ranges stay inside riser 0.15-0.19 m, tread 0.25-0.32 m, 8-12 steps; corridor/stairwell widths
# inside 2-3 m (the ranges of building codes and the dissertation's campus stairs; design choices, not fits).

# Building reserved for the generalisation test: never drawn by the rng, only when forced with building=.
generalisation_building: D
# The buildings a route is drawn in.
training_buildings: [A, B, C]

buildings:
  A:
    description: "1970s teaching block: concrete stairs with yellow nosings, vinyl corridors"
    riser_m: [0.165, 0.175]
    tread_m: [0.28, 0.30]
    n_steps: [9, 11]
    flight_width_m: [1.10, 1.25]
    well_m: [0.15, 0.25]
    nosing_m: 0.025
    corridor_width_m: [2.2, 3.0]
    ceiling_m: [2.7, 3.0]
    style:
      wall_rgb: [0.90, 0.88, 0.82]
      floor_material: vinyl
      floor_rgb: [0.55, 0.57, 0.60]
      stair_material: concrete
      nosing_rgb: [0.95, 0.80, 0.10]
      handrail_material: painted_steel
      door_rgb: [0.45, 0.30, 0.20]
      lighting: fluorescent
  B:
    description: "brick faculty building: terrazzo stairs, wooden handrails"
    riser_m: [0.17, 0.18]
    tread_m: [0.27, 0.29]
    n_steps: [8, 12]
    flight_width_m: [1.0, 1.2]
    well_m: [0.2, 0.3]
    nosing_m: 0.03
    corridor_width_m: [2.0, 2.6]
    ceiling_m: [2.6, 2.9]
    style:
      wall_rgb: [0.80, 0.74, 0.66]
      floor_material: terrazzo
      floor_rgb: [0.70, 0.68, 0.64]
      stair_material: terrazzo
      nosing_rgb: [0.25, 0.25, 0.25]
      handrail_material: oak
      door_rgb: [0.20, 0.35, 0.55]
      lighting: warm_led
  C:
    description: "new learning centre: timber-clad stairs, glass balustrades, carpet"
    riser_m: [0.155, 0.17]
    tread_m: [0.29, 0.32]
    n_steps: [10, 12]
    flight_width_m: [1.2, 1.3]
    well_m: [0.15, 0.3]
    nosing_m: 0.02
    corridor_width_m: [2.4, 3.0]
    ceiling_m: [2.8, 3.2]
    style:
      wall_rgb: [0.96, 0.96, 0.96]
      floor_material: carpet_tiles
      floor_rgb: [0.30, 0.34, 0.40]
      stair_material: timber
      nosing_rgb: [0.15, 0.15, 0.15]
      handrail_material: stainless_glass
      door_rgb: [0.85, 0.85, 0.80]
      lighting: daylight_led
  D:
    description: "generalisation building: steep narrow stairs, dark rubber floors"
    riser_m: [0.18, 0.19]
    tread_m: [0.25, 0.27]
    n_steps: [8, 10]
    flight_width_m: [1.0, 1.1]
    well_m: [0.1, 0.2]
    nosing_m: 0.035
    corridor_width_m: [2.0, 2.4]
    ceiling_m: [2.5, 2.8]
    style:
      wall_rgb: [0.62, 0.70, 0.66]
      floor_material: rubber
      floor_rgb: [0.18, 0.18, 0.20]
      stair_material: rubber_on_steel
      nosing_rgb: [0.90, 0.90, 0.90]
      handrail_material: galvanised_steel
      door_rgb: [0.60, 0.10, 0.10]
      lighting: cold_led
