name: exec_test
map: two_rooms.yaml
mission: go_east.cdl
seed: 7
tick: 0.1 s
duration: 120 s
clock: "09:00"
robot:
  start: home
  odometry: {distance_sigma: 0.0, heading_sigma_deg: 0.0, drift_deg_per_m: 0.0}
events:
  - {at: 2 s, request: go, from: east}
localization: operator
