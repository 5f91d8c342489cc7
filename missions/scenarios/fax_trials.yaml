# The paper's trials (section 4.4): ten fax requests from the same start, help in the
# fax room in some and not in others, dead reckoning as on the real Nomad 200. The
# paper: 7 successes (4 deliveries with help, 3 returns home when nobody helped) and
# 3 failures, all from dead reckoning. `missionctl batch --scenario fax_trials --runs 10
# --seed 2004` runs it; docs/trials.md has the tables and the calibration.
name: fax_trials
map: ../../maps/office.yaml
mission: ../fax_delivery.cdl
seed: 2004
tick: 0.1 s
duration: 600 s                      # a normal run takes 180-250 s
clock: "09:00"
robot:
  start: home                        # always the same start
  # Calibration, to the paper's 3 failures in 10 (docs/trials.md): about 30 % of 200 runs
  # fail from dead reckoning without map localization (30.0 % at seed 2004, with today's
  # navigation and dead reckoning judged from the run). 1 cm/sqrt(m) along the track,
  # 0.35 deg/sqrt(m) of random heading error and a systematic drift of 0.05 deg/m (it was
  # 0.1 when failures were counted by a fixed 1.5 m threshold): over the ~50 m of a
  # delivery that often puts the belief further off than the AtGoal tolerance.
  odometry: {distance_sigma: 0.01, heading_sigma_deg: 0.35, drift_deg_per_m: 0.05}
people:
  - {name: person1, at: office_12, picks_up: true, response: 3 s}                # the requester
  - {name: person2, at: [23.8, 8.6], helps: true, response: 15 s, present: 0.5}  # in the fax room, or not
events:
  - {at: 5 s, request: fax_delivery, from: office_12}
localization: none                   # as in the paper; `localization=map` is the future work
# The paper's successes: the fax delivered, or home after giving up (docs/trials.md, "Outcomes").
success: [delivered, returned_home]
