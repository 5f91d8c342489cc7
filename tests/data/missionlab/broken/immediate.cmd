-- expect: 2:1: an IMMEDIATE COMMAND is a console command, not a mission
IMMEDIATE COMMAND: UNIT all STOP
