# The vehicle of the thesis problems (problems/thesis): the 1987 Honda Accord of
# accord-1987.yaml with the calibrated hydraulic assist and steering friction on
# (fitted by `sbwopt problems calibrate`, docs/problems.md).
#   sbwopt simulate --manoeuvre iso3888-1 --speed-kph 48 --seed 1 \
#       --vehicle problems/vehicles/accord-1987-assisted.yaml -o run1.csv
# reproduces the numbers of problems/thesis/iso3888-1_48kph_run1.csv.
name: Honda Accord 1987 with hydraulic assist (thesis problems)
wheelbase_m: 2.60                          # L, Table 2 ('89 Accord: 102.4 in)
cg_to_front_axle_m: 1.01                   # a, Table 2
cg_to_rear_axle_m: 1.59                    # b, Table 2
mass_kg: 1270                              # m, Table 2
yaw_inertia_kg_m2: 673.6                   # J, Table 2 (low: m*a*b = 2040 is typical)
handwheel_inertia_kg_m2: 0.088             # J_sw, Table 2
road_wheel_inertia_kg_m2: 1.91             # J_w, Table 2 ("191" in the OCR)
trail_m: 0.047                             # c, Table 2: caster + pneumatic trail
cornering_stiffness_front_n_per_rad: 50863 # C_f, axle, Table 2
cornering_stiffness_rear_n_per_rad: 38906  # C_r, axle, Table 2
steering_ratio: 16                         # 1/g, omitted by the thesis (15-18 typical)
width_m: 1.694                             # w, implied by Table 3 lane widths
steering_damping_low_nm_s_per_rad: 375     # b_s at the road wheels, 48 and 64 km/h
steering_damping_high_nm_s_per_rad: 500    # b_s at 97 km/h
steering_damping_low_speed_m_s: "64 km/h"  # linear in speed between, held outside
steering_damping_high_speed_m_s: "97 km/h"
assist:                                    # hydraulic power assist, on: the vehicle of problems/thesis
  enabled: true
  relief_pressure_pa: "8 MPa"              # Honda pump shut-off 7.85-8.55 MPa
  piston_area_m2: "7.5 cm**2"
  pinion_radius_m: "7.3 mm"                # 45.58 mm of rack per pinion turn
  valve_saturation_torque_nm: 11.85        # calibrated (sbwopt problems calibrate)
  boost_exponent: 2.474                    # calibrated
  speed_gain_min: 0.8717                   # calibrated: 87 % of the assist at high speed
  speed_gain_ref_m_s: 20.0
friction:                                  # Dahl friction at the handwheel (docs/model.md)
  column_friction_nm: 0.8412               # calibrated: column bearings and joints, felt directly
  column_stiffness_nm_per_rad: 49.18       # calibrated
  rack_friction_nm: 0.5403                 # calibrated: rack and gear, shared by the assist
  rack_stiffness_nm_per_rad: 30.75         # calibrated
