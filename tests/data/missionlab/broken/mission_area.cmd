-- expect: 6:1: MISSION-AREA in a command file has no equivalent
MISSION NAME "broken"
OVERLAY "../lab.ovl"
NEW-ROBOT r "mlab-robot"
UNIT <all> r
MISSION-AREA 40 40
COMMAND LIST:
 0. UNIT all START StartPlace
