# The paper's Fig. 6g: on the way to deliver the fax, person3 claps to draw the
# robot's attention. The first claps are attended (the robot turns to the person,
# acknowledges, resumes its plan); curiosity wears down with every detection until
# the clapping is ignored; clapping on regardless makes the robot angry enough to
# warn the person. Otherwise as `helpers`.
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
  - {name: person3, at: [17.5, 4.4]}                 # in the corridor, by the south wall
sounds:
  - {source: person3, start: 100 s, every: 0.6 s, count: 150, level: 4}
events:
  - {at: 5 s, request: fax_delivery, from: office_12}
localization: operator
localization_delay: 5 s
