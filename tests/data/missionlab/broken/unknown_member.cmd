-- expect: 5:1: unit 'all': no robot called 'rr'
MISSION NAME "broken"
OVERLAY "../lab.ovl"
NEW-ROBOT r "mlab-robot"
UNIT <all> rr
COMMAND LIST:
 0. UNIT all START StartPlace
