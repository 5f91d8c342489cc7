-- expect: 4:27: robot parameter 'base_velocity' = 0.1 has no equivalent
MISSION NAME "broken"
OVERLAY "../lab.ovl"
NEW-ROBOT r "mlab-robot" (base_velocity = 0.1)
UNIT <all> r
COMMAND LIST:
 0. UNIT all START StartPlace
 1. UNIT all MOVETO Bench
