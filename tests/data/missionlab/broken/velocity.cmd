-- expect: 4:27: robot parameter 'base_velocity' must be a speed in m/s above 0, got fast
MISSION NAME "broken"
OVERLAY "../lab.ovl"
NEW-ROBOT r "mlab-robot" (base_velocity = fast)
UNIT <all> r
COMMAND LIST:
 0. UNIT all START StartPlace
 1. UNIT all MOVETO Bench
