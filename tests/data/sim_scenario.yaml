name: sim_test
map: sim_room.yaml
mission: sim_empty.cdl
seed: 7
tick: 0.1 s
duration: 60 s
clock: "09:30"
robot:
  start: home
  odometry: {distance_sigma: 0.02, heading_sigma_deg: 1.0, drift_deg_per_m: 0.5}
people:
  - {name: helper, at: west, helps: true, response: 3 s}
  - {name: walker, route: [east, east_far], speed: 0.8 m/s}
  - {name: maybe, at: [3, 3], present: 0.5}
sounds:
  - {source: walker, start: 2 s, every: 1 s, count: 3, level: 4}
events:
  - {at: 0.5 s, request: fax_delivery, from: east}
  - {at: 20 s, button: fax_taken}
localization: operator
localization_delay: 2 s
