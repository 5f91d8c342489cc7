# The paper's Fig. 7 on the paper's own floor: the MaRC 3rd floor (maps/marc3f.yaml, from
# MissionLab's marc3f.ovl). The robot starts at home in the Mobile Robot Lab; person1, who
# asks for the fax, sits in the lab too (the paper's Fig. 6h-i: the robot "comes back to the
# room where it started" to deliver). Nobody is in the Copy Room, so the robot waits in vain,
# grows frustrated and homesick, and goes home. Otherwise as no_helpers.
name: marc3f_no_helpers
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
events:
  - {at: 5 s, request: fax_delivery, from: P3}
localization: none
