# Layout tables of the synthetic routes (read by analysis.synth.buildings): the CHAMP courses, the
# classroom furniture and the human timings the route builders use. Metres and seconds.

# One foot in metres (the CHAMP courses are specified in feet / yards).
foot_m: 0.3048

# The CHAMP agility tests (Gailey et al. 2013, Comprehensive High-level Activity Mobility Predictor;
# the dissertation, section "Comprehensive High-Level Activity Mobility Predictor (CHAMP)").
champ:
  # Edgren side step: five cones in a line three feet apart, side stepping back and forth for 10 s.
  edgren:
    cone_spacing_ft: 3
    n_cones: 5
    test_s: 10.0
  # Illinois agility test: a 10 m x 5 m weaving run; the four centre cones 3.3 m apart (the standard
  # Illinois layout).
  illinois:
    length_m: 10.0
    width_m: 5.0
    cone_spacing_m: 3.3
  # T-test (Semenick 1990): 10 yd forward, 5 yd to each side (the dissertation summarises the course as
  # 10 m by 3.5 m; the generator uses the standard yard layout); the hand touches the cones, so the
  # pelvis stops short of them (an assumption).
  ttest:
    forward_ft: 30
    side_ft: 15
    touch_offset_m: 0.4
  # rest between repeated trials of one test (an assumption)
  rest_s: [15.0, 45.0]

# Classroom furniture: pairs of desks in rows facing the front, two chairs behind each (typical
# university teaching room furniture; design choices).
classroom:
  desk_m: [0.6, 1.2]        # footprint: depth along the room, width across it
  chair_m: [0.45, 0.45]     # chair footprint
  chair_back_m: 0.99        # extreme of a (jittered) chair behind its desk centre
  n_rows: 3
  n_columns: 3
  turn_radius_m: 0.4        # radius of the 90 deg turns between classroom lanes
  chair_clearance_m: 0.35   # classroom paths keep at least this distance from every chair footprint

# Human timings and clearances (assumptions in the range of everyday walking).
walker:
  stop_duration_s: [2.0, 8.0]   # a stop in a corridor
  door_duration_s: [2.5, 3.5]   # opening a door and passing it
  door_standoff_m: 0.5          # a door is opened standing this far in front of its plane
  handrail_height_m: 0.9        # rail top above the walking surface (inside building codes' 0.85-1.0 m)
