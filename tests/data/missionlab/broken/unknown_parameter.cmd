-- expect: 4:27: robot parameter 'avoid_obstacle_spere' has no equivalent
MISSION NAME "broken"
OVERLAY "../lab.ovl"
NEW-ROBOT r "mlab-robot" (avoid_obstacle_spere = 1)
UNIT <all> r
COMMAND LIST:
 0. UNIT all START StartPlace
 1. UNIT all MOVETO Bench
