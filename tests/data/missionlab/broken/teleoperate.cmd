-- expect: 8:14: TELEOPERATE has no equivalent
MISSION NAME "broken"
OVERLAY "../lab.ovl"
NEW-ROBOT r "mlab-robot"
UNIT <all> r
COMMAND LIST:
 0. UNIT all START StartPlace
 1. UNIT all TELOP Bench
