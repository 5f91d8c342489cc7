-- expect: 8:5: MOVETO: 'Bnech' is not a PP of the overlay
MISSION NAME "broken"
OVERLAY "../lab.ovl"
NEW-ROBOT r "mlab-robot"
UNIT <all> r
COMMAND LIST:
 0. UNIT all START StartPlace
 1. UNIT all MOVETO Bnech
