-- expect: 9:2: expected
MISSION NAME "broken"
OVERLAY "../lab.ovl"
NEW-ROBOT r "mlab-robot"
UNIT <all> r
COMMAND LIST:
 0. UNIT all START StartPlace
 1. UNIT all MOVETO Bench
 2 UNIT all STOP
