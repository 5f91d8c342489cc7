# The fax delivered on the MaRC 3rd floor: person2, at the fax machine in the Copy Room, loads
# the fax when asked; the robot brings it to person1 in the Mobile Robot Lab and goes home.
# Otherwise as marc3f_no_helpers (and helpers, on our office).
name: marc3f_helpers
map: ../../maps/marc3f.yaml
mission: ../fax_delivery.cdl
seed: 1
tick: 0.1 s
duration: 900 s
clock: "09:00"
robot:
  start: home
  odometry: {distance_sigma: 0.01, heading_sigma_deg: 0.5, drift_deg_per_m: 0.0}
people:
  - {name: person1, at: P3, picks_up: true, response: 3 s}
  - {name: person2, at: [29.8, 12.6], helps: true, response: 15 s}   # in the Copy Room, by the fax
events:
  - {at: 5 s, request: fax_delivery, from: P3}
localization: operator
localization_delay: 5 s
