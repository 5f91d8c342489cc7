# First draft (simulator engineer): as helpers, and person3 walks the corridor
# clapping to draw the robot's attention (the paper's Fig. 6g).
name: clapping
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
  - {name: person2, at: [23.8, 8.6], helps: true, response: 15 s}
  - {name: person3, route: [corridor_w, corridor_e], speed: 1.0 m/s}
sounds:
  - {source: person3, start: 150 s, every: 4 s, count: 10, level: 4}
events:
  - {at: 5 s, request: fax_delivery, from: office_12}
localization: operator
