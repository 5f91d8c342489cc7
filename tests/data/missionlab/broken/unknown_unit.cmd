-- expect: 7:5: no unit or robot called 'al'
MISSION NAME "broken"
OVERLAY "../lab.ovl"
NEW-ROBOT r "mlab-robot"
UNIT <all> r
COMMAND LIST:
 0. UNIT al START StartPlace
