# The paper's Fig. 6g on the MaRC 3rd floor: on the way back from the Copy Room with the fax,
# person3, standing by the north wall of the hallway, claps to draw the robot's attention. The
# first claps are attended; curiosity wears down with every detection until the clapping is
# ignored; clapping on regardless makes the robot angry enough to warn the person. Otherwise
# as marc3f_helpers (and clapping, on our office).
name: marc3f_clapping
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
  - {name: person3, at: [23.0, 18.6]}                                # in the hallway, by its north wall
sounds:
  - {source: person3, start: 70 s, every: 0.6 s, count: 150, level: 4}   # from when the robot sets off with the fax
events:
  - {at: 5 s, request: fax_delivery, from: P3}
localization: operator
localization_delay: 5 s
