-- expect: 8:27: the UNTIL clause of OCCUPY has no equivalent
MISSION NAME "broken"
OVERLAY "../lab.ovl"
NEW-ROBOT r "mlab-robot"
UNIT <all> r
COMMAND LIST:
 0. UNIT all START StartPlace
 1. UNIT all OCCUPY Bench UNTIL TIMEOUT 30
