-- expect: 4:1: robot 'r' is never started
MISSION NAME "broken"
OVERLAY "../lab.ovl"
NEW-ROBOT r "mlab-robot"
UNIT <all> r
COMMAND LIST:
 0. QUIT
