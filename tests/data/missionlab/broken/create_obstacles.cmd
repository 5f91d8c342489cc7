-- expect: 6:1: CREATE-OBSTACLES has no equivalent in a scenario
MISSION NAME "broken"
OVERLAY "../lab.ovl"
NEW-ROBOT r "mlab-robot"
UNIT <all> r
CREATE-OBSTACLES
COMMAND LIST:
 0. UNIT all START StartPlace
