-- expect: 3:1: the OVERLAY nowhere.ovl does not exist
MISSION NAME "broken"
OVERLAY "nowhere.ovl"
NEW-ROBOT r "mlab-robot"
COMMAND LIST:
 0. UNIT r START StartPlace
