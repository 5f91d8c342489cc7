# First draft (simulator engineer): the fax room is empty, so the robot waits in
# vain, grows frustrated and homesick, and goes home (the paper's 3 failed requests).
name: no_helpers
map: ../../maps/office.yaml
mission: ../fax_delivery.cdl
seed: 1
tick: 0.1 s
duration: 900 s
clock: "09:00"
robot:
  start: home
  odometry: {distance_sigma: 0.01, heading_sigma_deg: 0.5, drift_deg_per_m: 0.0}
people:
  - {name: person1, at: office_12, picks_up: true, response: 3 s}
events:
  - {at: 5 s, request: fax_delivery, from: office_12}
localization: none
